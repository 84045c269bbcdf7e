"""Kinematics of SRS 7-DOF arms (KUKA LBR iiwa): FK, Jacobian, arm angle ψ, its Jacobian, IK.

**singav's own extension, not the paper's** (docs/srs.md). Compiled with numba; one formula of
the arm's geometry (:func:`frame1`) serves the forward kinematics, the Jacobian, the arm angle,
the factors and the separated inverse (:mod:`singav.arms.srs.kernels`).

Canonical SRS convention (docs/srs.md, eq. 1). Joint angles θ_i = s_i q_i + o_i (signs s_i = ±1,
offsets o_i in rad: the URDF's q mapped onto the convention; :mod:`singav.arms.srs.pattern`).
The base frame {0} (rotation R_b in the URDF root, origin the shoulder point S) has z0 along
axis 1, and

    R_0i = R_b Rz(θ1) Ry(θ2) Rz(θ3) Ry(θ4) Rz(θ5) Ry(θ6) Rz(θ7)   (first i factors)
    E - S = d_se z3,  W - E = d_ew z5,  p - W = R_07 t,  R_tool = R_07 R_t

with z_i the axis of joint i (z1, z3, z5, z7 the z axes and z2, z4, z6 the y axes of the
frames), S the shoulder (axes 1, 2, 3 meet), E the elbow (axes 3, 4, 5), W the wrist (5, 6, 7),
t and R_t the tool frame in link 7. The formulas work in frame {1} = R_b Rz(θ1) (z0 = e_z there);
quantities named "frame 1" below are in that frame.

Arm angle (docs/srs.md, eq. 2): u = (W - S)/|W - S|, e = (E - S) - u ((E - S)·u),
r = z0 - u (z0·u), ψ = atan2(u·(r × e), r·e). Singular places of this parametrisation (not of
the arm): u ∥ z0 (r = 0, the wrist point on axis 1; reported as the reference factor
k_ref = |u × z0| = 0), and e = 0 (elbow stretched or folded, sin θ4 = 0), where singav extends
ψ by continuity within the elbow branch: ê = -σ4 (z4 × u), σ4 = sign(sin θ4) (+1 at 0), which
equals e/|e| wherever e ≠ 0 (eq. 3).

Constant array ``c`` (the geometry; :func:`geometry_constants`): c[0:9] R_b (row-major),
c[9:12] S (m), c[12] d_se, c[13] d_ew (m), c[14:21] s_i, c[21:28] o_i (rad), c[28:31] t (m),
c[31] 1.0 if t lies on axis 7 (t_x = t_y = 0: θ7 is then not needed for positions), c[32:41]
R_t (row-major), c[41] 1/(d_se d_ew) (1/m²). The separated inverse appends its own entries.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav._trig import sincos

if TYPE_CHECKING:
    from singav.arms.srs.pattern import SRSGeometry

Array = NDArray[np.float64]

# offsets into the constant array (module docstring)
RB, SHOULDER, DSE, DEW, SIGNS, OFFS = 0, 9, 12, 13, 14, 21
TOOL_T, ON_AXIS, TOOL_R, INV_DD = 28, 31, 32, 41
#: Size of the geometry part of the constant array (module docstring).
GEOM_SIZE = 42
#: Below this reference factor |u × z0| (1) the arm angle is reported undefined (NaN; the
#: Python functions raise): the exact reciprocal's own threshold, singav.reciprocals.SINGULAR_TOL.
PSI_TOL = 1e-12
# IK statuses
IK_OK, IK_INPUT, IK_REACH, IK_REFERENCE = 0, 1, 2, 3


def geometry_constants(R_b: ArrayLike, S: ArrayLike, d_se: float, d_ew: float, signs: ArrayLike,
                       offsets: ArrayLike, t: ArrayLike, R_t: ArrayLike) -> Array:
    """The constant array of the geometry (layout: module docstring).

    Args:
        R_b: (3, 3) the canonical base frame in the URDF root (rotation).
        S: (3,) the shoulder point in the root (m).
        d_se: upper arm |E - S| (m), > 0.
        d_ew: forearm |W - E| (m), > 0.
        signs: (7,) s_i = ±1.
        offsets: (7,) o_i (rad).
        t: (3,) the tool point from W in the canonical link-7 frame (m).
        R_t: (3, 3) the tool frame's rotation in the canonical link-7 frame.
    """
    c = np.zeros(GEOM_SIZE)
    c[RB:RB + 9] = np.asarray(R_b, dtype=float).reshape(9)
    c[SHOULDER:SHOULDER + 3] = S
    c[DSE], c[DEW] = d_se, d_ew
    c[SIGNS:SIGNS + 7] = signs
    c[OFFS:OFFS + 7] = offsets
    t = np.asarray(t, dtype=float)
    c[TOOL_T:TOOL_T + 3] = t
    c[ON_AXIS] = 1.0 if t[0] == 0.0 and t[1] == 0.0 else 0.0
    c[TOOL_R:TOOL_R + 9] = np.asarray(R_t, dtype=float).reshape(9)
    c[INV_DD] = 1.0 / (d_se * d_ew)
    return c


# ----------------------------------------------------------------------------- 3-vectors
@njit(cache=True, inline="always")
def lin(a, x, b, y):
    """A x + b y for 3-tuples x, y."""
    return a * x[0] + b * y[0], a * x[1] + b * y[1], a * x[2] + b * y[2]


@njit(cache=True, inline="always")
def dot(x, y):
    """The dot product x · y of two 3-tuples."""
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


@njit(cache=True, inline="always")
def cross(x, y):
    """The cross product x × y of two 3-tuples."""
    return x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]


@njit(cache=True, inline="always")
def to_root(c, s1, c1, x):
    """A frame-1 vector in the URDF root: R_b Rz(θ1) x."""
    a, b, z = c1 * x[0] - s1 * x[1], s1 * x[0] + c1 * x[1], x[2]
    return (c[0] * a + c[1] * b + c[2] * z, c[3] * a + c[4] * b + c[5] * z,
            c[6] * a + c[7] * b + c[8] * z)


@njit(cache=True, inline="always")
def from_root(c, s1, c1, x0, x1, x2):
    """A root vector in frame 1: Rz(-θ1) R_bᵀ x."""
    a = c[0] * x0 + c[3] * x1 + c[6] * x2
    b = c[1] * x0 + c[4] * x1 + c[7] * x2
    z = c[2] * x0 + c[5] * x1 + c[8] * x2
    return c1 * a + s1 * b, c1 * b - s1 * a, z


# ----------------------------------------------------------------------------- geometry
@njit(cache=True, inline="always")
def trig7(q, c):
    """(sin θ1, cos θ1, ..., sin θ7, cos θ7) with θ_i = s_i q_i + o_i (single calls; the batch
    loop takes them from :func:`singav.kernels_common.block_sincos`).
    """
    s1, c1 = sincos(c[SIGNS] * q[0] + c[OFFS])
    s2, c2 = sincos(c[SIGNS + 1] * q[1] + c[OFFS + 1])
    s3, c3 = sincos(c[SIGNS + 2] * q[2] + c[OFFS + 2])
    s4, c4 = sincos(c[SIGNS + 3] * q[3] + c[OFFS + 3])
    s5, c5 = sincos(c[SIGNS + 4] * q[4] + c[OFFS + 4])
    s6, c6 = sincos(c[SIGNS + 5] * q[5] + c[OFFS + 5])
    s7, c7 = sincos(c[SIGNS + 6] * q[6] + c[OFFS + 6])
    return s1, c1, s2, c2, s3, c3, s4, c4, s5, c5, s6, c6, s7, c7


@njit(cache=True, inline="always")
def frame1(t, c):
    """The arm's geometry in frame 1 (docs/srs.md, eq. 1), from the sines and cosines t.

    Returns (z3, z4, x4, z5, x5, z6, z7, D, e): the unit axes z3 (upper arm), z4 (elbow), z5
    (forearm), z6, z7, the x axes x4 = z4 × z5 and x5 of frames 4 and 5, D = W - S (m) and
    e = p - W (the tool point from the wrist, m). θ7 (t[12], t[13]) is read only for a tool
    point off axis 7.
    """
    s1, c1, s2, c2, s3, c3, s4, c4, s5, c5, s6, c6, s7, c7 = t
    # R_13 = Ry(θ2) Rz(θ3): columns x3, y3 = z4, z3
    x3 = (c2 * c3, s3, -s2 * c3)
    z4 = (-c2 * s3, c3, s2 * s3)
    z3 = (s2, 0.0, c2)
    # R_14 = R_13 Ry(θ4): x4, z4, z5; R_15 = R_14 Rz(θ5): x5, z6, z5; z7 = R_16 e_z
    x4 = lin(c4, x3, -s4, z3)
    z5 = lin(s4, x3, c4, z3)
    x5 = lin(c5, x4, s5, z4)
    z6 = lin(-s5, x4, c5, z4)
    z7 = lin(s6, x5, c6, z5)
    D = lin(c[DSE], z3, c[DEW], z5)
    if c[ON_AXIS] != 0.0:
        tz = c[TOOL_T + 2]
        e = (tz * z7[0], tz * z7[1], tz * z7[2])
    else:
        x6 = lin(c6, x5, -s6, z5)
        x7 = lin(c7, x6, s7, z6)
        y7 = lin(-s7, x6, c7, z6)
        a = lin(c[TOOL_T], x7, c[TOOL_T + 1], y7)
        tz = c[TOOL_T + 2]
        e = (a[0] + tz * z7[0], a[1] + tz * z7[1], a[2] + tz * z7[2])
    return z3, z4, x4, z5, x5, z6, z7, D, e


@njit(cache=True, inline="always")
def reference_factor(D):
    """(k_ref, ρ², n2): k_ref = |u × z0| = sqrt(n2)/ρ (1), ρ² = |D|², n2 = |D × z0|² (m²)."""
    n2 = D[0] * D[0] + D[1] * D[1]
    r2 = n2 + D[2] * D[2]
    return math.sqrt(n2 / r2), r2, n2


@njit(cache=True, inline="always")
def elbow_branch(c, s4):
    """σ4 = sign(sin θ4) of eq. 3, with sin θ4 = 0 counted on the branch k_elbow = s4 sin θ4 ≥ 0
    (the branch flag of :func:`branch_flags`, +1 at 0).
    """
    g = c[SIGNS + 3]
    return g if g * s4 >= 0.0 else -g


@njit(cache=True, inline="always")
def arm_angle_from(z4, D, sig):
    """ψ (rad) from the frame-1 elbow axis z4, D = W - S and the elbow branch σ4
    (:func:`elbow_branch`; eq. 3): with ê = -σ4 (z4 × u), u·(r × ê) = σ4 z4·z0 and r·ê =
    σ4 (z4_y u_x - z4_x u_y), so ψ = atan2(σ4 ρ z4_z, σ4 (z4_y D_x - z4_x D_y)). NaN where
    k_ref < :data:`PSI_TOL`.
    """
    k, r2, _ = reference_factor(D)
    if not k >= PSI_TOL:
        return math.nan
    return math.atan2(sig * math.sqrt(r2) * z4[2], sig * (z4[1] * D[0] - z4[0] * D[1]))


@njit(cache=True, inline="always")
def factors_from(t, c, D):
    """(k_shoulder, k_elbow, k_wrist, k_ref) = (s2 sin θ2, s4 sin θ4, s6 sin θ6, |u × z0|):
    the sines in the arm's own sign convention (sin q_j where o_j = 0), and the reference
    factor of the arm angle (1, all four).
    """
    k, _, _ = reference_factor(D)
    return c[SIGNS + 1] * t[2], c[SIGNS + 3] * t[6], c[SIGNS + 5] * t[10], k


# ----------------------------------------------------------------------------- compiled calls
@njit(cache=True)
def fk_into(q, c, R, p):
    """Tool frame at q: R (3, 3) and p (3,) (m) in the URDF root (eq. 1)."""
    t = trig7(q, c)
    s1, c1 = t[0], t[1]
    s6, c6, s7, c7 = t[10], t[11], t[12], t[13]
    z3, z4, x4, z5, x5, z6, z7, D, e = frame1(t, c)
    x6 = lin(c6, x5, -s6, z5)
    x7 = to_root(c, s1, c1, lin(c7, x6, s7, z6))
    y7 = to_root(c, s1, c1, lin(-s7, x6, c7, z6))
    z7r = to_root(c, s1, c1, z7)
    w = to_root(c, s1, c1, (D[0] + e[0], D[1] + e[1], D[2] + e[2]))
    for i in range(3):
        p[i] = c[SHOULDER + i] + w[i]
        for j in range(3):  # R = R_07 R_t
            R[i, j] = (x7[i] * c[TOOL_R + j] + y7[i] * c[TOOL_R + 3 + j]
                       + z7r[i] * c[TOOL_R + 6 + j])


@njit(cache=True)
def points_into(q, c, P):
    """S, E, W and the tool point (rows of P (4, 3), m) in the URDF root."""
    t = trig7(q, c)
    s1, c1 = t[0], t[1]
    z3, z4, x4, z5, x5, z6, z7, D, e = frame1(t, c)
    E = to_root(c, s1, c1, (c[DSE] * z3[0], c[DSE] * z3[1], c[DSE] * z3[2]))
    W = to_root(c, s1, c1, D)
    Pt = to_root(c, s1, c1, (D[0] + e[0], D[1] + e[1], D[2] + e[2]))
    for i in range(3):
        P[0, i] = c[SHOULDER + i]
        P[1, i] = c[SHOULDER + i] + E[i]
        P[2, i] = c[SHOULDER + i] + W[i]
        P[3, i] = c[SHOULDER + i] + Pt[i]


@njit(cache=True, inline="always")
def _column(J, k, c, s1, c1, z, r):
    """Column k of J: s_k [z × r; z] (frame-1 axis z, r = tool point minus a point of the axis)
    in the root.
    """
    g = c[SIGNS + k]
    a = to_root(c, s1, c1, cross(z, r))
    b = to_root(c, s1, c1, z)
    for i in range(3):
        J[i, k] = g * a[i]
        J[3 + i, k] = g * b[i]


@njit(cache=True)
def jacobian_into(q, c, J):
    """Geometric Jacobian (6, 7) of the tool point, rows [v; w], URDF root (Pinocchio's
    LOCAL_WORLD_ALIGNED), columns per q_i (the signs s_i included).
    """
    t = trig7(q, c)
    s1, c1 = t[0], t[1]
    z3, z4, x4, z5, x5, z6, z7, D, e = frame1(t, c)
    p = (D[0] + e[0], D[1] + e[1], D[2] + e[2])  # tool point from S (frame 1)
    pe = (p[0] - c[DSE] * z3[0], p[1] - c[DSE] * z3[1], p[2] - c[DSE] * z3[2])  # from E
    _column(J, 0, c, s1, c1, (0.0, 0.0, 1.0), p)
    _column(J, 1, c, s1, c1, (0.0, 1.0, 0.0), p)
    _column(J, 2, c, s1, c1, z3, p)
    _column(J, 3, c, s1, c1, z4, pe)
    _column(J, 4, c, s1, c1, z5, e)
    _column(J, 5, c, s1, c1, z6, e)
    _column(J, 6, c, s1, c1, z7, e)


@njit(cache=True)
def arm_angle_c(q, c):
    """ψ(q) (rad, eq. 3); NaN where the reference factor |u × z0| < :data:`PSI_TOL`."""
    t = trig7(q, c)
    z3, z4, x4, z5, x5, z6, z7, D, e = frame1(t, c)
    return arm_angle_from(z4, D, elbow_branch(c, t[6]))


@njit(cache=True)
def arm_angle_jacobian_into(q, c, out):
    """Jψ (7,) into ``out``, dψ/dt = Jψ q̇ (rad per rad; eq. 8).

    With ρ = |D|, n2 = D_x² + D_y² (frame 1),

        Jψ_j = s_j (ρ/n2) (D_x z_jx + D_y z_jy)          j = 1, 2, 3 (0 for j = 1)
        Jψ_4 = s_4 d_ew D_z (D_y x4_x - D_x x4_y)/(ρ n2)
        Jψ_5 = Jψ_6 = Jψ_7 = 0.

    NaN entries where the reference factor < :data:`PSI_TOL` (ψ undefined).
    """
    t = trig7(q, c)
    z3, z4, x4, z5, x5, z6, z7, D, e = frame1(t, c)
    k, r2, n2 = reference_factor(D)
    for j in range(7):
        out[j] = 0.0
    if not k >= PSI_TOL:
        for j in range(4):
            out[j] = math.nan
        return
    rho = math.sqrt(r2)
    g = rho / n2
    out[1] = c[SIGNS + 1] * g * D[1]
    out[2] = c[SIGNS + 2] * g * (D[0] * z3[0] + D[1] * z3[1])
    out[3] = c[SIGNS + 3] * c[DEW] * D[2] * (D[1] * x4[0] - D[0] * x4[1]) / (rho * n2)


@njit(cache=True)
def factors_into(q, c, out):
    """(k_shoulder, k_elbow, k_wrist, k_ref) into out (4,) (:func:`factors_from`)."""
    t = trig7(q, c)
    z3, z4, x4, z5, x5, z6, z7, D, e = frame1(t, c)
    k = factors_from(t, c, D)
    for i in range(4):
        out[i] = k[i]


@njit(cache=True, inline="always")
def _zyz(R, sig):
    """(a, b, g) with R = Rz(a) Ry(b) Rz(g) and sign(sin b) = sig (eq. 7). a = atan2(σ R12,
    σ R02) (a = 0 where |sin b| ≤ 1e-15, the Euler singularity: only a + g or a - g is
    defined), b = atan2(σ sqrt(R02² + R12²), R22), then g from the rest, Ry(b)ᵀ Rz(a)ᵀ R =
    Rz(g), so that the three reproduce R to rounding even where a is ill-conditioned.
    """
    h = math.sqrt(R[0][2] * R[0][2] + R[1][2] * R[1][2])
    b = math.atan2(sig * h, R[2][2])
    a = math.atan2(sig * R[1][2], sig * R[0][2]) if h > 1e-15 else 0.0
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    a00 = ca * R[0][0] + sa * R[1][0]
    a10 = -sa * R[0][0] + ca * R[1][0]
    return a, b, math.atan2(a10, cb * a00 - sb * R[2][0])


@njit(cache=True, inline="always")
def _mm(A, B, ta, tb):
    """A B for 3x3 tuples of rows, each transposed first if ta / tb (compile-time booleans)."""
    def a(i, k):
        return A[k][i] if ta else A[i][k]

    def b(k, j):
        return B[j][k] if tb else B[k][j]

    return ((a(0, 0) * b(0, 0) + a(0, 1) * b(1, 0) + a(0, 2) * b(2, 0),
             a(0, 0) * b(0, 1) + a(0, 1) * b(1, 1) + a(0, 2) * b(2, 1),
             a(0, 0) * b(0, 2) + a(0, 1) * b(1, 2) + a(0, 2) * b(2, 2)),
            (a(1, 0) * b(0, 0) + a(1, 1) * b(1, 0) + a(1, 2) * b(2, 0),
             a(1, 0) * b(0, 1) + a(1, 1) * b(1, 1) + a(1, 2) * b(2, 1),
             a(1, 0) * b(0, 2) + a(1, 1) * b(1, 2) + a(1, 2) * b(2, 2)),
            (a(2, 0) * b(0, 0) + a(2, 1) * b(1, 0) + a(2, 2) * b(2, 0),
             a(2, 0) * b(0, 1) + a(2, 1) * b(1, 1) + a(2, 2) * b(2, 1),
             a(2, 0) * b(0, 2) + a(2, 1) * b(1, 2) + a(2, 2) * b(2, 2)))


@njit(cache=True, inline="always")
def _cols(a, b, g):
    """The 3x3 matrix (tuple of rows) with columns a, b, g."""
    return (a[0], b[0], g[0]), (a[1], b[1], g[1]), (a[2], b[2], g[2])


@njit(cache=True, inline="always")
def _wrap(x):
    """X mapped into [-π, π)."""
    return x - 2.0 * math.pi * math.floor((x + math.pi) / (2.0 * math.pi))


@njit(cache=True)
def ik_into(R, p, psi, flags, c, q):
    """Closed-form IK for a tool pose (R (3, 3), p (3,) in the root) and an arm angle ψ (rad)
    with branch flags (3,) = signs of (k_shoulder, k_elbow, k_wrist) (±1); q (7,) receives the
    joint angles wrapped into [-π, π) (docs/srs.md, "Inverse kinematics"). Returns 0 ok, 1
    non-finite input, 2 the wrist point out of reach (|W - S| outside [|d_se - d_ew|, d_se +
    d_ew]), 3 the wrist point on the reference axis (ψ undefined).
    """
    for i in range(3):
        if not (math.isfinite(p[i]) and math.isfinite(R[i, 0]) and math.isfinite(R[i, 1])
                and math.isfinite(R[i, 2])):
            return IK_INPUT
    if not math.isfinite(psi):
        return IK_INPUT
    dse, dew = c[DSE], c[DEW]
    # canonical (frame 0): R_07 = R_bᵀ R R_tᵀ, D = W - S = R_bᵀ (p - S) - R_07 t
    Rb = ((c[0], c[1], c[2]), (c[3], c[4], c[5]), (c[6], c[7], c[8]))
    Rt = ((c[TOOL_R], c[TOOL_R + 1], c[TOOL_R + 2]), (c[TOOL_R + 3], c[TOOL_R + 4],
          c[TOOL_R + 5]), (c[TOOL_R + 6], c[TOOL_R + 7], c[TOOL_R + 8]))
    Rr = ((R[0, 0], R[0, 1], R[0, 2]), (R[1, 0], R[1, 1], R[1, 2]), (R[2, 0], R[2, 1], R[2, 2]))
    R07 = _mm(_mm(Rb, Rr, True, False), Rt, False, True)
    dx, dy, dz = p[0] - c[SHOULDER], p[1] - c[SHOULDER + 1], p[2] - c[SHOULDER + 2]
    tx, ty, tz = c[TOOL_T], c[TOOL_T + 1], c[TOOL_T + 2]
    D = (Rb[0][0] * dx + Rb[1][0] * dy + Rb[2][0] * dz
         - (R07[0][0] * tx + R07[0][1] * ty + R07[0][2] * tz),
         Rb[0][1] * dx + Rb[1][1] * dy + Rb[2][1] * dz
         - (R07[1][0] * tx + R07[1][1] * ty + R07[1][2] * tz),
         Rb[0][2] * dx + Rb[1][2] * dy + Rb[2][2] * dz
         - (R07[2][0] * tx + R07[2][1] * ty + R07[2][2] * tz))
    r2 = dot(D, D)
    rho = math.sqrt(r2)
    c4 = (r2 - dse * dse - dew * dew) / (2.0 * dse * dew)
    if c4 > 1.0 + 1e-12 or c4 < -1.0 - 1e-12:
        return IK_REACH
    c4 = min(1.0, max(-1.0, c4))
    sg2 = c[SIGNS + 1] * flags[0]
    sg4 = c[SIGNS + 3] * flags[1]
    sg6 = c[SIGNS + 5] * flags[2]
    s4 = sg4 * math.sqrt(1.0 - c4 * c4)
    th4 = math.atan2(s4, c4)
    # the target frame F = [u, ê, u × ê] (eq. 2) and the same frame in link 3, F' (eq. 3)
    u = (D[0] / rho, D[1] / rho, D[2] / rho)
    nr = math.sqrt(u[0] * u[0] + u[1] * u[1])
    if not nr >= PSI_TOL:
        return IK_REFERENCE
    cz = u[2]
    rh = (-cz * u[0] / nr, -cz * u[1] / nr, nr)  # (z0 - u (z0·u))/|r|, |r| = nr
    sh = cross(u, rh)
    sp, cp = math.sin(psi), math.cos(psi)
    eh = lin(cp, rh, sp, sh)
    nh = cross(u, eh)
    up = (dew * s4 / rho, 0.0, (dse + dew * c4) / rho)
    ep = (-sg4 * up[2], 0.0, sg4 * up[0])  # -σ4 (e_y × u'), σ4 the flag's branch
    npv = cross(up, ep)
    R03 = _mm(_cols(u, eh, nh), _cols(up, ep, npv), False, True)  # F F'ᵀ
    th1, th2, th3 = _zyz(R03, sg2)
    # R_04 = R_03 Ry(θ4); R_47 = R_04ᵀ R_07
    R04 = ((R03[0][0] * c4 - R03[0][2] * s4, R03[0][1], R03[0][0] * s4 + R03[0][2] * c4),
           (R03[1][0] * c4 - R03[1][2] * s4, R03[1][1], R03[1][0] * s4 + R03[1][2] * c4),
           (R03[2][0] * c4 - R03[2][2] * s4, R03[2][1], R03[2][0] * s4 + R03[2][2] * c4))
    th5, th6, th7 = _zyz(_mm(R04, R07, True, False), sg6)
    th = (th1, th2, th3, th4, th5, th6, th7)
    for i in range(7):
        q[i] = _wrap(c[SIGNS + i] * (th[i] - c[OFFS + i]))
    return IK_OK


# ----------------------------------------------------------------------------- Python API
def _c(geom: SRSGeometry | Array) -> Array:
    """The geometry array of an :class:`~singav.arms.srs.pattern.SRSGeometry` (or the array)."""
    c = getattr(geom, "constants", geom)
    if not (isinstance(c, np.ndarray) and c.dtype == np.float64 and c.ndim == 1
            and c.shape[0] >= GEOM_SIZE):
        raise ValueError("geom must be an SRSGeometry (singav.arms.srs.pattern)")
    return c


def _q(q: ArrayLike) -> Array:
    return np.ascontiguousarray(_validate.angles(q, "q", 7))


def fk(geom: SRSGeometry, q: ArrayLike) -> tuple[Array, Array]:
    """Tool frame (R (3, 3), p (3,) in m) in the URDF root at the seven angles q (rad)."""
    R, p = np.empty((3, 3)), np.empty(3)
    fk_into(_q(q), _c(geom), R, p)
    return R, p


def points(geom: SRSGeometry, q: ArrayLike) -> Array:
    """Rows S, E, W and the tool point (4, 3) in the URDF root (m)."""
    P = np.empty((4, 3))
    points_into(_q(q), _c(geom), P)
    return P


def jacobian(geom: SRSGeometry, q: ArrayLike) -> Array:
    """Geometric Jacobian (6, 7) of the tool point, rows [v; w] (m/s, rad/s per rad/s), URDF
    root (Pinocchio's LOCAL_WORLD_ALIGNED).
    """
    J = np.empty((6, 7))
    jacobian_into(_q(q), _c(geom), J)
    return J


def factors(geom: SRSGeometry, q: ArrayLike) -> Array:
    """[k_shoulder, k_elbow, k_wrist, k_ref] (1) at q (:func:`factors_from`)."""
    out = np.empty(4)
    factors_into(_q(q), _c(geom), out)
    return out


def _undefined(geom: SRSGeometry, q: Array) -> ValueError:
    k = factors(geom, q)[3]
    return ValueError(f"the arm angle is undefined at q = {q}: the wrist point lies on the "
                      f"reference axis (axis 1), |u × z0| = {k:.3g} < {PSI_TOL:g}")


def arm_angle(geom: SRSGeometry, q: ArrayLike) -> float:
    """The arm angle ψ (rad, in (-π, π]; docs/srs.md, eqs. 2-3).

    Raises:
        ValueError: where it is undefined, |u × z0| < :data:`PSI_TOL` (the wrist point on
            axis 1), naming the reference factor.
    """
    q = _q(q)
    psi = arm_angle_c(q, _c(geom))
    if not math.isfinite(psi):
        raise _undefined(geom, q)
    return float(psi)


def arm_angle_jacobian(geom: SRSGeometry, q: ArrayLike) -> Array:
    """Jψ (7,), dψ/dt = Jψ q̇ (rad/s per rad/s; :func:`arm_angle_jacobian_into`).

    Raises:
        ValueError: where ψ is undefined (as :func:`arm_angle`).
    """
    q = _q(q)
    out = np.empty(7)
    arm_angle_jacobian_into(q, _c(geom), out)
    if not np.all(np.isfinite(out)):
        raise _undefined(geom, q)
    return out


def augmented_jacobian(geom: SRSGeometry, q: ArrayLike) -> Array:
    """[J; Jψ] (7, 7): the tool twist and the arm-angle rate per joint rate."""
    return np.vstack([jacobian(geom, q), arm_angle_jacobian(geom, q)])


def branch_flags(geom: SRSGeometry, q: ArrayLike) -> tuple[int, int, int]:
    """(shoulder, elbow, wrist) = signs of (k_shoulder, k_elbow, k_wrist) at q (+1 at 0)."""
    k = factors(geom, q)
    s, e, w = (-1 if x < 0.0 else 1 for x in k[:3])
    return s, e, w


def ik(geom: SRSGeometry, R: ArrayLike, p: ArrayLike, psi: float,
       flags: tuple[int, int, int] = (1, 1, 1)) -> Array:
    """Closed-form IK: the seven angles (rad, in [-π, π)) with the tool at (R, p) (root frame),
    the arm angle ψ (rad) and the branch flags (signs of k_shoulder, k_elbow, k_wrist).

    Exactly one solution per (pose, ψ, flags) where the factors are not zero; at k_shoulder = 0
    (k_wrist = 0) only θ1 + θ3 (θ5 + θ7) is defined and θ1 = 0 (θ5 = 0) is returned. Joint
    limits are not applied.

    Raises:
        UnreachablePose: the wrist point out of reach. ValueError: bad input (R not a
            rotation, non-finite values, bad flags), or the wrist point on the reference axis
            (ψ undefined).
    """
    from singav.exceptions import UnreachablePose

    R = np.ascontiguousarray(_validate.matrix(R, (3, 3), "R"))
    if not (np.abs(R.T @ R - np.eye(3)).max() <= 1e-9 and np.linalg.det(R) > 0.0):
        raise ValueError(f"R must be a rotation matrix (RᵀR = I within 1e-9, det R > 0), got {R}")
    p = np.ascontiguousarray(_validate.vector(p, 3, "p"))
    psi = _validate.real_number(psi, "psi")
    f = np.array([float(x) for x in flags])
    if f.shape != (3,) or not np.all(np.abs(f) == 1.0):
        raise ValueError(f"flags must be three signs ±1, got {flags!r}")
    q = np.empty(7)
    st = ik_into(R, p, psi, f, _c(geom), q)
    if st == IK_REACH:
        raise UnreachablePose(f"the wrist point of the pose p = {p} is out of reach")
    if st == IK_REFERENCE:
        raise ValueError("the arm angle is undefined for this pose: its wrist point lies on "
                         "the reference axis (axis 1)")
    if st != IK_OK:
        raise ValueError(f"R, p and psi must be finite (status {st})")
    return q


def configuration_with_factors(geom: SRSGeometry, q: ArrayLike,
                               k_shoulder: float | None = None, k_elbow: float | None = None,
                               k_wrist: float | None = None) -> Array:
    """Q with joints 2, 4, 6 moved so that the factors take the given values (|k| ≤ 1):
    θ_j = asin(s_j k) on the branch of q's cos θ_j (θ_j = π - asin when cos θ_j < 0),
    q_j = s_j (θ_j - o_j). On the branch through θ_j = 0 with o_j = 0: exact for |k| ≤ 1e-8
    (asin and sin return their argument: k = 0 and k = 1e-300 are reached), within 1 ulp
    otherwise; on the branch through π within 3.5e-16 (π is not a float). None leaves a joint
    as it is.

    Raises:
        ValueError: a |k| > 1.
    """
    out = _q(q).copy()
    c = _c(geom)
    for j, k in ((1, k_shoulder), (3, k_elbow), (5, k_wrist)):
        if k is None:
            continue
        if not abs(k) <= 1.0:
            raise ValueError(f"a factor must lie in [-1, 1], got {k!r}")
        s, o = c[SIGNS + j], c[OFFS + j]
        th = math.asin(s * k)
        if math.cos(s * out[j] + o) < 0.0:
            th = math.pi - th
        out[j] = s * (th - o)
    return out
