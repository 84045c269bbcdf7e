"""``singav animate``: the closed-loop runs of a scenario as a self-contained Meshcat page."""

from __future__ import annotations

import argparse
from pathlib import Path

from singav.cli._run_options import add_force_argument
from singav.cli._viz_options import (
    add_common_arguments,
    add_scenario_arguments,
    check_viz_options,
    scenario_runs,
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav animate``."""
    add_scenario_arguments(p)
    p.add_argument("--out", "-o", type=Path, default=Path("out/animation.html"),
                   help="HTML file to write")
    add_force_argument(p)
    add_common_arguments(p)


def run(args: argparse.Namespace) -> int:
    """Write the page; prints its path and size."""
    from singav.utils.outdir import Output

    if args.out.suffix != ".html":
        raise ValueError(f"--out {args.out} must end in .html")
    check_viz_options(args)
    with Output(args.out, force=args.force, command="animate", kind="file") as o:
        arm, t, runs, desired, eps = scenario_runs(args)
        from singav.viz import animate

        animate(arm, t, runs, desired=desired, eps=eps, out=o.path,
                fps=args.fps, spacing=args.spacing, warn_ratio=args.warn_ratio,
                play=not args.no_play)
    size = args.out.stat().st_size / 1e6
    print(f"wrote {args.out} ({size:.1f} MB); open it in a browser")
    return 0
