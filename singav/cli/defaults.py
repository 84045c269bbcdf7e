"""``singav defaults``: the damping presets side by side with DLS and the direct inverse on
near-miss paths (the study behind docs/defaults.md); ``--sweep``: the per-robot default against
other EDR scalings on near misses of every catalogue arm with a family, with the coverage of
its regions (:mod:`singav.experiments.default_sweep`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from singav.cli._checks import positive_float, positive_int, seed
from singav.cli._run_options import add_force_argument


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav defaults``."""
    p.add_argument("--n", type=positive_int, default=12, help="near-miss lines per robot")
    p.add_argument("--seed", type=seed, default=0, help="seed of the lines")
    p.add_argument("--sweep", action="store_true",
                   help="instead: the default against 1/4-4 x its regions on near misses of "
                   "every arm with a family, and the share of the joint space they cover")
    p.add_argument("--miss", type=positive_float, default=1e-3,
                   help="--sweep: min |k| of the near-miss lines (m for k1, k2; k3 = sin θ5)")
    p.add_argument("--out", type=Path, default=None,
                   help="write nearmiss.json (sweep.json with --sweep) into this folder "
                   "(default: print only)")
    add_force_argument(p)


def run(args: argparse.Namespace) -> int:
    """Print the tables (and write the JSON)."""
    from singav.experiments.defaults import report
    from singav.utils.outdir import Output, summary_line

    if args.sweep:
        return _sweep(args)
    if args.out is None:
        report(args.n, args.seed, None)
        return 0
    with Output(args.out, force=args.force, command="defaults") as o:
        report(args.n, args.seed, o.path)
    print(summary_line(o.files))
    return 0


def _sweep(args: argparse.Namespace) -> int:
    """``--sweep``: print the tables (and write sweep.json)."""
    import json

    from singav.experiments import default_sweep
    from singav.utils.outdir import Output, summary_line

    res = default_sweep.sweep(miss=args.miss, seed=args.seed, progress=True)
    print(default_sweep.markdown(res))
    if args.out is not None:
        with Output(args.out, force=args.force, command="defaults") as o:
            (o.path / "sweep.json").write_text(json.dumps(res, indent=1) + "\n")
        print(summary_line(o.files))
    return 0
