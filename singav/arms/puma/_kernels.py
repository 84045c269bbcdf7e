"""Compiled kernels of the PUMA family: eq. (14) and the separation (eqs. 15-21, 24).

One formula per form, compiled with numba and shared by the single call and the batch loop:

* :func:`_dh_core` — the closed form in frames {3} and {5} (docs/derivations.md, sections 1
  and 5) for an arm with a DH table g = [a1, a2, a3, d3, d4, d6], from the sines and cosines of
  the joint angles; called by the single call :func:`separated_dh` (through
  :func:`_dh_rates`) and, through :func:`_mapped_core`, by :func:`separated_dh_mapped` for a
  URDF arm with an identified DH table; the batch loops run their fully inlined twins
  (:func:`singav.jit.inlined`: the same source, the same numbers, the row in the loop);
* :func:`separated_cf` — the coordinate-free form (docs/derivations.md, section 7) from joint
  axes and points of any PUMA-pattern arm.

They write the joint rates into ``out`` and the diagnostics [k1, k2, k3, λ1, λ2, λ3] into
``diag`` and return a status: 0 ok, 1 input that is not finite or beyond the accepted magnitude
(|q_i| ≤ :data:`singav._validate.ANGLE_MAX`, |twist_i| ≤ :data:`singav._validate.TWIST_MAX`),
2 non-finite output (the exact reciprocal at |k| < :data:`singav.reciprocals.SINGULAR_TOL`, or
an overflow); the batch loop and the row helpers are those of :mod:`singav.kernels_common`.

Speed (``singav bench``): a single call from Python costs mostly the numba dispatch, which
looks up the type of every argument; the DH kernels therefore take their constants (DH lengths,
damping parameters, reciprocal code, variant, diagnostics scratch) as one array ``c``. In a
batch the rows' arithmetic dominates: the loop (:func:`singav.kernels_common.batch_rows`)
passes each row as a tuple, reads constants in place, and takes the rows' sines and cosines
from :func:`singav.kernels_common.block_sincos`, computed for 64 rows at a time in one
vectorised loop. The batch and the single call give the same rates bit for bit
(``tests/test_trig.py``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from singav._trig import sincos
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.jit import inlined
from singav.kernels_common import (
    NAN6,
    batch_rows,
    cross3,
    finite6,
    put6,
    row_reciprocal,
    trig5,
    within6,
)

PAPER, DIRECTION = 0, 1  # variants


# ----------------------------------------------------------------------------- eq. (14)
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


# ----------------------------------------------------------------------------- eqs. (15)-(21), (24)
class DHLayout(NamedTuple):
    """Named offsets of the constant array ``c`` of the DH kernels (:func:`dh_constants`).

    One array instead of four arguments: every argument of a compiled function costs its
    dispatcher a type lookup on each call from Python. Small integers (code, variant) are stored
    exactly as floats.

    Attributes:
        g: the DH lengths g = [a1, a2, a3, d3, d4, d6] (m, 6 entries).
        params: p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (6 entries).
        code: the reciprocal code (EXACT, DR, EDR of :mod:`singav.reciprocals`).
        variant: PAPER or DIRECTION.
        diag: scratch for the diagnostics [k1, k2, k3, λ1, λ2, λ3] of a single call.
        size: the length of the array.
    """

    g: int
    params: int
    code: int
    variant: int
    diag: int
    size: int


#: The layout of the DH constants.
DH_C = DHLayout(g=0, params=6, code=12, variant=13, diag=14, size=20)


def dh_constants(g, p, code: int, variant: int) -> np.ndarray:
    """The constant array ``c`` (layout :data:`DH_C`) of :func:`separated_dh` and
    :func:`separated_dh_batch`.
    """
    L = DH_C
    c = np.zeros(L.size)
    c[L.g:L.g + 6] = g
    c[L.params:L.params + 6] = p
    c[L.code] = code
    c[L.variant] = variant
    return c


@njit(cache=True, inline="always", error_model="numpy")
def _dh_rates(q, tw, c, diag):
    """Separated joint rates of a DH arm (eqs. 15-21 and 24): input test, then :func:`_dh_core`.

    q (6,) rad, tw (6,) = [v; w] of the tool point in the base frame, c the constants
    (:data:`DH_C`). Returns (status, rates).
    """
    if not (within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX)):
        return 1, NAN6
    return _dh_core(trig5(q), tw, c, diag)


@njit(cache=True, error_model="numpy")
def _dh_core(t, tw, c, diag):
    """Separated joint rates of a DH arm (eqs. 15-21 and 24; docs/derivations.md, sections 1 and 5).

    The one formula of the closed form, shared by the single call and the batch loop.
    t = (s1, c1, ..., s5, c5) the sines and cosines of the joint angles, tw (6,) = [v; w] of
    the tool point in the base frame, c the constants (:data:`DH_C`: DH lengths (m), p =
    [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3], reciprocal code EXACT/DR/EDR, variant PAPER/DIRECTION).
    Returns (status, rates): 0 ok, 2 non-finite rates.
    """
    g, p = DH_C.g, DH_C.params
    a1, a2, a3, d3, d4, d6 = c[g], c[g + 1], c[g + 2], c[g + 3], c[g + 4], c[g + 5]
    code, variant = int(c[DH_C.code]), int(c[DH_C.variant])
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
    thd1 = row_reciprocal(code, k1, c[p], c[p + 1], diag, 0) * v3z
    vxp = v3x + d3 * c23 * thd1
    vyp = v3y - d3 * s23 * thd1
    r2 = row_reciprocal(code, k2, c[p + 2], c[p + 3], diag, 1) / a2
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
    thd4 = row_reciprocal(code, k3, c[p + 4], c[p + 5], diag, 2) * w5x
    r = (thd1, thd2, thd3, thd4, w5z, w5y - c5 * thd4)
    return (0 if finite6(r) else 2), r


@njit(cache=True, inline="always", error_model="numpy")
def _dh_core6(t, s6, c6, tw, c, diag):
    """:func:`_dh_core` with the signature :func:`batch_rows` calls (angle 6 is not read)."""
    return _dh_core(t, tw, c, diag)


#: The batch loops' rows, fully inlined (:func:`singav.jit.inlined`).
_dh_row = inlined(_dh_core6)


@njit(cache=True, error_model="numpy")
def separated_dh(q, twist, c, out):
    """Separated joint rates of a DH arm at one configuration (:func:`_dh_rates`).

    q (6,) rad, twist (6,) [v; w], c from :func:`dh_constants` (its scratch receives the
    diagnostics), out (6,) the joint rates. Status 3: q or twist is not a vector of 6 entries
    (the ndim test is resolved at compile time, so a 2-D argument compiles to ``return 3``).
    """
    if q.ndim != 1 or twist.ndim != 1:
        return 3
    if q.shape[0] != 6 or twist.shape[0] != 6:
        return 3
    st, r = _dh_rates(q, twist, c, c[DH_C.diag:DH_C.size])
    put6(out, r)
    return st


@njit(cache=True, error_model="numpy")
def separated_dh_batch(Q, TWIST, c, OUT, DIAG):
    """Row-wise :func:`_dh_rates`; returns the first failing row's status (or 0).

    Q, TWIST, OUT (N, 6); DIAG (N, 6) receives the diagnostics per row, or (1, 6) as scratch
    when they are not wanted (no N-row array to allocate and fill).
    """
    return batch_rows(Q, TWIST, c, OUT, DIAG, _dh_row, 5, -1)


# ----------------------------------------------------------------------------- coordinate-free
@njit(cache=True, error_model="numpy")
def separated_cf(Z, P, pw, pe, a2, twist, p, code, variant, out, diag):
    """Coordinate-free separated rates (docs/derivations.md, section 7) of any PUMA-pattern arm.

    Z (6, 3) joint axes and P (6, 3) points on them (base frame), pw wrist centre, pe tool
    point (m), a2 the distance between axes 2 and 3 (m). Factors: k1 = z2·(z1 × r1),
    k2 = z2·(u × r3)/a2, k3 = -z4·(z5 × z6), equal to eq. (14) on a DH arm.
    """
    if not within6(twist, TWIST_MAX):
        return 1
    vx, vy, vz, wx, wy, wz = twist[0], twist[1], twist[2], twist[3], twist[4], twist[5]
    # eq. (15) coordinate-free: the wrist-centre velocity v_w = v_e - w x (pe - pw)
    cx, cy, cz = cross3(wx, wy, wz, pe[0] - pw[0], pe[1] - pw[1], pe[2] - pw[2])
    vx, vy, vz = vx - cx, vy - cy, vz - cz
    z1x, z1y, z1z = Z[0, 0], Z[0, 1], Z[0, 2]
    z2x, z2y, z2z = Z[1, 0], Z[1, 1], Z[1, 2]
    z3x, z3y, z3z = Z[2, 0], Z[2, 1], Z[2, 2]
    r1x, r1y, r1z = pw[0] - P[0, 0], pw[1] - P[0, 1], pw[2] - P[0, 2]
    r2x, r2y, r2z = pw[0] - P[1, 0], pw[1] - P[1, 1], pw[2] - P[1, 2]
    r3x, r3y, r3z = pw[0] - P[2, 0], pw[1] - P[2, 1], pw[2] - P[2, 2]
    # eqs. (16), (24) coordinate-free: shoulder thd1 = z2·v_w / D1, D1 = z2·(z1 × r1) = k1
    b1x, b1y, b1z = cross3(z1x, z1y, z1z, r1x, r1y, r1z)
    k1 = z2x * b1x + z2y * b1y + z2z * b1z
    thd1 = row_reciprocal(code, k1, p[0], p[1], diag, 0) * (z2x * vx + z2y * vy + z2z * vz)
    vpx, vpy, vpz = vx - thd1 * b1x, vy - thd1 * b1y, vz - thd1 * b1z
    # eqs. (17)-(18), (24) coordinate-free: elbow c2 = z2 × r2, c3 = z3 × r3,
    # D2 = z2·(c2 × c3) = z2·(r2 × r3) (z3·z2)
    c2x, c2y, c2z = cross3(z2x, z2y, z2z, r2x, r2y, r2z)
    c3x, c3y, c3z = cross3(z3x, z3y, z3z, r3x, r3y, r3z)
    ux, uy, uz = P[2, 0] - P[1, 0], P[2, 1] - P[1, 1], P[2, 2] - P[1, 2]
    ex, ey, ez = cross3(ux, uy, uz, r3x, r3y, r3z)
    k2 = (z2x * ex + z2y * ey + z2z * ez) / a2
    rho2 = row_reciprocal(code, k2, p[2], p[3], diag, 1)
    s = z2x * z3x + z2y * z3y + z2z * z3z  # +1 or -1: z3 = s z2
    if variant == PAPER:
        # thd2 = z2·(v' × c3)/D2, thd3 = z2·(c2 × v')/D2 with 1/D2 = s/(a2 k2) -> s rho2/a2
        tx, ty, tz = cross3(vpx, vpy, vpz, c3x, c3y, c3z)
        thd2 = s * rho2 / a2 * (z2x * tx + z2y * ty + z2z * tz)
        tx, ty, tz = cross3(c2x, c2y, c2z, vpx, vpy, vpz)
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
    fx, fy, fz = cross3(z5x, z5y, z5z, z6x, z6y, z6z)
    k3 = -(z4x * fx + z4y * fy + z4z * fz)
    rho3 = -row_reciprocal(code, k3, p[4], p[5], diag, 2)  # 1/D3 = -1/k3
    thd4 = rho3 * (wrx * fx + wry * fy + wrz * fz)
    # z5 ⊥ z4 and z5 ⊥ z6 (checked by the pattern): thd5 = z5·w_r and thd6 compensates the
    # z6 component, so a damped thd4 loses only the direction z4 - (z4·z6) z6 (= x5)
    out[0] = thd1
    out[1] = thd2
    out[2] = thd3
    out[3] = thd4
    out[4] = z5x * wrx + z5y * wry + z5z * wrz
    out[5] = (z6x * wrx + z6y * wry + z6z * wrz) - (z4x * z6x + z4y * z6y + z4z * z6z) * thd4
    if not finite6(out):
        return 2
    return 0


# ----------------------------------------------------------------------------- mapped DH
class MappedLayout(NamedTuple):
    """Named offsets of the constants of :func:`separated_dh_mapped` (:func:`mapped_constants`;
    singav's own extension, for a URDF arm identified with a DH table,
    :mod:`singav.arms.puma.dh_identify`).

    The head (g, params, code, variant) is that of :data:`DH_C` (the DH closed form reads it
    unchanged; d6 = 0 when the tool point is off axis 6).

    Attributes:
        g, params, code, variant: as :class:`DHLayout`.
        rb: R_b, the DH base frame {0} in the URDF root (row-major, 9 entries).
        signs: the joint signs s_i (6 entries).
        offsets: the angle offsets o_i (θ_i = s_i q_i + o_i, rad, 6 entries); they follow the
            signs directly, as :func:`singav.kernels_common.block_sincos` reads them.
        e6: the tool point minus the wrist centre in DH frame {6} (m, 3 entries).
        general: 1.0 if that offset is used (tool off axis 6), else 0.0.
        diag: the diagnostics of a single call (the last six entries).
        size: the length of the array.
    """

    g: int
    params: int
    code: int
    variant: int
    rb: int
    signs: int
    offsets: int
    e6: int
    general: int
    diag: int
    size: int


#: The layout of the mapped-DH constants.
MAPPED_C = MappedLayout(g=DH_C.g, params=DH_C.params, code=DH_C.code, variant=DH_C.variant,
                        rb=14, signs=23, offsets=29, e6=35, general=38, diag=39, size=45)


def mapped_constants(g, p, code: int, variant: int, Rb, signs, offsets, e6,
                     general: bool) -> np.ndarray:
    """The constant array (layout :data:`MAPPED_C`) of :func:`separated_dh_mapped`."""
    L = MAPPED_C
    c = np.zeros(L.size)
    c[L.g:L.g + 6] = g
    c[L.params:L.params + 6] = p
    c[L.code] = code
    c[L.variant] = variant
    c[L.rb:L.rb + 9] = np.asarray(Rb, dtype=float).reshape(9)
    c[L.signs:L.signs + 6] = signs
    c[L.offsets:L.offsets + 6] = offsets
    c[L.e6:L.e6 + 3] = e6
    c[L.general] = 1.0 if general else 0.0
    if general:
        c[L.g + 5] = 0.0  # d6: the kernel gets the wrist-centre velocity
    return c


@njit(cache=True, inline="always", error_model="numpy")
def _mapped_rates(q, tw, c, diag):
    """Input test, θ = s q + o and its sines and cosines, then :func:`_mapped_core` (single
    calls; the batch loop takes the sines and cosines from
    :func:`singav.kernels_common.block_sincos`).
    """
    if not (within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX)):
        return 1, NAN6
    S, O = MAPPED_C.signs, MAPPED_C.offsets
    s1, c1 = sincos(c[S] * q[0] + c[O])
    s2, c2 = sincos(c[S + 1] * q[1] + c[O + 1])
    s3, c3 = sincos(c[S + 2] * q[2] + c[O + 2])
    s4, c4 = sincos(c[S + 3] * q[3] + c[O + 3])
    s5, c5 = sincos(c[S + 4] * q[4] + c[O + 4])
    s6, c6 = sincos(c[S + 5] * q[5] + c[O + 5]) if c[MAPPED_C.general] != 0.0 else (0.0, 1.0)
    return _mapped_core((s1, c1, s2, c2, s3, c3, s4, c4, s5, c5), s6, c6, tw, c, diag)


@njit(cache=True, error_model="numpy")
def _mapped_core(t, s6, c6, tw, c, diag):
    """The DH closed form (:func:`_dh_core`, unchanged) for a URDF arm identified with a DH
    table (singav's own): θ = s q + o, with t = (sin θ1, cos θ1, ..., sin θ5, cos θ5) and
    (s6, c6) of θ6 (read only for a tool point off axis 6); the twist rotated into the DH base
    frame {0} (and moved to the wrist centre for a tool point off axis 6), the rates
    multiplied by the signs. The entries of c are read in place (a slice is a view built on
    every row of a batch).
    """
    S, R, E = MAPPED_C.signs, MAPPED_C.rb, MAPPED_C.e6
    vx, vy, vz, wx, wy, wz = tw[0], tw[1], tw[2], tw[3], tw[4], tw[5]
    r = (c[R], c[R + 1], c[R + 2], c[R + 3], c[R + 4], c[R + 5], c[R + 6], c[R + 7], c[R + 8])
    ux = r[0] * vx + r[3] * vy + r[6] * vz  # R_b^T v
    uy = r[1] * vx + r[4] * vy + r[7] * vz
    uz = r[2] * vx + r[5] * vy + r[8] * vz
    ox = r[0] * wx + r[3] * wy + r[6] * wz  # R_b^T w
    oy = r[1] * wx + r[4] * wy + r[7] * wz
    oz = r[2] * wx + r[5] * wy + r[8] * wz
    if c[MAPPED_C.general] != 0.0:
        # e = 0R6 e6 with 0R6 = Rz(θ1) Rx(-90°) Rz(θ2+θ3) Rx(-90°) Rz(θ4) Rx(90°) Rz(θ5)
        # Rx(-90°) Rz(θ6); then v_w = v - w x e
        s1, c1, s2, c2, s3, c3, s4, c4, s5, c5 = t
        ex, ey, ez = c[E], c[E + 1], c[E + 2]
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
        cx, cy, cz = cross3(ox, oy, oz, ex, ey, ez)
        ux, uy, uz = ux - cx, uy - cy, uz - cz
    st, r = _dh_core(t, (ux, uy, uz, ox, oy, oz), c, diag)
    return st, (c[S] * r[0], c[S + 1] * r[1], c[S + 2] * r[2], c[S + 3] * r[3],
                c[S + 4] * r[4], c[S + 5] * r[5])


#: The batch loop's row, fully inlined (:func:`singav.jit.inlined`).
_mapped_row = inlined(_mapped_core)


@njit(cache=True, error_model="numpy")
def separated_dh_mapped(q, twist, c, out):
    """Separated joint rates of a URDF arm identified with a DH table (:func:`_mapped_rates`).

    q (6,) the URDF's joint angles (rad), twist (6,) [v; w] of the URDF tool point in the URDF
    root frame, c from :func:`mapped_constants` (its last six entries receive the diagnostics),
    out (6,) the joint rates (rad/s). Status as :func:`separated_dh`.
    """
    if q.ndim != 1 or twist.ndim != 1:
        return 3
    if q.shape[0] != 6 or twist.shape[0] != 6:
        return 3
    st, r = _mapped_rates(q, twist, c, c[MAPPED_C.diag:MAPPED_C.size])
    put6(out, r)
    return st


@njit(cache=True, error_model="numpy")
def separated_dh_mapped_batch(Q, TWIST, c, OUT, DIAG):
    """Row-wise :func:`separated_dh_mapped`; returns the first failing row's status (or 0)."""
    return batch_rows(Q, TWIST, c, OUT, DIAG, _mapped_row,
                      6 if c[MAPPED_C.general] != 0.0 else 5, MAPPED_C.signs)
