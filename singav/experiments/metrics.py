"""Metrics of a run along a path — the one place every comparison takes them from.

Units: joint rates rad/s, accelerations rad/s², position errors mm, orientation errors deg,
twist errors m/s and rad/s, times s, compute times µs. Every value is a finite float (a
quantity that cannot be computed is left out rather than written as NaN).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def _f(x: float) -> float:
    return float(x)


def rate_metrics(t: ArrayLike, QD: ArrayLike) -> dict[str, Any]:
    """Peak |q̇_i| (rad/s) and when (s), largest jump between consecutive samples (rad/s) and
    peak |q̈| (rad/s², finite differences) per joint, plus their maxima over the joints.

    Rows with NaN (failed samples) are ignored, and so are the differences that touch them.
    """
    t = np.asarray(t, dtype=float)
    QD = np.asarray(QD, dtype=float)
    ok = np.all(np.isfinite(QD), axis=1)
    if ok.sum() < 2:
        return {}
    a = np.where(ok[:, None], np.abs(QD), -1.0)
    ipk = np.argmax(a, axis=0)
    pair = ok[1:] & ok[:-1]
    jumps = np.abs(np.diff(QD, axis=0))[pair]
    qdd = jumps / np.diff(t)[pair][:, None]
    return {
        "peak_rate": [_f(v) for v in a[ipk, range(QD.shape[1])]],
        "peak_rate_time_s": [_f(t[i]) for i in ipk],
        "max_peak_rate": _f(a.max()),
        "max_jump": [_f(v) for v in jumps.max(axis=0)],
        "max_jump_all": _f(jumps.max()),
        "peak_acc": [_f(v) for v in qdd.max(axis=0)],
        "max_peak_acc": _f(qdd.max()),
    }


def pose_errors(R_des: ArrayLike, p_des: ArrayLike, R: ArrayLike, p: ArrayLike,
                ) -> tuple[Array, Array]:
    """Position error (m) and orientation error (rad, angle of R_des Rᵀ), each (N,)."""
    R_des, R = np.asarray(R_des, float), np.asarray(R, float)
    ep = np.linalg.norm(np.asarray(p_des, float) - np.asarray(p, float), axis=1)
    tr = np.einsum("nij,nij->n", R_des, R)  # trace(R_des Rᵀ)
    eo = np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))
    return ep, eo


def error_metrics(pos_m: ArrayLike, ori_rad: ArrayLike, mask: ArrayLike | None = None,
                  ) -> dict[str, float]:
    """Peak and RMS of position (mm) and orientation (deg) errors, optionally on a mask."""
    pos = np.asarray(pos_m, float) * 1e3
    ori = np.degrees(np.asarray(ori_rad, float))
    if mask is not None:
        m = np.asarray(mask, bool)
        pos, ori = pos[m], ori[m]
    if pos.size == 0:
        return {}
    return {
        "pos_err_peak_mm": _f(pos.max()),
        "pos_err_rms_mm": _f(rms(pos)),
        "ori_err_peak_deg": _f(ori.max()),
        "ori_err_rms_deg": _f(rms(ori)),
    }


def rms(x: ArrayLike) -> float:
    """Root mean square of the entries of ``x`` (its unit)."""
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x**2)))


def rms_norm(rows: ArrayLike) -> float:
    """Root mean square of the Euclidean norms of the rows of ``rows`` (N, k) (their unit)."""
    rows = np.asarray(rows, float)
    return float(np.sqrt(np.mean(np.sum(rows**2, axis=1))))


def least_singular_directions(J: ArrayLike) -> tuple[Array, Array]:
    """(u6, σ6): left singular vector of the smallest singular value of each J (N, 6, n)."""
    U, S, _ = np.linalg.svd(np.asarray(J, float), full_matrices=False)
    return U[:, :, -1], S[:, -1]


def twist_error_split(J: ArrayLike, QD: ArrayLike, TWIST: ArrayLike,
                      u6: ArrayLike | None = None) -> dict[str, Array]:
    """Achieved-twist error e = J q̇ - ẋ, split on the least-singular direction of J.

    ``singular``: |u6ᵀ e| with u6 the left singular vector of the smallest singular value at
    that sample; ``other``: the norm of the rest. Both in the mixed twist units (m/s, rad/s).
    Also the linear (m/s) and angular (rad/s) error norms. ``u6`` may be passed precomputed
    (:func:`least_singular_directions`).
    """
    J, QD, TWIST = np.asarray(J, float), np.asarray(QD, float), np.asarray(TWIST, float)
    e = np.einsum("nij,nj->ni", J, QD) - TWIST
    u6 = least_singular_directions(J)[0] if u6 is None else np.asarray(u6, float)
    along = np.abs(np.einsum("ni,ni->n", u6, e))
    other = np.sqrt(np.maximum(np.einsum("ni,ni->n", e, e) - along**2, 0.0))
    return {"singular": along, "other": other, "linear": np.linalg.norm(e[:, :3], axis=1),
            "angular": np.linalg.norm(e[:, 3:], axis=1)}


def region_times(t: ArrayLike, K: ArrayLike, eps: ArrayLike,
                 names: tuple[str, ...] = ("shoulder", "elbow", "wrist")) -> dict[str, float]:
    """Time (s) spent with |k_i| ≤ ε_i in each region (the shoulder, elbow and wrist regions
    of a family's factors; ``("singular",)`` for σ_6 of an arm without a family).
    """
    t = np.asarray(t, float)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    inside = np.abs(np.asarray(K, float)) <= np.asarray(eps, float)
    return {f"time_in_{n}_s": _f(inside[:, i].sum() * dt) for i, n in enumerate(names)}


def timing_metrics(step_ns: ArrayLike) -> dict[str, float]:
    """Median and 95th percentile of per-step compute time (µs)."""
    us = np.asarray(step_ns, float) / 1e3
    if us.size == 0:
        return {}
    return {"step_us_median": _f(np.median(us)), "step_us_p95": _f(np.percentile(us, 95))}


def finite_tree(x: Any) -> bool:
    """Whether every number in a nested dict/list is finite (what summary.json requires)."""
    if isinstance(x, dict):
        return all(finite_tree(v) for v in x.values())
    if isinstance(x, (list, tuple)):
        return all(finite_tree(v) for v in x)
    if isinstance(x, (int, np.integer)):  # integers (of any size) are finite
        return True
    if isinstance(x, (float, np.floating)):
        return bool(np.isfinite(x))
    return True


def plant_metrics(plant: Any, qd_ref: ArrayLike, dt: float) -> dict[str, Any]:
    """Metrics of a dynamic-plant record (:class:`singav.experiments.plant.PlantRecord`) with
    the velocity references ``qd_ref`` (rad/s, the run's ``QD``) of its rows, every ``dt`` (s):
    peak and RMS torque per joint (N m) and the largest peak over the limit (τ/τ_max); time
    (s) with some torque saturated, with the acceleration command clipped, with some joint at
    a position limit; the joints at a limit and when; end stops (substeps a joint passed its
    limit); peak |q̈| (rad/s²) per joint and overall; the actual peak rate and the velocity
    tracking error |q̇_ref - q̇| (rad/s, norm over the joints) peak and RMS.
    """
    tau = np.asarray(plant.tau, float)
    n = len(tau)
    if n == 0:
        return {}
    peak = np.abs(tau).max(axis=0)
    tau_max = np.asarray(plant.tau_max, float)
    ratio = np.where(np.isfinite(tau_max), peak / tau_max, 0.0)
    qdd = np.asarray(plant.qdd_peak, float).max(axis=0)
    err = np.linalg.norm(np.asarray(qd_ref, float)[:n] - np.asarray(plant.QD, float), axis=1)
    return {
        "tau_peak_Nm": [_f(x) for x in peak],
        "tau_rms_Nm": [_f(x) for x in np.sqrt(np.mean(tau ** 2, axis=0))],
        "tau_peak_ratio": _f(ratio.max()),
        "tau_peak_ratio_joint": int(np.argmax(ratio)) + 1,
        "tau_max_Nm": [_f(x) if np.isfinite(x) else "inf" for x in tau_max],
        "torque_saturated_s": _f(np.any(plant.saturated, axis=1).sum() * dt),
        "torque_saturated_joints": [int(j) + 1 for j in np.flatnonzero(plant.saturated.any(0))],
        "accel_limited_s": _f(np.any(plant.accel_limited, axis=1).sum() * dt),
        "position_limit_s": _f(np.any(plant.at_limit, axis=1).sum() * dt),
        "position_limits": plant.describe_limits() or "none",
        "end_stops": int(plant.end_stops),
        "qdd_peak_rad_s2": [_f(x) for x in qdd],
        "max_qdd_peak": _f(qdd.max()),
        "qdd_max_rad_s2": [_f(x) for x in plant.qdd_max],
        "actual_peak_rate": _f(np.abs(plant.QD).max()),
        "rate_err_peak_rad_s": _f(err.max()),
        "rate_err_rms_rad_s": rms(err),
        "integration_step_s": _f(plant.h),
        "inertias": plant.source,
    }
