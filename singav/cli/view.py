"""``singav view``: the closed-loop runs of a scenario in a live Meshcat viewer (loopback)."""

from __future__ import annotations

import argparse
import sys

from singav.cli._viz_options import add_common_arguments, add_scenario_arguments, scenario_runs


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav view``."""
    add_scenario_arguments(p)
    p.add_argument("--host", default="127.0.0.1",
                   help="address the viewer binds to (loopback only by default)")
    p.add_argument("--port", type=int, default=None, help="web port (default: a free one)")
    add_common_arguments(p)


def run(args: argparse.Namespace) -> int:
    """Serve the animation until Ctrl-C; the server is stopped on the way out."""
    arm, t, runs, desired, eps = scenario_runs(args)
    from singav.viz import serve

    viewer = serve(arm, t, runs, desired=desired, eps=eps, fps=args.fps,
                   spacing=args.spacing, warn_ratio=args.warn_ratio, play=not args.no_play,
                   host=args.host, port=args.port)
    with viewer:
        print(f"open {viewer.url} in a browser (Ctrl-C to stop)", flush=True)
        try:
            code = viewer.wait()
        except KeyboardInterrupt:
            return 0
    if code not in (None, 0):
        print(f"viewer server exited with code {code}", file=sys.stderr)
        return 1
    return 0
