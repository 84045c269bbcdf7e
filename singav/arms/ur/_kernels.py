"""Compiled separated inverse of UR-pattern arms (coordinate-free form; docs/ur.md).

**singav's extension, not the paper's.** The paper separates PUMA-pattern arms (spherical
wrist). A UR-pattern arm (axes 2, 3, 4 parallel, axes 5 and 6 meeting at the wrist point p_w)
separates too: referred to p_w its Jacobian is block triangular, joints (1, 5, 6) first and
the planar 3R chain (2, 3, 4) second, and its only divisions are by three factors. Each is
replaced by a damped reciprocal ρ (eqs. 22-23 of the paper, reconstructed; the schedule and
reciprocals of :mod:`singav.reciprocals`) exactly as the paper does for the PUMA factors.

Notation (base frame, m): z_i the unit axis of joint i through the point p_i, a = z2,
s_j = sign(z_j · a) (j = 2, 3, 4), x⊥ = x - (x·a) a, u2 = (p3 - p2)⊥, u3 = (p4 - p3)⊥,
z5p = (z5)⊥, n = (a × z5)/|z5p|. The coordinate-free determinants are

    D1 = a · (z1 × (p_w - p1))   [m]  shoulder
    D2 = a · (u2 × u3) / |u2|    [m]  elbow
    D3 = z6 · n                  [1]  wrist

and |det J| = |u2| |z5p| |D1 D2 D3|. The kernel reports k_i = -D_i: on the UR DH convention
(docs/ur.md; a2 < 0, the senses of example-robot-data's URDFs) these are the DH factors
k1 = a2 c2 + a3 c23 + d5 s234 (m), k2 = a3 s3 (m), k3 = s5 (1), and det J = a2 k1 k2 k3.
Reciprocals are odd, so ρ(D_i) = -ρ(k_i) exactly (bit for bit).

Three compiled forms, one formula (:func:`ur_core`): the coordinate-free call
(:func:`ur_cf_rates`, :func:`separated_ur_cf`) from joint axes and points, the chain form
(:func:`separated_ur`: the compiled chain's geometry, :func:`_ur_geometry`, then
:func:`ur_cf_rates`) and the planar form (:func:`separated_ur_planar`: the geometry in closed
form in the arm-plane frame). Each constant array is described by its layout
(:data:`UR_CHAIN`, :data:`PLANAR`).

Status codes as :mod:`singav.kernels_common`: 0 ok, 1 non-finite twist, 2 non-finite output
(the exact reciprocal at |k| < SINGULAR_TOL, or a non-finite geometry), 3 (wrapper only) an
argument of the wrong shape.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav._trig import sincos
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.arms.chain import CHAIN, ChainData, check_chain_damping, move, turn
from singav.jit import inlined
from singav.kernels_common import (
    NAN6,
    batch_rows,
    cross3,
    finite6,
    row_reciprocal,
    trig5,
    within6,
)
from singav.reciprocals import EXACT

Array = NDArray[np.float64]


@njit(cache=True, inline="always")
def _v3(A, i):
    return A[i, 0], A[i, 1], A[i, 2]


@njit(cache=True, error_model="numpy")
def ur_cf_rates(Z, P, pw, pe, twist, p, code, out, diag):
    """Separated joint rates of a UR-pattern arm, coordinate-free (singav's extension).

    Args:
        Z: (6, 3) unit joint axes z1..z6 in the base frame.
        P: (6, 3) a point on each axis (m), base frame.
        pw: (3,) the wrist point where axes 5 and 6 meet (m).
        pe: (3,) the tool point (m).
        twist: (6,) the tool-point twist [v; w] (m/s, rad/s), base frame.
        p: (6,) damping [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] in the units of (k1, k2, k3) = (m, m, 1).
        code: the reciprocal code EXACT, DR or EDR (:mod:`singav.reciprocals`).
        out: (6,) receives the joint rates (rad/s).
        diag: (6,) receives [k1, k2, k3, λ1, λ2, λ3] with k_i = -D_i (module docstring).

    Returns:
        0 ok, 1 non-finite twist, 2 non-finite output.

    The formula is :func:`ur_core` (vectors passed as tuples).
    """
    if not within6(twist, TWIST_MAX):
        return 1
    a = _v3(Z, 1)
    f2 = _perp2(_v3(Z, 4), a)
    nu2 = math.sqrt(_perp2((P[2, 0] - P[1, 0], P[2, 1] - P[1, 1], P[2, 2] - P[1, 2]), a))
    g2 = _perp2((P[3, 0] - P[2, 0], P[3, 1] - P[2, 1], P[3, 2] - P[2, 2]), a)
    st, r = ur_core(_v3(Z, 0), a, _v3(Z, 2), _v3(Z, 3), _v3(Z, 4), _v3(Z, 5),
                    _v3(P, 0), _v3(P, 1), _v3(P, 2), _v3(P, 3), (pw[0], pw[1], pw[2]),
                    (pe[0], pe[1], pe[2]), twist, p[0], p[1], p[2], p[3], p[4], p[5], code, diag,
                    1.0 / math.sqrt(f2), 1.0 / f2, 1.0 / nu2, 1.0 / g2)
    out[0], out[1], out[2], out[3], out[4], out[5] = r[0], r[1], r[2], r[3], r[4], r[5]
    return st


@njit(cache=True, inline="always")
def _perp2(x, a):
    """|x - (x·a) a|² for a unit a (3-tuples)."""
    t = x[0] * a[0] + x[1] * a[1] + x[2] * a[2]
    y0, y1, y2 = x[0] - t * a[0], x[1] - t * a[1], x[2] - t * a[2]
    return y0 * y0 + y1 * y1 + y2 * y2


@njit(cache=True, error_model="numpy")
def ur_core(z1, a, z3, z4, z5, z6, p1, p2, p3, p4, pw, pe, twist, e1, l1, e2, l2, e3, l3, code,
            diag, inv_f, inv_f2, inv_u2, inv_g2):
    """The one formula of the UR separated inverse (singav's extension), on 3-tuples.

    z1, a = z2, z3, z4, z5, z6 the unit joint axes and p1..p4 points on axes 1-4, pw the
    wrist point, pe the tool point (m), all in one frame (any: the rates and factors do not
    depend on it), twist = [v; w] of the tool point in that frame (m/s, rad/s), (e_i, l_i) the
    damping (ε_i, λ0_i) of k_i, code EXACT/DR/EDR (the reciprocal), diag (6,) receives
    [k1, k2, k3, λ1, λ2, λ3];
    inv_f = 1/|z5p|, inv_f2 = 1/|z5p|², inv_u2 = 1/|u2| (1/m), inv_g2 = 1/|u3|² (1/m²), constants
    of the arm (z5 is fixed in link 4 and turns about a with it; u2, u3 are link lengths), so
    a caller that knows them passes them and the formula divides by nothing else. Returns
    (status, rates): status 0 ok, 2 non-finite rates. The caller tests its input (|q_i| ≤
    ANGLE_MAX, |twist_i| ≤ TWIST_MAX: status 1) before: a twist rotated into another frame
    may have a component up to sqrt(3) times the largest input one.

    Steps (docs/ur.md, "Separated inverse"): v_w = v + w × (p_w - p_e);
    q̇1 = (a·v_w) ρ(D1); w_r = w - q̇1 z1; q̇6 = (w_r·n) ρ(D3);
    q̇5 = (w_r·z5p - q̇6 z6·z5p)/|z5p|²; w_a = a·(w_r - q̇5 z5 - q̇6 z6);
    v_o = v_w - q̇1 z1 × (p_w - p1) - w_a a × (p_w - p4);
    q̇2 = s2 (v_o·u3) ρ(D2)/|u2|; q̇3 = s3 (v_o·(a × u3) - s2 q̇2 (u2 + u3)·u3)/|u3|²;
    q̇4 = s4 (w_a - s2 q̇2 - s3 q̇3). Here s2 = 1 (a = z2), s_j = sign(z_j·a).
    """
    vx, vy, vz, wx, wy, wz = twist[0], twist[1], twist[2], twist[3], twist[4], twist[5]
    # step 0: v_w = v_e + w × (p_w - p_e)
    cx, cy, cz = cross3(wx, wy, wz, pw[0] - pe[0], pw[1] - pe[1], pw[2] - pe[2])
    vx, vy, vz = vx + cx, vy + cy, vz + cz
    ax, ay, az = a[0], a[1], a[2]
    z1x, z1y, z1z = z1[0], z1[1], z1[2]
    # shoulder: b1 = z1 × (p_w - p1), D1 = a·b1, q̇1 = (a·v_w) ρ(D1)
    b1x, b1y, b1z = cross3(z1x, z1y, z1z, pw[0] - p1[0], pw[1] - p1[1], pw[2] - p1[2])
    k1 = -(ax * b1x + ay * b1y + az * b1z)
    thd1 = -row_reciprocal(code, k1, e1, l1, diag, 0) * (ax * vx + ay * vy + az * vz)
    # wrist: w_r = w - q̇1 z1; n = a × z5 / |z5p|, D3 = z6·n, q̇6 = (w_r·n) ρ(D3)
    wrx, wry, wrz = wx - thd1 * z1x, wy - thd1 * z1y, wz - thd1 * z1z
    z5x, z5y, z5z = z5[0], z5[1], z5[2]
    z6x, z6y, z6z = z6[0], z6[1], z6[2]
    t = ax * z5x + ay * z5y + az * z5z
    fx, fy, fz = z5x - t * ax, z5y - t * ay, z5z - t * az  # z5p
    nx, ny, nz = cross3(ax, ay, az, z5x, z5y, z5z)
    nx, ny, nz = nx * inv_f, ny * inv_f, nz * inv_f
    k3 = -(z6x * nx + z6y * ny + z6z * nz)
    thd6 = -row_reciprocal(code, k3, e3, l3, diag, 2) * (wrx * nx + wry * ny + wrz * nz)
    thd5 = ((wrx * fx + wry * fy + wrz * fz) - thd6 * (z6x * fx + z6y * fy + z6z * fz)) * inv_f2
    wa = (ax * wrx + ay * wry + az * wrz) - thd5 * t - thd6 * (ax * z6x + ay * z6y + az * z6z)
    # arm: v_o = v_w - q̇1 b1 - w_a a × (p_w - p4), the velocity left to joints 2, 3, 4
    ex, ey, ez = cross3(ax, ay, az, pw[0] - p4[0], pw[1] - p4[1], pw[2] - p4[2])
    vox = vx - thd1 * b1x - wa * ex
    voy = vy - thd1 * b1y - wa * ey
    voz = vz - thd1 * b1z - wa * ez
    ux, uy, uz = p3[0] - p2[0], p3[1] - p2[1], p3[2] - p2[2]
    t = ax * ux + ay * uy + az * uz
    ux, uy, uz = ux - t * ax, uy - t * ay, uz - t * az  # u2
    gx, gy, gz = p4[0] - p3[0], p4[1] - p3[1], p4[2] - p3[2]
    t = ax * gx + ay * gy + az * gz
    gx, gy, gz = gx - t * ax, gy - t * ay, gz - t * az  # u3
    hx, hy, hz = cross3(ux, uy, uz, gx, gy, gz)
    k2 = -(ax * hx + ay * hy + az * hz) * inv_u2
    thd2 = -row_reciprocal(code, k2, e2, l2, diag, 1) * inv_u2 * (vox * gx + voy * gy + voz * gz)
    hx, hy, hz = cross3(ax, ay, az, gx, gy, gz)  # a × u3
    s3 = math.copysign(1.0, ax * z3[0] + ay * z3[1] + az * z3[2])
    s4 = math.copysign(1.0, ax * z4[0] + ay * z4[1] + az * z4[2])
    thd3 = s3 * ((vox * hx + voy * hy + voz * hz)
                 - thd2 * ((ux + gx) * gx + (uy + gy) * gy + (uz + gz) * gz)) * inv_g2
    r = (thd1, thd2, thd3, s4 * (wa - thd2 - s3 * thd3), thd5, thd6)
    return (0 if finite6(r) else 2), r


@njit(cache=True, error_model="numpy")
def separated_ur_cf(Z, P, pw, pe, twist, p, code, out, diag):
    """:func:`ur_cf_rates` as a compiled call (singav's extension, not the paper's).

    Arguments and statuses as :func:`ur_cf_rates`, plus status 3: an argument of the wrong shape
    (Z, P (6, 3); pw, pe (3,); twist, p, out, diag (6,)); the ndim tests are resolved at compile
    time.
    """
    if Z.ndim != 2 or P.ndim != 2 or pw.ndim != 1 or pe.ndim != 1 or twist.ndim != 1:
        return 3
    if p.ndim != 1 or out.ndim != 1 or diag.ndim != 1:
        return 3
    if (Z.shape[0] != 6 or Z.shape[1] != 3 or P.shape[0] != 6 or P.shape[1] != 3
            or pw.shape[0] != 3 or pe.shape[0] != 3 or twist.shape[0] != 6 or p.shape[0] != 6
            or out.shape[0] != 6 or diag.shape[0] != 6):
        return 3
    return ur_cf_rates(Z, P, pw, pe, twist, p, code, out, diag)


@njit(cache=True, error_model="numpy")
def _ur_factors(Z, P, pw, diag):
    out = np.empty(6)
    tw = np.zeros(6)
    ur_cf_rates(Z, P, pw, pw, tw, np.zeros(6), EXACT, out, diag)


def ur_factors(Z: np.ndarray, P: np.ndarray, pw: np.ndarray) -> np.ndarray:
    """Singular factors (k1 (m), k2 (m), k3 (1)) of a UR-pattern arm (singav's extension).

    Evaluated by :func:`ur_cf_rates` itself (the one implementation): k_i = -D_i of the module
    docstring, the DH factors of docs/ur.md on the UR DH convention. Z, P (6, 3), pw (3,) as
    :func:`ur_cf_rates`.

    Raises:
        ValueError: if Z or P is not (6, 3), pw not (3,), or any entry is not finite.
    """
    Z = np.ascontiguousarray(_validate.matrix(Z, (6, 3), "Z"))
    P = np.ascontiguousarray(_validate.matrix(P, (6, 3), "P"))
    pw = np.ascontiguousarray(_validate.vector(pw, 3, "pw"))
    diag = np.empty(6)
    _ur_factors(Z, P, pw, diag)
    return diag[:3].copy()


# ----------------------------------------------------------------------------- planar form
class PlanarLayout(NamedTuple):
    """Named offsets of the constants of :func:`separated_ur_planar` (:func:`planar_constants`).

    singav's own arrangement of the UR form (docs/ur.md, "Planar form"). The geometry is
    written in the *arm-plane frame* W, fixed to link 1: origin on axis 2, W_z = a (the common
    direction of axes 2-4), W_x along u2 at q = 0. In W the arm's joints 2-4 turn about the z
    axis, so the geometry at q needs only planar rotations; the twist is brought into W by
    v_W = M2 Rz(-q1) M1 v.

    Attributes:
        m1: M1 (row-major, 9 entries). m2: M2 (row-major, 9 entries).
        z1: axis 1 in W (3 entries). p1: a point of axis 1 in W (m, 3 entries).
        u2: |u2| (m). u3: u3 at q = 0 (x, y in W, m; 2 entries).
        s3, s4: sign(z_j·a) of axes 3 and 4.
        z5: z5 at q = 0 (3 entries). w4: p_w - p4 at q = 0 (m, 3 entries).
        z6: (A, B, C) with z6 = Rz(φ4) (A cos q5 + B sin q5 + C) in W (9 entries).
        on_axis: 1.0 if the tool point is on axis 6, else 0.0.
        tool_dist: the tool point's signed distance from p_w along z6 (m).
        tool: (A', B', C') with p_e - p_w = Rz(φ4) Rot(z5, q5) (A' cos q6 + B' sin q6 + C')
            for a tool point off axis 6 (9 entries).
        params: the damping [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (6 entries).
        code: the reciprocal code (EXACT, DR, EDR).
        inv: the constants 1/|z5p|, 1/|z5p|², 1/|u2|, 1/|u3|² of :func:`ur_core` (4 entries).
        diag: the diagnostics of a single call (the last six entries).
        size: the length of the array.
    """

    m1: int
    m2: int
    z1: int
    p1: int
    u2: int
    u3: int
    s3: int
    s4: int
    z5: int
    w4: int
    z6: int
    on_axis: int
    tool_dist: int
    tool: int
    params: int
    code: int
    inv: int
    diag: int
    size: int


#: The layout of the planar-form constants.
PLANAR = PlanarLayout(m1=0, m2=9, z1=18, p1=21, u2=24, u3=25, s3=27, s4=28, z5=29, w4=32,
                      z6=35, on_axis=44, tool_dist=45, tool=46, params=55, code=61, inv=62,
                      diag=66, size=72)


@njit(cache=True)
def _m3(c, o, x, y, z):
    """The 3x3 matrix stored row-major at c[o:o+9] times (x, y, z)."""
    return (c[o] * x + c[o + 1] * y + c[o + 2] * z,
            c[o + 3] * x + c[o + 4] * y + c[o + 5] * z,
            c[o + 6] * x + c[o + 7] * y + c[o + 8] * z)


@njit(cache=True)
def _rz(s, co, x, y, z):
    return co * x - s * y, s * x + co * y, z


@njit(cache=True)
def _rod(c, o, s, co):
    """A co + B s + C with (A, B, C) at c[o:o+9]: a constant vector turned about a unit axis."""
    return (c[o] * co + c[o + 3] * s + c[o + 6],
            c[o + 1] * co + c[o + 4] * s + c[o + 7],
            c[o + 2] * co + c[o + 5] * s + c[o + 8])


@njit(cache=True, inline="always", error_model="numpy")
def _planar_rates(q, tw, c, diag):
    """Input test, the sines and cosines of q, then :func:`_planar_core` (single calls; the
    batch loop takes them from :func:`singav._trig.block_sincos`).
    """
    if not (within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX)):
        return 1, NAN6
    s6, c6 = sincos(q[5]) if c[PLANAR.on_axis] == 0.0 else (0.0, 1.0)
    return _planar_core(trig5(q), s6, c6, tw, c, diag)


@njit(cache=True, error_model="numpy")
def _planar_core(t, s6, c6, tw, c, diag):
    """UR geometry at q in the arm-plane frame W, then :func:`ur_core` (singav's extension).

    t = (s1, c1, ..., s5, c5) the sines and cosines of q1..q5, (s6, c6) those of q6 (read only
    for a tool point off axis 6), tw (6,) the tool twist in the base frame, c the constants
    (:data:`PLANAR`).
    """
    L = PLANAR
    s1, c1, s2, c2, s3, c3, s4, c4, s5, c5 = t
    g3, g4 = c[L.s3], c[L.s4]
    # φ3 = q2 + s3 q3, φ4 = φ3 + s4 q4 by angle addition (sin(s q) = s sin q)
    sp3, cp3 = s2 * c3 + c2 * (g3 * s3), c2 * c3 - s2 * (g3 * s3)
    sp4, cp4 = sp3 * c4 + cp3 * (g4 * s4), cp3 * c4 - sp3 * (g4 * s4)
    # the twist in W: v_W = M2 Rz(-q1) M1 v
    x, y, z = _m3(c, L.m1, tw[0], tw[1], tw[2])
    vx, vy, vz = _m3(c, L.m2, c1 * x + s1 * y, c1 * y - s1 * x, z)
    x, y, z = _m3(c, L.m1, tw[3], tw[4], tw[5])
    wx, wy, wz = _m3(c, L.m2, c1 * x + s1 * y, c1 * y - s1 * x, z)
    # joints 2-4: points of axes 3 and 4 (a = W_z; axial parts do not enter the rates)
    u2 = c[L.u2]
    p3 = (u2 * c2, u2 * s2, 0.0)
    ux, uy, _ = _rz(sp3, cp3, c[L.u3], c[L.u3 + 1], 0.0)
    p4 = (p3[0] + ux, p3[1] + uy, 0.0)
    z5 = _rz(sp4, cp4, c[L.z5], c[L.z5 + 1], c[L.z5 + 2])
    x, y, z = _rz(sp4, cp4, c[L.w4], c[L.w4 + 1], c[L.w4 + 2])
    pw = (p4[0] + x, p4[1] + y, z)
    x, y, z = _rod(c, L.z6, s5, c5)
    z6 = _rz(sp4, cp4, x, y, z)
    if c[L.on_axis] != 0.0:
        e = c[L.tool_dist]
        pe = (pw[0] + e * z6[0], pw[1] + e * z6[1], pw[2] + e * z6[2])
    else:
        dx, dy, dz = _rod(c, L.tool, s6, c6)
        k0, k1, k2 = c[L.z5], c[L.z5 + 1], c[L.z5 + 2]  # Rot(z5_0, q5) by Rodrigues
        kx, ky, kz = cross3(k0, k1, k2, dx, dy, dz)
        t = (k0 * dx + k1 * dy + k2 * dz) * (1.0 - c5)
        x, y, z = _rz(sp4, cp4, dx * c5 + kx * s5 + k0 * t, dy * c5 + ky * s5 + k1 * t,
                      dz * c5 + kz * s5 + k2 * t)
        pe = (pw[0] + x, pw[1] + y, pw[2] + z)
    a = (0.0, 0.0, 1.0)
    z3 = (0.0, 0.0, g3)
    z4 = (0.0, 0.0, g4)
    p, v = L.params, L.inv
    return ur_core((c[L.z1], c[L.z1 + 1], c[L.z1 + 2]), a, z3, z4, z5, z6,
                   (c[L.p1], c[L.p1 + 1], c[L.p1 + 2]),
                   (0.0, 0.0, 0.0), p3, p4, pw, pe, (vx, vy, vz, wx, wy, wz),
                   c[p], c[p + 1], c[p + 2], c[p + 3], c[p + 4], c[p + 5], int(c[L.code]),
                   diag, c[v], c[v + 1], c[v + 2], c[v + 3])


#: The batch loop's row, fully inlined (:func:`singav.jit.inlined`).
_planar_row = inlined(_planar_core)


@njit(cache=True, error_model="numpy")
def separated_ur_planar(q, twist, c, out):
    """Separated joint rates of a UR-pattern arm in its planar form (singav's extension).

    q (6,) rad, twist (6,) = [v; w] (m/s, rad/s) of the tool point in the base frame, c from
    :func:`planar_constants` (its last six entries receive the diagnostics [k1, k2, k3, λ1, λ2,
    λ3]), out (6,) the joint rates (rad/s). Status 0 ok, 1 input beyond the accepted bounds,
    2 non-finite output, 3 q or twist not a vector of 6 entries (the statuses of
    :mod:`singav.kernels_common`).
    """
    if q.ndim != 1 or twist.ndim != 1:
        return 3
    if q.shape[0] != 6 or twist.shape[0] != 6:
        return 3
    st, r = _planar_rates(q, twist, c, c[PLANAR.diag:PLANAR.size])
    out[0], out[1], out[2], out[3], out[4], out[5] = r[0], r[1], r[2], r[3], r[4], r[5]
    return st


@njit(cache=True, error_model="numpy")
def separated_ur_planar_batch(Q, TWIST, c, OUT, DIAG):
    """Row-wise :func:`separated_ur_planar`; returns the first failing row's status (or 0).

    Q, TWIST, OUT (N, 6); DIAG (N, 6) receives the diagnostics per row, or (1, 6) as scratch.
    """
    return batch_rows(Q, TWIST, c, OUT, DIAG, _planar_row,
                      5 if c[PLANAR.on_axis] != 0.0 else 6, -1)


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x)


def planar_constants(Z0: np.ndarray, P0: np.ndarray, pw0: np.ndarray, pe0: np.ndarray,
                     p: np.ndarray, code: int) -> np.ndarray:
    """The constant array of :func:`separated_ur_planar` from the geometry at q = 0.

    Args:
        Z0: (6, 3) joint axes (positive senses) at q = 0, base frame.
        P0: (6, 3) points on them at q = 0 (m).
        pw0: (3,) the wrist point at q = 0 (m).
        pe0: (3,) the tool point at q = 0 (m).
        p: (6,) damping [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3].
        code: the reciprocal code EXACT, DR or EDR.

    The form takes axes 3 and 4 as ±a exactly (a = z2), as the coordinate-free kernel does;
    the family checks it against that kernel when it builds the form.
    """
    Z0, P0 = np.asarray(Z0, float), np.asarray(P0, float)
    z1, a = Z0[0], Z0[1]
    e = (P0[2] - P0[1]) - ((P0[2] - P0[1]) @ a) * a
    u2 = float(np.linalg.norm(e))
    e = e / u2
    f = np.cross(a, e)
    W = np.column_stack([e, f, a])
    cand = min((e, f, a), key=lambda v: abs(v @ z1))  # x_b: the least parallel to z1
    xb = _unit(cand - (cand @ z1) * z1)
    RB = np.column_stack([xb, np.cross(z1, xb), z1])
    L = PLANAR
    c = np.zeros(L.size)
    c[L.m1:L.m1 + 9] = RB.T.reshape(9)
    c[L.m2:L.m2 + 9] = (W.T @ RB).reshape(9)
    o = P0[1]
    c[L.z1:L.z1 + 3] = W.T @ z1
    c[L.p1:L.p1 + 3] = W.T @ (P0[0] - o)
    c[L.u2] = u2
    u3 = W.T @ (P0[3] - P0[2])
    c[L.u3:L.u3 + 2] = u3[:2]
    g3, g4 = math.copysign(1.0, Z0[2] @ a), math.copysign(1.0, Z0[3] @ a)
    c[L.s3], c[L.s4] = g3, g4
    k5 = W.T @ Z0[4]
    c[L.z5:L.z5 + 3] = k5
    c[L.w4:L.w4 + 3] = W.T @ (pw0 - o) - np.array([u2 + u3[0], u3[1], 0.0])

    def turned(k: np.ndarray, v: np.ndarray) -> np.ndarray:  # (A, B, C) of Rodrigues
        C = k * (k @ v)
        return np.concatenate([v - C, np.cross(k, v), C])

    k6 = W.T @ Z0[5]
    c[L.z6:L.z6 + 9] = turned(k5, k6)
    d = W.T @ (pe0 - pw0)
    ed = float(d @ k6)
    on_axis = float(np.linalg.norm(d - ed * k6)) <= 1e-15 * max(1.0, float(np.linalg.norm(d)))
    c[L.on_axis] = 1.0 if on_axis else 0.0
    c[L.tool_dist] = ed
    c[L.tool:L.tool + 9] = turned(k6, d)
    c[L.params:L.params + 6] = p
    c[L.code] = code
    f2 = float(k5[0] ** 2 + k5[1] ** 2)  # |z5p|² (W_z = a)
    g2 = float(u3[0] ** 2 + u3[1] ** 2)  # |u3|²
    c[L.inv:L.inv + 4] = [1.0 / math.sqrt(f2), 1.0 / f2, 1.0 / u2, 1.0 / g2]
    return c


# ----------------------------------------------------------------------------- chain form
class URChainLayout(NamedTuple):
    """Named offsets of the constants of :func:`separated_ur` (:func:`ur_constants`).

    Entries ``[0, CHAIN.size)`` are the chain array (:data:`singav.arms.chain.CHAIN`; its wrist
    point is p_w, on axis 6). One array: each argument of a compiled call costs its dispatcher
    a type lookup.

    Attributes:
        params: p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (m, m, m, m, 1, 1; 6 entries).
        code: the reciprocal code (EXACT, DR, EDR).
        on_axis: 1.0 if the tool point lies on axis 6 (chain frame 6: x = y = 0 exactly).
        scratch: Z (18), P (18), p_w (3), p_e (3) of a single call (42 entries).
        diag: the diagnostics [k1, k2, k3, λ1, λ2, λ3] of the last single call (the last six).
        size: the length of the array.
    """

    params: int
    code: int
    on_axis: int
    scratch: int
    diag: int
    size: int


#: The layout of the UR chain-form constants.
UR_CHAIN = URChainLayout(params=CHAIN.size, code=CHAIN.size + 6, on_axis=CHAIN.size + 7,
                         scratch=CHAIN.size + 8, diag=CHAIN.size + 50, size=CHAIN.size + 56)
#: Offset of joint k's placement (k = 0..5) in the chain array: R_k row-major, then t_k.
_J = tuple(k * CHAIN.stride for k in range(6))


@njit(cache=True)
def _ur_geometry(q, c, Z, P, pw, pe):
    """What :func:`ur_cf_rates` reads, by the shortest route (singav's own arrangement).

    The same quantities as :func:`singav.arms.chain.chain_geometry` (Z all six axes, P rows
    0-4, p_w, p_e; base frame, m), with three savings: the base rotation is the identity
    (T_1 = C_1 Rz(q1)); p_w lies on axis 6 (chain frame 6: (0, 0, w)), so p_w = p6 + w z6 and
    z6 = R5 R_6 e_z need no angle of joint 6; with the tool point on axis 6 (flag
    ``UR_CHAIN.on_axis``) p_e = p6 + e z6 likewise, so joint 6's sine and cosine are never
    formed.
    """
    o = _J[0]
    s, co = math.sin(q[0]), math.cos(q[0])
    r02, r12, r22 = c[o + 2], c[o + 5], c[o + 8]
    r00, r01 = co * c[o] + s * c[o + 1], co * c[o + 1] - s * c[o]
    r10, r11 = co * c[o + 3] + s * c[o + 4], co * c[o + 4] - s * c[o + 3]
    r20, r21 = co * c[o + 6] + s * c[o + 7], co * c[o + 7] - s * c[o + 6]
    t = o + CHAIN.trans
    px, py, pz = c[t], c[t + 1], c[t + 2]
    Z[0, 0], Z[0, 1], Z[0, 2] = r02, r12, r22
    P[0, 0], P[0, 1], P[0, 2] = px, py, pz
    for k in range(1, 5):
        px, py, pz = move(c, k * CHAIN.stride + CHAIN.trans, r00, r01, r02, r10, r11, r12,
                          r20, r21, r22, px, py, pz)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turn(
            c, k * CHAIN.stride, q[k], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        Z[k, 0], Z[k, 1], Z[k, 2] = r02, r12, r22
        P[k, 0], P[k, 1], P[k, 2] = px, py, pz
    o = _J[5]
    px, py, pz = move(c, o + CHAIN.trans, r00, r01, r02, r10, r11, r12, r20, r21, r22,
                      px, py, pz)
    z0 = r00 * c[o + 2] + r01 * c[o + 5] + r02 * c[o + 8]  # z6 = R5 R_6 e_z
    z1 = r10 * c[o + 2] + r11 * c[o + 5] + r12 * c[o + 8]
    z2 = r20 * c[o + 2] + r21 * c[o + 5] + r22 * c[o + 8]
    Z[5, 0], Z[5, 1], Z[5, 2] = z0, z1, z2
    P[5, 0], P[5, 1], P[5, 2] = px, py, pz
    w = c[CHAIN.wrist + 2]
    pw[0], pw[1], pw[2] = px + w * z0, py + w * z1, pz + w * z2
    if c[UR_CHAIN.on_axis] != 0.0:
        e = c[CHAIN.tool + CHAIN.trans + 2]
        pe[0], pe[1], pe[2] = px + e * z0, py + e * z1, pz + e * z2
    else:
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turn(
            c, o, q[5], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        pe[0], pe[1], pe[2] = move(c, CHAIN.tool + CHAIN.trans, r00, r01, r02, r10, r11, r12,
                                   r20, r21, r22, px, py, pz)


@njit(cache=True, inline="always", error_model="numpy")
def _ur_rates(q, tw, c, out, diag, Z, P, pw, pe):
    """UR geometry at q, then the coordinate-free UR rates (singav's extension)."""
    L = UR_CHAIN
    if not (within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX)):
        return 1
    _ur_geometry(q, c, Z, P, pw, pe)
    return ur_cf_rates(Z, P, pw, pe, tw, c[L.params:L.params + 6], int(c[L.code]), out, diag)


@njit(cache=True, error_model="numpy")
def separated_ur(q, twist, c, out):
    """Separated joint rates of a UR-pattern chain at one configuration (singav's extension).

    q (6,) rad, twist (6,) = [v; w] (m/s, rad/s) of the tool point in the base frame, c from
    :func:`ur_constants` (its last six entries receive the diagnostics [k1, k2, k3, λ1, λ2,
    λ3]), out (6,) the joint rates (rad/s). Status 0 ok, 1 non-finite input, 2 non-finite
    output (exact reciprocal at |k| < SINGULAR_TOL), 3 q or twist not a vector of 6 entries:
    the statuses of :mod:`singav.kernels_common`.
    """
    L = UR_CHAIN
    if q.ndim != 1 or twist.ndim != 1:
        return 3
    if q.shape[0] != 6 or twist.shape[0] != 6:
        return 3
    s = c[L.scratch:L.diag]
    return _ur_rates(q, twist, c, out, c[L.diag:L.size], s[0:18].reshape((6, 3)),
                     s[18:36].reshape((6, 3)), s[36:39], s[39:42])


#: The batch loop's row, fully inlined (:func:`singav.jit.inlined`).
_ur_row = inlined(_ur_rates)


@njit(cache=True, error_model="numpy")
def separated_ur_batch(Q, TWIST, c, OUT, DIAG):
    """Row-wise :func:`separated_ur`; returns the first failing row's status (or 0).

    Q, TWIST, OUT (N, 6); DIAG (N, 6) receives the diagnostics per row, or (1, 6) as scratch
    when they are not wanted.
    """
    status = 0
    full = DIAG.shape[0] == Q.shape[0]
    Z = np.empty((6, 3))
    P = np.empty((6, 3))
    pw = np.empty(3)
    pe = np.empty(3)
    for i in range(Q.shape[0]):
        s = _ur_row(Q[i], TWIST[i], c, OUT[i], DIAG[i] if full else DIAG[0], Z, P, pw, pe)
        if s != 0 and status == 0:
            status = s
    return status


def ur_constants(chain: ChainData, p: ArrayLike, code: int) -> Array:
    """The constant array (layout :data:`UR_CHAIN`) of :func:`separated_ur`.

    Args:
        chain: from :func:`singav.arms.chain.chain_from_model` with the wrist point p_w.
        p: [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (m, m, m, m, 1, 1), finite and ≥ 0.
        code: the reciprocal code EXACT, DR or EDR (:mod:`singav.reciprocals`).

    Raises:
        ValueError: naming the bad argument.
    """
    L = UR_CHAIN
    p = check_chain_damping(chain, p, code)
    c = np.zeros(L.size)
    c[:CHAIN.size] = chain.data
    c[L.params:L.params + 6] = p
    c[L.code] = code
    t = chain.data[CHAIN.tool + CHAIN.trans:CHAIN.tool + CHAIN.stride]
    c[L.on_axis] = 1.0 if t[0] == 0.0 and t[1] == 0.0 else 0.0
    return c
