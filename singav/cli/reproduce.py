"""``singav reproduce``: the paper's scenario and its near-miss reconstruction for every solver
(the main job), both with the paper's damping preset unless ``--params`` says otherwise.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from singav.cli._run_options import (
    _wrap,
    add_run_arguments,
    check_animation_meshes,
    check_run_names,
    execute,
    print_report,
    resolve_scenario,
)

#: The scenarios of the reproduction: the paper's path, then its near miss of the wrist
#: (reconstructed: docs/scenarios.md). Outputs: the first in OUT, the others in OUT/NAME.
SCENARIOS = ("paper", "paper-nearmiss")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav reproduce``."""
    add_run_arguments(p, Path("out/paper"), params="paper")


def scenario_dir(out: Path, name: str) -> Path:
    """Where ``reproduce`` writes scenario ``name``: OUT for ``paper``, OUT/NAME otherwise."""
    return Path(out) if name == SCENARIOS[0] else Path(out) / name


def combined_summary(out: Path, preset: str) -> dict:
    """OUT/summary.json of the reproduction from the scenarios' own outputs:
    ``{"damping_preset", "note", "scenarios": {name: that scenario's summary, with "outputs"
    (its folder, relative to OUT) and "wrist_peaks"
    (:func:`singav.experiments.stored_runs.wrist_peaks`)}}``.
    """
    from singav.experiments import stored_runs

    d: dict = {"damping_preset": preset,
               "note": (f"both scenarios use the {preset!r} damping preset (the paper's own "
                        "numbers reproduce the paper's figures); SeparationSolver(arm) and "
                        "singav.solvers(arm) use the per-robot 'default' preset "
                        "(docs/defaults.md)"),
               "scenarios": {}}
    for name in SCENARIOS:
        folder = scenario_dir(out, name)
        s = json.loads((folder / f"summary_{name}.json").read_text())
        s["outputs"] = str(folder.relative_to(out))
        s["wrist_peaks"] = stored_runs.wrist_peaks(stored_runs.load_runs(folder / "runs.npz"))
        d["scenarios"][name] = s
    return d


def run(args: argparse.Namespace) -> int:
    """Run ``paper`` into OUT and ``paper-nearmiss`` into OUT/paper-nearmiss, then write
    OUT/summary.json holding both; the whole folder appears at once when complete.
    """
    from singav.experiments import outputs
    from singav.utils.outdir import Output, summary_line

    check_run_names(args)
    scs = [resolve_scenario(n) for n in SCENARIOS]
    if not args.no_animation:
        for sc in scs:
            check_animation_meshes(sc)
    reports = []
    with Output(args.out, force=args.force, command="reproduce") as o:
        for name, sc in zip(SCENARIOS, scs, strict=True):
            print(f"== scenario {name!r}, damping preset {args.params!r}")
            folder = scenario_dir(o.path, name)
            folder.mkdir(parents=True, exist_ok=True)
            t0 = time.perf_counter()
            s = execute(sc, args, folder)
            (folder / f"summary_{name}.json").write_text((folder / "summary.json").read_text())
            reports.append((s, scenario_dir(args.out, name), time.perf_counter() - t0))
        d = combined_summary(o.path, args.params)
        outputs.write_summary(d, o.path)
    for s, out, total in reports:
        print_report(s, out, total)
    nm = d["scenarios"]["paper-nearmiss"]["wrist_peaks"]
    for n in ("sep-exact", "direct", "sep-dr", "sep-edr"):
        if n in nm:
            r = nm[n]
            extra = (f", ≤ {r['max_share_of_rate_bound']:.3f} × rate_bound()"
                     if "max_share_of_rate_bound" in r else "")
            print(f"paper-nearmiss {n}: peak |q̇4| {r['peak_qd4_rad_s']:.4g} rad/s "
                  f"({r['peak_qd4_over_nominal']:.4g} × nominal), |q̇6| "
                  f"{r['peak_qd6_rad_s']:.4g} rad/s{extra}")
    print(_wrap(summary_line(o.files)))
    print(f"{args.out}/summary.json holds both scenarios; {args.out}/paper-nearmiss/ the near "
          "miss's own outputs")
    return 0
