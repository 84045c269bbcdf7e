"""``singav defaults``: the damping presets side by side with DLS and the direct inverse on
near-miss paths (the study behind docs/defaults.md)."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav defaults``."""
    p.add_argument("--n", type=int, default=12, help="near-miss lines per robot")
    p.add_argument("--seed", type=int, default=0, help="seed of the lines")
    p.add_argument("--out", type=Path, default=None, help="write nearmiss.json there")


def run(args: argparse.Namespace) -> int:
    """Print the tables (and write the JSON)."""
    from singav.experiments.defaults import report

    report(args.n, args.seed, args.out)
    return 0
