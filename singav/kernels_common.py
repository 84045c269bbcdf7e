"""The batch loop and the row helpers shared by every compiled separation kernel.

Each arm family writes the separated inverse of its pattern as a *row function*
``core(t, s6, c6, twist, c, diag) -> (status, rates)`` (numba ``njit``; a single call calls
it, the batch loops run its fully inlined twin, :func:`singav.jit.inlined`), with
t = (s1, c1, ..., s5, c5) the sines and cosines of the first five joint angles, (s6, c6) those of
the sixth, ``c`` the family's constant array and ``diag`` (6,) receiving [k1, k2, k3, λ1, λ2,
λ3]. This module holds what every family shares around that row:

* :func:`batch_rows` — the batch loop of every kernel (64 rows per block, their sines and cosines
  first, :func:`block_sincos`);
* the row helpers: :func:`row6` (a row as a tuple), :func:`put6`, :func:`finite6`,
  :func:`within6` (the input test), :func:`cross3`, :func:`trig5`, :func:`block5`;
* :func:`row_reciprocal` — the reciprocal ρ of eqs. (22)-(23) that replaces 1/k in a row
  (:func:`damped_reciprocal`), with k and λ written into the diagnostics.

Status codes of every kernel: 0 ok, 1 input that is not finite or beyond the accepted magnitude
(|q_i| ≤ :data:`singav._validate.ANGLE_MAX`, |twist_i| ≤ :data:`singav._validate.TWIST_MAX`),
2 non-finite output (the exact reciprocal at |k| < :data:`singav.reciprocals.SINGULAR_TOL`, or
an overflow), 3 (single calls) an argument that is not a vector of 6 entries.

Speed (``singav bench``): the loops pass each row as a tuple (:func:`row6`, no array view per
row), and take the rows' sines and cosines from :func:`block_sincos`, computed for
:data:`BLOCK` rows at a time in one vectorised loop. The batch and the single call give the same
rates bit for bit (``tests/test_trig.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from singav._trig import sincos, sincos_inline
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.reciprocals import EXACT, SINGULAR_TOL, damping, reciprocal

#: Six NaN rates (the row of an input that fails :func:`within6`).
NAN6 = (math.nan, math.nan, math.nan, math.nan, math.nan, math.nan)

#: Rows per block of the batch kernels: their sines and cosines are computed first, for the
#: whole block, in one loop the compiler vectorises (about 5 ns per pair instead of 11 ns
#: within the row's own arithmetic, ``singav bench``); 64 rows x 6 angles fit in the L1 cache.
BLOCK = 64


@njit(cache=True, inline="always")
def finite6(x) -> bool:
    """Whether the six entries of ``x`` are finite."""
    return (math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2])
            and math.isfinite(x[3]) and math.isfinite(x[4]) and math.isfinite(x[5]))


@njit(cache=True, inline="always")
def within6(x, bound) -> bool:
    """Every |x_i| ≤ bound (False for NaN): finiteness and magnitude in one test."""
    return (abs(x[0]) <= bound and abs(x[1]) <= bound and abs(x[2]) <= bound
            and abs(x[3]) <= bound and abs(x[4]) <= bound and abs(x[5]) <= bound)


@njit(cache=True, inline="always")
def row6(A, i):
    """Row i of an (N, 6) array as a tuple: the batch loops pass rows in registers, which is
    about 1.5x faster per row than an array view (a view is a struct built on every row).
    """
    return A[i, 0], A[i, 1], A[i, 2], A[i, 3], A[i, 4], A[i, 5]


@njit(cache=True, inline="always")
def put6(out, r):
    """Write the six entries of the tuple ``r`` into ``out``."""
    out[0], out[1], out[2], out[3], out[4], out[5] = r[0], r[1], r[2], r[3], r[4], r[5]


@njit(cache=True)
def cross3(a0, a1, a2, b0, b1, b2):
    """The cross product a × b of two 3-vectors given by their components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, error_model="numpy")
def damped_reciprocal(code, k, eps, lam0):
    """(ρ, λ): the reciprocal ρ that replaces 1/k (eqs. 22-23, reconstructed) and the damping
    λ(k) it used (0 for the exact reciprocal), for ``code`` EXACT/DR/EDR
    (:mod:`singav.reciprocals`) and (eps, lam0) the region half-width and standard damping of
    k (unit of k). The exact reciprocal at |k| < :data:`~singav.reciprocals.SINGULAR_TOL`
    returns inf, which the row reports as status 2.
    """
    lam = 0.0 if code == EXACT else damping(k, eps, lam0)
    if code == EXACT and abs(k) < SINGULAR_TOL:
        return math.inf, lam  # numerically singular: reported as status 2
    return reciprocal(code, k, lam), lam


@njit(cache=True, inline="always")
def row_reciprocal(code, k, eps, lam0, diag, i):
    """The reciprocal ρ that replaces 1/k_i in a row (:func:`damped_reciprocal`), with k written
    into ``diag[i]`` and the damping λ(k) into ``diag[3 + i]``.

    A small wrapper the compiler inlines, so that :func:`damped_reciprocal` is compiled once for
    every row index ``i`` (a constant at each call site).
    """
    rho, lam = damped_reciprocal(code, k, eps, lam0)
    diag[i] = k
    diag[3 + i] = lam
    return rho


@njit(cache=True, inline="always")
def trig5(q):
    """(s1, c1, ..., s5, c5) of the first five angles (single calls; the batch loops take them
    from :func:`block_sincos`).
    """
    s1, c1 = sincos(q[0])
    s2, c2 = sincos(q[1])
    s3, c3 = sincos(q[2])
    s4, c4 = sincos(q[3])
    s5, c5 = sincos(q[4])
    return s1, c1, s2, c2, s3, c3, s4, c4, s5, c5


@njit(cache=True, inline="always")
def block5(S, C, j):
    """The trig tuple of :func:`trig5` for row j of a block (:func:`block_sincos`)."""
    return (S[j], C[j], S[BLOCK + j], C[BLOCK + j], S[2 * BLOCK + j], C[2 * BLOCK + j],
            S[3 * BLOCK + j], C[3 * BLOCK + j], S[4 * BLOCK + j], C[4 * BLOCK + j])


@njit(cache=True, inline="always")
def block_sincos(Q, i0, m, nang, c, so, X, S, C):
    """Sines and cosines of the angles of rows i0 .. i0+m-1 of Q (N, 6) into S, C.

    Angle k of row i0+j goes to entry k·BLOCK + j (k < nang). With so ≥ 0 the angle is
    θ = c[so + k] q + c[so + 6 + k] (joint signs, then offsets, as a family's constant array
    stores them); with so < 0 it is q itself. X, S, C: scratch of nang·BLOCK entries.
    """
    for k in range(nang):
        if so >= 0:
            g, o = c[so + k], c[so + 6 + k]
            for j in range(m):
                X[k * BLOCK + j] = g * Q[i0 + j, k] + o
        else:
            for j in range(m):
                X[k * BLOCK + j] = Q[i0 + j, k]
    for j in range(nang * BLOCK):
        S[j], C[j] = sincos_inline(X[j])


@njit(cache=True, inline="always", error_model="numpy")
def batch_rows(Q, TWIST, c, OUT, DIAG, core, nang, so):
    """The batch loop of every separation kernel; returns the first failing row's status (or 0).

    Q, TWIST, OUT (N, 6); DIAG (N, 6) receives the diagnostics per row, or (1, 6) as scratch
    when they are not wanted. Per block of :data:`BLOCK` rows the sines and cosines of the first
    ``nang`` angles (θ = c[so + k] q + c[so + 6 + k] with so ≥ 0, else q) come from
    :func:`block_sincos`; then each row with |q_i| ≤ ANGLE_MAX and |twist_i| ≤ TWIST_MAX gets
    ``core(t, s6, c6, twist, c, diag) -> (status, rates)`` with t = (s1, c1, ..., s5, c5) and
    (s6, c6) of angle 6 (stale unless nang = 6), the others status 1 and NaN rates. ``core`` is
    a compiled function passed as an argument (numba compiles one loop per core).
    """
    status = 0
    n = Q.shape[0]
    full = DIAG.shape[0] == n
    X, S, C = np.zeros(6 * BLOCK), np.empty(6 * BLOCK), np.empty(6 * BLOCK)
    k6 = 5 * BLOCK
    for i0 in range(0, n, BLOCK):
        m = min(BLOCK, n - i0)
        block_sincos(Q, i0, m, nang, c, so, X, S, C)
        for j in range(m):
            i = i0 + j
            q, tw = row6(Q, i), row6(TWIST, i)
            if within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX):
                s, r = core(block5(S, C, j), S[k6 + j], C[k6 + j], tw, c,
                            DIAG[i] if full else DIAG[0])
            else:
                s, r = 1, NAN6
            put6(OUT[i], r)
            if s != 0 and status == 0:
                status = s
    return status
