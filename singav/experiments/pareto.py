"""The fronts study (``singav pareto``): every method over a log grid of its damping parameter.

singav's own study, not the paper's. Each family of solvers is run over a log grid of its
parameter (:data:`GRIDS`; the package-default value is always a member) on the benchmark paths
of :mod:`singav.experiments.bench_paths`, along the path
(:func:`~singav.experiments.simulate.along_path`) and in closed loop
(:func:`~singav.experiments.simulate.closed_loop`: the same gain, velocity limits and noise for
everyone; the near misses at δ = 1e-3 and the stream also with measurement noise).

Families: EDR and DR (the arm family's first variant; (ε, λ0) = s × the arm's ``default``
preset), DLS and selective damping (λ_max = ε), SDLS (γ_max; one step per 1 ms control
period), J-PARSE (γ), the QP (λ), MoveIt-Servo scaling (κ_hard with κ_low = κ_hard · 17/30),
and the direct inverse as the reference member.

Metrics per (member, path) (:func:`path_metrics`, :func:`loop_metrics`): peak |q̇_i|/q̇max_i,
the largest one-step change of q̇ (rad/s), the RMS linear (mm/s) and angular (deg/s) twist
error inside the path's singular window, the closed-loop position (mm) and orientation (deg)
error peaks, the outcome (tracked / halted / refused / failed, with time and reason) and the
median cost per step (µs; a timing, the one number that is not reproducible bit for bit).

Fronts (:func:`fronts`): per (arm, group, metric pair) each family's non-dominated members
(both metrics minimised) over the members that tracked every path of the group, and the
non-dominated members of all families together. Matched rate budget (:func:`matched_budget`):
for each family the least-damping member whose peak rate stays within the arm's velocity limits
on every near miss and that neither halts nor refuses there.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav.arms.arm import Arm
from singav.arms.catalogue import load
from singav.baselines import (
    DLS,
    SDLS,
    CasadiQP,
    DirectInverse,
    JParse,
    SelectiveDamping,
    ServoScaling,
    casadi_qp,
    dls,
    jparse,
    sdls,
    selective,
    servo,
)
from singav.experiments import bench_paths as B
from singav.experiments.runner import worker_signals
from singav.experiments.simulate import HALTED_OUTCOME, REFUSED, along_path, closed_loop
from singav.experiments.trajectory import DT, Trajectory
from singav.params import DampingParams, preset
from singav.separation import SeparationSolver
from singav.solver import VelocitySolver

Array = NDArray[np.float64]

#: Servo's κ_low / κ_hard, the package default's ratio (17 / 30).
SERVO_RATIO = servo.KAPPA_LOW / servo.KAPPA_HARD
#: Grid sizes.
GRID_NAMES = ("small", "default")
#: Log-spaced members of the QP's default grid (the others: 10): the QP runs in Python, at
#: ~0.25 s per 2 s path along it and ~0.5 s per closed loop, ~3/4 of the study's time with 10.
QP_MEMBERS = 8


class Family(NamedTuple):
    """One family of solvers over a grid of its parameter.

    Attributes:
        name: the family's label (``"EDR"``, ``"DLS"``, ...).
        parameter: what the value is (with its unit).
        values: the grid, ordered from the least to the most damping member.
        default: the package-default value (a member of ``values``), None for the reference.
        build: ``build(arm, value)`` -> the solver.
    """

    name: str
    parameter: str
    values: tuple[float, ...]
    default: float | None
    build: Callable[[Arm, float], VelocitySolver]


def _log(lo: float, hi: float, n: int) -> Array:
    """The n values evenly spaced in log10 between lo and hi (exact decades stay exact)."""
    return 10.0 ** np.linspace(math.log10(lo), math.log10(hi), n)


def _grid(lo: float, hi: float, n: int, default: float, descending: bool = False,
          ) -> tuple[float, ...]:
    """The n-member log grid over [lo, hi] (ends exact) with the package default in place of
    its log-nearest member (within half a grid step), least damping first.
    """
    g = _log(lo, hi, n)
    g[0], g[-1] = lo, hi
    g[int(np.argmin(np.abs(np.log(g) - math.log(default))))] = default
    v = sorted(float(x) for x in g)
    return tuple(reversed(v)) if descending else tuple(v)


def _separation(reciprocal: str) -> Callable[[Arm, float], VelocitySolver]:
    def build(arm: Arm, s: float) -> VelocitySolver:
        d = preset("default", arm)
        variant = arm.family.variants[0] if arm.family is not None else None
        p = DampingParams(tuple(s * e for e in d.eps), tuple(s * v for v in d.lam0),
                          name=f"{s:.4g} x default")
        return SeparationSolver(arm, reciprocal, params=p, variant=variant)
    return build


def families(grid: str = "default", names: Sequence[str] | None = None) -> list[Family]:
    """The families of the study with the ``grid`` (``"small"``: 3 members; ``"default"``: 10,
    the QP :data:`QP_MEMBERS`; the package default one of them), optionally only ``names``.

    Raises:
        ValueError: for an unknown grid or family name.
    """
    if grid not in GRID_NAMES:
        raise ValueError(f"grid must be one of {GRID_NAMES}, got {grid!r}")
    n = 3 if grid == "small" else 10
    n_qp = 3 if grid == "small" else QP_MEMBERS
    fams = [
        Family("EDR", "s: (eps, lam0) = s x default preset", _grid(1e-2, 1e1, n, 1.0), 1.0,
               _separation("edr")),
        Family("DR", "s: (eps, lam0) = s x default preset", _grid(1e-2, 1e1, n, 1.0), 1.0,
               _separation("dr")),
        Family("DLS", "lambda_max = eps", _grid(1e-4, 0.3, n, dls.LAMBDA_MAX), dls.LAMBDA_MAX,
               lambda arm, v: DLS(arm, lambda_max=v, eps=v)),
        Family("selective", "lambda_max = eps", _grid(1e-4, 0.3, n, selective.LAMBDA_MAX),
               selective.LAMBDA_MAX,
               lambda arm, v: SelectiveDamping(arm, lambda_max=v, eps=v)),
        Family("SDLS", "gamma_max (rad per 1 ms step)",
               _grid(1e-4, 1.0, n, sdls.GAMMA_MAX, descending=True), sdls.GAMMA_MAX,
               lambda arm, v: SDLS(arm, gamma_max=v, dt=DT)),
        Family("J-PARSE", "gamma", _grid(1e-4, 0.3, n, jparse.GAMMA), jparse.GAMMA,
               lambda arm, v: JParse(arm, gamma=v)),
        Family("QP", "lambda", _grid(1e-5, 0.3, n_qp, casadi_qp.LAMBDA), casadi_qp.LAMBDA,
               lambda arm, v: CasadiQP(arm, lambda_=v)),
        Family("Servo", "kappa_hard (kappa_low = 17/30 kappa_hard)",
               _grid(30.0, 3e5, n, servo.KAPPA_HARD, descending=True), servo.KAPPA_HARD,
               lambda arm, v: ServoScaling(arm, kappa_low=SERVO_RATIO * v, kappa_hard=v)),
        Family("direct", "-", (0.0,), None, lambda arm, v: DirectInverse(arm)),
    ]
    if names is None:
        return fams
    known = [f.name for f in fams]
    bad = [x for x in names if x not in known]
    if bad:
        raise ValueError(f"unknown family(ies) {bad}; known: {', '.join(known)}")
    return [f for f in fams if f.name in names]


# --- metrics of one run -------------------------------------------------------------------

def _nan() -> float:
    return float("nan")


def path_metrics(run: Any, tp: B.Tracked, qd_max: Array) -> dict[str, Any]:
    """Along-path metrics of ``run`` (a :class:`~singav.experiments.simulate.PathRun`) on the
    tracked path ``tp``: peak rate / limit, largest one-step jump (rad/s), RMS linear (mm/s)
    and angular (deg/s) twist error inside the window and over the whole path, and the
    samples refused, halted or failed with the first reason.
    """
    assert run.outcome is not None and tp.J is not None and tp.traj is not None
    ok = ~run.no_rates
    out: dict[str, Any] = {
        "path_refused": int((run.outcome == REFUSED).sum()),
        "path_halted": int((run.outcome == HALTED_OUTCOME).sum()),
        "path_failed": int(run.failed.sum()),
        "path_reason": "; ".join(f"{k} at {t:.3f} s: {why}"
                                 for k, (t, why) in sorted((run.reasons or {}).items())),
    }
    keys = ("path_peak", "path_jump", "win_lin_mm_s", "win_ang_deg_s", "path_lin_mm_s",
            "path_ang_deg_s")
    out.update({k: _nan() for k in keys})
    if ok.sum() < 2:
        return out
    QD = run.QD
    out["path_peak"] = float(np.max(np.abs(QD[ok]) / qd_max))
    pair = ok[1:] & ok[:-1]
    out["path_jump"] = float(np.abs(np.diff(QD, axis=0))[pair].max()) if pair.any() else _nan()
    e = np.einsum("nij,nj->ni", tp.J[ok], QD[ok]) - tp.traj.twist[ok]
    lin, ang = np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)
    assert tp.window is not None
    w = tp.window[ok]
    rms = lambda x: float(np.sqrt(np.mean(x**2)))  # noqa: E731
    if w.any():
        out["win_lin_mm_s"] = rms(lin[w]) * 1e3
        out["win_ang_deg_s"] = math.degrees(rms(ang[w]))
    out["path_lin_mm_s"] = rms(lin) * 1e3
    out["path_ang_deg_s"] = math.degrees(rms(ang))
    return out


def loop_metrics(run: Any, qd_max: Array, prefix: str = "loop") -> dict[str, Any]:
    """Closed-loop metrics of ``run`` (a :class:`~singav.experiments.simulate.LoopRun`):
    outcome, its time (s) and reason, peaks of the position (mm) and orientation (deg) errors
    and of the applied rate / limit, the largest one-step jump of the applied rates (rad/s)
    and the median cost per step (µs), keys prefixed with ``prefix``.
    """
    n = run.n_ok
    out: dict[str, Any] = {f"{prefix}_outcome": run.outcome,
                           f"{prefix}_at_s": _nan() if run.outcome_at is None
                           else float(run.outcome_at),
                           f"{prefix}_reason": run.reason or ""}
    ep, eo, QD = run.pos_err[:max(n, 1)], run.ori_err[:max(n, 1)], run.QD[:n]
    out[f"{prefix}_pos_mm"] = float(np.nanmax(ep)) * 1e3 if np.isfinite(ep).any() else _nan()
    out[f"{prefix}_ori_deg"] = (math.degrees(float(np.nanmax(eo))) if np.isfinite(eo).any()
                                else _nan())
    out[f"{prefix}_peak"] = float(np.max(np.abs(QD) / qd_max)) if n else _nan()
    out[f"{prefix}_jump"] = float(np.abs(np.diff(QD, axis=0)).max()) if n >= 2 else _nan()
    out[f"{prefix}_step_us"] = (float(np.median(run.step_ns)) / 1e3 if len(run.step_ns)
                                else _nan())
    return out


def run_member(arm: Arm, fam: Family, value: float, tracked: Sequence[B.Tracked],
               seed: int) -> list[dict[str, Any]]:
    """One row of metrics per benchmark path for the member ``value`` of ``fam``."""
    solver = fam.build(arm, value)
    rows = []
    for tp in tracked:
        p = tp.path
        row: dict[str, Any] = {"arm": arm.name, "family": fam.name, "value": float(value),
                               "package_default": fam.default is not None
                               and value == fam.default,
                               "path": p.name, "kind": p.kind, "label": p.label,
                               "miss": p.miss}
        if tp.traj is not None:
            row.update(path_metrics(along_path(solver, tp.traj, tp.Q), tp, arm.qd_max))
        row.update(loop_metrics(closed_loop(solver, p.scenario.path(), p.scenario.q0),
                                arm.qd_max))
        if p.noisy:
            row.update(loop_metrics(closed_loop(solver, p.scenario.path(), p.scenario.q0,
                                                noise=B.NOISE, seed=seed), arm.qd_max,
                                    "noisy"))
        rows.append(row)
    return rows


# --- the study ------------------------------------------------------------------------------

_JOB: Any = None  # (arm, families, tracked paths, seed) of the running study


def _task(key: tuple[int, int]) -> tuple[tuple[int, int], list[dict[str, Any]]]:
    arm, fams, tracked, seed = _JOB
    f, i = key
    return key, run_member(arm, fams[f], fams[f].values[i], tracked, seed)


def _warm_up(arm: Arm, fams: Sequence[Family], tp: B.Tracked) -> None:
    """Compile (or load) every family's kernels once before the workers fork."""
    assert tp.traj is not None and tp.Q is not None
    n = 20
    short = Trajectory(*(np.ascontiguousarray(f[:n]) for f in tp.traj))
    for fam in fams:
        s = fam.build(arm, fam.values[0])
        along_path(s, short, tp.Q[:n])
        closed_loop(s, short, tp.Q[0])


def _cost(fam: Family) -> float:
    return 50.0 if fam.name == "QP" else 1.0


def study(robot: str, grid: str = "default", seed: int = B.SEED, workers: int | None = None,
          family_names: Sequence[str] | None = None, kinds: Sequence[str] | None = None,
          ) -> dict[str, Any]:
    """Run the study on one arm: ``{"arm", "grid", "seed", "paths", "rows", "families"}``.

    ``rows``: one dict per (member, path) (:func:`run_member`), in family, grid and path
    order; ``paths``: the benchmark paths with their measured misses and windows;
    ``kinds`` restricts the paths to those groups (``"shoulder"``, ..., ``"teleop"``).
    Deterministic for a seed but for the ``*_step_us`` timings.
    """
    arm = load(robot)
    fams = families(grid, family_names)
    groups = (*B.KINDS, "unreachable", "teleop")
    if kinds is not None:
        bad = [k for k in kinds if k not in groups]
        if bad:
            raise ValueError(f"unknown path group(s) {bad}; known: {', '.join(groups)}")
    tracked = [B.tracked(robot, seed, p.name) for p in B.paths(robot, seed)
               if kinds is None or p.kind in kinds]
    keys = sorted(((f, i) for f, fam in enumerate(fams) for i in range(len(fam.values))),
                  key=lambda k: -_cost(fams[k[0]]))
    first = next((t for t in tracked if t.traj is not None), None)
    if first is not None:
        _warm_up(arm, fams, first)
    global _JOB
    _JOB = (arm, fams, tracked, seed)
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(keys)))
    try:
        if n_workers == 1:
            results = dict(_task(k) for k in keys)
        else:
            ctx = mp.get_context("fork")
            with ctx.Pool(n_workers, initializer=worker_signals,
                          initargs=(os.getpid(),)) as pool:
                results = dict(pool.imap_unordered(_task, keys))
    finally:
        _JOB = None
    rows = [r for f, fam in enumerate(fams) for i in range(len(fam.values))
            for r in results[(f, i)]]
    return {"arm": robot, "grid": grid, "seed": seed, "qd_max": arm.qd_max.tolist(),
            "families": [{"name": f.name, "parameter": f.parameter, "values": list(f.values),
                          "package_default": f.default} for f in fams],
            "paths": [_path_info(t) for t in tracked], "rows": rows}


def _path_info(t: B.Tracked) -> dict[str, Any]:
    p = t.path
    return {"name": p.name, "kind": p.kind, "label": p.label, "factor": f"k{p.factor + 1}",
            "miss": p.miss, "measured_miss": p.measured_miss, "noisy": p.noisy,
            "window_s": None if t.window is None or t.traj is None
            else float(t.window.sum() * DT), "tf": p.scenario.tf}
