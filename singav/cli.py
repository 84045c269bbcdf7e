"""The ``singav`` command line. Each subcommand lives in the module that owns its work."""

from __future__ import annotations

import argparse
import importlib
import sys

#: (subcommand, module, help). The module provides ``add_arguments(parser)`` and ``run(args)``.
COMMANDS: list[tuple[str, str, str]] = [
    ("robots", "singav.cli_robots", "list the known robots and their singular factors at a pose"),
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="singav",
        description="Singularity separation + exponential damped reciprocal for PUMA-type arms "
        "(Cui et al., China Mechanical Engineering 28(11), 2017).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module, help_ in COMMANDS:
        p = sub.add_parser(name, help=help_, description=help_)
        p.set_defaults(_module=module)
        importlib.import_module(module).add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    return int(importlib.import_module(args._module).run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
