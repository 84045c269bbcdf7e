"""``singav stats``: every solver along seeded random lines through singular configurations."""

from __future__ import annotations

import argparse
from pathlib import Path

from singav.cli._checks import known, nonneg_float, positive_float, positive_int, seed
from singav.cli._run_options import add_force_argument


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav stats``."""
    p.add_argument("--robot", default="paper6r",
                   help="a robot of `singav robots` (DH arms: closed-form lines; others: lines "
                   "built with line_through, singav.experiments.random_lines)")
    p.add_argument("--n", type=positive_int, default=12, help="number of random lines")
    p.add_argument("--seed", type=seed, default=0, help="seed of the lines")
    p.add_argument("--dt", type=positive_float, default=0.01,
                   help="sampling step along the lines (s)")
    p.add_argument("--solvers", nargs="+", default=None, metavar="NAME",
                   help="solver names (default: all)")
    p.add_argument("--params", default="default",
                   help="damping preset: default (per robot, the API's) or paper")
    p.add_argument("--out", type=Path, default=Path("out/stats"), help="output folder")
    add_force_argument(p)
    p.add_argument("--miss", nargs=3, type=nonneg_float, default=None,
                   metavar=("K1_M", "K2_M", "K3"),
                   help="near-miss lines: miss distances in k1 (m), k2 (m), k3 (sin th5) "
                   "(default: through the singularities)")


def run(args: argparse.Namespace) -> int:
    """Run the lines, write stats.json / stats.md and print the table (<= 100 columns)."""
    from singav.arms.catalogue import robots
    from singav.baselines.registry import names as solver_names
    from singav.experiments.statistics import random_line_stats, terminal_table, write
    from singav.params import presets
    from singav.utils.outdir import Output, summary_line

    known("robot", args.robot, robots())
    known("solver(s)", args.solvers, solver_names())
    known("damping preset", args.params, presets())
    with Output(args.out, force=args.force, command="stats") as o:
        stats = random_line_stats(args.robot, args.n, args.seed, args.solvers, args.dt,
                                  args.params, progress=True,
                                  miss=None if args.miss is None else tuple(args.miss))
        write(stats, o.path)
    print(terminal_table(stats), end="")
    print(summary_line(o.files))
    return 0
