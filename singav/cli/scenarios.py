"""``singav scenarios``: list the stored scenarios, or reconstruct their poses."""

from __future__ import annotations

import argparse


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav scenarios``."""
    p.add_argument("--reconstruct", nargs="*", metavar="NAME", default=None,
                   help="rebuild the named scenarios (all when none named) and print them")
    p.add_argument("--write", action="store_true", help="update singav/data/scenarios.json")


def run(args: argparse.Namespace) -> int:
    """List, or reconstruct (and with ``--write`` store) scenario poses."""
    from singav.experiments import reconstruct, scenarios

    if args.reconstruct is None:
        for n in scenarios.names():
            s = scenarios.get(n)
            print(f"{n:18s} {s.robot:8s} {s.description}")
        return 0
    reconstruct.rebuild(args.reconstruct or None, write=args.write)
    return 0
