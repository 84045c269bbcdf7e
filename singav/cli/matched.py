"""``singav matched``: the SVD-based baselines tuned to EDR's smoothness on the paper scenario."""

from __future__ import annotations

import argparse


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav matched``."""
    p.add_argument("--scenario", default="paper", help="scenario name")
    p.add_argument("--reference", default="sep-edr", help="the solver whose smoothness is matched")


def run(args: argparse.Namespace) -> int:
    """Print the matched-cost table."""
    from singav.experiments.matched import markdown, matched_table

    print(markdown(matched_table(args.scenario, args.reference)))
    return 0
