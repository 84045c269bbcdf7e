"""How close a configuration is to a singularity, for any arm: the family's factors or σ_6.

An arm with a family has its three singular factors k1, k2, k3 (shoulder, elbow, wrist;
:meth:`singav.Arm.factors`) and the regions |k_i| ≤ ε_i of the damping preset. An arm no
family separates (baseline-only) has none: its measure is σ_6, the smallest singular value of
its 6 x n Jacobian (units of J, :mod:`singav.baselines._base`), and its one region
σ_6 ≤ :data:`SIGMA_EPS`, the width at which the DLS baseline starts to damp. The metrics,
tables and figures of a run read the measure of its arm from here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav.arms.arm import Arm

Array = NDArray[np.float64]

#: The near-singular region of an arm without a family: σ_6 ≤ 0.05 (units of J), the DLS
#: baseline's default ε (:data:`singav.baselines.dls.EPS`).
SIGMA_EPS = 0.05
#: The region names of a family's factors and of σ_6.
FACTOR_REGIONS = ("shoulder", "elbow", "wrist")
SIGMA_REGIONS = ("singular",)


def separable(arm: Arm) -> bool:
    """Whether a family serves the arm (its factors are the measures)."""
    return arm.family is not None


def region_names(arm: Arm) -> tuple[str, ...]:
    """The names of the arm's singular regions."""
    return FACTOR_REGIONS if separable(arm) else SIGMA_REGIONS


def sigma_min(arm: Arm, Q: ArrayLike) -> Array:
    """σ_6 (units of J) of the arm's Pinocchio Jacobian at each configuration of Q (N, n)."""
    J = np.array([arm.pin_jacobian(q) for q in np.asarray(Q, float)])
    return np.linalg.svd(J, compute_uv=False)[:, -1] if len(J) else np.zeros(0)


def measures(arm: Arm, Q: ArrayLike) -> Array:
    """The singular measures at each configuration of Q (N, n): the factors (N, 3) of an arm
    with a family, σ_6 (N, 1) of one without.
    """
    if separable(arm):
        return np.array([arm.factors(q) for q in np.asarray(Q, float)]).reshape(-1, 3)
    return sigma_min(arm, Q).reshape(-1, 1)


def not_applicable(arm: Arm) -> str:
    """The table cell of the separation solvers on an arm no family separates."""
    return f"n/a: no arm family separates {arm.name} ({arm.no_family_reason})"
