"""Damped reciprocals (eq. 22), the damping schedule (eq. 23) and the error coefficient (eq. 25).

**Reconstructed.** The available text of the paper lost its display equations; these are the forms
singav uses (docs/derivations.md, section 2), chosen to satisfy every property the text states:

* DR (the paper's ref. [8]):  ρ_DR(k)  = k / (k² + λ²)
* EDR (this paper):           ρ_EDR(k) = (1 - exp(-k²/λ²)) / k,  ρ_EDR(0) = 0
* schedule:                   λ(k) = λ0 (1 - (k/ε)²) for |k| ≤ ε, else 0
* error coefficient:          η = 1 - k ρ, so a damped joint rate is (1 - η) × the exact one;
  η_DR = λ²/(k² + λ²) (algebraic decay), η_EDR = exp(-k²/λ²) (exponential decay).

The scalar formulas (:func:`damping`, :func:`reciprocal`, numba ``njit``) are the ones every
separation kernel inlines, with the reciprocal codes :data:`EXACT`, :data:`DR`, :data:`EDR`;
the public functions (:func:`dr`, :func:`edr`, :func:`schedule`, :func:`error_coefficient`)
are numpy ufuncs compiled from them (at their first use) that broadcast over arrays. k and λ
share a unit (m for k1, k2; 1 for k3); ρ has the inverse unit.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import numpy as np
from numba import njit, vectorize
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav._deprecation import renamed_keyword

# ----------------------------------------------------------------------------- eqs. (22)-(23)
# Reconstructed (docs/derivations.md, section 2): the available text of the paper lost the
# display equations.

#: Reciprocal codes of the compiled kernels: EXACT (1/k), DR, EDR (eq. 22). ``SeparationSolver``
#: names them "exact", "dr", "edr" (:data:`CODES`).
EXACT, DR, EDR = 0, 1, 2
#: Reciprocal name → code.
CODES = {"exact": EXACT, "dr": DR, "edr": EDR}
#: |k| below which the exact reciprocal reports a singular configuration (m for k1, k2; 1 for
#: k3): the rates would exceed 1e12 times the command and carry no correct digit.
SINGULAR_TOL = 1e-12


@njit(cache=True, inline="always")
def damping(k: float, eps: float, lam0: float) -> float:
    """Eq. (23), reconstructed: λ(k) = λ0 (1 - (k/ε)²) for |k| ≤ ε, else 0 (units of k)."""
    if abs(k) <= eps:
        r = k / eps
        return lam0 * (1.0 - r * r)
    return 0.0


@njit(cache=True, inline="always", error_model="numpy")
def reciprocal(code: int, k: float, lam: float) -> float:
    """Eq. (22), reconstructed: the reciprocal ρ that replaces 1/k.

    code EXACT: 1/k. code DR: k/(k² + λ²). code EDR: (1 - exp(-k²/λ²))/k, evaluated with
    expm1; ρ(0) = 0 for λ > 0 and ρ = 1/k exactly when λ = 0 (both DR and EDR).
    """
    if code == EXACT or lam == 0.0:
        return 1.0 / k
    if code == DR:
        return k / (k * k + lam * lam)
    if k == 0.0:
        return 0.0
    x = k / lam
    return -math.expm1(-x * x) / k


#: Accepted range of a region half-width ε_i (unit of k_i: m for k1, k2; 1 for k3).
#: singav's own bounds, chosen so that every derived number stays finite: the lower end is
#: :data:`SINGULAR_TOL` (1e-12), the |k| below which the exact reciprocal already
#: declares the configuration singular, so a narrower region damps nothing that matters; the
#: upper end 1e3 exceeds every factor of any arm (k1, k2 are at most the arm's reach, a few m;
#: |k3| ≤ 1), so a wider region changes nothing either. Within these ranges the reciprocal
#: bound of :func:`singav.reciprocals.peak_reciprocal` is at most ≈ 1e12 (finite), where
#: ε = λ0 = 1e-300 used to divide by zero and 1e308 to give NaN.
EPS_RANGE = (1e-12, 1e3)
#: Accepted range of a standard damping λ0_i > 0 (unit of k_i); λ0_i = 0 (no damping) is also
#: accepted. The same bounds and reasons as :data:`EPS_RANGE`.
LAM0_RANGE = (1e-12, 1e3)


def check_damping(eps: float, lam0: float, where: str) -> tuple[float, float]:
    """``(ε, λ0)`` as floats if ε ∈ :data:`EPS_RANGE` and λ0 = 0 or λ0 ∈ :data:`LAM0_RANGE`.

    Args:
        eps: region half-width (unit of the factor).
        lam0: standard damping (unit of the factor).
        where: names the pair in the message, e.g. ``"k2"``.

    Raises:
        ValueError: naming ``where`` and the violated range (also for non-real input).
    """
    e = _validate.real_number(eps, f"eps ({where})")
    v = _validate.real_number(lam0, f"lam0 ({where})")
    lo, hi = EPS_RANGE
    if not (math.isfinite(e) and lo <= e <= hi):
        raise ValueError(f"eps ({where}) must be finite and in [{lo:g}, {hi:g}], got {eps!r}")
    lo, hi = LAM0_RANGE
    if not (v == 0.0 or (math.isfinite(v) and lo <= v <= hi)):
        raise ValueError(f"lam0 ({where}) must be 0 or finite and in [{lo:g}, {hi:g}], "
                         f"got {lam0!r}")
    return e, v


def _dr_scalar(k: float, lam: float) -> float:
    return reciprocal(DR, k, lam)


def _edr_scalar(k: float, lam: float) -> float:
    return reciprocal(EDR, k, lam)


def _schedule_scalar(k: float, eps: float, lam0: float) -> float:
    return damping(k, eps, lam0)


@cache
def _ufunc(which: str) -> Any:
    """The ufunc compiled from the scalar formula ``which``, at its first use (or loaded from
    numba's cache): ``import singav`` compiles nothing.
    """
    if which == "schedule":
        return vectorize(["float64(float64, float64, float64)"], cache=True)(_schedule_scalar)
    return vectorize(["float64(float64, float64)"], cache=True)(
        _dr_scalar if which == "dr" else _edr_scalar)


def dr(k: ArrayLike, lam: ArrayLike) -> NDArray[np.float64]:
    """Damped reciprocal ρ_DR = k/(k² + λ²) (eq. 22, reconstructed); 1/k at λ = 0."""
    return _ufunc("dr")(np.asarray(k, dtype=float), np.asarray(lam, dtype=float))


def edr(k: ArrayLike, lam: ArrayLike) -> NDArray[np.float64]:
    """Exponential damped reciprocal ρ_EDR = (1 - exp(-k²/λ²))/k (eq. 22, reconstructed).

    Evaluated as -expm1(-k²/λ²)/k; ρ_EDR(0) = 0 for λ > 0; exactly 1/k when λ = 0.
    """
    return _ufunc("edr")(np.asarray(k, dtype=float), np.asarray(lam, dtype=float))


def schedule(k: ArrayLike, eps: ArrayLike, lam0: ArrayLike) -> NDArray[np.float64]:
    """Damping λ(k) = λ0 (1 - (k/ε)²) inside |k| ≤ ε, 0 outside (eq. 23, reconstructed)."""
    return _ufunc("schedule")(np.asarray(k, dtype=float), np.asarray(eps, dtype=float),
                              np.asarray(lam0, dtype=float))


def error_coefficient(k: ArrayLike, lam: ArrayLike, reciprocal: str = "edr", *,
                      kind: str | None = None) -> NDArray[np.float64]:
    """Error coefficient η = 1 - k ρ(k) (eq. 25) for ``reciprocal`` in {"dr", "edr"}.

    Closed forms: η_DR = λ²/(k² + λ²), η_EDR = exp(-k²/λ²) (η = 1 at k = 0, 0 at λ = 0).
    ``kind=`` is the deprecated spelling of ``reciprocal=``.
    """
    reciprocal = renamed_keyword(reciprocal, kind, "kind", "reciprocal", "error_coefficient")
    k = np.asarray(k, dtype=float)
    lam = np.asarray(lam, dtype=float)
    if reciprocal == "dr":
        return 1.0 - k * dr(k, lam)
    if reciprocal == "edr":
        return 1.0 - k * edr(k, lam)
    raise ValueError(f"reciprocal must be 'dr' or 'edr', got {reciprocal!r}")


#: max over x > 0 of (1 - exp(-x²))/x, the peak of |ρ_EDR|·λ (at x ≈ 1.1209), rounded up.
EDR_PEAK = 0.638172686339  # rounded up from 0.63817268633895...
#: max over k of |ρ_DR|·λ = 1/2 (at |k| = λ).
DR_PEAK = 0.5


def peak_reciprocal(reciprocal: str | None = None, eps: float | None = None,
                    lam0: float | None = None, *, kind: str | None = None) -> float:
    """A bound B with |ρ(k)| ≤ B for every k when λ follows the schedule (eq. 23).

    Derivation: at fixed λ, |ρ| ≤ c/λ with c = 1/2 (DR, AM-GM) or c = EDR_PEAK (EDR), and
    |ρ| ≤ 1/|k| always (since 0 ≤ 1 - η ≤ 1). With λ(k) = λ0 (1 - k²/ε²), the first bound
    grows and the second falls with |k|; they cross at the root k* of
    (λ0/ε²) k² + c k - λ0 = 0, so |ρ(k)| ≤ 1/k* for |k| ≤ ε, and |ρ| = 1/|k| < 1/ε ≤ 1/k*
    outside. Returns 1/k* (inf if λ0 = 0: no damping).

    Evaluated without cancellation or overflow as 1/k* = (c + sqrt(c² + 4r²)) / (2 r ε) with
    r = λ0/ε (the root k* = ε (sqrt(c² + 4r²) - c)/(2r) rationalised); finite (≤ ≈ 1e12) for
    every ε, λ0 > 0 in the ranges of :class:`~singav.params.DampingParams`.

    ``reciprocal`` is "dr" or "edr" (``kind=`` is its deprecated spelling).

    Raises:
        ValueError: for ``reciprocal`` not "dr"/"edr", or ε, λ0 outside
            :data:`singav.params.EPS_RANGE` / :data:`singav.params.LAM0_RANGE` (λ0 = 0 allowed).
    """
    reciprocal = renamed_keyword(reciprocal, kind, "kind", "reciprocal", "peak_reciprocal")
    if reciprocal not in ("dr", "edr"):
        raise ValueError(f"reciprocal must be 'dr' or 'edr', got {reciprocal!r}")
    if eps is None or lam0 is None:
        raise ValueError("peak_reciprocal needs eps and lam0")
    eps, lam0 = check_damping(eps, lam0, "peak_reciprocal")
    if lam0 == 0.0:
        return math.inf
    c = DR_PEAK if reciprocal == "dr" else EDR_PEAK
    r = lam0 / eps
    return (c + math.hypot(c, 2.0 * r)) / (2.0 * r) / eps
