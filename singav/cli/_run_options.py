"""Options and output shared by ``singav reproduce`` and ``singav compare``."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def add_run_arguments(p: argparse.ArgumentParser, default_out: Path | None) -> None:
    """Options of a scenario run (solvers, animation, noise, workers, output folder)."""
    p.add_argument("--out", type=Path, default=default_out,
                   help="output directory" + ("" if default_out else " (default: out/SCENARIO)"))
    p.add_argument("--solvers", nargs="+", default=None, metavar="NAME",
                   help="solver names (default: all; see `singav compare --list`)")
    p.add_argument("--no-animation", action="store_true", help="skip animation.html")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--noise", type=float, nargs=2, default=(0.0, 0.0), metavar=("POS_M", "ORI_RAD"),
                   help="closed loop: std of the measured position (m) and orientation (rad)")
    p.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    p.add_argument("--workers", type=int, default=None, help="processes (default: one per core)")


def run_scenario(scenario: str, args: argparse.Namespace, out: Path) -> int:
    """Run ``scenario``, write its outputs into ``out`` and print the summary."""
    from singav.experiments import runner

    t0 = time.perf_counter()
    res = runner.run(scenario, args.solvers, progress=not args.quiet, workers=args.workers,
                     loop={"noise": tuple(args.noise), "seed": args.seed})
    s = runner.write_outputs(res, out)
    if not args.no_animation:
        t1 = time.perf_counter()
        try:
            from singav import viz
        except ImportError as exc:  # viz is optional at run time
            print(f"animation skipped: {exc}", file=sys.stderr)
        else:
            arm, t, runs, desired = runner.animation_inputs(res)
            viz.animate(arm, t, runs, desired=desired, epsilon=runner.PAPER_EPS,
                        out=out / "animation.html")
        s["stages_s"]["animation_s"] = time.perf_counter() - t1
        runner.write_summary(s, out)
    total = time.perf_counter() - t0
    ev = s["events"]
    print(f"{s['scenario']['name']} on {s['robot']}: min |k2| = {abs(ev['boundary_k2_m']):.2e} m "
          f"at {ev['boundary_touch_s']:.3f} s; wrist crossings (θ5 = 0) at "
          f"{', '.join(f'{x:.3f} s' for x in ev['wrist_crossings_s']) or 'none'}; "
          f"shoulder crossings (k1 = 0) at "
          f"{', '.join(f'{x:.3f} s' for x in ev['shoulder_crossings_s']) or 'none'}; "
          f"min |k1| = {ev['k1_min_m'] * 1e3:.2f} mm")
    print((out / "comparison.md").read_text())
    stages = ", ".join(f"{k[:-2].replace('_', ' ')} {v:.1f} s" for k, v in s["stages_s"].items())
    print(f"stages: {stages}; total {total:.1f} s")
    print(f"wrote {out}/summary.json, comparison.md/.csv and figures")
    return 0
