"""Options and scenario runs shared by ``singav animate`` and ``singav view``.

Nothing here imports :mod:`singav.viz` (Meshcat) or the harness at import time: they are loaded
when an animation actually runs.
"""

from __future__ import annotations

import argparse
from typing import Any

#: The solvers animated unless ``--solvers`` names others.
DEFAULT_SOLVERS = ["sep-exact", "sep-dr", "sep-edr"]


def add_scenario_arguments(p: argparse.ArgumentParser) -> None:
    """Scenario and solvers of the closed-loop runs to show."""
    p.add_argument("--robot", default=None, help="check the scenario's robot (optional)")
    p.add_argument("--scenario", default="paper", help="scenario name")
    p.add_argument("--solvers", nargs="+", default=DEFAULT_SOLVERS, metavar="NAME",
                   help="solvers to animate")


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """Frame rate, region thresholds and layout of the animation."""
    from singav.params import preset

    parser.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    parser.add_argument("--epsilon", type=float, nargs=3, default=list(preset("paper").eps),
                        metavar=("EPS1_M", "EPS2_M", "EPS3"),
                        help="singular-region thresholds for k1 (m), k2 (m), k3 (default: paper)")
    parser.add_argument("--spacing", type=float, default=None,
                        help="distance between the arms along y (m); default: automatic")
    parser.add_argument("--warn-ratio", type=float, default=10.0,
                        help="|k_i|/eps_i from which a marker is green")
    parser.add_argument("--no-play", action="store_true", help="do not start playing on load")


def scenario_runs(args: argparse.Namespace) -> tuple[Any, Any, Any, Any]:
    """(arm, t, runs, desired) of the closed-loop runs of ``args.solvers`` on the scenario."""
    from singav.experiments import runner, scenarios

    sc = scenarios.get(args.scenario)
    if args.robot is not None and args.robot != sc.robot:
        raise ValueError(f"scenario {sc.name!r} is defined for robot {sc.robot!r}, "
                         f"not {args.robot!r}")
    res = runner.run(sc.name, args.solvers, modes=("closed_loop",))
    return runner.animation_inputs(res, args.solvers)
