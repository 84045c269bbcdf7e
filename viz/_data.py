"""Input checks and the per-frame quantities the scene shows (placements, factors, tool points)."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav.params import PAPER_EPS, preset

Array = NDArray[np.float64]

#: Names of the three singular regions, in the order of the factors [k1, k2, k3].
REGIONS = ("shoulder", "elbow", "wrist")
#: Index (0-based, into the arm's six joints) of the joint whose origin carries each marker.
MARKER_JOINTS = (1, 2, 4)  # joint 2 (shoulder), joint 3 (elbow), joint 5 (wrist centre)


def check_times(t: ArrayLike) -> Array:
    """``t`` as a float array (N,), N >= 2, finite, strictly increasing (s)."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must have shape (N,) with N >= 2, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t contains NaN or infinite values")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("t must be strictly increasing")
    return t


def check_runs(runs: Mapping[str, ArrayLike], n: int, n_joints: int = 6) -> dict[str, Array]:
    """The runs as float arrays (n, n_joints) of finite joint angles (rad), keyed by non-empty
    names.
    """
    if not isinstance(runs, Mapping) or len(runs) == 0:
        raise ValueError(f"runs must be a non-empty mapping {{solver name: Q (N, {n_joints})}}")
    out: dict[str, Array] = {}
    for name, q in runs.items():
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"solver names must be non-empty strings, got {name!r}")
        q = np.asarray(q, dtype=float)
        if q.shape != (n, n_joints):
            raise ValueError(f"runs[{name!r}] must have shape ({n}, {n_joints}) like t, got "
                             f"{q.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError(f"runs[{name!r}] contains NaN or infinite joint angles")
        out[name] = q
    return out


def check_desired(desired: ArrayLike | None, n: int) -> Array | None:
    """``desired`` as a float array (n, 3) of finite positions (m), or ``None``."""
    if desired is None:
        return None
    d = np.asarray(desired, dtype=float)
    if d.shape != (n, 3):
        raise ValueError(f"desired must have shape ({n}, 3) like t, got {d.shape}")
    if not np.all(np.isfinite(d)):
        raise ValueError("desired contains NaN or infinite positions")
    return d


def default_eps(arm) -> tuple[float, ...]:
    """The region thresholds drawn when none are given: those of the arm's ``default`` damping
    preset (:func:`singav.params.preset`), the regions of ``SeparationSolver(arm)`` and of
    ``singav compare``; for an arm without a family (no factors, nothing drawn) the paper's.
    """
    if getattr(arm, "family", True) is None:
        return PAPER_EPS
    return preset("default", arm).eps


def check_eps(eps: ArrayLike, n: int = 3) -> Array:
    """The region thresholds, finite and > 0: three (m, m, 1) for an arm with a family, one
    (σ_6, units of J) for an arm without (``n``).
    """
    e = np.asarray(eps, dtype=float)
    if e.shape != (n,) or not np.all(np.isfinite(e)) or np.any(e <= 0.0):
        raise ValueError(f"eps must be {n} finite values > 0, got {eps!r}")
    return e


def check_positive(value: float, name: str) -> float:
    """``value`` as a finite float > 0."""
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return v


def node_names(names: list[str]) -> list[str]:
    """Meshcat-safe, unique node names for the solver names (``/`` would nest nodes)."""
    out: list[str] = []
    for name in names:
        base = re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_") or "solver"
        cand, k = base, 2
        while cand in out:
            cand, k = f"{base}_{k}", k + 1
        out.append(cand)
    return out


def frame_times(t: Array, fps: float) -> Array:
    """Animation sample times (s): ``t[0] + i / fps`` up to ``t[-1]``, plus ``t[-1]`` itself."""
    span = float(t[-1] - t[0])
    n = int(math.floor(span * fps + 1e-9)) + 1
    ts = t[0] + np.arange(n) / fps
    if span - (n - 1) / fps > 1e-6 / fps:
        ts = np.append(ts, t[-1])
    return ts


def resample(t: Array, values: Array, ts: Array) -> Array:
    """Linear interpolation of the rows of ``values`` (N, m), sampled at ``t``, at times ``ts``."""
    return np.column_stack([np.interp(ts, t, values[:, j]) for j in range(values.shape[1])])


@dataclass
class RunFrames:
    """What one solver's arm shows at each animation frame (F frames).

    geom: {geometry index: (F, 4, 4) placements (m) in the arm's base frame; the meshes'
        vertices already carry the URDF's scale}.
    markers: (F, 3, 3) positions (m) of the shoulder, elbow and wrist markers.
    factors: (F, 3) singular factors [k1 (m), k2 (m), k3], or ``None`` for arms without them.
    tool: (F, 3) tool-point positions (m). trace: (N, 3) tool positions at every sample of t.
    """

    geom: dict[int, Array]
    markers: Array
    factors: Array | None
    tool: Array
    trace: Array


def arm_factors(arm, q: Array) -> Array | None:
    """[k1, k2, k3] at ``q``, or ``None`` if the arm has no closed-form factors (no family)."""
    if getattr(arm, "family", True) is None:
        return None
    try:
        return np.asarray(arm.factors(q), dtype=float)
    except ValueError:
        if getattr(arm, "dh", True) is None:
            return None
        raise


def sample_factors(arm, q: Array) -> Array | None:
    """(N, 3) factors [k1 (m), k2 (m), k3] at every row of ``q`` (N, 6) (rad), or ``None`` for
    an arm without closed-form factors.
    """
    if arm_factors(arm, q[0]) is None:
        return None
    return np.array([arm.factors(qi) for qi in q], dtype=float)


def run_frames(arm, geom_model: pin.GeometryModel, q_samples: Array, q_frames: Array
               ) -> RunFrames:
    """Evaluate placements, markers, factors and tool points of one run.

    Args:
        arm: the :class:`singav.Arm`.
        geom_model: its visual geometry model.
        q_samples: (N, 6) joint angles (rad) at every sample of t (for the tool trace).
        q_frames: (F, 6) joint angles (rad) at the animation frames.
    """
    model = arm.model
    data = model.createData()
    gdata = pin.GeometryData(geom_model)
    joint_ids = list(arm.joint_ids)
    f = len(q_frames)
    geom = {i: np.empty((f, 4, 4)) for i in range(len(geom_model.geometryObjects))}
    markers = np.empty((f, 3, 3))
    tool = np.empty((f, 3))
    factors = np.empty((f, 3))
    has_factors = True
    for k, q in enumerate(q_frames):
        pin.forwardKinematics(model, data, arm.to_pinocchio(q))
        pin.updateFramePlacements(model, data)
        pin.updateGeometryPlacements(model, data, geom_model, gdata)
        for i in range(len(geom_model.geometryObjects)):  # meshes come scaled: no meshScale
            geom[i][k] = gdata.oMg[i].homogeneous
        for m, j in enumerate(MARKER_JOINTS):
            markers[k, m] = data.oMi[joint_ids[j]].translation
        tool[k] = data.oMf[arm.tool_frame_id].translation
        if has_factors:
            kf = arm_factors(arm, q)
            if kf is None:
                has_factors = False
            else:
                factors[k] = kf
    trace = np.empty((len(q_samples), 3))
    for k, q in enumerate(q_samples):
        pin.framesForwardKinematics(model, data, arm.to_pinocchio(q))
        trace[k] = data.oMf[arm.tool_frame_id].translation
    return RunFrames(geom, markers, factors if has_factors else None, tool, trace)


def active_regions(factors: Array, eps: Array) -> list[tuple[str, ...]]:
    """Per frame, the names of the regions with |k_i| <= eps_i (empty tuple: none)."""
    inside = np.abs(factors) <= eps
    return [tuple(REGIONS[i] for i in range(3) if row[i]) for row in inside]


def region_label(active: tuple[str, ...]) -> str:
    """Text of the label shown for a set of active regions."""
    if not active:
        return "no singular region"
    return " + ".join(active) + " singular region"


def marker_colour(ratio: float, warn_ratio: float) -> list[float]:
    """RGB (0..1) of a marker for ``ratio = |k_i| / eps_i``.

    Inside the region (ratio <= 1): pure red. Outside: orange just past the border, through
    yellow, to green at ``ratio >= warn_ratio``, linear in log(ratio).
    """
    if ratio <= 1.0:
        return [1.0, 0.0, 0.0]
    s = min(1.0, math.log(ratio) / math.log(warn_ratio))
    if s < 0.5:  # orange (1, 0.45, 0) -> yellow (1, 0.9, 0)
        u = s / 0.5
        return [1.0, 0.45 + 0.45 * u, 0.0]
    u = (s - 0.5) / 0.5  # yellow -> green (0.1, 0.75, 0.15)
    return [1.0 - 0.9 * u, 0.9 - 0.15 * u, 0.15 * u]
