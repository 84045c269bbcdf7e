"""``singav qp-search``: seeded search for QP inputs the plugin gets wrong near singularities."""

from __future__ import annotations

import argparse

from singav.cli._checks import known, positive_int, seed


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav qp-search``."""
    p.add_argument("--robot", default="puma560", help="a DH robot")
    p.add_argument("-n", type=positive_int, default=14700, help="inputs per singular set (7 sets)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the search")


def run(args: argparse.Namespace) -> int:
    """Print the counts and the inputs that needed the safeguard or the fallback."""
    from singav.arms.catalogue import robots
    from singav.bench.qp_search import print_search

    known("robot", args.robot, robots())

    print_search(args.robot, args.n, args.seed)
    return 0
