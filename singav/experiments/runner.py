"""Run a scenario for every solver in both simulation modes: the summary and the raw runs.

This is what ``singav reproduce`` (the paper scenario) and ``singav compare`` (any scenario)
run (:func:`run`, giving :class:`Results`); :mod:`singav.experiments.outputs` writes the
summary, figures and tables of a run, :mod:`singav.experiments.stored_runs` its ``runs.npz``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import multiprocessing as mp
import os
import signal
import sys
import time
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav.baselines.registry import SEPARATION, takes_period
from singav.baselines.registry import names as registry_names
from singav.baselines.registry import solvers as build_solvers
from singav.experiments import metrics, regions, scenarios
from singav.experiments.measures import (
    SIGMA_EPS,
    measures,
    not_applicable,
    region_names,
    separable,
)
from singav.experiments.plant import plant_description
from singav.experiments.simulate import (
    FAILED,
    TRACKED,
    LoopRun,
    PathRun,
    along_path,
    closed_loop,
)
from singav.experiments.trajectory import events as path_events
from singav.params import DampingParams, preset
from singav.utils.memory import check_allocation

Array = NDArray[np.float64]

#: The paper's three methods (Fig. 4) on a PUMA-pattern arm: direct inversion, DR, EDR
#: (separated forms); :func:`singav.baselines.registry.paper_trio` gives them for any arm.
PAPER_TRIO = ("sep-exact", "sep-dr", "sep-edr")

#: Closed-loop settings used for every solver (section 4.2, simulated).
_PR_SET_PDEATHSIG = 1  # prctl option (Linux)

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
    params: DampingParams | None = None  # the damping of the run (None: no family)
    scenario: scenarios.Scenario | None = None  # the scenario run (None: stored, by name)
    sigma_ref: Array | None = None  # singular values (N, 6) of J along the reference path


#: Along the path: the summary keys of each outcome other than tracked (count, first times,
#: first reason).
PATH_OUTCOME_KEYS = {"halted": ("halted_samples", "halted_at_s", "halt_reason"),
                     "refused": ("refused_samples", "refused_at_s", "refusal"),
                     "failed": ("failed_samples", "failed_at_s", "failure")}


def _path_outcomes(run: PathRun) -> tuple[dict[str, Any], NDArray[np.bool_]]:
    """The outcome keys of a path run (:data:`PATH_OUTCOME_KEYS`; ``outcome`` the first
    sample's other than tracked, in time) and the mask of its tracked samples.
    """
    m: dict[str, Any] = {}
    codes = run.outcome if run.outcome is not None else np.where(run.failed, FAILED, TRACKED)
    first: tuple[float, str] | None = None
    for name, (count, times, why) in PATH_OUTCOME_KEYS.items():
        t = run.times_of(name)
        if not t.size:
            continue
        m[count] = int(t.size)
        m[times] = [float(x) for x in t[:20]]
        if name == "failed":
            m[why] = run.error
        else:
            at, text = (run.reasons or {}).get(name, (float(t[0]), ""))
            m[why] = text if name == "halted" else f"t = {at:.4f} s: {text}"
        if first is None or t[0] < first[0]:
            first = (float(t[0]), name)
    m["outcome"] = "tracked" if first is None else first[1]
    return m, codes == TRACKED


def _path_metrics(run: PathRun, J: Array, u6: Array, TW: Array, K: Array, eps,
                  regions: tuple[str, ...]) -> dict[str, Any]:
    m, ok = _path_outcomes(run)
    if ok.sum() < 2:
        m.update(metrics.timing_metrics(run.step_ns) if run.step_ns.size else {})
        return m
    QD = np.where(ok[:, None], run.QD, np.nan)  # the tracked samples' rates
    m.update(metrics.rate_metrics(run.t, QD))
    split = metrics.twist_error_split(J[ok], run.QD[ok], TW[ok], u6[ok])
    lin, ang = split["linear"], split["angular"]
    m["twist_err_lin_peak_mm_s"] = float(lin.max() * 1e3)
    m["twist_err_lin_rms_mm_s"] = metrics.rms(lin) * 1e3
    m["twist_err_ang_peak_deg_s"] = float(np.degrees(ang.max()))
    m["twist_err_ang_rms_deg_s"] = float(np.degrees(metrics.rms(ang)))
    m["twist_err_singular_dir_rms"] = metrics.rms(split["singular"])
    m["twist_err_other_rms"] = metrics.rms(split["other"])
    inside = np.abs(K[ok]) <= np.asarray(eps)
    for i, name in enumerate(regions):
        if inside[:, i].any():
            m[f"{name}_region_twist_err_lin_rms_mm_s"] = metrics.rms(lin[inside[:, i]]) * 1e3
            m[f"{name}_region_twist_err_ang_rms_deg_s"] = float(
                np.degrees(metrics.rms(ang[inside[:, i]])))
    m.update(metrics.timing_metrics(run.step_ns))
    return m


def _loop_metrics(run: LoopRun, arm, eps) -> dict[str, Any]:
    s = slice(0, run.n_ok)
    m: dict[str, Any] = {"outcome": run.outcome}
    if run.outcome != "tracked":
        m["outcome_at_s"] = run.stopped_at
        m["outcome_reason"] = run.reason
    if run.failed_at is not None:
        m["failed_at_s"] = run.failed_at
        m["failure"] = run.error
    if run.n_ok < 2:
        return m
    m.update(metrics.rate_metrics(run.t[s], run.QD[s]))
    m.update(metrics.error_metrics(run.pos_err[s], run.ori_err[s]))
    K = measures(arm, run.Q[s][::10])  # actual factors (or σ_6), every 10 ms
    inside = np.abs(K) <= np.asarray(eps)
    sub = slice(0, run.n_ok, 10)
    regions = region_names(arm)
    for i, name in enumerate(regions):
        if inside[:, i].any():
            e = metrics.error_metrics(run.pos_err[sub], run.ori_err[sub], inside[:, i])
            m.update({f"{name}_region_{k}": v for k, v in e.items()})
    m.update(metrics.region_times(run.t[s][::10], K, eps, regions))
    m["limited_fraction"] = float(run.limited[s].mean())
    if run.plant is not None:
        m["plant"] = metrics.plant_metrics(run.plant, run.QD[s], float(run.t[1] - run.t[0]))
    m.update(metrics.timing_metrics(run.step_ns))
    return m


_JOB: Any = None  # (solvers per mode, traj, Q, scenario, loop settings) of the running job


def _do(task: tuple[str, str]):
    solvers, traj, Q, sc, loop_kw = _JOB
    name, mode = task
    if mode == "along_path":
        return along_path(solvers[mode][name], traj, Q)
    return closed_loop(solvers[mode][name], sc.path(), sc.q0, dt=sc.dt, **loop_kw)


def worker_signals(parent: int) -> None:
    """Signals of a worker process: the parent alone answers Ctrl-C (SIGINT ignored here; the
    parent ends the pool), SIGTERM ends the worker at once without a traceback (the default
    action), and the worker gets SIGTERM when the parent dies (Linux ``PR_SET_PDEATHSIG``), so
    ``kill -9`` of the parent leaves no worker behind.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


#: Estimated bytes per sample of a run: the reference path (poses, twists, configurations,
#: Jacobians, factors) and, per solver and mode, its stored series and the metrics' copies.
BYTES_PER_SAMPLE = 1000
BYTES_PER_SAMPLE_AND_RUN = 300


def check_run_memory(sc: scenarios.Scenario, n_solvers: int, n_modes: int = 2) -> None:
    """Refuse, before anything is allocated, a run whose samples (tf / dt + 1) times solvers
    and modes would not fit in memory (:func:`singav.utils.memory.check_allocation`).
    """
    n = sc.tf / sc.dt + 1
    check_allocation(n * (BYTES_PER_SAMPLE + BYTES_PER_SAMPLE_AND_RUN * n_solvers * n_modes),
                     f"scenario {sc.name!r}: tf / dt = {n:.3g} samples x {n_solvers} solvers",
                     "shorten tf, coarsen dt or run fewer solvers (--solvers)")


def build_for_modes(arm, names: list[str] | None, params: str | DampingParams, path_dt: float,
                    loop_dt: float) -> dict[str, dict[str, Any]]:
    """The solvers of each mode: along the path with the sampling step ``path_dt`` (s) as the
    period of the solvers that step once per period (SDLS), in closed loop with the loop's
    period ``loop_dt`` (s); the others are the same objects in both modes.
    """
    path = build_solvers(arm, names, params, period=path_dt)
    loop = dict(path)
    if loop_dt != path_dt:
        loop.update(build_solvers(arm, [n for n in path if takes_period(n)], params,
                                  period=loop_dt))
    return {"along_path": path, "closed_loop": loop}


def _do_keyed(task: tuple[str, str]):
    return task, _do(task)


def run(scenario: str | scenarios.Scenario = "paper", solver_names: list[str] | None = None, *,
        progress: bool = True, loop: dict[str, Any] | None = None,
        modes: tuple[str, ...] = ("along_path", "closed_loop"), workers: int | None = None,
        log=sys.stderr, params: str | DampingParams = "default") -> Results:
    """Run ``scenario`` (a stored name or a :class:`~singav.experiments.scenarios.Scenario`,
    e.g. from :func:`~singav.experiments.scenarios.load_file`) for the named solvers (default:
    all) along the path and in closed loop (``modes`` may drop one of the two), in ``workers``
    processes (default: one per core), with the damping ``params`` (a preset name, default the
    per-robot ``"default"`` of the API, or a :class:`~singav.params.DampingParams`; also the
    singular regions of the metrics and figures).

    With several workers the per-step compute times are measured while the other cores run
    solvers too; ``singav bench`` measures them alone.
    """
    stages: dict[str, float] = {}
    t0 = time.perf_counter()
    sc = scenario if isinstance(scenario, scenarios.Scenario) else scenarios.get(scenario)
    check_run_memory(sc, len(solver_names) if solver_names else len(registry_names()),
                     len(modes))
    if not sc.available():
        raise ValueError(f"scenario {sc.name!r} needs robot {sc.robot!r}, which is not available")
    arm = sc.arm()
    traj, Q = sc.track(arm)
    J = np.array([arm.jacobian(q) for q in Q])
    u6, sigma6 = metrics.least_singular_directions(J)
    S = regions.singular_values(J)
    if separable(arm):
        ev = path_events(arm, traj, Q)
        K, damping = ev.factors, preset(params, arm)
        eps = damping.eps
    else:  # baseline-only: the measure is σ_6, the separation is not applicable
        ev, K, damping, eps = None, sigma6[:, None], None, (SIGMA_EPS,)
    stages["reference_path_s"] = time.perf_counter() - t0
    na = {} if separable(arm) else {n: not_applicable(arm) for n in SEPARATION
                                     if solver_names is None or n in solver_names}
    wanted = None if solver_names is None else [n for n in solver_names if n not in na]
    by_mode = build_for_modes(arm, wanted, damping or params, float(traj.t[1] - traj.t[0]),
                              sc.dt)
    solvers = by_mode["along_path"]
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
    _JOB = (by_mode, traj, Q, sc, loop_kw)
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
        with ctx.Pool(n_workers, initializer=worker_signals, initargs=(os.getpid(),)) as pool:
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
    methods: dict[str, dict[str, Any]] = {name: {"not_applicable": why} for name, why in na.items()}
    methods.update({name: {} for name in solvers})
    for name in path_runs:
        methods[name]["along_path"] = _path_metrics(path_runs[name], J, u6, traj.twist,
                                                    K, eps, region_names(arm))
    for name in loop_runs:
        methods[name]["closed_loop"] = _loop_metrics(loop_runs[name], arm, eps)
    for name, s in solvers.items():
        own = regions.own_region(s, K, S)
        if own is not None:
            methods[name]["own_region"] = own._asdict()
        methods[name]["parameters"] = _describe(s)
        if "closed_loop" in modes and by_mode["closed_loop"][name] is not s:
            methods[name]["parameters_closed_loop"] = _describe(by_mode["closed_loop"][name])
    stages["metrics_s"] = time.perf_counter() - t1
    summary = {
        "robot": arm.name,
        "scenario": {"name": sc.name, "x0": [float(v) for v in sc.x0],
                     "xe": [float(v) for v in sc.xe], "units": "x = (alpha, beta, gamma) rad, "
                     "(Px, Py, Pz) m", "tf": sc.tf, "ts": sc.ts, "dt": sc.dt,
                     "provenance": sc.provenance},
        "q0": [float(v) for v in sc.q0],
        "events": {**_events(ev, traj.t, sigma6), **regions.path_measures(traj.t, S)},
        "damping": ({"preset": damping.name, "eps": list(damping.eps),
                     "lam0": list(damping.lam0)} if damping is not None else
                    {"preset": not_applicable(arm), "eps": [SIGMA_EPS],
                     "measure": "sigma6 of J (units of J), region sigma6 <= eps"}),
        "closed_loop_settings": {k: (list(v) if isinstance(v, tuple) else v)
                                 for k, v in loop_kw.items()},
        **({"plant": plant_description(sc.dt)} if loop_kw.get("plant") == "dynamic" else {}),
        "region_times_s": metrics.region_times(traj.t, K, eps, region_names(arm)),
        "min_sigma6": float(sigma6.min()),
        "min_manipulability": float(np.abs(np.linalg.det(J)).min() if J.shape[2] == 6 else
                                    np.prod(np.linalg.svd(J, compute_uv=False), axis=1).min()),
        "methods": methods,
        "stages_s": stages,
        "workers": n_workers,
    }
    return Results(summary, traj.t, Q, K, path_runs, loop_runs, damping, sc, S)


def _events(ev, t: Array, sigma6: Array) -> dict[str, Any]:
    """The events of the reference path: the family's factor crossings, or (an arm without a
    family) the smallest σ_6 and when.
    """
    if ev is None:
        i = int(np.argmin(sigma6))
        return {"sigma6_min": float(sigma6[i]), "sigma6_min_s": float(t[i]),
                "wrist_crossings_s": []}
    wrist = [float(x) for x in ev.wrist_crossings]
    i3 = int(np.argmin(np.abs(ev.factors[:, 2])))
    return {"boundary_touch_s": ev.boundary_time, "boundary_k2_m": ev.boundary_k2,
            "wrist_cross_s": wrist[0] if wrist else -1.0, "wrist_crossings_s": wrist,
            "k1_min_m": ev.k1_min, "shoulder_crossings_s":
            [float(x) for x in ev.shoulder_crossings],
            "k3_min": float(abs(ev.factors[i3, 2])), "k3_min_at_s": float(t[i3])}


def _describe(s) -> dict[str, Any]:
    """The solver's class and its own description (``describe()``), JSON-safe."""
    out: dict[str, Any] = {"class": type(s).__name__}
    for k, v in (s.describe() if hasattr(s, "describe") else {}).items():
        if isinstance(v, float) and not math.isfinite(v):
            v = str(v)
        out[k] = v
    return out
