"""Statistics over seeded random lines through singular configurations (``singav stats``).

Each line of :func:`singav.experiments.random_lines.random_lines` passes exactly through a wrist,
shoulder or
(at its end) elbow singularity. Every solver is evaluated along each line (the along-path mode
of :func:`singav.experiments.simulate.along_path`); per solver the table reports the median and 90th
percentile over the lines of the peak joint rate (rad/s) and of the largest sample-to-sample
jump (rad/s), the median RMS twist error inside the singular regions (linear mm/s, angular
deg/s), and on how many lines the solver raised at some sample.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from singav.arms.catalogue import load
from singav.baselines.registry import solvers as build_solvers
from singav.exceptions import UnreachablePose
from singav.experiments import metrics
from singav.experiments.random_lines import random_lines
from singav.experiments.simulate import along_path
from singav.experiments.trajectory import track_ik
from singav.params import preset


def random_line_stats(robot: str = "paper6r", n: int = 12, seed: int = 0,
                      solver_names: list[str] | None = None, dt: float = 0.01,
                      params: str = "default", progress: bool = False,
                      log=sys.stderr, miss: tuple[float, float, float] | None = None,
                      ) -> dict[str, Any]:
    """Run every solver along ``n`` seeded random singular lines of ``robot``; aggregate.

    ``params``: damping preset of the separation solvers; the singular regions of the error
    columns are those of the same preset. ``miss``: near-miss distances (k1 m, k2 m, k3) of
    the lines (:func:`singav.experiments.random_lines.random_lines`; ``None``: through the
    singularities).
    """
    arm = load(robot)
    lines = random_lines(arm, n, seed, dt=dt, miss=miss)
    sv = build_solvers(arm, solver_names, params=params)
    eps = np.array(preset(params, arm).eps)
    per: dict[str, list[dict[str, float]]] = {name: [] for name in sv}
    kinds: list[str] = []
    skipped = 0
    for k, sc in enumerate(lines):
        traj = sc.trajectory()
        try:
            Q = track_ik(arm, traj, sc.q0)
        except UnreachablePose:
            skipped += 1
            continue
        kinds.append(sc.expected["kind"])
        J = np.array([arm.jacobian(q) for q in Q])
        K = np.array([arm.factors(q) for q in Q])
        inside = np.abs(K) <= eps
        for name, s in sv.items():
            r = along_path(s, traj, Q)
            ok = ~r.no_rates  # refused or failed samples have no rates
            row: dict[str, float] = {"failed": float(r.no_rates.any())}
            rm = metrics.rate_metrics(r.t, r.QD)
            if rm:
                row["peak_rate"] = rm["max_peak_rate"]
                row["max_jump"] = rm["max_jump_all"]
            if ok.sum() >= 2:
                e = np.einsum("nij,nj->ni", J[ok], r.QD[ok]) - traj.twist[ok]
                ins = inside[ok].any(axis=1)
                if ins.any():
                    row["region_lin_err_rms_mm_s"] = metrics.rms_norm(e[ins, :3]) * 1e3
                    row["region_ang_err_rms_deg_s"] = float(
                        np.degrees(metrics.rms_norm(e[ins, 3:])))
            per[name].append(row)
        if progress:
            print(f"line {k + 1}/{len(lines)} ({sc.expected['kind']}) done", file=log)
    table: dict[str, dict[str, float]] = {}
    for name, rows in per.items():
        agg: dict[str, float] = {"lines": float(len(rows)),
                                 "lines_failed": float(sum(r["failed"] for r in rows))}
        for key in ("peak_rate", "max_jump", "region_lin_err_rms_mm_s",
                    "region_ang_err_rms_deg_s"):
            vals = np.array([r[key] for r in rows if key in r])
            if vals.size:
                agg[f"{key}_median"] = float(np.median(vals))
                agg[f"{key}_p90"] = float(np.percentile(vals, 90))
        table[name] = agg
    return {"robot": robot, "n_lines": len(lines), "skipped": skipped, "seed": seed, "dt": dt,
            "kinds": kinds, "damping": params, "eps": [float(e) for e in eps],
            "miss": None if miss is None else [float(v) for v in miss], "solvers": table}


COLUMNS = [
    ("peak rate median (rad/s)", "peak_rate_median"), ("peak rate p90", "peak_rate_p90"),
    ("max jump median (rad/s)", "max_jump_median"), ("max jump p90", "max_jump_p90"),
    ("region lin. err RMS median (mm/s)", "region_lin_err_rms_mm_s_median"),
    ("region ang. err RMS median (deg/s)", "region_ang_err_rms_deg_s_median"),
    ("lines with a failed sample", "lines_failed"),
]


def markdown(stats: dict[str, Any]) -> str:
    """The statistics as a Markdown table, one row per solver."""
    head = ["method"] + [c for c, _ in COLUMNS]
    near = "" if stats.get("miss") is None else f"near-miss (miss {stats['miss']}) "
    out = [f"{stats['n_lines']} random {near}singular lines on `{stats['robot']}` (seed "
           f"{stats['seed']}, dt = {stats['dt']} s, kinds {sorted(set(stats['kinds']))}); "
           f"damping preset `{stats['damping']}`.", "",
           "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, agg in stats["solvers"].items():
        cells = [f"{agg[k]:.4g}" if k in agg else "—" for _, k in COLUMNS]
        out.append("| " + " | ".join([name] + cells) + " |")
    return "\n".join(out) + "\n"


#: Short headers of :data:`COLUMNS` for the terminal (same order), with their legend.
SHORT = ["peak med", "peak p90", "jump med", "jump p90", "lin err", "ang err", "failed"]
SHORT_LEGEND = ("peak/jump: peak joint rate and largest sample-to-sample jump (rad/s), median "
                "and 90th percentile over the lines; lin/ang err: median RMS twist error in the "
                "singular regions (mm/s, deg/s); failed: lines with a failed sample")


def terminal_table(stats: dict[str, Any], width: int = 100) -> str:
    """The statistics for the terminal: the table of :func:`markdown` with short headers,
    aligned, every line at most ``width`` columns (the columns split over several tables if
    they do not fit), and a legend; stats.md keeps the full headers.
    """
    import textwrap

    keys = [k for _, k in COLUMNS]
    names = list(stats["solvers"])
    cells = [[f"{stats['solvers'][n][k]:.4g}" if k in stats["solvers"][n] else "—"
              for k in keys] for n in names]
    first = max(len(x) for x in ["method", *names])
    col = [max(len(SHORT[j]), *(len(r[j]) for r in cells)) for j in range(len(keys))]
    groups, cur, used = [], [], first
    for j in range(len(keys)):  # as many columns per table as fit the width
        if cur and used + 2 + col[j] > width:
            groups.append(cur)
            cur, used = [], first
        cur.append(j)
        used += 2 + col[j]
    groups.append(cur)
    head = markdown(stats).split("\n", 1)[0].replace("`", "")
    out = textwrap.wrap(head, width)
    for g in groups:
        out.append("")
        out.append("  ".join(["method".ljust(first)] + [SHORT[j].rjust(col[j]) for j in g]))
        out += ["  ".join([n.ljust(first)] + [r[j].rjust(col[j]) for j in g])
                for n, r in zip(names, cells, strict=True)]
    return "\n".join(out + [""] + textwrap.wrap(SHORT_LEGEND, width)) + "\n"


def write(stats: dict[str, Any], out: Path) -> None:
    """stats.json and stats.md into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    if not metrics.finite_tree(stats):
        raise AssertionError("stats.json would contain a non-finite number")
    (out / "stats.json").write_text(json.dumps(stats, indent=2) + "\n")
    (out / "stats.md").write_text(markdown(stats))
