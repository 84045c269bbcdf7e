"""``singav stress``: near-singular samples through every damped separation solver, every arm."""

from __future__ import annotations

import argparse

from singav.cli._checks import seed


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav stress``."""
    p.add_argument("--n", type=int, default=100000, help="samples per arm")
    p.add_argument("--seed", type=seed, default=0, help="seed of the sampling")
    p.add_argument("--robot", action="append", default=None,
                   help="only this robot (repeatable; default: every robot of singav robots)")


def run(args: argparse.Namespace) -> int:
    """Print the table; exit status 1 on any non-finite rate, bound violation or mismatch."""
    from singav.bench.stress import failed, format_rows, stress

    rows = stress(args.n, args.seed, args.robot)
    print(format_rows(rows))
    if failed(rows):
        print("FAILED: non-finite rates, bound violations or batch/single mismatches above")
        return 1
    return 0
