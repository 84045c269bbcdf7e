"""Command-line helpers for ``singav animate`` / ``singav view`` (the wiring lives in singav.cli).

``runs_provider(args)`` must return ``(arm, t, runs, desired)``: the :class:`singav.Arm`, times
(N,) in s, {solver name: Q (N, 6) in rad}, and desired tool positions (N, 3) in m or ``None``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

from .export import PAPER_EPSILON, animate
from .live import serve

RunsProvider = Callable[[argparse.Namespace], tuple[Any, Any, Any, Any]]


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    parser.add_argument("--epsilon", type=float, nargs=3, default=list(PAPER_EPSILON),
                        metavar=("EPS1_M", "EPS2_M", "EPS3"),
                        help="singular-region thresholds for k1 (m), k2 (m), k3 (default: paper)")
    parser.add_argument("--spacing", type=float, default=None,
                        help="distance between the arms along y (m); default: automatic")
    parser.add_argument("--warn-ratio", type=float, default=10.0,
                        help="|k_i|/eps_i from which a marker is green (default 10)")
    parser.add_argument("--no-play", action="store_true", help="do not start playing on load")


def add_animate_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``animate``: ``--out`` plus the common animation options."""
    parser.add_argument("--out", "-o", default="out/animation.html",
                        help="HTML file to write (default out/animation.html)")
    _add_common(parser)


def run_animate(args: argparse.Namespace, runs_provider: RunsProvider) -> int:
    """Write the page; prints its path and size. Returns the exit code."""
    arm, t, runs, desired = runs_provider(args)
    path = animate(arm, t, runs, desired=desired, epsilon=args.epsilon, out=args.out,
                   fps=args.fps, spacing=args.spacing, warn_ratio=args.warn_ratio,
                   play=not args.no_play)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB); open it in a browser")
    return 0


def add_view_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``view``: ``--host``, ``--port`` plus the common animation options."""
    parser.add_argument("--host", default="127.0.0.1",
                        help="address the viewer binds to (default 127.0.0.1, loopback only)")
    parser.add_argument("--port", type=int, default=None, help="web port (default: a free one)")
    _add_common(parser)


def run_view(args: argparse.Namespace, runs_provider: RunsProvider) -> int:
    """Serve the animation until Ctrl-C; the server is stopped on the way out."""
    arm, t, runs, desired = runs_provider(args)
    viewer = serve(arm, t, runs, desired=desired, epsilon=args.epsilon, fps=args.fps,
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
