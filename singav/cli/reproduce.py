"""``singav reproduce``: the paper's scenario and its near-miss reconstruction for every solver
(the main job), both with the paper's damping preset."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from singav.cli._run_options import add_run_arguments, run_scenario

#: The scenarios of the reproduction: the paper's path, then its near miss of the wrist
#: (reconstructed: docs/scenarios.md). Outputs: the first in OUT, the others in OUT/NAME.
SCENARIOS = ("paper", "paper-nearmiss")

#: The damping preset of the reproduction: the paper's own numbers (the paper's figures), not
#: singav's per-robot default that ``SeparationSolver(arm)`` uses.
PRESET = "paper"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav reproduce``."""
    add_run_arguments(p, Path("out/paper"))


def scenario_dir(out: Path, name: str) -> Path:
    """Where ``reproduce`` writes scenario ``name``: OUT for ``paper``, OUT/NAME otherwise."""
    return Path(out) if name == SCENARIOS[0] else Path(out) / name


def combined_summary(out: Path) -> dict:
    """OUT/summary.json of the reproduction from the scenarios' own outputs:
    ``{"damping_preset", "note", "scenarios": {name: that scenario's summary, with "outputs"
    (its folder) and "wrist_peaks" (:func:`singav.experiments.runner.wrist_peaks`)}}``."""
    from singav.experiments import runner

    d: dict = {"damping_preset": PRESET,
               "note": ("both scenarios use the paper's damping preset, to reproduce the "
                        "paper's figures; SeparationSolver(arm) and singav.solvers(arm) use the "
                        "per-robot 'default' preset (docs/defaults.md)"),
               "scenarios": {}}
    for name in SCENARIOS:
        folder = scenario_dir(out, name)
        s = json.loads((folder / f"summary_{name}.json").read_text())
        s["outputs"] = str(folder)
        s["wrist_peaks"] = runner.wrist_peaks(runner.load_runs(folder / "runs.npz"))
        d["scenarios"][name] = s
    return d


def run(args: argparse.Namespace) -> int:
    """Run ``paper`` into OUT and ``paper-nearmiss`` into OUT/paper-nearmiss (paper preset),
    then write OUT/summary.json holding both."""
    from singav.experiments import runner

    for name in SCENARIOS:
        print(f"== scenario {name!r}, damping preset {PRESET!r} (the paper's figures)")
        rc = run_scenario(name, args, scenario_dir(args.out, name))
        if rc:
            return rc
        # the scenario's own summary, kept beside its figures (OUT/summary.json is replaced)
        (scenario_dir(args.out, name) / f"summary_{name}.json").write_text(
            (scenario_dir(args.out, name) / "summary.json").read_text())
    d = combined_summary(args.out)
    runner.write_summary(d, args.out)
    nm = d["scenarios"]["paper-nearmiss"]["wrist_peaks"]
    for n in ("sep-exact", "direct", "sep-dr", "sep-edr"):
        if n in nm:
            r = nm[n]
            extra = (f", ≤ {r['max_share_of_rate_bound']:.3f} × rate_bound()"
                     if "max_share_of_rate_bound" in r else "")
            print(f"paper-nearmiss {n}: peak |q̇4| {r['peak_qd4_rad_s']:.4g} rad/s "
                  f"({r['peak_qd4_over_nominal']:.4g} × nominal), |q̇6| "
                  f"{r['peak_qd6_rad_s']:.4g} rad/s{extra}")
    print(f"wrote {args.out}/summary.json (both scenarios)")
    return 0
