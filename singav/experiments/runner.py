"""Run a scenario for every solver in both simulation modes; write summary, figures, table.

This is what ``singav reproduce`` (the paper scenario) and ``singav compare`` (any scenario)
run. Outputs in ``out``: ``summary.json`` (finite numbers only), ``comparison.md`` / ``.csv``,
the figures ``fig2_error_coefficient.png`` … ``fig7_tracking_errors.png`` and the same panels
for the baselines.
"""

from __future__ import annotations

import csv
import json
import math
import multiprocessing as mp
import os
import sys
import time
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav import reciprocals as R
from singav.arms.catalogue import load
from singav.baselines.registry import paper_trio
from singav.baselines.registry import solvers as build_solvers
from singav.experiments import metrics, plots, scenarios
from singav.experiments.simulate import LoopRun, PathRun, along_path, closed_loop
from singav.experiments.trajectory import events as path_events
from singav.params import DampingParams, preset

Array = NDArray[np.float64]

#: The paper's three methods (Fig. 4) on a PUMA-pattern arm: direct inversion, DR, EDR
#: (separated forms); :func:`singav.baselines.registry.paper_trio` gives them for any arm.
PAPER_TRIO = ("sep-exact", "sep-dr", "sep-edr")

#: Singular-region half-widths (ε1, ε2 in m, ε3) of the paper preset: the regions shaded in the
#: figures and the animation.
PAPER_EPS = preset("paper").eps

#: Closed-loop settings used for every solver (section 4.2, simulated).
LOOP = {"gain": (10.0, 10.0), "noise": (0.0, 0.0), "seed": 0, "limit": True,
        "diverge": (0.05, 0.5)}


class Results(NamedTuple):
    """Everything a run produced: the summary dict and the raw runs (for plots and viz)."""

    summary: dict[str, Any]
    t: Array
    Q_ref: Array
    K_ref: Array
    path_runs: dict[str, PathRun]
    loop_runs: dict[str, LoopRun]
    params: DampingParams | None = None  # the damping of the run (None: the paper preset)
    scenario: scenarios.Scenario | None = None  # the scenario run (None: stored, by name)


def _path_metrics(run: PathRun, J: Array, u6: Array, TW: Array, K: Array, eps,
                  ) -> dict[str, Any]:
    m: dict[str, Any] = {}
    if run.failed.any():
        m["failed_samples"] = int(run.failed.sum())
        m["failed_at_s"] = [float(x) for x in run.failed_times[:20]]
        m["failure"] = run.error
    ok = ~run.failed
    if ok.sum() < 2:
        return m
    m.update(metrics.rate_metrics(run.t, run.QD))
    split = metrics.twist_error_split(J[ok], run.QD[ok], TW[ok], u6[ok])
    lin, ang = split["linear"], split["angular"]
    m["twist_err_lin_peak_mm_s"] = float(lin.max() * 1e3)
    m["twist_err_lin_rms_mm_s"] = metrics.rms(lin) * 1e3
    m["twist_err_ang_peak_deg_s"] = float(np.degrees(ang.max()))
    m["twist_err_ang_rms_deg_s"] = float(np.degrees(metrics.rms(ang)))
    m["twist_err_singular_dir_rms"] = metrics.rms(split["singular"])
    m["twist_err_other_rms"] = metrics.rms(split["other"])
    inside = np.abs(K[ok]) <= np.asarray(eps)
    for i, name in enumerate(plots.REGIONS):
        if inside[:, i].any():
            m[f"{name}_region_twist_err_lin_rms_mm_s"] = metrics.rms(lin[inside[:, i]]) * 1e3
            m[f"{name}_region_twist_err_ang_rms_deg_s"] = float(
                np.degrees(metrics.rms(ang[inside[:, i]])))
    m.update(metrics.timing_metrics(run.step_ns))
    return m


def _loop_metrics(run: LoopRun, arm, eps) -> dict[str, Any]:
    s = slice(0, run.n_ok)
    m: dict[str, Any] = {}
    if run.failed_at is not None:
        m["failed_at_s"] = run.failed_at
        m["failure"] = run.error
    if run.n_ok < 2:
        return m
    m.update(metrics.rate_metrics(run.t[s], run.QD[s]))
    m.update(metrics.error_metrics(run.pos_err[s], run.ori_err[s]))
    K = np.array([arm.factors(q) for q in run.Q[s][::10]])  # actual factors, every 10 ms
    inside = np.abs(K) <= np.asarray(eps)
    sub = slice(0, run.n_ok, 10)
    for i, name in enumerate(plots.REGIONS):
        if inside[:, i].any():
            e = metrics.error_metrics(run.pos_err[sub], run.ori_err[sub], inside[:, i])
            m.update({f"{name}_region_{k}": v for k, v in e.items()})
    m.update(metrics.region_times(run.t[s][::10], K, eps))
    m["limited_fraction"] = float(run.limited[s].mean())
    m.update(metrics.timing_metrics(run.step_ns))
    return m


_JOB: Any = None  # (solvers, traj, Q, scenario, loop settings) of the running job


def _do(task: tuple[str, str]):
    solvers, traj, Q, sc, loop_kw = _JOB
    name, mode = task
    if mode == "along_path":
        return along_path(solvers[name], traj, Q)
    return closed_loop(solvers[name], sc.line(), sc.q0, dt=sc.dt, **loop_kw)


def _do_keyed(task: tuple[str, str]):
    return task, _do(task)


def run(scenario: str | scenarios.Scenario = "paper", solver_names: list[str] | None = None, *,
        progress: bool = True, loop: dict[str, Any] | None = None,
        modes: tuple[str, ...] = ("along_path", "closed_loop"), workers: int | None = None,
        log=sys.stderr, params: str = "paper") -> Results:
    """Run ``scenario`` (a stored name or a :class:`~singav.experiments.scenarios.Scenario`,
    e.g. from :func:`~singav.experiments.scenarios.load_file`) for the named solvers (default:
    all) along the path and in closed loop (``modes`` may drop one of the two), in ``workers``
    processes (default: one per core), with the damping preset ``params`` (also the singular
    regions of the metrics and figures).

    With several workers the per-step compute times are measured while the other cores run
    solvers too; ``singav bench`` measures them alone.
    """
    stages: dict[str, float] = {}
    t0 = time.perf_counter()
    sc = scenario if isinstance(scenario, scenarios.Scenario) else scenarios.get(scenario)
    if not sc.available():
        raise ValueError(f"scenario {sc.name!r} needs robot {sc.robot!r}, which is not available")
    arm = sc.arm()
    traj, Q = sc.track(arm)
    ev = path_events(arm, traj, Q)
    J = np.array([arm.jacobian(q) for q in Q])
    u6, sigma6 = metrics.least_singular_directions(J)
    stages["reference_path_s"] = time.perf_counter() - t0
    params = preset(params, arm)
    eps = params.eps
    solvers = build_solvers(arm, solver_names, params)
    loop_kw = {**LOOP, **(loop or {})}
    # slowest solvers first, closed loop before path, so that the pool ends together
    tasks = sorted(((n, mode) for n in solvers for mode in modes),
                   key=lambda t: (-getattr(solvers[t[0]], "nominal_call_us", 1.0),
                                  t[1] != "closed_loop"))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), desc=f"{sc.name}: solvers x modes", file=log,
                   unit="run", leave=True)
    global _JOB
    _JOB = (solvers, traj, Q, sc, loop_kw)
    t1 = time.perf_counter()
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    results: dict[tuple[str, str], Any] = {}
    if n_workers == 1:
        for task in tasks:
            results[task] = _do(task)
            if bar:
                bar.set_postfix_str(" ".join(task))
                bar.update()
    else:  # fork: the workers inherit the solvers, the path and the compiled kernels
        ctx = mp.get_context("fork")
        with ctx.Pool(n_workers) as pool:
            for task, r in pool.imap_unordered(_do_keyed, tasks):
                results[task] = r
                if bar:
                    bar.set_postfix_str(" ".join(task))
                    bar.update()
    _JOB = None
    if bar:
        bar.close()
    stages["simulation_s"] = time.perf_counter() - t1
    path_runs: dict[str, PathRun] = {n: results[(n, "along_path")] for n in solvers
                                     if (n, "along_path") in results}
    loop_runs: dict[str, LoopRun] = {n: results[(n, "closed_loop")] for n in solvers
                                     if (n, "closed_loop") in results}
    t1 = time.perf_counter()
    methods: dict[str, dict[str, Any]] = {name: {} for name in solvers}
    for name in path_runs:
        methods[name]["along_path"] = _path_metrics(path_runs[name], J, u6, traj.twist,
                                                    ev.factors, eps)
    for name in loop_runs:
        methods[name]["closed_loop"] = _loop_metrics(loop_runs[name], arm, eps)
    for name, s in solvers.items():
        methods[name]["parameters"] = _describe(s)
    stages["metrics_s"] = time.perf_counter() - t1
    wrist = [float(x) for x in ev.wrist_crossings]
    summary = {
        "robot": arm.name,
        "scenario": {"name": sc.name, "x0": [float(v) for v in sc.x0],
                     "xe": [float(v) for v in sc.xe], "units": "x = (alpha, beta, gamma) rad, "
                     "(Px, Py, Pz) m", "tf": sc.tf, "ts": sc.ts, "dt": sc.dt,
                     "provenance": sc.provenance},
        "q0": [float(v) for v in sc.q0],
        "events": {"boundary_touch_s": ev.boundary_time, "boundary_k2_m": ev.boundary_k2,
                   "wrist_cross_s": wrist[0] if wrist else -1.0, "wrist_crossings_s": wrist,
                   "k1_min_m": ev.k1_min, "shoulder_crossings_s":
                   [float(x) for x in ev.shoulder_crossings]},
        "damping": {"preset": params.name, "eps": list(params.eps), "lam0": list(params.lam0)},
        "closed_loop_settings": {k: (list(v) if isinstance(v, tuple) else v)
                                 for k, v in loop_kw.items()},
        "region_times_s": metrics.region_times(traj.t, ev.factors, eps),
        "min_sigma6": float(sigma6.min()),
        "min_manipulability": float(np.abs(np.linalg.det(J)).min()),
        "methods": methods,
        "stages_s": stages,
        "workers": n_workers,
    }
    return Results(summary, traj.t, Q, ev.factors, path_runs, loop_runs, params, sc)


def _describe(s) -> dict[str, Any]:
    """The solver's class and its own description (``describe()``), JSON-safe."""
    out: dict[str, Any] = {"class": type(s).__name__}
    for k, v in (s.describe() if hasattr(s, "describe") else {}).items():
        if isinstance(v, float) and not math.isfinite(v):
            v = str(v)
        out[k] = v
    return out


# ----------------------------------------------------------------------------- outputs
COLUMNS = [
    ("method", None),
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
    ("loop: failed at (s)", ("closed_loop", "failed_at_s")),
    ("step median (µs)", ("along_path", "step_us_median")),
    ("step p95 (µs)", ("along_path", "step_us_p95")),
]


def _cell(m: dict, key, missing: str = "—") -> str:
    v = m.get(key[0], {}).get(key[1])
    if v is None:
        return missing
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def table_rows(summary: dict[str, Any], missing: str = "—") -> list[list[str]]:
    """The comparison table: one row per solver; ``missing`` for not applicable."""
    rows = []
    for name, m in summary["methods"].items():
        rows.append([name] + [_cell(m, key, missing) for _, key in COLUMNS[1:]])
    return rows


def _arm(res: Results):
    """The arm of a run: its scenario's (a file scenario's own arm) or the stored robot."""
    return res.scenario.arm() if res.scenario is not None else load(res.summary["robot"])


def branch_switches(res: Results, eps=PAPER_EPS) -> dict[str, list[tuple[float, str]]]:
    """Closed-loop runs that leave the reference path's arm branch: per run, the first time
    (s) where the run's k1 or k2 crosses zero before taking the opposite sign to the reference
    path's while both lie outside the region (|k| > ε), with a text for the figures; factors
    sampled every 10 ms. The reference branch is the
    one the path's closed-form IK keeps (``Q_ref``)."""
    arm = _arm(res)
    out: dict[str, list[tuple[float, str]]] = {}
    for name, r in res.loop_runs.items():
        n = r.n_ok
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
    the other solvers, into ``out``; the damping preset of the run shades the regions."""
    out = Path(out)
    s = res.summary
    arm = _arm(res)
    params = res.params or preset(s["damping"]["preset"], arm)
    eps = params.eps
    t, K = res.t, res.K_ref
    name = s["scenario"]["name"]
    tag = f"scenario {name!r}, preset {params.name!r}"
    written = [plots.fig2_error_coefficient(params, out / "fig2_error_coefficient.png"),
               plots.fig3_singular_factors(t, K, params, out / "fig3_singular_factors.png",
                                           s["events"])]
    trio = [n for n in paper_trio(arm) if n in res.path_runs]
    others = [n for n in res.path_runs if n not in trio]
    notes = branch_switches(res, eps)
    path_fail = {n: [float(x) for x in r.failed_times] for n, r in res.path_runs.items()}
    loop_fail = {n: [r.failed_at] for n, r in res.loop_runs.items() if r.failed_at is not None}
    for names, suffix, what, off in ((trio, "", "", 0.1),
                                     (others, "_baselines", " — other methods", 0.0)):
        if not names:
            continue
        clip = _clip(res, names)
        written.append(plots.joint_rate_panels(
            t, {n: res.path_runs[n].QD for n in names}, K, eps,
            out / f"fig4{suffix}_joint_rates.png",
            f"Fig. 4 — joint rates along the reference path{what} ({tag})", offset=off,
            clip=clip, qd_max=arm.qd_max, failures=path_fail))
        looped = [n for n in names if n in res.loop_runs]
        if not looped:
            continue
        written.append(plots.joint_rate_panels(
            t, {n: res.loop_runs[n].QD for n in looped}, K, eps,
            out / f"fig6{suffix}_closed_loop_rates.png",
            f"Fig. 6 — closed-loop joint rates{what} ({tag})", offset=off, clip=clip,
            qd_max=arm.qd_max, failures=loop_fail,
            notes={n: v for n, v in notes.items() if n in names}))
        written.append(plots.tracking_error_panels(
            t, {n: (res.loop_runs[n].pos_err, res.loop_runs[n].ori_err) for n in looped}, K,
            eps, out / f"fig7{suffix}_tracking_errors.png",
            f"Fig. 7 — closed-loop tracking errors{what} ({tag})", failures=loop_fail,
            notes={n: v for n, v in notes.items() if n in names},
            abort=tuple(s["closed_loop_settings"]["diverge"])))
    return written


def write_outputs(res: Results, out: Path) -> dict:
    """Write summary.json, comparison.md/.csv, runs.npz and the figures into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t1 = time.perf_counter()
    s = res.summary
    write_figures(res, out)
    s["stages_s"]["figures_s"] = time.perf_counter() - t1
    header = [c for c, _ in COLUMNS]
    rows = table_rows(s)
    with open(out / "comparison.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(table_rows(s, missing=""))  # empty cell: not applicable
    md = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(r) + " |" for r in rows]
    (out / "comparison.md").write_text(
        f"Scenario `{s['scenario']['name']}` on `{s['robot']}`; damping preset "
        f"`{s['damping']['preset']}`; closed loop at {1 / s['scenario']['dt']:.0f} Hz with "
        f"gains {s['closed_loop_settings']['gain']} 1/s, measurement noise "
        f"{s['closed_loop_settings']['noise']} (m, rad) and velocity limits. '—': not "
        f"applicable (region not entered, or no failure).\n\n"
        + "\n".join(md) + "\n")
    write_runs(res, out / "runs.npz")
    write_summary(s, out)
    return s


# ----------------------------------------------------------------------------- runs.npz
#: Per-run arrays in ``runs.npz``, stored as ``MODE/SOLVER/KEY`` (MODE: along_path,
#: closed_loop); see :func:`write_runs`.
RUN_KEYS = ("q", "qd", "factors", "damping", "lin_err", "ang_err", "failed")


def _damping_of(summary: dict[str, Any], name: str, K: Array) -> Array:
    """λ_i(k_i) (m, m, 1) of a separation solver at the factors K (eq. 23, reconstructed);
    NaN for a solver without a separated damping (the baselines, the exact inverse)."""
    d = summary["methods"].get(name, {}).get("parameters", {}).get("damping")
    if not d or summary["methods"][name]["parameters"].get("reciprocal") == "exact":
        return np.full(K.shape, np.nan)
    return np.column_stack([R.schedule(K[:, i], d["eps"][i], d["lam0"][i]) for i in range(3)])


def write_runs(res: Results, path: Path) -> Path:
    """Every run's time series as one compressed ``.npz`` (load it with :func:`load_runs`).

    Keys: ``t`` (N,) s; ``q_ref`` (N, 6) rad, the reference path's configurations;
    ``factors_ref`` (N, 3) its singular factors k1, k2 (m), k3 (1); ``meta``, a JSON string
    (scenario, robot, damping preset with ε and λ0, closed-loop settings, solver names); and
    per solver and mode ``MODE/SOLVER/KEY`` with MODE ``along_path`` or ``closed_loop``:

    - ``q`` (N, 6) rad (closed loop only; along the path the configurations are ``q_ref``);
    - ``qd`` (N, 6) rad/s, NaN where the solver failed (closed loop: after the failure);
    - ``factors`` (N, 3) k1, k2 (m), k3 (1) at ``q`` (closed loop only; along the path
      ``factors_ref``);
    - ``damping`` (N, 3) λ1, λ2 (m), λ3 (1) of the separation solvers' schedule at those
      factors (eq. 23, reconstructed; 0 outside the regions), NaN for the other solvers;
    - ``lin_err`` (N,) m/s and ``ang_err`` (N,) rad/s along the path: |J q̇ − ẋ|, linear and
      angular parts; in closed loop the pose errors, m and rad;
    - ``failed`` (N,) bool, the samples where the solver failed (closed loop: from the
      failure on).

    :func:`load_runs` fills the along-path ``q`` and ``factors`` from the reference, so every
    run has every key of :data:`RUN_KEYS`.
    """
    s = res.summary
    sc = res.scenario or scenarios.get(s["scenario"]["name"])
    arm = sc.arm()
    tw = sc.trajectory().twist
    data: dict[str, Any] = {"t": res.t, "q_ref": res.Q_ref, "factors_ref": res.K_ref}
    J = None
    for name, r in res.path_runs.items():
        if J is None:
            J = np.array([arm.jacobian(q) for q in res.Q_ref])
        e = np.einsum("nij,nj->ni", J, np.nan_to_num(r.QD)) - tw
        lin, ang = np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)
        lin[r.failed], ang[r.failed] = np.nan, np.nan
        _put(data, "along_path", name, None, r.QD, None,
             _damping_of(s, name, res.K_ref), lin, ang, r.failed)
    for name, r in res.loop_runs.items():
        K = np.full((len(r.t), 3), np.nan)
        K[:r.n_ok] = [arm.factors(q) for q in r.Q[:r.n_ok]]
        failed = np.zeros(len(r.t), bool)
        failed[r.n_ok:] = True
        _put(data, "closed_loop", name, r.Q, r.QD, K, _damping_of(s, name, K), r.pos_err,
             r.ori_err, failed)
    meta = {"scenario": s["scenario"]["name"], "robot": s["robot"], "damping": s["damping"],
            "closed_loop_settings": s["closed_loop_settings"],
            "along_path": list(res.path_runs), "closed_loop": list(res.loop_runs),
            "keys": list(RUN_KEYS)}
    data["meta"] = np.array(json.dumps(meta))
    np.savez_compressed(path, **data)
    return Path(path)


def _put(data, mode, name, q, qd, K, lam, lin, ang, failed) -> None:
    for key, v in zip(RUN_KEYS, (q, qd, K, lam, lin, ang, failed), strict=True):
        if v is not None:
            data[f"{mode}/{name}/{key}"] = np.asarray(v)


class StoredRuns(NamedTuple):
    """``runs.npz`` loaded back: ``t`` (N,) s, ``q_ref`` (N, 6) rad, ``factors_ref`` (N, 3),
    ``meta`` (dict) and ``runs[mode][solver][key]`` (arrays, keys :data:`RUN_KEYS`)."""

    t: Array
    q_ref: Array
    factors_ref: Array
    meta: dict[str, Any]
    runs: dict[str, dict[str, dict[str, np.ndarray]]]


def load_runs(path: str | Path) -> StoredRuns:
    """Load a ``runs.npz`` written by ``singav reproduce`` / ``singav compare``
    (:func:`write_runs`).

    Raises:
        ValueError: if ``path`` is not such a file (no ``meta``, or a run's key missing).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"path must be an existing runs.npz file, got {str(path)!r}")
    with np.load(path, allow_pickle=False) as z:
        files = set(z.files)
        if not {"t", "q_ref", "factors_ref", "meta"} <= files:
            raise ValueError(f"path {str(path)!r} is not a runs.npz of singav (keys missing)")
        meta = json.loads(str(z["meta"]))
        runs: dict[str, dict[str, dict[str, np.ndarray]]] = {}
        for mode in ("along_path", "closed_loop"):
            shared = {"q": z["q_ref"], "factors": z["factors_ref"]} if mode == "along_path" \
                else {}
            for name in meta[mode]:
                missing = [k for k in RUN_KEYS if k not in shared
                           and f"{mode}/{name}/{k}" not in files]
                if missing:
                    raise ValueError(f"path {str(path)!r}: {mode}/{name} lacks {missing}")
                runs.setdefault(mode, {})[name] = {
                    k: shared[k] if k in shared else z[f"{mode}/{name}/{k}"] for k in RUN_KEYS}
        return StoredRuns(z["t"], z["q_ref"], z["factors_ref"], meta, runs)


def write_summary(s: dict[str, Any], out: Path) -> None:
    """Write ``summary.json`` (finite numbers only) into ``out``."""
    if not metrics.finite_tree(s):
        raise AssertionError("summary.json would contain a non-finite number")
    (Path(out) / "summary.json").write_text(json.dumps(s, indent=2, ensure_ascii=False) + "\n")


def _clip(res: Results, names) -> float:
    """Plot range (rad/s) of a figure of ``names``: 3x the largest rate along the path of its
    damped methods, so that the direct inverse's spikes leave the frame visibly instead of
    flattening the other curves."""
    damped = [res.path_runs[n].QD for n in names if n in res.path_runs
              and n not in ("sep-exact", "direct")]
    vals = [np.nanmax(np.abs(Q)) for Q in damped if np.isfinite(Q).any()]
    return 3.0 * max(vals) if vals else 10.0


def wrist_peaks(stored: StoredRuns, names=("sep-exact", "direct", "sep-dr", "sep-edr"),
                ) -> dict[str, Any]:
    """Peak |q̇4|, |q̇6| (rad/s) along the path of each solver in ``names``, their ratio to the
    path's nominal rate (its largest angular speed |ω|, rad/s), and for the damped solvers the
    largest share of their derived bound ``rate_bound()`` over every sample (≤ 1: within it).
    ``stored``: :func:`load_runs` of a run (the along-path runs and the damping preset used)."""
    sc = scenarios.get(stored.meta["scenario"])
    arm = sc.arm()
    tw = sc.trajectory().twist
    nominal = float(np.linalg.norm(tw[:, 3:], axis=1).max())
    runs = stored.runs.get("along_path", {})
    out: dict[str, Any] = {"nominal_rate_rad_s": nominal,
                           "nominal_rate": "largest angular speed |w| of the path's twist"}
    bound_solvers = build_solvers(arm, [n for n in names if n in runs and n in ("sep-dr",
                                  "sep-edr", "sep-dr-dir", "sep-edr-dir")],
                                  params=stored.meta["damping"]["preset"])
    for n in names:
        if n not in runs:
            continue
        qd = runs[n]["qd"]
        p4, p6 = float(np.nanmax(np.abs(qd[:, 3]))), float(np.nanmax(np.abs(qd[:, 5])))
        row = {"peak_qd4_rad_s": p4, "peak_qd6_rad_s": p6, "peak_qd4_over_nominal": p4 / nominal,
               "peak_qd6_over_nominal": p6 / nominal}
        if n in bound_solvers:
            B = np.array([bound_solvers[n].rate_bound(x) for x in tw])
            share = np.divide(np.abs(qd), B, out=np.zeros_like(B), where=B > 0)
            row["max_share_of_rate_bound"] = float(np.nanmax(share))
            row["within_rate_bound"] = bool(np.all(np.abs(qd) <= B))
        out[n] = row
    return out


def animation_inputs(res: Results, names=None):
    """(arm, t, runs, desired) of the closed-loop runs of ``names`` (default: the paper's three
    methods for the arm, :func:`singav.baselines.registry.paper_trio`) for
    :func:`singav.viz.animate`; after a failure a run holds its last valid pose."""
    sc = res.scenario or scenarios.get(res.summary["scenario"]["name"])
    arm = sc.arm()
    runs = {}
    for n in paper_trio(arm) if names is None else names:
        if n in res.loop_runs:
            r = res.loop_runs[n]
            Q = r.Q.copy()
            if r.n_ok < len(Q):
                Q[r.n_ok:] = Q[max(r.n_ok - 1, 0)]
            runs[n] = Q
    return arm, res.t, runs, sc.line().at(res.t).position
