"""The ``singav`` command line. Each subcommand lives in the module that owns its work."""

from __future__ import annotations

import argparse
import importlib
import sys

#: (subcommand, module, help[, add_arguments name, run name]). The module provides
#: ``add_arguments(parser)`` and ``run(args)`` unless other names are given.
COMMANDS: list[tuple[str, ...]] = [
    ("robots", "singav.cli_robots", "list the known robots and their singular factors at a pose"),
    ("bench", "singav.bench", "time every solver side by side; separation batch, JIT, flop counts"),
    ("reproduce", "singav.cli_reproduce",
     "run the paper's scenario for every solver: summary.json, figures, comparison table"),
    ("compare", "singav.cli_reproduce", "run any scenario for every (or some) solver(s)",
     "add_compare_arguments", "run_compare"),
    ("stats", "singav.statistics",
     "every solver along seeded random lines through singular configurations"),
    ("animate", "singav.cli_viz", "write a self-contained Meshcat page of closed-loop runs",
     "add_animate_arguments", "run_animate"),
    ("view", "singav.cli_viz", "show the animation in a live Meshcat viewer (127.0.0.1)",
     "add_view_arguments", "run_view"),
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="singav",
        description="Singularity separation + exponential damped reciprocal for PUMA-type arms "
        "(Cui et al., China Mechanical Engineering 28(11), 2017).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module, help_, *fns in COMMANDS:
        add, runner = fns if fns else ("add_arguments", "run")
        p = sub.add_parser(name, help=help_, description=help_)
        p.set_defaults(_module=module, _run=runner)
        getattr(importlib.import_module(module), add)(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    return int(getattr(importlib.import_module(args._module), args._run)(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
