"""``singav compare``: any stored scenario for every (or some) solver(s)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from singav.cli._run_options import add_run_arguments, run_scenario


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav compare``."""
    p.add_argument("--robot", default=None, help="check the scenario's robot (optional)")
    p.add_argument("--scenario", default="paper", help="scenario name")
    p.add_argument("--list", action="store_true", help="list scenarios and solvers, then exit")
    add_run_arguments(p, None)


def run(args: argparse.Namespace) -> int:
    """Run the scenario (``--list``: print the scenarios and solvers)."""
    from singav.baselines.registry import names as solver_names
    from singav.experiments import scenarios

    if args.list:
        for n in scenarios.names():
            sc = scenarios.get(n)
            print(f"{n:20s} {sc.robot:8s} {sc.description}")
        print("solvers:", " ".join(solver_names()))
        return 0
    sc = scenarios.get(args.scenario)
    if args.robot is not None and args.robot != sc.robot:
        print(f"scenario {sc.name!r} is defined for robot {sc.robot!r}, not {args.robot!r}",
              file=sys.stderr)
        return 2
    return run_scenario(sc.name, args, args.out or Path("out") / sc.name)
