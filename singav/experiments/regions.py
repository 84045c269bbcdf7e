"""Each method's own damping region along a path, and the share of the path inside it.

A threshold that covers the whole path measures the threshold, not the method: the summary
and the comparison table give, per solver, the share of the reference path's samples inside
the solver's *own* region — the separation solvers' factor regions |k_i| ≤ ε_i (DR, EDR; the
exact inverse has none), DLS and selective damping σ6 < ε, J-PARSE its singular branch
σ6 ≤ γ σ1, MoveIt Servo κ = σ1/σ6 > κ_low (the baselines' ``damping_region``); SDLS (it
clamps every step), the QP and the direct inverse have no such region.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav.params import DampingParams

Array = NDArray[np.float64]

#: κ reported where σ6 = 0 (an exactly singular sample; the summary holds finite numbers).
KAPPA_CAP = 1e16


class Region(NamedTuple):
    """A solver's own region: in words, and the share (0-1) of the path's samples inside."""

    region: str
    share: float


def singular_values(J: ArrayLike) -> Array:
    """Singular values (N, 6) of the Jacobians J (N, 6, n), descending (units of J)."""
    return np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)


def condition_numbers(S: ArrayLike) -> Array:
    """κ = σ1/σ6 (N,) from singular values (N, 6), :data:`KAPPA_CAP` where σ6 = 0."""
    S = np.asarray(S, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = S[:, 0] / S[:, -1]
    return np.where(np.isfinite(k), np.minimum(k, KAPPA_CAP), KAPPA_CAP)


def own_region(solver: Any, K: ArrayLike, S: ArrayLike) -> Region | None:
    """The solver's own region on the path (module docstring) from the factors K (N, 3) and
    the singular values S (N, 6) of its samples; ``None`` for a solver without one.
    """
    params = getattr(solver, "params", None)
    if isinstance(params, DampingParams):  # a separation solver
        if getattr(solver, "reciprocal", "exact") == "exact":
            return None
        inside = (np.abs(np.asarray(K, dtype=float)) <= np.asarray(params.eps)).any(axis=1)
        return Region("|k_i| ≤ ε_i (any factor)", float(inside.mean()))
    mask = solver.damping_region(S) if hasattr(solver, "damping_region") else None
    if mask is None:
        return None
    return Region(str(type(solver).REGION), float(np.mean(mask)))


def path_measures(t: ArrayLike, S: ArrayLike) -> dict[str, float]:
    """σ6 and κ along the path for the summary's events: their extremes, when, and at t0."""
    t = np.asarray(t, dtype=float)
    S = np.asarray(S, dtype=float)
    kappa = condition_numbers(S)
    i, j = int(np.argmin(S[:, -1])), int(np.argmax(kappa))
    return {"sigma6_min": float(S[i, -1]), "sigma6_min_s": float(t[i]),
            "sigma6_max": float(S[:, -1].max()), "sigma6_q0": float(S[0, -1]),
            "kappa_min": float(kappa.min()), "kappa_max": float(kappa[j]),
            "kappa_max_s": float(t[j]), "kappa_q0": float(kappa[0])}
