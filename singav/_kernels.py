"""Compiled kernels of the separation method (eqs. 15-21, 24), single call and batch.

One formula per form, compiled with numba and shared by the single call and the batch loop:

* :func:`_dh_core` — the closed form in frames {3} and {5} (docs/derivations.md, sections 1
  and 5) for an arm with a DH table g = [a1, a2, a3, d3, d4, d6], from the sines and cosines of
  the joint angles; inlined into the single call :func:`separated_dh` (through
  :func:`_dh_rates`) and the batch loop :func:`separated_dh_batch`, and (through
  :func:`_mapped_core`) into :func:`separated_dh_mapped` for a URDF arm with an identified
  DH table;
* :func:`separated_cf` — the coordinate-free form (docs/derivations.md, section 7) from joint
  axes and points of any PUMA-pattern arm.

They write the joint rates into ``out`` and the diagnostics [k1, k2, k3, λ1, λ2, λ3] into
``diag`` and return a status: 0 ok, 1 input that is not finite or beyond the accepted magnitude
(|q_i| ≤ :data:`singav._validate.ANGLE_MAX`, |twist_i| ≤ :data:`singav._validate.TWIST_MAX`),
2 non-finite output (the exact reciprocal at |k| < :data:`SINGULAR_TOL`, or an overflow).

Speed (``singav bench``): a single call from Python costs mostly the numba dispatch, which
looks up the type of every argument; the DH kernels therefore take their constants (DH lengths,
damping parameters, reciprocal kind, variant, diagnostics scratch) as one array ``c``. In a
batch the rows' arithmetic dominates: the loops pass each row as a tuple (:func:`_row`, no
array view per row), read constants in place, and take the rows' sines and cosines from
:func:`singav._trig.block_sincos`, computed for 64 rows at a time in one vectorised loop. The
batch and the single call give the same rates bit for bit (``tests/test_trig.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from singav._formulas import EXACT, damping, factors_from_trig, reciprocal
from singav._trig import BLOCK, block_sincos, sincos
from singav._validate import ANGLE_MAX, TWIST_MAX

PAPER, DIRECTION = 0, 1  # variants
_NAN6 = (math.nan, math.nan, math.nan, math.nan, math.nan, math.nan)
#: |k| below which the exact reciprocal reports a singular configuration (m for k1, k2; 1 for
#: k3): the rates would exceed 1e12 times the command and carry no correct digit.
SINGULAR_TOL = 1e-12


@njit(cache=True, inline="always")
def _finite6(x) -> bool:
    return (math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2])
            and math.isfinite(x[3]) and math.isfinite(x[4]) and math.isfinite(x[5]))


@njit(cache=True, inline="always")
def _within6(x, bound) -> bool:
    """Every |x_i| ≤ bound (False for NaN): finiteness and magnitude in one test."""
    return (abs(x[0]) <= bound and abs(x[1]) <= bound and abs(x[2]) <= bound
            and abs(x[3]) <= bound and abs(x[4]) <= bound and abs(x[5]) <= bound)


@njit(cache=True, inline="always")
def _row(A, i):
    """Row i of an (N, 6) array as a tuple: the batch loops pass rows in registers, which is
    about 1.5x faster per row than an array view (a view is a struct built on every row)."""
    return A[i, 0], A[i, 1], A[i, 2], A[i, 3], A[i, 4], A[i, 5]


@njit(cache=True, inline="always", error_model="numpy")
def _rho(kind, k, eps, lam0, diag, i):
    lam = 0.0 if kind == EXACT else damping(k, eps, lam0)
    diag[i] = k
    diag[3 + i] = lam
    if kind == EXACT and abs(k) < SINGULAR_TOL:
        return math.inf  # numerically singular: reported as status 2
    return reciprocal(kind, k, lam)


#: Layout of the constant array ``c`` of the DH kernels (:func:`dh_constants`):
#: c[0:6] = g = [a1, a2, a3, d3, d4, d6] (m), c[6:12] = p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3],
#: c[12] = kind, c[13] = variant (small integers stored exactly as floats), c[14:20] = scratch
#: for the diagnostics of a single call. One array instead of four arguments: every argument of
#: a compiled function costs its dispatcher a type lookup on each call from Python.
C_SIZE = 20


def dh_constants(g, p, kind: int, variant: int) -> np.ndarray:
    """The constant array ``c`` of :func:`separated_dh` / :func:`separated_dh_batch`."""
    c = np.zeros(C_SIZE)
    c[0:6] = g
    c[6:12] = p
    c[12] = kind
    c[13] = variant
    return c


@njit(cache=True, inline="always")
def _trig5(q):
    """(s1, c1, ..., s5, c5) of the first five angles (single calls; the batch loops take them
    from :func:`singav._trig.block_sincos`)."""
    s1, c1 = sincos(q[0])
    s2, c2 = sincos(q[1])
    s3, c3 = sincos(q[2])
    s4, c4 = sincos(q[3])
    s5, c5 = sincos(q[4])
    return s1, c1, s2, c2, s3, c3, s4, c4, s5, c5


@njit(cache=True, inline="always")
def _block5(S, C, j):
    """The trig tuple of :func:`_trig5` for row j of a block (:func:`singav._trig.block_sincos`)."""
    return (S[j], C[j], S[BLOCK + j], C[BLOCK + j], S[2 * BLOCK + j], C[2 * BLOCK + j],
            S[3 * BLOCK + j], C[3 * BLOCK + j], S[4 * BLOCK + j], C[4 * BLOCK + j])


@njit(cache=True, inline="always", error_model="numpy")
def _dh_rates(q, tw, c, diag):
    """Separated joint rates of a DH arm (eqs. 15-21 and 24): input test, then :func:`_dh_core`.

    q (6,) rad, tw (6,) = [v; w] of the tool point in the base frame, c the constants
    (:data:`C_SIZE`). Returns (status, rates).
    """
    if not (_within6(q, ANGLE_MAX) and _within6(tw, TWIST_MAX)):
        return 1, _NAN6
    return _dh_core(_trig5(q), tw, c, diag)


@njit(cache=True, inline="always", error_model="numpy")
def _dh_core(t, tw, c, diag):
    """Separated joint rates of a DH arm (eqs. 15-21 and 24; docs/derivations.md, sections 1 and 5).

    The one formula of the closed form, inlined into the single call and the batch loop.
    t = (s1, c1, ..., s5, c5) the sines and cosines of the joint angles, tw (6,) = [v; w] of
    the tool point in the base frame, c the constants (:data:`C_SIZE`: DH lengths (m), p =
    [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3], kind EXACT/DR/EDR, variant PAPER/DIRECTION). Returns
    (status, rates): 0 ok, 2 non-finite rates.
    """
    a1, a2, a3, d3, d4, d6 = c[0], c[1], c[2], c[3], c[4], c[5]
    kind, variant = int(c[12]), int(c[13])
    s1, c1, s2, c2, s3, c3, s4, c4, s5, c5 = t
    s23, c23 = s2 * c3 + c2 * s3, c2 * c3 - s2 * s3  # angle addition: one sincos fewer
    k1, k2, k3 = factors_from_trig(a1, a2, a3, d4, c2, s3, c3, s23, c23, s5)  # eq. (14)
    # eq. (15): the twist in frame {3}, 3v = 0R3^T v, 0R3 = Rz(th1) Rx(-90°) Rz(th23)
    vx, vy, vz, wx, wy, wz = tw[0], tw[1], tw[2], tw[3], tw[4], tw[5]
    t = c1 * vx + s1 * vy
    v3x = c23 * t - s23 * vz
    v3y = -s23 * t - c23 * vz
    v3z = -s1 * vx + c1 * vy
    t = c1 * wx + s1 * wy
    w3x = c23 * t - s23 * wz
    w3y = -s23 * t - c23 * wz
    w3z = -s1 * wx + c1 * wy
    if d6 != 0.0:  # wrist-centre velocity v_w = v_e - d6 (w x z6), 3z6 = (-c4 s5, c5, s4 s5)
        zx, zy, zz = -c4 * s5, c5, s4 * s5
        v3x -= d6 * (w3y * zz - w3z * zy)
        v3y -= d6 * (w3z * zx - w3x * zz)
        v3z -= d6 * (w3x * zy - w3y * zx)
    # eqs. (16)-(18), (24): shoulder (k1) then elbow (k2), reciprocals replaced
    thd1 = _rho(kind, k1, c[6], c[7], diag, 0) * v3z
    vxp = v3x + d3 * c23 * thd1
    vyp = v3y - d3 * s23 * thd1
    r2 = _rho(kind, k2, c[8], c[9], diag, 1) / a2
    thd2 = r2 * (a3 * vxp + d4 * vyp)
    if variant == PAPER:
        thd3 = r2 * (-(a2 * c3 + a3) * vxp + (a2 * s3 - d4) * vyp)
    else:  # error confined to the forearm direction r3 = (a3, d4, 0)/L in frame {3}
        L2 = a3 * a3 + d4 * d4
        thd3 = ((-d4 * vxp + a3 * vyp) - (a2 * (a3 * c3 - d4 * s3) + L2) * thd2) / L2
    # eqs. (19)-(21), (24): wrist, w_r = w - thd1 z1 - (thd2 + thd3) z2 in frame {3} then {5}
    wrx = w3x + s23 * thd1
    wry = w3y + c23 * thd1
    wrz = w3z - (thd2 + thd3)
    w5x = c4 * c5 * wrx + s5 * wry - s4 * c5 * wrz
    w5y = -c4 * s5 * wrx + c5 * wry + s4 * s5 * wrz
    w5z = s4 * wrx + c4 * wrz
    thd4 = _rho(kind, k3, c[10], c[11], diag, 2) * w5x
    r = (thd1, thd2, thd3, thd4, w5z, w5y - c5 * thd4)
    return (0 if _finite6(r) else 2), r


@njit(cache=True, inline="always", error_model="numpy")
def _dh_core6(t, s6, c6, tw, c, diag):
    """:func:`_dh_core` with the signature :func:`batch_rows` calls (angle 6 is not read)."""
    return _dh_core(t, tw, c, diag)


@njit(cache=True, inline="always")
def _put(out, r):
    out[0], out[1], out[2], out[3], out[4], out[5] = r[0], r[1], r[2], r[3], r[4], r[5]


@njit(cache=True, inline="always", error_model="numpy")
def batch_rows(Q, TW, c, OUT, DIAG, core, nang, so):
    """The batch loop of every separation kernel; returns the first failing row's status (or 0).

    Q, TW, OUT (N, 6); DIAG (N, 6) receives the diagnostics per row, or (1, 6) as scratch when
    they are not wanted. Per block of :data:`~singav._trig.BLOCK` rows the sines and cosines of
    the first ``nang`` angles (θ = c[so + k] q + c[so + 6 + k] with so ≥ 0, else q) come from
    :func:`singav._trig.block_sincos`; then each row with |q_i| ≤ ANGLE_MAX and |twist_i| ≤
    TWIST_MAX gets ``core(t, s6, c6, tw, c, diag) -> (status, rates)`` with t = (s1, c1, ...,
    s5, c5) and (s6, c6) of angle 6 (stale unless nang = 6), the others status 1 and NaN rates.
    ``core`` is a compiled function passed as an argument (numba compiles one loop per core).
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
            q, tw = _row(Q, i), _row(TW, i)
            if _within6(q, ANGLE_MAX) and _within6(tw, TWIST_MAX):
                s, r = core(_block5(S, C, j), S[k6 + j], C[k6 + j], tw, c,
                            DIAG[i] if full else DIAG[0])
            else:
                s, r = 1, _NAN6
            _put(OUT[i], r)
            if s != 0 and status == 0:
                status = s
    return status


@njit(cache=True, error_model="numpy")
def separated_dh(q, tw, c, out):
    """Separated joint rates of a DH arm at one configuration (:func:`_dh_rates`).

    q (6,) rad, tw (6,) [v; w], c from :func:`dh_constants` (its scratch receives the
    diagnostics), out (6,) the joint rates. Status 3: q or tw is not a vector of 6 entries
    (the ndim test is resolved at compile time, so a 2-D argument compiles to ``return 3``).
    """
    if q.ndim != 1 or tw.ndim != 1:
        return 3
    if q.shape[0] != 6 or tw.shape[0] != 6:
        return 3
    st, r = _dh_rates(q, tw, c, c[14:20])
    _put(out, r)
    return st


@njit(cache=True, error_model="numpy")
def separated_dh_batch(Q, TW, c, OUT, DIAG):
    """Row-wise :func:`_dh_rates`; returns the first failing row's status (or 0).

    Q, TW, OUT (N, 6); DIAG (N, 6) receives the diagnostics per row, or (1, 6) as scratch
    when they are not wanted (no N-row array to allocate and fill).
    """
    return batch_rows(Q, TW, c, OUT, DIAG, _dh_core6, 5, -1)


# ----------------------------------------------------------------------------- coordinate-free
@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, error_model="numpy")
def separated_cf(Z, P, pw, pe, a2, tw, p, kind, variant, out, diag):
    """Coordinate-free separated rates (docs/derivations.md, section 7) of any PUMA-pattern arm.

    Z (6, 3) joint axes and P (6, 3) points on them (base frame), pw wrist centre, pe tool
    point (m), a2 the distance between axes 2 and 3 (m). Factors: k1 = z2·(z1 × r1),
    k2 = z2·(u × r3)/a2, k3 = -z4·(z5 × z6), equal to eq. (14) on a DH arm.
    """
    if not _within6(tw, TWIST_MAX):
        return 1
    vx, vy, vz, wx, wy, wz = tw[0], tw[1], tw[2], tw[3], tw[4], tw[5]
    # eq. (15) coordinate-free: the wrist-centre velocity v_w = v_e - w x (pe - pw)
    cx, cy, cz = _cross(wx, wy, wz, pe[0] - pw[0], pe[1] - pw[1], pe[2] - pw[2])
    vx, vy, vz = vx - cx, vy - cy, vz - cz
    z1x, z1y, z1z = Z[0, 0], Z[0, 1], Z[0, 2]
    z2x, z2y, z2z = Z[1, 0], Z[1, 1], Z[1, 2]
    z3x, z3y, z3z = Z[2, 0], Z[2, 1], Z[2, 2]
    r1x, r1y, r1z = pw[0] - P[0, 0], pw[1] - P[0, 1], pw[2] - P[0, 2]
    r2x, r2y, r2z = pw[0] - P[1, 0], pw[1] - P[1, 1], pw[2] - P[1, 2]
    r3x, r3y, r3z = pw[0] - P[2, 0], pw[1] - P[2, 1], pw[2] - P[2, 2]
    # eqs. (16), (24) coordinate-free: shoulder thd1 = z2·v_w / D1, D1 = z2·(z1 × r1) = k1
    b1x, b1y, b1z = _cross(z1x, z1y, z1z, r1x, r1y, r1z)
    k1 = z2x * b1x + z2y * b1y + z2z * b1z
    thd1 = _rho(kind, k1, p[0], p[1], diag, 0) * (z2x * vx + z2y * vy + z2z * vz)
    vpx, vpy, vpz = vx - thd1 * b1x, vy - thd1 * b1y, vz - thd1 * b1z
    # eqs. (17)-(18), (24) coordinate-free: elbow c2 = z2 × r2, c3 = z3 × r3,
    # D2 = z2·(c2 × c3) = z2·(r2 × r3) (z3·z2)
    c2x, c2y, c2z = _cross(z2x, z2y, z2z, r2x, r2y, r2z)
    c3x, c3y, c3z = _cross(z3x, z3y, z3z, r3x, r3y, r3z)
    ux, uy, uz = P[2, 0] - P[1, 0], P[2, 1] - P[1, 1], P[2, 2] - P[1, 2]
    ex, ey, ez = _cross(ux, uy, uz, r3x, r3y, r3z)
    k2 = (z2x * ex + z2y * ey + z2z * ez) / a2
    rho2 = _rho(kind, k2, p[2], p[3], diag, 1)
    s = z2x * z3x + z2y * z3y + z2z * z3z  # +1 or -1: z3 = s z2
    if variant == 0:
        # thd2 = z2·(v' × c3)/D2, thd3 = z2·(c2 × v')/D2 with 1/D2 = s/(a2 k2) -> s rho2/a2
        tx, ty, tz = _cross(vpx, vpy, vpz, c3x, c3y, c3z)
        thd2 = s * rho2 / a2 * (z2x * tx + z2y * ty + z2z * tz)
        tx, ty, tz = _cross(c2x, c2y, c2z, vpx, vpy, vpz)
        thd3 = s * rho2 / a2 * (z2x * tx + z2y * ty + z2z * tz)
    else:
        # along r3: v'·r3 = (c2·r3) thd2 with c2·r3 = a2 k2; across: c3 direction
        # r3 projected on the plane normal to z2 (v' may keep an axial part when k1 is damped)
        t = r3x * z2x + r3y * z2y + r3z * z2z
        qx, qy, qz = r3x - t * z2x, r3y - t * z2y, r3z - t * z2z
        thd2 = rho2 / a2 * (vpx * qx + vpy * qy + vpz * qz)
        n2 = c3x * c3x + c3y * c3y + c3z * c3z
        thd3 = ((vpx * c3x + vpy * c3y + vpz * c3z)
                - (c2x * c3x + c2y * c3y + c2z * c3z) * thd2) / n2
    # eqs. (19)-(21), (24) coordinate-free: wrist w_r = w - thd1 z1 - thd2 z2 - thd3 z3;
    # thd4 = w_r·(z5 × z6)/D3, D3 = z4·(z5 × z6) = -k3
    wrx = wx - thd1 * z1x - thd2 * z2x - thd3 * z3x
    wry = wy - thd1 * z1y - thd2 * z2y - thd3 * z3y
    wrz = wz - thd1 * z1z - thd2 * z2z - thd3 * z3z
    z4x, z4y, z4z = Z[3, 0], Z[3, 1], Z[3, 2]
    z5x, z5y, z5z = Z[4, 0], Z[4, 1], Z[4, 2]
    z6x, z6y, z6z = Z[5, 0], Z[5, 1], Z[5, 2]
    fx, fy, fz = _cross(z5x, z5y, z5z, z6x, z6y, z6z)
    k3 = -(z4x * fx + z4y * fy + z4z * fz)
    rho3 = -_rho(kind, k3, p[4], p[5], diag, 2)  # 1/D3 = -1/k3
    thd4 = rho3 * (wrx * fx + wry * fy + wrz * fz)
    # z5 ⊥ z4 and z5 ⊥ z6 (checked by the pattern): thd5 = z5·w_r and thd6 compensates the
    # z6 component, so a damped thd4 loses only the direction z4 - (z4·z6) z6 (= x5)
    out[0] = thd1
    out[1] = thd2
    out[2] = thd3
    out[3] = thd4
    out[4] = z5x * wrx + z5y * wry + z5z * wrz
    out[5] = (z6x * wrx + z6y * wry + z6z * wrz) - (z4x * z6x + z4y * z6y + z4z * z6z) * thd4
    if not _finite6(out):
        return 2
    return 0


# ----------------------------------------------------------------------------- mapped DH
#: Layout of the constants of :func:`separated_dh_mapped` (:func:`mapped_constants`; singav's
#: own extension, for a URDF arm identified with a DH table, :mod:`singav.arms.dh_identify`):
#: c[0:14] as :func:`dh_constants` (d6 = 0 when the tool point is off axis 6), c[14:23] R_b,
#: the DH base frame {0} in the URDF root (row-major), c[23:29] joint signs s_i, c[29:35]
#: angle offsets o_i (θ_i = s_i q_i + o_i, rad), c[35:38] e6, the tool point minus the wrist
#: centre in DH frame {6} (m), c[38] = 1.0 if that offset is used (tool off axis 6), c[39:45]
#: the diagnostics of a single call (the last six).
MAPPED_SIZE = 45
_RB, _SIGNS, _OFFS, _E6, _GENERAL, _MDIAG = 14, 23, 29, 35, 38, 39


def mapped_constants(g, p, kind: int, variant: int, Rb, signs, offsets, e6,
                     general: bool) -> np.ndarray:
    """The constant array of :func:`separated_dh_mapped` (layout: :data:`MAPPED_SIZE`)."""
    c = np.zeros(MAPPED_SIZE)
    c[0:6] = g
    c[6:12] = p
    c[12] = kind
    c[13] = variant
    c[_RB:_RB + 9] = np.asarray(Rb, dtype=float).reshape(9)
    c[_SIGNS:_SIGNS + 6] = signs
    c[_OFFS:_OFFS + 6] = offsets
    c[_E6:_E6 + 3] = e6
    c[_GENERAL] = 1.0 if general else 0.0
    if general:
        c[5] = 0.0  # the kernel gets the wrist-centre velocity
    return c


@njit(cache=True, inline="always", error_model="numpy")
def _mapped_rates(q, tw, c, diag):
    """Input test, θ = s q + o and its sines and cosines, then :func:`_mapped_core` (single
    calls; the batch loop takes the sines and cosines from :func:`singav._trig.block_sincos`)."""
    if not (_within6(q, ANGLE_MAX) and _within6(tw, TWIST_MAX)):
        return 1, _NAN6
    S, O = _SIGNS, _OFFS
    s1, c1 = sincos(c[S] * q[0] + c[O])
    s2, c2 = sincos(c[S + 1] * q[1] + c[O + 1])
    s3, c3 = sincos(c[S + 2] * q[2] + c[O + 2])
    s4, c4 = sincos(c[S + 3] * q[3] + c[O + 3])
    s5, c5 = sincos(c[S + 4] * q[4] + c[O + 4])
    s6, c6 = sincos(c[S + 5] * q[5] + c[O + 5]) if c[_GENERAL] != 0.0 else (0.0, 1.0)
    return _mapped_core((s1, c1, s2, c2, s3, c3, s4, c4, s5, c5), s6, c6, tw, c, diag)


@njit(cache=True, inline="always", error_model="numpy")
def _mapped_core(t, s6, c6, tw, c, diag):
    """The DH closed form (:func:`_dh_core`, unchanged) for a URDF arm identified with a DH
    table (singav's own): θ = s q + o, with t = (sin θ1, cos θ1, ..., sin θ5, cos θ5) and
    (s6, c6) of θ6 (read only for a tool point off axis 6); the twist rotated into the DH base
    frame {0} (and moved to the wrist centre for a tool point off axis 6), the rates
    multiplied by the signs. The entries of c are read in place (a slice is a view built on
    every row of a batch)."""
    S, R = _SIGNS, _RB
    vx, vy, vz, wx, wy, wz = tw[0], tw[1], tw[2], tw[3], tw[4], tw[5]
    r = (c[R], c[R + 1], c[R + 2], c[R + 3], c[R + 4], c[R + 5], c[R + 6], c[R + 7], c[R + 8])
    ux = r[0] * vx + r[3] * vy + r[6] * vz  # R_b^T v
    uy = r[1] * vx + r[4] * vy + r[7] * vz
    uz = r[2] * vx + r[5] * vy + r[8] * vz
    ox = r[0] * wx + r[3] * wy + r[6] * wz  # R_b^T w
    oy = r[1] * wx + r[4] * wy + r[7] * wz
    oz = r[2] * wx + r[5] * wy + r[8] * wz
    if c[_GENERAL] != 0.0:
        # e = 0R6 e6 with 0R6 = Rz(θ1) Rx(-90°) Rz(θ2+θ3) Rx(-90°) Rz(θ4) Rx(90°) Rz(θ5)
        # Rx(-90°) Rz(θ6); then v_w = v - w x e
        s1, c1, s2, c2, s3, c3, s4, c4, s5, c5 = t
        ex, ey, ez = c[_E6], c[_E6 + 1], c[_E6 + 2]
        ex, ey = c6 * ex - s6 * ey, s6 * ex + c6 * ey
        ey, ez = ez, -ey  # Rx(-90°)
        ex, ey = c5 * ex - s5 * ey, s5 * ex + c5 * ey
        ey, ez = -ez, ey  # Rx(90°)
        ex, ey = c4 * ex - s4 * ey, s4 * ex + c4 * ey
        ey, ez = ez, -ey  # Rx(-90°)
        sn, co = s2 * c3 + c2 * s3, c2 * c3 - s2 * s3  # θ2 + θ3
        ex, ey = co * ex - sn * ey, sn * ex + co * ey
        ey, ez = ez, -ey  # Rx(-90°)
        ex, ey = c1 * ex - s1 * ey, s1 * ex + c1 * ey
        cx, cy, cz = _cross(ox, oy, oz, ex, ey, ez)
        ux, uy, uz = ux - cx, uy - cy, uz - cz
    st, r = _dh_core(t, (ux, uy, uz, ox, oy, oz), c, diag)
    return st, (c[S] * r[0], c[S + 1] * r[1], c[S + 2] * r[2], c[S + 3] * r[3],
                c[S + 4] * r[4], c[S + 5] * r[5])


@njit(cache=True, error_model="numpy")
def separated_dh_mapped(q, tw, c, out):
    """Separated joint rates of a URDF arm identified with a DH table (:func:`_mapped_rates`).

    q (6,) the URDF's joint angles (rad), tw (6,) [v; w] of the URDF tool point in the URDF
    root frame, c from :func:`mapped_constants` (its last six entries receive the diagnostics),
    out (6,) the joint rates (rad/s). Status as :func:`separated_dh`.
    """
    if q.ndim != 1 or tw.ndim != 1:
        return 3
    if q.shape[0] != 6 or tw.shape[0] != 6:
        return 3
    st, r = _mapped_rates(q, tw, c, c[_MDIAG:MAPPED_SIZE])
    _put(out, r)
    return st


@njit(cache=True, error_model="numpy")
def separated_dh_mapped_batch(Q, TW, c, OUT, DIAG):
    """Row-wise :func:`separated_dh_mapped`; returns the first failing row's status (or 0)."""
    return batch_rows(Q, TW, c, OUT, DIAG, _mapped_core, 6 if c[_GENERAL] != 0.0 else 5,
                      _SIGNS)
