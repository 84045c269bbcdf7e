"""``singav qp-plugins``: time and check every CasADi QP plugin on the baseline QP."""

from __future__ import annotations

import argparse

from singav.cli._checks import positive_int


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav qp-plugins``."""
    p.add_argument("-n", type=positive_int, default=1000, help="problems per arm and plugin")
    p.add_argument("--plugins", nargs="*", default=None,
                   help="plugins to time (default: every plugin singav knows)")


def run(args: argparse.Namespace) -> int:
    """Print the plugin table for both shipped DH arms."""
    from singav.bench.qp_plugins import print_table

    print_table(args.n, args.plugins)
    return 0
