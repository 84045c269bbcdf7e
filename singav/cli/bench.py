"""``singav bench``: every solver timed side by side (Python calls, kernels), the separation
batch, the closed loop, the first call (``--cold``), flop counts.
"""

from __future__ import annotations

import argparse

from singav.cli._checks import positive_int, seed


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav bench``."""
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quick", action="store_true",
                   help="tiny repetition counts (smoke test; numbers only indicative)")
    p.add_argument("--calls", type=positive_int, default=None,
                   help="timed calls per solver (default: the solver's own bench_calls)")
    p.add_argument("--seed", type=seed, default=0, help="seed of configurations and twists")
    p.add_argument("--cold", action="store_true",
                   help="also time the first call from new processes, with an empty numba "
                   "cache and with the cache it wrote, per arm (eight fresh processes)")
    p.add_argument("--no-loops", action="store_true",
                   help="skip the closed-loop measurement")
    p.add_argument("--robot", action="append", default=[], metavar="NAME",
                   help="also time this robot of `singav robots` (repeatable; paper6r, "
                        "puma560, jaco2 and ur5 are always timed)")
    p.add_argument("--urdf", default=None, metavar="PATH",
                   help="also time the arm of this URDF (with --tool)")
    p.add_argument("--tool", default=None, metavar="FRAME",
                   help="tool frame of the --urdf arm")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print its report (or JSON)."""
    import json

    from singav.bench.report import format_report, json_safe
    from singav.bench.suite import run_all

    r = run_all(quick=args.quick, seed=args.seed, cold=args.cold, calls=args.calls,
                robots=args.robot, urdf=args.urdf, tool=args.tool, loops=not args.no_loops)
    if args.json:
        print(json.dumps(json_safe(r), indent=1, allow_nan=False))
    else:
        print(format_report(r))
    return 0
