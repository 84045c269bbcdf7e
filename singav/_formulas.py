"""Compiled scalar formulas shared by the kinematics and the separation kernels.

Each formula lives here once; :mod:`singav.kinematics` and :mod:`singav.separation`
call these functions (numba ``njit``, also callable from Python).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")
def singular_factors(a1: float, a2: float, a3: float, d4: float,
                     q2: float, q3: float, q5: float) -> tuple[float, float, float]:
    """Singular factors of eq. (14): (k1, k2, k3) in (m, m, 1).

    k1 = a1 + a2 c2 + a3 c23 - d4 s23 (internal / shoulder; = M of eq. 11),
    k2 = a3 s3 + d4 c3 (boundary / elbow), k3 = s5 (wrist).
    det J11 = a2 k1 k2, det J22 = -k3, det J = -a2 k1 k2 k3 (docs/derivations.md, section 1).
    """
    return factors_from_trig(a1, a2, a3, d4, math.cos(q2), math.sin(q3), math.cos(q3),
                             math.sin(q2 + q3), math.cos(q2 + q3), math.sin(q5))


@njit(cache=True, inline="always")
def factors_from_trig(a1: float, a2: float, a3: float, d4: float, c2: float, s3: float,
                      c3: float, s23: float, c23: float, s5: float) -> tuple[float, float, float]:
    """Eq. (14) from precomputed sines and cosines (the one implementation of the factors)."""
    k1 = a1 + a2 * c2 + a3 * c23 - d4 * s23
    k2 = a3 * s3 + d4 * c3
    return k1, k2, s5


# ----------------------------------------------------------------------------- eqs. (22)-(23)
# Reconstructed (docs/derivations.md, section 2): the available text of the paper lost the
# display equations.
EXACT, DR, EDR = 0, 1, 2  # reciprocal kinds, as used by the compiled kernels


@njit(cache=True, inline="always")
def damping(k: float, eps: float, lam0: float) -> float:
    """Eq. (23), reconstructed: λ(k) = λ0 (1 - (k/ε)²) for |k| ≤ ε, else 0 (units of k)."""
    if abs(k) <= eps:
        r = k / eps
        return lam0 * (1.0 - r * r)
    return 0.0


@njit(cache=True, inline="always", error_model="numpy")
def reciprocal(kind: int, k: float, lam: float) -> float:
    """Eq. (22), reconstructed: the reciprocal ρ that replaces 1/k.

    kind EXACT: 1/k. kind DR: k/(k² + λ²). kind EDR: (1 - exp(-k²/λ²))/k, evaluated with
    expm1; ρ(0) = 0 for λ > 0 and ρ = 1/k exactly when λ = 0 (both DR and EDR).
    """
    if kind == EXACT or lam == 0.0:
        return 1.0 / k
    if kind == DR:
        return k / (k * k + lam * lam)
    if k == 0.0:
        return 0.0
    x = k / lam
    return -math.expm1(-x * x) / k


@njit(cache=True, inline="always", error_model="numpy")
def scheduled_reciprocal(kind: int, k: float, eps: float, lam0: float) -> float:
    """ρ(k) with the damping λ(k) of eq. (23): the reciprocal used inside the singular region."""
    if kind == EXACT:
        return 1.0 / k
    return reciprocal(kind, k, damping(k, eps, lam0))
