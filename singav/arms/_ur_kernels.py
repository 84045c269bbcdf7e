"""Compiled separated inverse of UR-pattern arms (coordinate-free form; docs/ur.md).

**singav's extension, not the paper's.** The paper separates PUMA-pattern arms (spherical
wrist). A UR-pattern arm (axes 2, 3, 4 parallel, axes 5 and 6 meeting at the wrist point p_w)
separates too: referred to p_w its Jacobian is block triangular, joints (1, 5, 6) first and
the planar 3R chain (2, 3, 4) second, and its only divisions are by three factors. Each is
replaced by a damped reciprocal ρ (eqs. 22-23 of the paper, reconstructed; the schedule and
reciprocals of :mod:`singav._formulas`) exactly as the paper does for the PUMA factors.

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

Status codes as :mod:`singav._kernels`: 0 ok, 1 non-finite twist, 2 non-finite output (the exact
reciprocal at |k| < SINGULAR_TOL, or a non-finite geometry), 3 (wrapper only) an argument of
the wrong shape.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from singav import _validate
from singav._formulas import EXACT
from singav._kernels import _cross, _finite6, _rho, _within6
from singav._validate import TWIST_MAX


@njit(cache=True, inline="always", error_model="numpy")
def ur_cf_rates(Z, P, pw, pe, tw, p, kind, out, diag):
    """Separated joint rates of a UR-pattern arm, coordinate-free (singav's extension).

    Args:
        Z: (6, 3) unit joint axes z1..z6 in the base frame.
        P: (6, 3) a point on each axis (m), base frame.
        pw: (3,) the wrist point where axes 5 and 6 meet (m).
        pe: (3,) the tool point (m).
        tw: (6,) the tool-point twist [v; w] (m/s, rad/s), base frame.
        p: (6,) damping [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] in the units of (k1, k2, k3) = (m, m, 1).
        kind: EXACT, DR or EDR (:mod:`singav._formulas`).
        out: (6,) receives the joint rates (rad/s).
        diag: (6,) receives [k1, k2, k3, λ1, λ2, λ3] with k_i = -D_i (module docstring).

    Returns:
        0 ok, 1 non-finite twist, 2 non-finite output.

    Steps (docs/ur.md, "Separated inverse"): v_w = v + w × (p_w - p_e);
    q̇1 = (a·v_w) ρ(D1); w_r = w - q̇1 z1; q̇6 = (w_r·n) ρ(D3);
    q̇5 = (w_r·z5p - q̇6 z6·z5p)/|z5p|²; w_a = a·(w_r - q̇5 z5 - q̇6 z6);
    v_o = v_w - q̇1 z1 × (p_w - p1) - w_a a × (p_w - p4);
    q̇2 = s2 (v_o·u3) ρ(D2)/|u2|; q̇3 = s3 (v_o·(a × u3) - s2 q̇2 (u2 + u3)·u3)/|u3|²;
    q̇4 = s4 (w_a - s2 q̇2 - s3 q̇3). Here s2 = 1 (a = z2).
    """
    if not _within6(tw, TWIST_MAX):
        return 1
    vx, vy, vz, wx, wy, wz = tw[0], tw[1], tw[2], tw[3], tw[4], tw[5]
    # step 0: v_w = v_e + w × (p_w - p_e)
    cx, cy, cz = _cross(wx, wy, wz, pw[0] - pe[0], pw[1] - pe[1], pw[2] - pe[2])
    vx, vy, vz = vx + cx, vy + cy, vz + cz
    ax, ay, az = Z[1, 0], Z[1, 1], Z[1, 2]
    z1x, z1y, z1z = Z[0, 0], Z[0, 1], Z[0, 2]
    # shoulder: b1 = z1 × (p_w - p1), D1 = a·b1, q̇1 = (a·v_w) ρ(D1)
    b1x, b1y, b1z = _cross(z1x, z1y, z1z, pw[0] - P[0, 0], pw[1] - P[0, 1], pw[2] - P[0, 2])
    k1 = -(ax * b1x + ay * b1y + az * b1z)
    thd1 = -_rho(kind, k1, p[0], p[1], diag, 0) * (ax * vx + ay * vy + az * vz)
    # wrist: w_r = w - q̇1 z1; n = a × z5 / |z5p|, D3 = z6·n, q̇6 = (w_r·n) ρ(D3)
    wrx, wry, wrz = wx - thd1 * z1x, wy - thd1 * z1y, wz - thd1 * z1z
    z5x, z5y, z5z = Z[4, 0], Z[4, 1], Z[4, 2]
    z6x, z6y, z6z = Z[5, 0], Z[5, 1], Z[5, 2]
    t = ax * z5x + ay * z5y + az * z5z
    fx, fy, fz = z5x - t * ax, z5y - t * ay, z5z - t * az  # z5p
    f2 = fx * fx + fy * fy + fz * fz
    f = math.sqrt(f2)
    nx, ny, nz = _cross(ax, ay, az, z5x, z5y, z5z)
    nx, ny, nz = nx / f, ny / f, nz / f
    k3 = -(z6x * nx + z6y * ny + z6z * nz)
    thd6 = -_rho(kind, k3, p[4], p[5], diag, 2) * (wrx * nx + wry * ny + wrz * nz)
    thd5 = ((wrx * fx + wry * fy + wrz * fz) - thd6 * (z6x * fx + z6y * fy + z6z * fz)) / f2
    wa = (ax * wrx + ay * wry + az * wrz) - thd5 * t - thd6 * (ax * z6x + ay * z6y + az * z6z)
    # arm: v_o = v_w - q̇1 b1 - w_a a × (p_w - p4), the velocity left to joints 2, 3, 4
    ex, ey, ez = _cross(ax, ay, az, pw[0] - P[3, 0], pw[1] - P[3, 1], pw[2] - P[3, 2])
    vox = vx - thd1 * b1x - wa * ex
    voy = vy - thd1 * b1y - wa * ey
    voz = vz - thd1 * b1z - wa * ez
    ux, uy, uz = P[2, 0] - P[1, 0], P[2, 1] - P[1, 1], P[2, 2] - P[1, 2]
    t = ax * ux + ay * uy + az * uz
    ux, uy, uz = ux - t * ax, uy - t * ay, uz - t * az  # u2
    gx, gy, gz = P[3, 0] - P[2, 0], P[3, 1] - P[2, 1], P[3, 2] - P[2, 2]
    t = ax * gx + ay * gy + az * gz
    gx, gy, gz = gx - t * ax, gy - t * ay, gz - t * az  # u3
    nu2 = math.sqrt(ux * ux + uy * uy + uz * uz)
    g2 = gx * gx + gy * gy + gz * gz
    hx, hy, hz = _cross(ux, uy, uz, gx, gy, gz)
    k2 = -(ax * hx + ay * hy + az * hz) / nu2
    thd2 = -_rho(kind, k2, p[2], p[3], diag, 1) / nu2 * (vox * gx + voy * gy + voz * gz)
    hx, hy, hz = _cross(ax, ay, az, gx, gy, gz)  # a × u3
    s3 = math.copysign(1.0, ax * Z[2, 0] + ay * Z[2, 1] + az * Z[2, 2])
    s4 = math.copysign(1.0, ax * Z[3, 0] + ay * Z[3, 1] + az * Z[3, 2])
    thd3 = s3 * ((vox * hx + voy * hy + voz * hz)
                 - thd2 * ((ux + gx) * gx + (uy + gy) * gy + (uz + gz) * gz)) / g2
    out[0] = thd1
    out[1] = thd2
    out[2] = thd3
    out[3] = s4 * (wa - thd2 - s3 * thd3)
    out[4] = thd5
    out[5] = thd6
    if not _finite6(out):
        return 2
    return 0


@njit(cache=True, error_model="numpy")
def separated_ur_cf(Z, P, pw, pe, tw, p, kind, out, diag):
    """:func:`ur_cf_rates` as a compiled call (singav's extension, not the paper's).

    Arguments and statuses as :func:`ur_cf_rates`, plus status 3: an argument of the wrong shape
    (Z, P (6, 3); pw, pe (3,); tw, p, out, diag (6,)); the ndim tests are resolved at compile
    time.
    """
    if Z.ndim != 2 or P.ndim != 2 or pw.ndim != 1 or pe.ndim != 1 or tw.ndim != 1:
        return 3
    if p.ndim != 1 or out.ndim != 1 or diag.ndim != 1:
        return 3
    if (Z.shape[0] != 6 or Z.shape[1] != 3 or P.shape[0] != 6 or P.shape[1] != 3
            or pw.shape[0] != 3 or pe.shape[0] != 3 or tw.shape[0] != 6 or p.shape[0] != 6
            or out.shape[0] != 6 or diag.shape[0] != 6):
        return 3
    return ur_cf_rates(Z, P, pw, pe, tw, p, kind, out, diag)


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
