"""``singav reproduce``: the paper's scenario for every solver (the main job)."""

from __future__ import annotations

import argparse
from pathlib import Path

from singav.cli._run_options import add_run_arguments, run_scenario


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav reproduce``."""
    add_run_arguments(p, Path("out/paper"))


def run(args: argparse.Namespace) -> int:
    """Run the ``paper`` scenario and write its outputs."""
    return run_scenario("paper", args, args.out, "reproduce")
