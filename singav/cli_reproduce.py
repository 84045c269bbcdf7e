"""``singav reproduce`` (the paper scenario) and ``singav compare`` (any scenario)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, default=Path("out/paper"), help="output directory")
    p.add_argument("--solvers", nargs="+", default=None, metavar="NAME",
                   help="solver names (default: all; see `singav compare --list`)")
    p.add_argument("--no-animation", action="store_true", help="skip animation.html")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--noise", type=float, nargs=2, default=(0.0, 0.0), metavar=("POS_M", "ORI_RAD"),
                   help="closed loop: std of the measured position (m) and orientation (rad)")
    p.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    p.add_argument("--workers", type=int, default=None, help="processes (default: one per core)")


def add_compare_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default=None, help="check the scenario's robot (optional)")
    p.add_argument("--scenario", default="paper", help="scenario name")
    p.add_argument("--list", action="store_true", help="list scenarios and solvers, then exit")
    add_arguments(p)


def _run(scenario: str, args: argparse.Namespace) -> int:
    from . import experiment

    t0 = time.perf_counter()
    res = experiment.run(scenario, args.solvers, progress=not args.quiet, workers=args.workers,
                         loop={"noise": tuple(args.noise), "seed": args.seed})
    s = experiment.write_outputs(res, args.out, animation=not args.no_animation)
    total = time.perf_counter() - t0
    ev = s["events"]
    print(f"{s['scenario']['name']} on {s['robot']}: min |k2| = {abs(ev['boundary_k2_m']):.2e} m "
          f"at {ev['boundary_touch_s']:.3f} s; wrist crossings (θ5 = 0) at "
          f"{', '.join(f'{x:.3f} s' for x in ev['wrist_crossings_s']) or 'none'}; "
          f"shoulder crossings (k1 = 0) at "
          f"{', '.join(f'{x:.3f} s' for x in ev['shoulder_crossings_s']) or 'none'}; "
          f"min |k1| = {ev['k1_min_m'] * 1e3:.2f} mm")
    print((args.out / "comparison.md").read_text())
    stages = ", ".join(f"{k[:-2].replace('_', ' ')} {v:.1f} s" for k, v in s["stages_s"].items())
    print(f"stages: {stages}; total {total:.1f} s")
    print(f"wrote {args.out}/summary.json, comparison.md/.csv and figures")
    return 0


def run(args: argparse.Namespace) -> int:
    return _run("paper", args)


def run_compare(args: argparse.Namespace) -> int:
    from . import scenarios
    from .solver import solver_factories

    if args.list:
        for n in scenarios.names():
            sc = scenarios.get(n)
            print(f"{n:20s} {sc.robot:8s} {sc.description}")
        print("solvers:", " ".join(solver_factories()))
        return 0
    sc = scenarios.get(args.scenario)
    if args.robot is not None and args.robot != sc.robot:
        print(f"scenario {sc.name!r} is defined for robot {sc.robot!r}, not {args.robot!r}",
              file=sys.stderr)
        return 2
    if args.out == Path("out/paper"):
        args.out = Path("out") / sc.name
    return _run(sc.name, args)
