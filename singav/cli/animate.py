"""``singav animate``: the closed-loop runs of a scenario as a self-contained Meshcat page."""

from __future__ import annotations

import argparse

from singav.cli._viz_options import add_common_arguments, add_scenario_arguments, scenario_runs


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav animate``."""
    add_scenario_arguments(p)
    p.add_argument("--out", "-o", default="out/animation.html", help="HTML file to write")
    add_common_arguments(p)


def run(args: argparse.Namespace) -> int:
    """Write the page; prints its path and size."""
    arm, t, runs, desired = scenario_runs(args)
    from singav.viz import animate

    path = animate(arm, t, runs, desired=desired, epsilon=args.epsilon, out=args.out,
                   fps=args.fps, spacing=args.spacing, warn_ratio=args.warn_ratio,
                   play=not args.no_play)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB); open it in a browser")
    return 0
