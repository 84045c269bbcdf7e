"""``singav defaults``: the damping presets side by side with DLS and the direct inverse on
near-miss paths (the study behind docs/defaults.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from singav.cli._checks import positive_int, seed
from singav.cli._run_options import add_force_argument


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav defaults``."""
    p.add_argument("--n", type=positive_int, default=12, help="near-miss lines per robot")
    p.add_argument("--seed", type=seed, default=0, help="seed of the lines")
    p.add_argument("--out", type=Path, default=None,
                   help="write nearmiss.json into this folder (default: print only)")
    add_force_argument(p)


def run(args: argparse.Namespace) -> int:
    """Print the tables (and write the JSON)."""
    from singav.experiments.defaults import report
    from singav.utils.outdir import Output, summary_line

    if args.out is None:
        report(args.n, args.seed, None)
        return 0
    with Output(args.out, force=args.force, command="defaults") as o:
        report(args.n, args.seed, o.path)
    print(summary_line(o.files))
    return 0
