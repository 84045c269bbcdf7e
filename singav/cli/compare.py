"""``singav compare``: a stored scenario or a scenario file for every (or some) solver(s)."""

from __future__ import annotations

import argparse
from pathlib import Path

from singav.cli._run_options import add_run_arguments, resolve_scenario, run_scenario


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav compare``."""
    p.add_argument("--scenario", default=None, metavar="NAME|FILE",
                   help="a stored scenario (see --list) or a .json/.toml scenario file "
                   "(docs/scenarios.md); required unless --list")
    p.add_argument("--list", action="store_true", help="list scenarios and solvers, then exit")
    add_run_arguments(p, None)


def run(args: argparse.Namespace) -> int:
    """Run the scenario into ``--out`` (default ``out/<scenario>``); ``--list``: print the
    scenarios and solvers.
    """
    from singav.baselines.registry import names as solver_names
    from singav.experiments import scenarios

    if args.list:
        for n in scenarios.names():
            sc = scenarios.get(n)
            print(f"{n:20s} {sc.robot:8s} {sc.description}")
        print("solvers:", " ".join(solver_names()))
        return 0
    if args.scenario is None:
        raise ValueError("--scenario is required: a stored scenario "
                         f"({', '.join(scenarios.names())}) or a .json/.toml file")
    sc = resolve_scenario(args.scenario)
    return run_scenario(sc, args, args.out or Path("out") / sc.name, "compare")
