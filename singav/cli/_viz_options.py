"""Options and scenario runs shared by ``singav animate`` and ``singav view``.

Nothing here imports :mod:`singav.viz` (Meshcat) or the harness at import time: they are loaded
when an animation actually runs.
"""

from __future__ import annotations

import argparse
from typing import Any

from singav.cli._checks import known, nonneg_float, positive_float


def add_scenario_arguments(p: argparse.ArgumentParser) -> None:
    """Scenario and solvers of the closed-loop runs to show."""
    p.add_argument("--scenario", default="paper", metavar="NAME|FILE",
                   help="a stored scenario or a .json/.toml scenario file (docs/scenarios.md)")
    p.add_argument("--solvers", nargs="+", default=None, metavar="NAME",
                   help="solvers to animate (default: the paper's three methods for the "
                   "scenario's arm: sep-exact sep-dr sep-edr on PUMA arms, the -dir forms on UR)")
    p.add_argument("--params", default="default",
                   help="damping preset of the separation solvers, whose regions the page "
                   "draws: default (per robot, docs/defaults.md) or paper")


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """Frame rate, region thresholds and layout of the animation."""
    parser.add_argument("--fps", type=positive_float, default=30.0,
                        help="animation frames per second")
    parser.add_argument("--epsilon", type=positive_float, nargs=3, default=None,
                        metavar=("EPS1_M", "EPS2_M", "EPS3"),
                        help="singular-region thresholds drawn for k1 (m), k2 (m), k3 "
                        "(default: the regions of the --params preset that ran)")
    parser.add_argument("--spacing", type=nonneg_float, default=None,
                        help="distance between the arms along y (m); default: automatic")
    parser.add_argument("--warn-ratio", type=positive_float, default=10.0,
                        help="|k_i|/eps_i from which a marker is green")
    parser.add_argument("--no-play", action="store_true", help="do not start playing on load")


def check_viz_options(args: argparse.Namespace) -> Any:
    """Check every option before any simulation (one line, exit status 2); the scenario."""
    from singav.baselines.registry import names as solver_names
    from singav.cli._run_options import check_animation_meshes, resolve_scenario
    from singav.params import presets

    known("solver(s)", args.solvers, solver_names())
    known("damping preset", args.params, presets())
    if args.warn_ratio <= 1.0:
        raise ValueError(f"--warn-ratio must be > 1, got {args.warn_ratio!r}")
    sc = resolve_scenario(args.scenario)
    check_animation_meshes(sc)
    return sc


def scenario_runs(args: argparse.Namespace, sc: Any = None) -> tuple[Any, Any, Any, Any, Any]:
    """(arm, t, runs, desired, eps) of the closed-loop runs of ``args.solvers`` on the scenario
    (``sc``, or ``args.scenario`` checked by :func:`check_viz_options`) with the damping preset
    ``args.params``; ``eps`` the regions to draw: ``args.epsilon`` if given, else the run's.
    """
    from singav.baselines.registry import paper_trio
    from singav.experiments import outputs, runner

    sc = check_viz_options(args) if sc is None else sc
    arm = sc.arm()
    default = paper_trio(arm) if arm.family is not None else outputs.BASELINE_ONLY_ANIMATED
    names = list(args.solvers or default)
    res = runner.run(sc, names, modes=("closed_loop",), params=args.params)
    eps = args.epsilon if args.epsilon is not None else res.summary["damping"]["eps"]
    return (*outputs.animation_inputs(res, names), eps)
