"""The true arm through the nominal separation (singav's own; docs/derivations.md, section 8).

A URDF arm within its family's tolerance but off the exact pattern (π/2 rounded, a
calibrated table) is served as it is, not as its nominal arm. Each family writes six row
functionals in the order of its separated inverse (the rows of the nominal arm's triangular
Jacobian: three *singular* rows, whose pivots are the factors, and three *regular* ones) from
the **true** geometry at q, normalised so that each pivot is a factor in its unit (m, m, 1) or
1. With W(q) those rows applied to twists at a reference point p_ref,

    M = W J_true,   r = W twist,

and M is the nominal arm's lower-triangular matrix plus entries of the size of the deviation.
Both families order their rows so that the singular ones are rows 0, 1, 3 and the regular
ones rows 2, 4, 5 (the unknowns in the same order, joint ``perm[k]`` being unknown k). The
joint rates solve M q̇ = r (:func:`corrected_rates`, compiled):

1. the regular rows are eliminated exactly (the 3x3 block M_RR has a unit diagonal up to the
   deviation and couplings of at most 1 below it, so no pivoting is needed):
   K = M_SS - M_SR M_RR⁻¹ M_RS, r' = r_S - M_SR M_RR⁻¹ r_R;
2. the 3x3 K (lower triangular on the nominal arm) is eliminated in the reverse of the
   separation's order, last factor first (a UL factorisation): each pivot u_i, in the unit of
   its factor, is a *true factor*; its reciprocal is the paper's (eqs. 22-23, reconstructed)
   ρ(u_i, λ(u_i)), exactly 1/u_i outside its region;
3. with no region active (always in exact mode) the same UL elimination with the exact
   reciprocals gives the exact solution while every pivot is at least :data:`UL_SAFE` (its
   multipliers, deviation-sized entries over the pivots, stay below 1); below, K is solved by
   LU with partial pivoting, backward stable, and a pivot below
   :data:`~singav.reciprocals.SINGULAR_TOL` means a singular true Jacobian (status 2);
4. the regular rates follow: q̇_R = M_RR⁻¹ (r_R - M_RS q̇_S).

Properties (tests in ``tests/arms/test_true_arms.py``): exact = ``np.linalg.solve(J_true,
twist)`` to rounding; outside the regions the damped modes take the exact path (bit for bit);
every pivot inside its region is damped, so |ρ_i| ≤ B_i (``peak_reciprocal``) and the rates
stay bounded on and near the true singular surfaces (:func:`ul_rate_bound`); the regular rows
hold exactly, so the twist error W (J q̇ - twist) lies in the singular rows: along the damped
factors' directions, and, through couplings of K of the size of the deviation, the other
singular directions ("to the model tolerance"). On an exact arm the pivots are the nominal
factors and the rates those of the nominal separated inverse ("direction" variant).

Diagnostics: damped modes report [u1, u2, u3, λ1, λ2, λ3]; exact mode the diagonal of K,
κ_i, the nominal factors measured on the true arm (what ``arm.factors(q)`` returns); κ_i and
u_i agree outside the other regions up to the deviation-sized couplings.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from singav._trig import sincos
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.arms.chain import CHAIN, move, turn_sc
from singav.kernels_common import BLOCK, block_sincos, cross3, finite6, row6, within6
from singav.reciprocals import EXACT, SINGULAR_TOL, damping, reciprocal

Array = NDArray[np.float64]

#: Entries of a call's work vector: Z (18), P (18), p_e (3), p_ref (3), M (36), r (6).
GEOM, MAT, RHS, WORK = 0, 42, 78, 84
#: Offsets of p_e and p_ref in the work vector.
PE, PREF = 36, 39


# ----------------------------------------------------------------------------- geometry
@njit(cache=True, inline="always")
def _joint(c, k, s, co, g, x):
    """Joint k of the chain: its origin and axis into g; x = (R row-major, p) before it, after
    it on return.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = x
    px, py, pz = move(c, k * CHAIN.stride + CHAIN.trans, r00, r01, r02, r10, r11, r12, r20,
                      r21, r22, px, py, pz)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = turn_sc(c, k * CHAIN.stride, s, co, r00,
                                                          r01, r02, r10, r11, r12, r20, r21,
                                                          r22)
    g[3 * k], g[3 * k + 1], g[3 * k + 2] = r02, r12, r22
    g[18 + 3 * k], g[19 + 3 * k], g[20 + 3 * k] = px, py, pz
    return r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz


@njit(cache=True, inline="always")
def true_geometry(t, c, g):
    """Joint axes (g[0:18], row k = z_k), joint origins (g[18:36]) and the tool point
    (g[36:39]) of the chain array c (:mod:`singav.arms.chain`) in the base frame (m), from
    t = (s1, c1, ..., s6, c6): the arithmetic of :func:`singav.arms.chain.chain_geometry`.
    """
    x = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    x = _joint(c, 0, t[0], t[1], g, x)
    x = _joint(c, 1, t[2], t[3], g, x)
    x = _joint(c, 2, t[4], t[5], g, x)
    x = _joint(c, 3, t[6], t[7], g, x)
    x = _joint(c, 4, t[8], t[9], g, x)
    r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = _joint(c, 5, t[10], t[11], g, x)
    g[PE], g[PE + 1], g[PE + 2] = move(c, CHAIN.tool + CHAIN.trans, r00, r01, r02, r10, r11,
                                       r12, r20, r21, r22, px, py, pz)


@njit(cache=True, inline="always")
def twist_at(tw, g):
    """The twist (v_ref, w) at p_ref = g[39:42]: v_ref = v + w × (p_ref - p_e)."""
    wx, wy, wz = tw[3], tw[4], tw[5]
    cx, cy, cz = cross3(wx, wy, wz, g[PREF] - g[PE], g[PREF + 1] - g[PE + 1],
                        g[PREF + 2] - g[PE + 2])
    return tw[0] + cx, tw[1] + cy, tw[2] + cz, wx, wy, wz


@njit(cache=True, inline="always")
def lever(g, j):
    """z_j × (p_ref - p_j): the linear velocity at p_ref of joint j's unit rate."""
    return cross3(g[3 * j], g[3 * j + 1], g[3 * j + 2], g[PREF] - g[18 + 3 * j],
                  g[PREF + 1] - g[19 + 3 * j], g[PREF + 2] - g[20 + 3 * j])


# ----------------------------------------------------------------------------- elimination
@njit(cache=True, inline="always", error_model="numpy")
def _lu3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """LU without pivoting of the regular block (unit diagonal up to the deviation): the
    factors, with the pivots' reciprocals, and the pivots.
    """
    i00 = 1.0 / a00
    l10, l20 = a10 * i00, a20 * i00
    u11, u12 = a11 - l10 * a01, a12 - l10 * a02
    i11 = 1.0 / u11
    l21 = (a21 - l20 * a01) * i11
    u22 = a22 - l20 * a02 - l21 * u12
    return (i00, a01, a02, l10, l20, i11, u12, l21, 1.0 / u22), (a00, u11, u22)


@njit(cache=True, inline="always", error_model="numpy")
def _solve3(f, b0, b1, b2):
    """The solution of A x = b from the factors of :func:`_lu3`."""
    i00, a01, a02, l10, l20, i11, u12, l21, i22 = f
    y1 = b1 - l10 * b0
    x2 = (b2 - l20 * b0 - l21 * y1) * i22
    x1 = (y1 - u12 * x2) * i11
    return (b0 - a01 * x1 - a02 * x2) * i00, x1, x2


@njit(cache=True, inline="always", error_model="numpy")
def _lupp_solve3(k, b):
    """X = K⁻¹ b by LU with partial pivoting (K a 9-tuple row-major, b a 3-tuple), and the
    smallest pivot.
    """
    r0, r1, r2 = (k[0], k[1], k[2], b[0]), (k[3], k[4], k[5], b[1]), (k[6], k[7], k[8], b[2])
    if abs(r1[0]) > abs(r0[0]) and abs(r1[0]) >= abs(r2[0]):
        r0, r1 = r1, r0
    elif abs(r2[0]) > abs(r0[0]):
        r0, r2 = r2, r0
    p0 = r0[0]
    if p0 == 0.0:
        return (math.nan, math.nan, math.nan), 0.0
    f1, f2 = r1[0] / p0, r2[0] / p0
    r1 = (0.0, r1[1] - f1 * r0[1], r1[2] - f1 * r0[2], r1[3] - f1 * r0[3])
    r2 = (0.0, r2[1] - f2 * r0[1], r2[2] - f2 * r0[2], r2[3] - f2 * r0[3])
    if abs(r2[1]) > abs(r1[1]):
        r1, r2 = r2, r1
    p1 = r1[1]
    if p1 == 0.0:
        return (math.nan, math.nan, math.nan), 0.0
    f = r2[1] / p1
    p2 = r2[2] - f * r1[2]
    x2 = (r2[3] - f * r1[3]) / p2
    x1 = (r1[3] - r1[2] * x2) / p1
    x0 = (r0[3] - r0[1] * x1 - r0[2] * x2) / p0
    return (x0, x1, x2), min(abs(p0), abs(p1), abs(p2))


@njit(cache=True, inline="always", error_model="numpy")
def _ul(k, b, code, p, fac):
    """Step 2: the UL elimination of K (9-tuple) and r' (3-tuple), last factor first, with
    each pivot's reciprocal (the exact 1/u_i in exact mode, ρ(u_i, λ(u_i)) otherwise).

    Returns (pivots u, dampings λ, whether a region is active, the singular rates x_S).
    """
    k00, k01, k02, k10, k11, k12, k20, k21, k22 = k
    b0, b1, b2 = b
    f0, f1, f2 = fac
    exact = code == EXACT
    lam2 = 0.0 if exact else damping(k22, p[2 * f2], p[2 * f2 + 1])
    rho2 = reciprocal(code, k22, lam2)
    g0, g1 = k02 * rho2, k12 * rho2  # eliminate column 2 from rows 0, 1
    k00, k01, b0 = k00 - g0 * k20, k01 - g0 * k21, b0 - g0 * b2
    k10, k11, b1 = k10 - g1 * k20, k11 - g1 * k21, b1 - g1 * b2
    lam1 = 0.0 if exact else damping(k11, p[2 * f1], p[2 * f1 + 1])
    rho1 = reciprocal(code, k11, lam1)
    g0 = k01 * rho1  # eliminate column 1 from row 0
    k00, b0 = k00 - g0 * k10, b0 - g0 * b1
    lam0 = 0.0 if exact else damping(k00, p[2 * f0], p[2 * f0 + 1])
    rho0 = reciprocal(code, k00, lam0)
    x0 = rho0 * b0
    x1 = rho1 * (b1 - k10 * x0)
    x2 = rho2 * (b2 - k20 * x0 - k21 * x1)
    return ((k00, k11, k22), (lam0, lam1, lam2), (lam0 > 0.0 or lam1 > 0.0 or lam2 > 0.0),
            (x0, x1, x2))


#: Pivots (unit of the factor) from which the UL elimination serves the exact solution too:
#: its multipliers, K_ij/u_j with K_ij of the size of the deviation, stay below 1 (stable);
#: below, LU with partial pivoting.
UL_SAFE = 0.01


@njit(cache=True, error_model="numpy")
def corrected_rates(M, r, code, p, diag, out, fac, perm):
    """Joint rates (out, joint order) of the normalised true system M q̇ = r (M flat 6x6
    row-major, module docstring: singular rows 0, 1, 3, regular rows 2, 4, 5), ``fac[i]`` the
    factor of singular row i, unknown k the rate of joint perm[k]; p the damping
    [ε1, λ0_1, ...], code the reciprocal; diag receives the diagnostics. Returns the status:
    0 ok, 2 non-finite rates or a singular true Jacobian (exact path).
    """
    f, piv = _lu3(M[14], M[16], M[17], M[26], M[28], M[29], M[32], M[34], M[35])
    umin = min(abs(piv[0]), abs(piv[1]), abs(piv[2]))
    # Y_b = M_RR⁻¹ M_R,s_b for the singular columns s_b = 0, 1, 3; y = M_RR⁻¹ r_R
    y00, y01, y02 = _solve3(f, M[12], M[24], M[30])
    y10, y11, y12 = _solve3(f, M[13], M[25], M[31])
    y20, y21, y22 = _solve3(f, M[15], M[27], M[33])
    z0, z1, z2 = _solve3(f, r[2], r[4], r[5])
    # K = M_SS - M_SR Y, r' = r_S - M_SR y (singular rows 0, 1, 3; regular columns 2, 4, 5)
    a0, a1, a2 = M[2], M[4], M[5]
    b0, b1, b2 = M[8], M[10], M[11]
    c0, c1, c2 = M[20], M[22], M[23]
    k = (M[0] - a0 * y00 - a1 * y01 - a2 * y02, M[1] - a0 * y10 - a1 * y11 - a2 * y12,
         M[3] - a0 * y20 - a1 * y21 - a2 * y22,
         M[6] - b0 * y00 - b1 * y01 - b2 * y02, M[7] - b0 * y10 - b1 * y11 - b2 * y12,
         M[9] - b0 * y20 - b1 * y21 - b2 * y22,
         M[18] - c0 * y00 - c1 * y01 - c2 * y02, M[19] - c0 * y10 - c1 * y11 - c2 * y12,
         M[21] - c0 * y20 - c1 * y21 - c2 * y22)
    rs = (r[0] - a0 * z0 - a1 * z1 - a2 * z2, r[1] - b0 * z0 - b1 * z1 - b2 * z2,
          r[3] - c0 * z0 - c1 * z1 - c2 * z2)
    u, lam, active, xs = _ul(k, rs, code, p, fac)
    if code == EXACT:  # the nominal factors measured on the true arm
        diag[fac[0]], diag[fac[1]], diag[fac[2]] = k[0], k[4], k[8]
        diag[3], diag[4], diag[5] = 0.0, 0.0, 0.0
    else:
        diag[fac[0]], diag[fac[1]], diag[fac[2]] = u
        diag[3 + fac[0]], diag[3 + fac[1]], diag[3 + fac[2]] = lam
    if not active and not min(abs(u[0]), abs(u[1]), abs(u[2])) >= UL_SAFE:
        xs, pmin = _lupp_solve3(k, rs)  # near a singular surface: partial pivoting
        if min(umin, pmin) < SINGULAR_TOL:
            for i in range(6):
                out[i] = math.nan
            return 2
    x0, x1, x3 = xs
    x2 = z0 - y00 * x0 - y10 * x1 - y20 * x3
    x4 = z1 - y01 * x0 - y11 * x1 - y21 * x3
    x5 = z2 - y02 * x0 - y12 * x1 - y22 * x3
    out[perm[0]], out[perm[1]], out[perm[2]] = x0, x1, x2
    out[perm[3]], out[perm[4]], out[perm[5]] = x3, x4, x5
    return 0 if finite6(out) else 2


# ----------------------------------------------------------------------------- kernels
@njit(cache=True, inline="always", error_model="numpy")
def corrected_row(t, tw, c, diag, out, w, rows, spec):
    """One configuration: true geometry, the family's rows, then :func:`corrected_rates`.

    ``rows(g, c, tw, M, r)`` writes p_ref into g[39:42], the normalised matrix M (flat 6x6) and
    right-hand side r of the family; spec = (params_at, code_at, fac, perm). w: the work
    vector (:data:`WORK` entries).
    """
    params_at, code_at, fac, perm = spec
    g, M, r = w[GEOM:MAT], w[MAT:RHS], w[RHS:WORK]
    true_geometry(t, c, g)
    rows(g, c, tw, M, r)
    return corrected_rates(M, r, int(c[code_at]), c[params_at:params_at + 6], diag, out, fac,
                           perm)


@njit(cache=True, inline="always", error_model="numpy")
def trig6(q):
    """(s1, c1, ..., s6, c6) of a single call's angles (:func:`singav._trig.sincos`)."""
    s1, c1 = sincos(q[0])
    s2, c2 = sincos(q[1])
    s3, c3 = sincos(q[2])
    s4, c4 = sincos(q[3])
    s5, c5 = sincos(q[4])
    s6, c6 = sincos(q[5])
    return s1, c1, s2, c2, s3, c3, s4, c4, s5, c5, s6, c6


@njit(cache=True, inline="always", error_model="numpy")
def corrected_single(q, tw, c, out, work_at, diag_at, rows, spec):
    """A single call: input test (status 1), then :func:`corrected_row` on c's work vector."""
    if not (within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX)):
        for k in range(6):
            out[k] = math.nan
        return 1
    return corrected_row(trig6(q), tw, c, c[diag_at:diag_at + 6], out,
                         c[work_at:work_at + WORK], rows, spec)


@njit(cache=True, inline="always", error_model="numpy")
def corrected_batch(Q, TWIST, c, OUT, DIAG, rows, spec):
    """Row-wise :func:`corrected_row` with the sines and cosines of 64 rows at a time
    (:func:`singav.kernels_common.block_sincos`); returns the first failing row's status.
    """
    status = 0
    n = Q.shape[0]
    full = DIAG.shape[0] == n
    X, S, C = np.zeros(6 * BLOCK), np.empty(6 * BLOCK), np.empty(6 * BLOCK)
    w = np.empty(WORK)
    for i0 in range(0, n, BLOCK):
        m = min(BLOCK, n - i0)
        block_sincos(Q, i0, m, 6, c, -1, X, S, C)
        for j in range(m):
            i = i0 + j
            tw = row6(TWIST, i)
            if within6(row6(Q, i), ANGLE_MAX) and within6(tw, TWIST_MAX):
                t = (S[j], C[j], S[BLOCK + j], C[BLOCK + j], S[2 * BLOCK + j],
                     C[2 * BLOCK + j], S[3 * BLOCK + j], C[3 * BLOCK + j], S[4 * BLOCK + j],
                     C[4 * BLOCK + j], S[5 * BLOCK + j], C[5 * BLOCK + j])
                st = corrected_row(t, tw, c, DIAG[i] if full else DIAG[0], OUT[i], w, rows,
                                   spec)
            else:
                st = 1
                for k in range(6):
                    OUT[i, k] = math.nan
            if st != 0 and status == 0:
                status = st
    return status


# ----------------------------------------------------------------------------- bound
#: Positions of the singular and regular rows (and unknowns) in a family's order.
SINGULAR_ROWS, REGULAR_ROWS = (0, 1, 3), (2, 4, 5)


def ul_rate_bound(mbar: Array, rbar: Array, B: Array, fac: tuple[int, ...],
                  perm: tuple[int, ...]) -> Array:
    """Per-joint bound (rad/s) on the rates of :func:`corrected_rates` at every configuration.

    The triangle inequality through each step of the elimination (singav's own), from
    entrywise bounds valid at every q: ``mbar`` (6, 6) ≥ |M_ij| off the diagonal, and on the
    regular rows' diagonal ≥ |M_ii - 1|; ``rbar`` (6,) ≥ |r_i| for the twist; B (3,) ≥ |ρ_i|
    for every pivot (``peak_reciprocal``; outside a region |1/u_i| < 1/ε_i ≤ B_i). Steps:
    |M_RR⁻¹| ≤ (I - N)⁻¹ entrywise with N = mbar on the regular block (Neumann series: needs
    spectral radius < 1); |K|, |r'| from the Schur complement; the UL elimination with
    |ρ_i| ≤ B_i; the back substitution; |q̇_R| ≤ |M_RR⁻¹| (|r_R| + |M_RS| |q̇_S|). The exact
    path (no region active) computes the same solution, so the same bound holds.

    Raises:
        ValueError: if the regular block's bound does not converge (deviation too large).
    """
    R, S = list(REGULAR_ROWS), list(SINGULAR_ROWS)
    N = mbar[np.ix_(R, R)]
    if np.max(np.abs(np.linalg.eigvals(N))) >= 1.0:
        raise ValueError("the regular rows' couplings are too large for a bound (the arm's "
                         "deviation from its pattern is too large)")
    inv = np.linalg.inv(np.eye(3) - N)
    Kb = mbar[np.ix_(S, S)] + mbar[np.ix_(S, R)] @ inv @ mbar[np.ix_(R, S)]
    rs = rbar[S] + mbar[np.ix_(S, R)] @ inv @ rbar[R]
    b = np.array([B[f] for f in fac])
    for i in (2, 1):  # UL: |K_aj - K_ai ρ_i K_ij| and |r_a - K_ai ρ_i r_i| for a < i
        for a in range(i):
            g = Kb[a, i] * b[i]
            Kb[a, :i] += g * Kb[i, :i]
            rs[a] += g * rs[i]
    xs = np.zeros(3)
    for i in range(3):
        xs[i] = b[i] * (rs[i] + Kb[i, :i] @ xs[:i])
    xr = inv @ (rbar[R] + mbar[np.ix_(R, S)] @ xs)
    xf = np.zeros(6)
    xf[S], xf[R] = xs, xr
    out = np.zeros(6)
    out[list(perm)] = xf
    return out


@njit(cache=True, inline="always", error_model="numpy")
def row_matrix(q, c, rows):
    """W(q) (6, 6): the family's normalised rows applied to unit tool twists, r = W twist
    (for the error directions W⁻¹ e_i; q in rad, c a family's constants).
    """
    w = np.empty(WORK)
    W = np.empty((6, 6))
    tw = np.zeros(6)
    true_geometry(trig6(q), c, w[GEOM:MAT])
    for j in range(6):
        for k in range(6):
            tw[k] = 1.0 if k == j else 0.0
        rows(w[GEOM:MAT], c, tw, w[MAT:RHS], w[RHS:WORK])
        for i in range(6):
            W[i, j] = w[RHS + i]
    return W
