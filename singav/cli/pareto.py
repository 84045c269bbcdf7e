"""``singav pareto``: the fronts of every method over a log grid of its damping parameter."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from singav.cli._checks import known, positive_int, seed
from singav.cli._run_options import add_force_argument

#: The arms of the default study.
ARMS = ("paper6r", "puma560", "jaco2", "ur5")
#: The families and path groups (checked before any work).
FAMILIES = ("EDR", "DR", "DLS", "selective", "SDLS", "J-PARSE", "QP", "Servo", "direct")
GROUPS = ("shoulder", "elbow", "wrist", "unreachable", "teleop")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav pareto``."""
    p.add_argument("--robot", nargs="+", default=list(ARMS), metavar="NAME",
                   help="arms of `singav robots` with a family (default: %(default)s)")
    p.add_argument("--out", type=Path, default=Path("out/pareto"), help="output folder")
    add_force_argument(p)
    p.add_argument("--grid", choices=("small", "default"), default="default",
                   help="grid size: default (10 log-spaced members per family, the QP 8; "
                   "the package default one of them) or small (3)")
    p.add_argument("--seed", type=seed, default=0,
                   help="seed of the benchmark paths (0: the stored ones) and of the noise")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="processes (default: one per core)")
    p.add_argument("--families", nargs="+", default=None, metavar="NAME",
                   help=f"only these families (default: all: {', '.join(FAMILIES)})")
    p.add_argument("--kinds", nargs="+", default=None, metavar="GROUP",
                   help=f"only these path groups (default: all: {', '.join(GROUPS)})")


def run(args: argparse.Namespace) -> int:
    """Run the study, write its files atomically and print the matched-budget tables."""
    from singav.arms.catalogue import robots
    from singav.experiments import pareto, pareto_outputs
    from singav.utils.outdir import Output, summary_line

    known("robot", args.robot, robots())
    known("family(ies)", args.families, FAMILIES)
    known("path group(s)", args.kinds, GROUPS)
    t0 = time.perf_counter()
    with Output(args.out, force=args.force, command="pareto") as o:
        results, analyses = [], []
        for robot in args.robot:
            t1 = time.perf_counter()
            res = pareto.study(robot, args.grid, args.seed, args.workers, args.families,
                               args.kinds)
            an = pareto_outputs.analyse(res)
            pareto_outputs.write_figures(res, an, o.path)
            results.append(res)
            analyses.append(an)
            print(f"{robot}: {len(res['rows'])} runs of (member, path) in "
                  f"{time.perf_counter() - t1:.1f} s", file=sys.stderr)
        pareto_outputs.write_points(results, o.path / "points.csv")
        pareto_outputs.write_matched(results, analyses, o.path)
        pareto_outputs.write_json(results, analyses, o.path / "pareto.json")
    print((args.out / "matched_budget.md").read_text())
    print(f"total {time.perf_counter() - t0:.1f} s")
    print(summary_line(o.files))
    return 0
