"""``singav matched``: the SVD-based baselines tuned to EDR's smoothness on the paper scenario."""

from __future__ import annotations

import argparse


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav matched``."""
    p.add_argument("--scenario", default="paper", help="scenario name")
    p.add_argument("--reference", default="sep-edr", help="the solver whose smoothness is matched")


def run(args: argparse.Namespace) -> int:
    """Print the matched-cost table."""
    from singav.baselines.registry import names
    from singav.cli._checks import known
    from singav.experiments import scenarios
    from singav.experiments.matched import markdown, matched_table

    scenarios.get(args.scenario)  # unknown name: one line listing the known ones
    known("solver", args.reference, names())
    print(markdown(matched_table(args.scenario, args.reference)))
    return 0
