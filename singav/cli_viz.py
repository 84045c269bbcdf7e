"""``singav animate`` / ``singav view``: the closed-loop runs of a scenario in Meshcat."""

from __future__ import annotations

import argparse

DEFAULT_SOLVERS = ["sep-exact", "sep-dr", "sep-edr"]


def _add_scenario(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default=None, help="check the scenario's robot (optional)")
    p.add_argument("--scenario", default="paper", help="scenario name (default: paper)")
    p.add_argument("--solvers", nargs="+", default=DEFAULT_SOLVERS, metavar="NAME",
                   help="solvers to animate (default: sep-exact sep-dr sep-edr)")


def _provider(args: argparse.Namespace):
    from . import experiment, scenarios

    sc = scenarios.get(args.scenario)
    if args.robot is not None and args.robot != sc.robot:
        raise SystemExit(f"scenario {sc.name!r} is defined for robot {sc.robot!r}, "
                         f"not {args.robot!r}")
    res = experiment.run(sc.name, args.solvers, modes=("closed_loop",))
    return experiment.animation_inputs(res, args.solvers)


def add_animate_arguments(p: argparse.ArgumentParser) -> None:
    from viz.cli import add_animate_arguments as add

    _add_scenario(p)
    add(p)


def run_animate(args: argparse.Namespace) -> int:
    from viz.cli import run_animate as run

    return run(args, _provider)


def add_view_arguments(p: argparse.ArgumentParser) -> None:
    from viz.cli import add_view_arguments as add

    _add_scenario(p)
    add(p)


def run_view(args: argparse.Namespace) -> int:
    from viz.cli import run_view as run

    return run(args, _provider)
