"""``singav stats``: every solver along seeded random lines through singular configurations."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav stats``."""
    p.add_argument("--robot", default="paper6r", help="a DH robot (paper6r, puma560)")
    p.add_argument("--n", type=int, default=12, help="number of random lines")
    p.add_argument("--seed", type=int, default=0, help="seed of the lines")
    p.add_argument("--dt", type=float, default=0.01, help="sampling step along the lines (s)")
    p.add_argument("--solvers", nargs="+", default=None, metavar="NAME", help="default: all")
    p.add_argument("--params", default="paper", help="damping preset: paper or default")
    p.add_argument("--out", type=Path, default=Path("out/stats"), help="output directory")
    p.add_argument("--miss", nargs=3, type=float, default=None, metavar=("K1_M", "K2_M", "K3"),
                   help="near-miss lines: miss distances in k1 (m), k2 (m), k3 (sin th5)")


def run(args: argparse.Namespace) -> int:
    """Run the lines, write stats.json / stats.md and print the table."""
    from singav.experiments.statistics import markdown, random_line_stats, write

    stats = random_line_stats(args.robot, args.n, args.seed, args.solvers, args.dt,
                              args.params, progress=True,
                              miss=None if args.miss is None else tuple(args.miss))
    write(stats, args.out)
    print(markdown(stats))
    print(f"wrote {args.out}/stats.json and stats.md")
    return 0
