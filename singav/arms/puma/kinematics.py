"""Closed-form kinematics of the PUMA-pattern arm (paper section 1, eqs. 1-14).

Conventions (see ``docs/conventions.md``):

* Craig's *modified* DH (the paper's section 1.1): T_{i-1,i} = Rx(alpha_{i-1}) Dx(a_{i-1})
  Rz(theta_i) Dz(d_i), with the table of :data:`DH_ALPHA` and the lengths of :class:`DH`.
* Units: m, rad, s. Twists are ``[v; w]`` of the tool point in the base frame
  (Pinocchio's ``LOCAL_WORLD_ALIGNED``).
* Orientation coordinates (eq. 4): Z-Y-X Euler angles, R = Rz(alpha) Ry(beta) Rx(gamma)
  (:mod:`singav.spatial`).
* Input checks (singav's own, not the paper's): every function refuses non-real, non-finite
  and absurdly large angles (``|q_i| > singav._validate.ANGLE_MAX = 1e6`` rad) with a
  ``ValueError`` naming the argument and joint, and the inverse kinematics refuses a rotation
  that is not orthonormal with determinant +1 to :data:`singav.spatial.ROTATION_TOL`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.puma._kernels import singular_factors
from singav.spatial import check_rotations, rot_x, rot_z, wrap

#: alpha_{i-1} of the modified-DH table (docs/conventions.md), rad.
DH_ALPHA = (0.0, -math.pi / 2, 0.0, -math.pi / 2, math.pi / 2, -math.pi / 2)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class DH:
    """Lengths of the PUMA-pattern modified-DH table (m).

    a1: shoulder-to-upper-arm offset a_1 (alpha_1 = -90°).
    a2: upper-arm length. a3: elbow offset. d3: shoulder offset along z3.
    d4: forearm length (elbow to wrist centre). d6: wrist centre to tool point along z6.
    """

    a1: float
    a2: float
    a3: float
    d3: float
    d4: float
    d6: float = 0.0

    def __post_init__(self) -> None:
        for name in ("a1", "a2", "a3", "d3", "d4", "d6"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"DH.{name} must be finite, got {v!r}")
        if self.a2 <= 0.0:
            raise ValueError(f"DH.a2 must be > 0 (upper-arm length), got {self.a2!r}")

    def table(self) -> list[tuple[float, float, float]]:
        """Rows (alpha_{i-1} [rad], a_{i-1} [m], d_i [m]) for i = 1..6."""
        a = (0.0, self.a1, self.a2, self.a3, 0.0, 0.0)
        d = (0.0, 0.0, self.d3, self.d4, 0.0, 0.0)
        return [(DH_ALPHA[i], a[i], d[i]) for i in range(6)]


# --------------------------------------------------------------------------- frame {3}
def r03(q: ArrayLike) -> Array:
    """Orientation 0R3 = Rz(θ1) Rx(-90°) Rz(θ2 + θ3) of frame {3} (the DH table's joints 1-3)."""
    t = np.asarray(q, dtype=np.float64)
    return rot_z(t[0]) @ rot_x(-math.pi / 2) @ rot_z(t[1] + t[2])


# --------------------------------------------------------------------------- forward
def dh_frames(dh: DH, q: ArrayLike) -> list[pin.SE3]:
    """0T_i for i = 1..6 as the product of the modified-DH link transforms (eq. 1)."""
    q = _validate.angles(q, "q")
    T = pin.SE3.Identity()
    out = []
    for i, (alpha, a, d) in enumerate(dh.table()):
        link = pin.SE3(rot_x(alpha), np.array([a, -math.sin(alpha) * d, math.cos(alpha) * d]))
        T = T * link * pin.SE3(rot_z(q[i]), np.zeros(3))
        out.append(T)
    return out


def rotation_terms(s1: float, c1: float, s4: float, c4: float, s5: float, c5: float,
                   s6: float, c6: float, s23: float, c23: float) -> tuple[float, ...]:
    """Eq. (2): r11, r12, ..., r33 of 0R6 (row by row) from the sines and cosines of θ1, θ4,
    θ5, θ6 and θ2 + θ3.

    Plain Python on floats, run as it is by :func:`fk` and compiled from this source by the
    compiled FK (:func:`singav.arms.puma._fk.dh_fk_kernel`): one formula, one rounding.
    """
    r11 = s1 * (c4 * s6 + s4 * c5 * c6) - c1 * (c6 * s23 * s5 + c23 * (s4 * s6 - c4 * c5 * c6))
    r12 = s1 * (c4 * c6 - s4 * c5 * s6) + c1 * (s23 * s5 * s6 - c23 * (s4 * c6 + c4 * c5 * s6))
    r13 = -s1 * s4 * s5 - c1 * (s23 * c5 + c23 * c4 * s5)
    r21 = s1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - c1 * (c4 * s6 + s4 * c5 * c6)
    r22 = s1 * (s23 * s5 * s6 - c23 * (c4 * c5 * s6 + s4 * c6)) - c1 * (c4 * c6 - s4 * c5 * s6)
    r23 = -s1 * (s23 * c5 + c23 * c4 * s5) + c1 * s4 * s5
    r31 = s23 * (s4 * s6 - c4 * c5 * c6) - c23 * s5 * c6
    r32 = s23 * (s4 * c6 + c4 * c5 * s6) + c23 * s5 * s6
    r33 = s23 * c4 * s5 - c23 * c5
    return r11, r12, r13, r21, r22, r23, r31, r32, r33


def wrist_terms(a1: float, a2: float, a3: float, d3: float, d4: float, s1: float, c1: float,
                s2: float, c2: float, s23: float, c23: float) -> tuple[float, float, float]:
    """Eq. (3): the wrist centre p_w (m) from the DH lengths (m) and the sines and cosines of
    θ1, θ2 and θ2 + θ3 (plain Python, compiled from this source as :func:`rotation_terms`).
    """
    M = a1 + a2 * c2 + a3 * c23 - d4 * s23
    N = a2 * s2 + a3 * s23 + d4 * c23
    return c1 * M - s1 * d3, s1 * M + c1 * d3, -N


def _orientation(q: Array) -> Array:
    """Eq. (2): the rotation entries r11..r33 of 0T_6 (the paper's closed form)."""
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s4, c4 = math.sin(q[3]), math.cos(q[3])
    s5, c5 = math.sin(q[4]), math.cos(q[4])
    s6, c6 = math.sin(q[5]), math.cos(q[5])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    return np.array(rotation_terms(s1, c1, s4, c4, s5, c5, s6, c6, s23, c23)).reshape(3, 3)


def wrist_position(dh: DH, q: ArrayLike) -> Array:
    """Eq. (3): wrist-centre position p_w in the base frame (m)."""
    q = _validate.angles(q, "q")
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s2, c2 = math.sin(q[1]), math.cos(q[1])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    return np.array(wrist_terms(dh.a1, dh.a2, dh.a3, dh.d3, dh.d4, s1, c1, s2, c2, s23, c23))


def fk(dh: DH, q: ArrayLike) -> pin.SE3:
    """Eqs. (2)-(3): pose of the tool frame (wrist centre + d6 along z6) in the base frame."""
    q = _validate.angles(q, "q")
    R = _orientation(q)
    return pin.SE3(R, wrist_position(dh, q) + dh.d6 * R[:, 2])


# --------------------------------------------------------------------------- jacobian
def joint_axes(q: ArrayLike) -> Array:
    """Joint axes z1..z6 in the base frame (eq. 8) as the columns of a (3, 6) array."""
    q = _validate.angles(q, "q")
    R = np.eye(3)
    Z = np.empty((3, 6))
    for i in range(6):
        R = R @ rot_x(DH_ALPHA[i]) @ rot_z(q[i])
        Z[:, i] = R[:, 2]
    return Z


def wrist_blocks(dh: DH, q: ArrayLike) -> tuple[Array, Array, Array]:
    """Eqs. (10)-(11): blocks (J11, J21, J22) of the wrist-point Jacobian [[J11, 0], [J21, J22]].

    J11 (3x3, m/rad) maps (thd1, thd2, thd3) to the wrist-centre velocity;
    J21 = [z1 z2 z3], J22 = [z4 z5 z6] map joint rates to the angular velocity (base frame).
    """
    q = _validate.angles(q, "q")
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s2, c2 = math.sin(q[1]), math.cos(q[1])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    M = dh.a1 + dh.a2 * c2 + dh.a3 * c23 - dh.d4 * s23
    N = dh.a2 * s2 + dh.a3 * s23 + dh.d4 * c23
    G = dh.a3 * s23 + dh.d4 * c23
    H = dh.a3 * c23 - dh.d4 * s23
    J11 = np.array(
        [
            [-s1 * M - c1 * dh.d3, -c1 * N, -c1 * G],
            [c1 * M - s1 * dh.d3, -s1 * N, -s1 * G],
            [0.0, -(dh.a2 * c2 + H), -H],
        ]
    )
    Z = joint_axes(q)
    return J11, Z[:, :3].copy(), Z[:, 3:].copy()


def jacobian(dh: DH, q: ArrayLike) -> Array:
    """Geometric Jacobian (6x6) of the tool point, rows [v; w] in the base frame.

    Built from the wrist blocks (eq. 10) shifted from the wrist centre to the tool point:
    J_v = J_v,w + J_w × (p_e - p_w) column-wise, with p_e - p_w = d6 z6.
    """
    J11, J21, J22 = wrist_blocks(dh, q)
    J = np.zeros((6, 6))
    J[:3, :3] = J11
    J[3:, :3] = J21
    J[3:, 3:] = J22
    if dh.d6 != 0.0:
        r = dh.d6 * J22[:, 2]
        J[:3, :] += np.cross(J[3:, :].T, r).T
    return J


def factors(dh: DH, q: ArrayLike) -> Array:
    """Singular factors [k1, k2, k3] of eq. (14), in (m, m, 1)."""
    q = _validate.angles(q, "q")
    return np.array(singular_factors(dh.a1, dh.a2, dh.a3, dh.d4, q[1], q[2], q[4]))


def with_factors(dh: DH, q: ArrayLike, k1: float | None = None, k2: float | None = None,
                 k3: float | None = None) -> Array | None:
    """``q`` with θ5, θ3, θ2 changed so that the named factors of eq. (14) take the given values.

    Eq. (14) inverted: k3 = sin θ5 → θ5 = asin k3; k2 = L cos(θ3 - atan2(a3, d4)) with
    L = hypot(a3, d4) → θ3 = atan2(a3, d4) - acos(k2/L) (k2 = 0 exactly: the stretched elbow
    θ3 = atan2(-d4, a3)); k1 = a1 + hypot(P, Q) cos(θ2 + atan2(Q, P)) with P = a2 + a3 c3 - d4 s3,
    Q = a3 s3 + d4 c3 → θ2 = acos((k1 - a1)/hypot(P, Q)) - atan2(Q, P). Factors left ``None``
    keep their value. Returns ``None`` where a value cannot be reached (|k3| > 1, |k2| > L, or
    |k1 - a1| > hypot(P, Q)). The one implementation of "a configuration with given factors".
    """
    out = _validate.vector(q, 6, "q").copy()
    if k3 is not None:
        if abs(k3) > 1.0:
            return None
        out[4] = math.asin(k3)
    if k2 is not None:
        L = math.hypot(dh.a3, dh.d4)
        if abs(k2) > L:
            return None
        out[2] = (math.atan2(-dh.d4, dh.a3) if k2 == 0.0
                  else math.atan2(dh.a3, dh.d4) - math.acos(k2 / L))
    if k1 is not None:
        P = dh.a2 + dh.a3 * math.cos(out[2]) - dh.d4 * math.sin(out[2])
        Q = dh.a3 * math.sin(out[2]) + dh.d4 * math.cos(out[2])
        c = (k1 - dh.a1) / math.hypot(P, Q)
        if abs(c) > 1.0:
            return None
        out[1] = math.acos(c) - math.atan2(Q, P)
    return out


# --------------------------------------------------------------------------- inverse
_DISC_TOL = 1e-12  # relative tolerance under which a negative discriminant is rounding


def _sqrt_clamped(x: Array, scale: float) -> Array:
    """sqrt(x), rounding-negative x (≥ -tol·scale) clamped to 0, NaN where unreachable."""
    return np.sqrt(np.where(x >= -_DISC_TOL * scale, np.maximum(x, 0.0), np.nan))


def ik_candidates(dh: DH, R: ArrayLike, p: ArrayLike, q_ref: ArrayLike | None = None,
                  ) -> tuple[Array, Array]:
    """Eq. (5) for N poses at once: every closed-form IK candidate, (Q, free).

    R (N, 3, 3), p (N, 3) tool poses; q_ref (N, 6) or None (zeros) gives the free angles.
    Q: (N, 8, 6), candidate 4 a + 2 b + c for the th1 sign a, th3 sign b and th5 sign c, angles
    wrapped to (-π, π]; rows of NaN where a branch does not reach. free: (N,) bool, where a
    joint is free — th1 when the wrist centre is on axis 1 and d3 = 0 (then th1 = q_ref[0] or
    q_ref[0] + π), th4 where s5 = 0 (then th4 = q_ref[3]; only th4 + th6 is defined).
    th6 is always recovered from the full rotation given (th4, th5), so FK is exact even where
    s5 → 0. The L3 of the available text has a sign typo; this uses
    L3 = (a2 c3 + a3) X + (a2 s3 - d4) pz (docs/conventions.md).
    """
    R = check_rotations(R, "R").reshape(-1, 3, 3)
    p = _validate.batch(p, 3, "p")
    if len(R) != len(p):
        raise ValueError(f"R and p must hold the same number of poses, got {len(R)} and {len(p)}")
    n = len(p)
    ref = np.zeros((n, 6)) if q_ref is None else _validate.angle_batch(q_ref, "q_ref")
    a1, a2, a3, d3, d4 = dh.a1, dh.a2, dh.a3, dh.d3, dh.d4
    pw = p - dh.d6 * R[:, :, 2]
    px, py, pz = pw[:, 0], pw[:, 1], pw[:, 2]
    L = a2 + math.hypot(a3, d4) + abs(a1) + abs(d3)
    r_xy2 = px * px + py * py
    on_axis = (r_xy2 < (1e-14 * L) ** 2) & (d3 == 0.0)
    free = on_axis.copy()
    rt = _sqrt_clamped(r_xy2 - d3 * d3, L * L)
    Q = np.full((n, 8, 6), np.nan)
    for ia, s1sign in enumerate((1.0, -1.0)):
        th1 = np.where(on_axis, ref[:, 0] + (0.0 if ia == 0 else math.pi),
                       np.arctan2(py, px) - np.arctan2(d3, s1sign * rt))
        s1, c1 = np.sin(th1), np.cos(th1)
        X = c1 * px + s1 * py - a1
        K = (X * X + pz * pz - a2 * a2 - a3 * a3 - d4 * d4) / (2.0 * a2)
        rk = _sqrt_clamped(a3 * a3 + d4 * d4 - K * K, L * L)
        for ib, s3sign in enumerate((1.0, -1.0)):
            th3 = math.atan2(a3, d4) - np.arctan2(K, s3sign * rk)
            s3, c3 = np.sin(th3), np.cos(th3)
            L2 = (a2 * s3 - d4) * X - (a3 + a2 * c3) * pz
            L3 = (a2 * c3 + a3) * X + (a2 * s3 - d4) * pz
            th23 = np.arctan2(L2, L3)
            th2 = th23 - th3
            # r' = 0R3^T R with 0R3 = Rz(th1) Rx(-90°) Rz(th23)
            c23, s23 = np.cos(th23), np.sin(th23)
            R03 = np.empty((n, 3, 3))
            R03[:, 0] = np.stack([c1 * c23, -c1 * s23, -s1], axis=1)
            R03[:, 1] = np.stack([s1 * c23, -s1 * s23, c1], axis=1)
            R03[:, 2] = np.stack([-s23, -c23, np.zeros(n)], axis=1)
            r = np.einsum("nji,njk->nik", R03, R)
            rho = np.hypot(r[:, 0, 2], r[:, 2, 2])
            wrist_free = rho < 1e-14
            free |= wrist_free
            for ic, sign in enumerate((1.0, -1.0)):
                th5 = np.arctan2(sign * rho, r[:, 1, 2])
                th4 = np.where(wrist_free, ref[:, 3],
                               np.arctan2(sign * r[:, 2, 2], -sign * r[:, 0, 2]))
                c4, s4 = np.cos(th4), np.sin(th4)
                # Rz(th6) = Ry(th5) Rz(-th4) Rx(90°) r'  (column 0)
                m00 = c4 * r[:, 0, 0] - s4 * r[:, 2, 0]
                m10 = -s4 * r[:, 0, 0] - c4 * r[:, 2, 0]
                th6 = np.arctan2(m10, np.cos(th5) * m00 + np.sin(th5) * r[:, 1, 0])
                Q[:, 4 * ia + 2 * ib + ic] = np.stack([th1, th2, th3, th4, th5, th6], axis=1)
    Q = wrap(Q)
    Q[np.isnan(Q).any(axis=2)] = np.nan  # a branch that does not reach is NaN throughout
    return Q, free


def ik(dh: DH, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
    """Eq. (5): all real closed-form IK solutions, shape (n, 6), angles in (-π, π].

    n = 0 for an unreachable pose (never NaN); at most 8. Coincident solutions (within 1e-9 rad,
    at singular poses) are returned once. Where a joint is free — th1 when the wrist centre is on
    axis 1 and d3 = 0, th4 when s5 = 0 — it takes its value from ``q_ref`` (default 0).
    :func:`ik_candidates` is the same computation for many poses at once.
    """
    if not isinstance(pose, pin.SE3):
        raise ValueError(f"pose must be a pinocchio.SE3, got {type(pose).__name__}")
    R = check_rotations(_validate.matrix(pose.rotation, (3, 3), "pose.rotation"),
                        "pose.rotation")
    p = _validate.vector(pose.translation, 3, "pose.translation")
    ref = None if q_ref is None else _validate.angles(q_ref, "q_ref")[None, :]
    C, _ = ik_candidates(dh, R[None], p[None], ref)
    sols = C[0][~np.isnan(C[0, :, 0])]
    uniq: list[Array] = []
    for s in sols:
        if all(np.max(np.abs(wrap(s - u))) > 1e-9 for u in uniq):
            uniq.append(s)
    return np.array(uniq) if uniq else np.zeros((0, 6))
