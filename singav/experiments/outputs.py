"""The outputs of a run: ``summary.json``, ``comparison.md`` / ``.csv``, the figures.

:func:`write_outputs` writes into ``out`` the summary (finite numbers only), the comparison
table, the figures ``fig2_error_coefficient.png`` … ``fig7_tracking_errors.png`` and the same
panels for the baselines, and the runs (:func:`singav.experiments.stored_runs.write_runs`);
:func:`animation_inputs` gives the closed-loop runs to :func:`singav.viz.animate`.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from singav.arms.catalogue import load
from singav.baselines.registry import paper_trio
from singav.experiments import metrics, plots, scenarios
from singav.experiments.measures import SIGMA_EPS, separable
from singav.experiments.runner import PATH_OUTCOME_KEYS, Results
from singav.experiments.stored_runs import write_runs
from singav.params import PAPER_EPS, preset

COLUMNS = [
    ("method", None),
    ("path: outcome", ("along_path", "outcome")),
    ("path in own region (%)", ("own_region", "share")),
    ("path: peak rate (rad/s)", ("along_path", "max_peak_rate")),
    ("path: max jump (rad/s)", ("along_path", "max_jump_all")),
    ("path: wrist-region ang. err RMS (deg/s)",
     ("along_path", "wrist_region_twist_err_ang_rms_deg_s")),
    ("path: elbow-region lin. err RMS (mm/s)",
     ("along_path", "elbow_region_twist_err_lin_rms_mm_s")),
    ("path: shoulder-region lin. err RMS (mm/s)",
     ("along_path", "shoulder_region_twist_err_lin_rms_mm_s")),
    ("loop: peak rate (rad/s)", ("closed_loop", "max_peak_rate")),
    ("loop: pos err peak (mm)", ("closed_loop", "pos_err_peak_mm")),
    ("loop: pos err RMS (mm)", ("closed_loop", "pos_err_rms_mm")),
    ("loop: ori err peak (deg)", ("closed_loop", "ori_err_peak_deg")),
    ("loop: ori err RMS (deg)", ("closed_loop", "ori_err_rms_deg")),
    ("loop: outcome", ("closed_loop", "outcome")),
    ("step median (µs)", ("along_path", "step_us_median")),
    ("step p95 (µs)", ("along_path", "step_us_p95")),
]


#: The runs an animation of an arm without a family shows by default.
BASELINE_ONLY_ANIMATED = ("dls", "task-priority", "jparse")


#: The columns of a run on an arm without a family: its one region, σ6 ≤ ε, instead of the
#: family's three.
SIGMA_COLUMNS = [c for c in COLUMNS if "-region" not in c[0]]
SIGMA_COLUMNS[3:3] = [
    ("path: near-singular (σ6 ≤ ε) lin. err RMS (mm/s)",
     ("along_path", "singular_region_twist_err_lin_rms_mm_s")),
    ("path: near-singular (σ6 ≤ ε) ang. err RMS (deg/s)",
     ("along_path", "singular_region_twist_err_ang_rms_deg_s")),
]


#: The columns of a run on the dynamic plant (:mod:`singav.experiments.plant`), after the others.
PLANT_COLUMNS = [
    ("dyn: peak τ/τmax", ("closed_loop", "plant", "tau_peak_ratio")),
    ("dyn: τ saturated (s)", ("closed_loop", "plant", "torque_saturated_s")),
    ("dyn: at a position limit (s)", ("closed_loop", "plant", "position_limit_s")),
    ("dyn: peak q̈ (rad/s²)", ("closed_loop", "plant", "max_qdd_peak")),
    ("dyn: q̈ limited (s)", ("closed_loop", "plant", "accel_limited_s")),
    ("dyn: rate err RMS (rad/s)", ("closed_loop", "plant", "rate_err_rms_rad_s")),
]


def columns(summary: dict[str, Any]) -> list:
    """The table columns of a run: :data:`COLUMNS`, or :data:`SIGMA_COLUMNS` for an arm without
    a family (its damping names its measure, σ6); on the dynamic plant :data:`PLANT_COLUMNS` too.
    """
    cols = SIGMA_COLUMNS if "measure" in summary["damping"] else COLUMNS
    if summary.get("closed_loop_settings", {}).get("plant") == "dynamic":
        cols = cols + PLANT_COLUMNS
    return cols


def _short(why: str | None) -> str:
    """A reason for a table cell: the halt's own text, an exception's name and the start of
    its message, a divergence's first words.
    """
    why = (why or "").split(" s: ", 1)[-1] if (why or "").startswith("t = ") else (why or "")
    return why if len(why) <= 60 else why[:57] + "..."


def outcome_cell(m: dict[str, Any], mode: str) -> str:
    """The outcome of a mode as a table cell: ``tracked``; in closed loop ``halted at 0 s
    (κ = 417 ≥ 30)``, ``refused at …`` or ``failed at … (…)``; along the path the same for
    each outcome met, with the number of its samples.
    """
    d = m.get(mode, {})
    if mode == "closed_loop":
        out = d.get("outcome", "tracked" if "failed_at_s" not in d else "failed")
        if out == "tracked":
            return out
        at = d.get("outcome_at_s", d.get("failed_at_s"))
        return f"{out} at {at:.4g} s ({_short(d.get('outcome_reason', d.get('failure')))})"
    parts = []
    for out, (count, times, why) in PATH_OUTCOME_KEYS.items():
        if count in d:
            parts.append(f"{out} at {d[times][0]:.4g} s ({_short(d.get(why))}), "
                         f"{d[count]} sample{'s' if d[count] > 1 else ''}")
    return "; ".join(parts) or "tracked"


def _cell(m: dict, key, missing: str = "—") -> str:
    if key[1] == "outcome":
        return outcome_cell(m, key[0])
    if key[0] == "own_region":  # a share of the path, in %; none: the method has no region
        own = m.get("own_region")
        return f"{100 * own['share']:.3g}" if own else "none"
    v = m.get(key[0], {}).get(key[1])
    if len(key) > 2:  # a nested metric (the dynamic plant's)
        v = v.get(key[2]) if isinstance(v, dict) else None
    if v is None:
        stopped = outcome_cell(m, key[0])  # no numbers: say why, not "not applicable"
        return stopped if stopped != "tracked" and _no_numbers(m, key[0]) else missing
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _no_numbers(m: dict, mode: str) -> bool:
    """Whether a mode has no metrics at all (a run stopped before two samples)."""
    return "max_peak_rate" not in m.get(mode, {})


def table_rows(summary: dict[str, Any], missing: str = "—") -> list[list[str]]:
    """The comparison table: one row per solver; ``missing`` for a metric not applicable (a
    region not entered, no failure). A solver not applicable to the arm (the separation on an
    arm no family separates) says so in its first cell: ``n/a: no arm family separates ...``.
    """
    rows = []
    cols = columns(summary)
    for name, m in summary["methods"].items():
        if "not_applicable" in m:
            rows.append([name, m["not_applicable"]] + ["n/a"] * (len(cols) - 2))
            continue
        rows.append([name] + [_cell(m, key, missing) for _, key in cols[1:]])
    return rows


def _arm(res: Results):
    """The arm of a run: its scenario's (a file scenario's own arm) or the stored robot."""
    return res.scenario.arm() if res.scenario is not None else load(res.summary["robot"])


def branch_switches(res: Results, eps=PAPER_EPS) -> dict[str, list[tuple[float, str]]]:
    """Closed-loop runs that leave the reference path's arm branch: per run, the first time
    (s) where the run's k1 or k2 crosses zero before taking the opposite sign to the reference
    path's while both lie outside the region (|k| > ε), with a text for the figures; factors
    sampled every 10 ms. The reference branch is the
    one the path's closed-form IK keeps (``Q_ref``).
    """
    arm = _arm(res)
    out: dict[str, list[tuple[float, str]]] = {}
    if not separable(arm):  # no factors, no branches of a closed form
        return out
    for name, r in res.loop_runs.items():
        n = r.n_ok
        if n < 2:
            continue
        idx = np.arange(0, n, 10)
        K = np.array([arm.factors(q) for q in r.Q[idx]])
        Kr = res.K_ref[idx]
        for i, (part, label) in enumerate((("shoulder", "k1"), ("elbow", "k2"))):
            far = (np.abs(K[:, i]) > eps[i]) & (np.abs(Kr[:, i]) > eps[i])
            flip = far & (np.sign(K[:, i]) != np.sign(Kr[:, i]))
            if flip.any():
                f = int(np.argmax(flip))
                # the switch itself: the run's last sign change of k before it
                ch = np.flatnonzero(np.diff(np.sign(K[:f + 1, i])) != 0)
                te = float(r.t[idx[ch[-1] + 1]]) if ch.size else float(r.t[idx[f]])
                sign = "<" if K[f, i] < 0 else ">"
                out.setdefault(name, []).append(
                    (te, f"crosses {label} = 0 at {te:.2f} s, other {part} branch "
                         f"({label} {sign} 0)"))
    return out


def write_figures(res: Results, out: Path) -> list[Path]:
    """The paper's figures (2, 3, 4, 6, 7) of the paper's three methods, and Figs. 4, 6, 7 of
    the other solvers, into ``out``; the damping preset of the run shades the regions.
    """
    out = Path(out)
    s = res.summary
    arm = _arm(res)
    t, K = res.t, res.K_ref
    name = s["scenario"]["name"]
    if separable(arm):
        params = res.params or preset(s["damping"]["preset"], arm)
        eps = params.eps
        tag = f"scenario {name!r}, preset {params.name!r}"
        written = [plots.fig2_error_coefficient(params, out / "fig2_error_coefficient.png"),
                   plots.fig3_singular_factors(t, K, params, out / "fig3_singular_factors.png",
                                               s["events"], res.sigma_ref)]
    else:  # baseline-only: σ_6 instead of the factors, no damped reciprocal
        eps = (SIGMA_EPS,)
        tag = f"scenario {name!r}, {arm.name}: baseline-only"
        written = [plots.fig3_sigma_min(t, K[:, 0], SIGMA_EPS, out / "fig3_sigma_min.png",
                                        f"σ6 of J along the path ({tag})", res.sigma_ref)]
    trio = [n for n in paper_trio(arm) if n in res.path_runs]
    others = [n for n in res.path_runs if n not in trio]
    notes = branch_switches(res, eps)
    path_fail = {n: [float(x) for x in r.failed_times] for n, r in res.path_runs.items()}
    loop_fail = {n: [r.failed_at] for n, r in res.loop_runs.items() if r.failed_at is not None}
    path_stops = {n: (at, out, _short(why)) for n, r in res.path_runs.items()
                  for out, (at, why) in sorted((r.reasons or {}).items())[:1]
                  if out in plots.STOP_MARKERS}
    loop_stops = {n: (r.outcome_at, r.outcome, _short(r.reason)) for n, r in res.loop_runs.items()
                  if r.outcome in plots.STOP_MARKERS and r.outcome_at is not None}
    for names, suffix, what, off in ((trio, "", "", 0.1),
                                     (others, "_baselines", " — other methods", 0.0)):
        if not names:
            continue
        clip = _clip(res, names)
        written.append(plots.joint_rate_panels(
            t, {n: res.path_runs[n].QD for n in names}, K, eps,
            out / f"fig4{suffix}_joint_rates.png",
            f"Fig. 4 — joint rates along the reference path{what} ({tag})", offset=off,
            clip=clip, qd_max=arm.qd_max, failures=path_fail, stops=path_stops))
        looped = [n for n in names if n in res.loop_runs]
        if not looped:
            continue
        written.append(plots.joint_rate_panels(
            t, {n: res.loop_runs[n].QD for n in looped}, K, eps,
            out / f"fig6{suffix}_closed_loop_rates.png",
            f"Fig. 6 — closed-loop joint rates{what} ({tag})", offset=off, clip=clip,
            qd_max=arm.qd_max, failures=loop_fail, stops=loop_stops,
            notes={n: v for n, v in notes.items() if n in names}))
        written.append(plots.tracking_error_panels(
            t, {n: (res.loop_runs[n].pos_err, res.loop_runs[n].ori_err) for n in looped}, K,
            eps, out / f"fig7{suffix}_tracking_errors.png",
            f"Fig. 7 — closed-loop tracking errors{what} ({tag})", failures=loop_fail,
            notes={n: v for n, v in notes.items() if n in names},
            abort=tuple(s["closed_loop_settings"]["diverge"]), stops=loop_stops))
    return written


def write_outputs(res: Results, out: Path) -> dict:
    """Write summary.json, comparison.md/.csv, runs.npz and the figures into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t1 = time.perf_counter()
    s = res.summary
    write_figures(res, out)
    s["stages_s"]["figures_s"] = time.perf_counter() - t1
    header = [c for c, _ in columns(s)]
    rows = table_rows(s)
    with open(out / "comparison.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(table_rows(s, missing=""))  # empty cell: not applicable
    md = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(r) + " |" for r in rows]
    damping = (f"damping preset `{s['damping']['preset']}`" if "measure" not in s["damping"]
               else f"baseline-only arm, {s['damping']['preset']}; singular region σ6 ≤ "
               f"{s['damping']['eps'][0]:g} (units of J)")
    (out / "comparison.md").write_text(
        f"Scenario `{s['scenario']['name']}` on `{s['robot']}`; {damping}; closed loop at "
        f"{1 / s['scenario']['dt']:.0f} Hz with gains {s['closed_loop_settings']['gain']} 1/s, "
        f"measurement noise "
        f"{s['closed_loop_settings']['noise']} (m, rad) and velocity limits. '—': not "
        f"applicable (region not entered). Outcomes: tracked; halted (zero rates by the "
        f"method's design, with its reason), refused (an exact inverse at a singular "
        f"configuration) or failed, at the time given; a run's errors end where it stopped.\n\n"
        + "\n".join(md) + "\n")
    write_runs(res, out / "runs.npz")
    write_summary(s, out)
    return s


def write_summary(s: dict[str, Any], out: Path) -> None:
    """Write ``summary.json`` (finite numbers only) into ``out``."""
    if not metrics.finite_tree(s):
        raise AssertionError("summary.json would contain a non-finite number")
    (Path(out) / "summary.json").write_text(json.dumps(s, indent=2, ensure_ascii=False) + "\n")


def _clip(res: Results, names) -> float:
    """Plot range (rad/s) of a figure of ``names``: 3x the largest rate along the path of its
    damped methods, so that the direct inverse's spikes leave the frame visibly instead of
    flattening the other curves.
    """
    damped = [res.path_runs[n].QD for n in names if n in res.path_runs
              and n not in ("sep-exact", "direct")]
    vals = [np.nanmax(np.abs(Q)) for Q in damped if np.isfinite(Q).any()]
    return 3.0 * max(vals) if vals else 10.0


def animation_inputs(res: Results, names=None):
    """(arm, t, runs, desired) of the closed-loop runs of ``names`` (default: the paper's three
    methods for the arm, :func:`singav.baselines.registry.paper_trio`) for
    :func:`singav.viz.animate`; after a failure a run holds its last valid pose.
    """
    sc = res.scenario or scenarios.get(res.summary["scenario"]["name"])
    arm = sc.arm()
    runs = {}
    if names is None:
        names = paper_trio(arm) if separable(arm) else BASELINE_ONLY_ANIMATED
    for n in names:
        if n in res.loop_runs:
            r = res.loop_runs[n]
            Q = r.Q.copy()
            if r.n_ok < len(Q):
                Q[r.n_ok:] = Q[max(r.n_ok - 1, 0)]
            runs[n] = Q
    return arm, res.t, runs, sc.trajectory().position
