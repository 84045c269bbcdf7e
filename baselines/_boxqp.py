"""Exact solution of a small strictly convex QP with box constraints (the QP's fallback).

``min_x ½ xᵀ H x + gᵀ x`` subject to ``lo ≤ x ≤ hi`` with ``H`` symmetric positive definite:
the problem of :class:`baselines.CasadiQP` (simple velocity bounds, and position bounds that
are bounds on the same variables since ``A = I``). Solved by the primal active-set method
(Nocedal & Wright, *Numerical Optimization*, 2nd ed., 2006, Algorithm 16.3) specialised to
bounds: fix the variables of a working set at their bounds, take the Newton step of the
others, stop at the first bound met, and release the bound whose multiplier has the wrong sign.
For positive definite ``H`` it terminates in finitely many steps; every iterate is feasible
(bounds are met exactly, never by a tolerance), so the result satisfies ``lo ≤ x ≤ hi``
bit-exactly. Not the paper's: part of singav's QP baseline.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate

Array = NDArray[np.float64]

#: Relative size (to the problem's scale) below which a Newton step or a multiplier counts as 0.
REL_TOL = 1e-12


class BoxQPResult(NamedTuple):
    """Result of :func:`box_qp`.

    Attributes:
        x: the minimiser (units of the variables, rad/s for the QP baseline), ``lo ≤ x ≤ hi``.
        iterations: active-set iterations used.
        converged: whether the KKT conditions hold to ``kkt ≤ REL_TOL · scale``.
        kkt: largest projected-gradient residual ``|x - clip(x - (Hx + g), lo, hi)|``
            (units of the variables when H is dimensionless).
    """

    x: Array
    iterations: int
    converged: bool
    kkt: float


def _kkt(H: Array, g: Array, lo: Array, hi: Array, x: Array) -> float:
    grad = H @ x + g
    return float(np.max(np.abs(x - np.clip(x - grad, lo, hi))))


def box_qp(H: ArrayLike, g: ArrayLike, lo: ArrayLike, hi: ArrayLike,
           x0: ArrayLike | None = None, max_iter: int = 100) -> BoxQPResult:
    """Minimise ``½ xᵀ H x + gᵀ x`` over the box ``lo ≤ x ≤ hi`` (primal active set).

    Args:
        H: (n, n) symmetric positive definite Hessian.
        g: (n,) linear term.
        lo: (n,) lower bounds, ``lo ≤ hi`` (entries may be -inf; ``lo_i = hi_i`` fixes x_i).
        hi: (n,) upper bounds (entries may be +inf).
        x0: starting point (clipped into the box); default the box point nearest 0.
        max_iter: iteration cap (each adds or releases one bound).

    Returns:
        :class:`BoxQPResult`; ``converged`` is False if the cap was reached or the KKT check
        fails (e.g. a singular H).

    Raises:
        ValueError: for malformed, non-finite H or g, NaN bounds, or ``lo > hi`` (empty box).
    """
    g = _validate.real_array(g, "g", "(n,)")
    n = g.shape[0] if g.ndim == 1 else -1
    g = _validate.vector(g, n, "g")
    H = _validate.matrix(H, (n, n), "H")
    lo = _validate.real_array(lo, "lo", f"({n},)")
    hi = _validate.real_array(hi, "hi", f"({n},)")
    if lo.shape != (n,) or hi.shape != (n,) or np.isnan(lo).any() or np.isnan(hi).any():
        raise ValueError(f"lo and hi must be ({n},) arrays without NaN")
    if np.any(lo > hi):
        j = int(np.flatnonzero(lo > hi)[0])
        raise ValueError(f"empty box: lo[{j}] = {lo[j]!r} > hi[{j}] = {hi[j]!r}")
    x = np.clip(np.zeros(n) if x0 is None else np.asarray(x0, dtype=np.float64), lo, hi)
    x = np.where(np.isfinite(x), x, np.clip(0.0, lo, hi))
    fixed = lo == hi  # equality: never released
    at_lo, at_hi = (x <= lo) | fixed, (x >= hi) & ~fixed
    scale = max(float(np.max(np.abs(g))), float(np.max(np.abs(H))) * float(np.max(np.abs(x))),
                np.finfo(float).tiny)
    stationary = False
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - it is reported
        W = at_lo | at_hi
        if not stationary:
            free = ~W
            grad = H @ x + g
            p = np.zeros(n)
            if free.any():
                Hf = H[np.ix_(free, free)]
                try:
                    p[free] = np.linalg.solve(Hf, -grad[free])
                except np.linalg.LinAlgError:  # singular H: least squares, then KKT decides
                    p[free] = np.linalg.lstsq(Hf, -grad[free], rcond=None)[0]
            if float(np.max(np.abs(p))) <= REL_TOL * max(1.0, float(np.max(np.abs(x)))):
                stationary = True
            else:
                # longest step in [0, 1] that keeps the free variables within their bounds
                with np.errstate(divide="ignore", invalid="ignore"):
                    steps = np.where(p > 0, (hi - x) / p, np.where(p < 0, (lo - x) / p, np.inf))
                steps[W] = np.inf
                j = int(np.argmin(steps))
                alpha = min(1.0, float(steps[j]))
                x = np.clip(x + alpha * p, lo, hi)
                if alpha < 1.0:  # blocked: the bound met joins the working set, exactly
                    if p[j] > 0:
                        x[j], at_hi[j] = hi[j], True
                    else:
                        x[j], at_lo[j] = lo[j], True
                else:
                    stationary = True  # the minimiser with the working set fixed
            continue
        # stationary on the working set: multipliers of the fixed bounds
        grad = H @ x + g
        mu = np.where(at_lo, grad, np.where(at_hi, -grad, np.inf))
        mu[fixed] = np.inf
        j = int(np.argmin(mu))
        if not mu[j] < -REL_TOL * scale:
            break  # KKT: every multiplier ≥ 0
        at_lo[j] = at_hi[j] = False  # release the most violated bound
        stationary = False
    kkt = _kkt(H, g, lo, hi, x)
    converged = stationary and bool(np.all(np.isfinite(x))) and kkt <= 1e3 * REL_TOL * scale
    return BoxQPResult(x, it, converged, kkt)
