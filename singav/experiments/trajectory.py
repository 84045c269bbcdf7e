"""Reference paths of section 4: trapezoidal time scaling, pose-space straight lines, IK tracking.

A pose is x = (alpha, beta, gamma, Px, Py, Pz) (eq. 4): Z-Y-X Euler angles (rad) and the tool
point's position (m) in the base frame. A straight line interpolates all six coordinates
linearly in the trapezoidal time scaling s(t) (0 → 1 over tf, acceleration and deceleration
time ts). The desired twist is ``[P'; w]`` with ``w = E(alpha, beta, gamma) (alpha', beta',
gamma')`` (base frame; :func:`singav.kinematics.euler_rate_matrix`).

:func:`track_ik` follows one closed-form IK branch along a sampled path (docs/scenarios.md):
the arm branch (joints 1-3) by continuity with the previous sample, the wrist
solution by continuity of the signed th5, free angles from the previous sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate, kinematics
from singav._formulas import singular_factors
from singav.arms.arm import Arm
from singav.exceptions import UnreachablePose
from singav.kinematics import rot_x, rot_y, rot_z, wrap

Array = NDArray[np.float64]

#: Default sampling period of a sampled path (s): the paper's 1 kHz.
DT = 1e-3


# --------------------------------------------------------------------------- time scaling
class TimeScaling(NamedTuple):
    """s(t), ṡ(t) (1/s) and s̈(t) (1/s²) of a time scaling, arrays shaped like t."""

    s: Array
    sd: Array
    sdd: Array


def _check_timing(tf: float, ts: float) -> tuple[float, float]:
    tf, ts = float(tf), float(ts)
    if not (math.isfinite(tf) and math.isfinite(ts)):
        raise ValueError(f"tf and ts must be finite, got tf={tf!r}, ts={ts!r}")
    if not (0.0 < 2.0 * ts <= tf):
        raise ValueError(f"need 0 < 2 ts <= tf, got tf={tf!r}, ts={ts!r}")
    return tf, ts


def trapezoid(t: ArrayLike, tf: float, ts: float) -> TimeScaling:
    """Trapezoidal time scaling from s = 0 at t = 0 to s = 1 at t = tf.

    Constant acceleration for ts, constant speed ``1 / (tf - ts)``, constant deceleration for
    the last ts (equal acceleration and deceleration times, 0 < 2 ts ≤ tf). Outside [0, tf]
    s is held at 0 or 1 with ṡ = s̈ = 0.

    Raises:
        ValueError: if the timing is invalid or ``t`` is not finite.
    """
    tf, ts = _check_timing(tf, ts)
    t = np.asarray(t, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise ValueError("t must be finite")
    v = 1.0 / (tf - ts)  # cruise speed
    a = v / ts  # acceleration
    tc = np.clip(t, 0.0, tf)
    te = tf - tc  # time to go
    acc = tc < ts
    dec = te < ts
    cruise = v * (tc - 0.5 * ts)
    s = np.where(acc, 0.5 * a * tc * tc, np.where(dec, 1.0 - 0.5 * a * te * te, cruise))
    sd = np.where(acc, a * tc, np.where(dec, a * te, v))
    sdd = np.where(acc, a, np.where(dec, -a, 0.0))
    outside = (t < 0.0) | (t > tf)
    sd = np.where(outside, 0.0, sd)
    sdd = np.where(outside, 0.0, sdd)
    return TimeScaling(s, sd, sdd)


# --------------------------------------------------------------------------- batch rotations
def euler_rate_matrices(angles: ArrayLike) -> Array:
    """E(alpha, beta, gamma) for an (N, 3) array of Z-Y-X angles, shape (N, 3, 3).

    The vectorised form of :func:`singav.kinematics.euler_rate_matrix` (held equal to it by
    the tests): w = E (alpha', beta', gamma').
    """
    e = _validate.batch(angles, 3, "angles")
    ca, sa, cb, sb = np.cos(e[:, 0]), np.sin(e[:, 0]), np.cos(e[:, 1]), np.sin(e[:, 1])
    E = np.zeros((len(e), 3, 3))
    E[:, 0, 1], E[:, 0, 2] = -sa, ca * cb
    E[:, 1, 1], E[:, 1, 2] = ca, sa * cb
    E[:, 2, 0], E[:, 2, 2] = 1.0, -sb
    return E


def rotations_zyx(angles: ArrayLike) -> Array:
    """R = Rz(alpha) Ry(beta) Rx(gamma) for an (N, 3) array of angles, shape (N, 3, 3).

    The vectorised form of :func:`singav.kinematics.rotation_zyx`.
    """
    e = _validate.batch(angles, 3, "angles")
    ca, sa = np.cos(e[:, 0]), np.sin(e[:, 0])
    cb, sb = np.cos(e[:, 1]), np.sin(e[:, 1])
    cg, sg = np.cos(e[:, 2]), np.sin(e[:, 2])
    R = np.empty((len(e), 3, 3))
    R[:, 0, 0] = ca * cb
    R[:, 0, 1] = ca * sb * sg - sa * cg
    R[:, 0, 2] = ca * sb * cg + sa * sg
    R[:, 1, 0] = sa * cb
    R[:, 1, 1] = sa * sb * sg + ca * cg
    R[:, 1, 2] = sa * sb * cg - ca * sg
    R[:, 2, 0] = -sb
    R[:, 2, 1] = cb * sg
    R[:, 2, 2] = cb * cg
    return R


# --------------------------------------------------------------------------- straight line
class Trajectory(NamedTuple):
    """A sampled (or evaluated) pose path; N samples.

    t: times (s), (N,). s, sd: time scaling s(t) and ṡ(t) (1/s), (N,).
    x: poses (alpha, beta, gamma, Px, Py, Pz) (rad, m), (N, 6); xd: their rates, (N, 6).
    rotation: (N, 3, 3); position: (N, 3) (m).
    twist: desired tool twist [P'; w] in the base frame (m/s, rad/s), (N, 6).
    """

    t: Array
    s: Array
    sd: Array
    x: Array
    xd: Array
    rotation: Array
    position: Array
    twist: Array

    def __len__(self) -> int:  # number of samples (not the number of fields)
        return int(self.t.shape[0])

    def pose(self, i: int) -> pin.SE3:
        """Sample ``i`` as a ``pinocchio.SE3``."""
        return pin.SE3(self.rotation[i], self.position[i])


@dataclass(frozen=True)
class StraightLine:
    """Straight line in pose space from ``x0`` to ``xe`` with the trapezoid (tf, ts) (s).

    x0, xe: (alpha, beta, gamma, Px, Py, Pz) in rad and m (eq. 4 coordinates).
    """

    x0: Array
    xe: Array
    tf: float
    ts: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x0", _validate.vector(self.x0, 6, "x0").copy())
        object.__setattr__(self, "xe", _validate.vector(self.xe, 6, "xe").copy())
        tf, ts = _check_timing(self.tf, self.ts)
        object.__setattr__(self, "tf", tf)
        object.__setattr__(self, "ts", ts)

    def x_at_s(self, s: ArrayLike) -> Array:
        """Poses at path parameters ``s`` (any shape), shape s.shape + (6,)."""
        s = np.asarray(s, dtype=np.float64)
        return self.x0 + s[..., None] * (self.xe - self.x0)

    def at(self, t: ArrayLike) -> Trajectory:
        """The line evaluated at arbitrary times ``t`` (scalar or 1-D, s) — e.g. for a closed
        loop running on its own clock."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        if t.ndim != 1:
            raise ValueError(f"t must be a scalar or 1-D, got shape {t.shape}")
        ts_ = trapezoid(t, self.tf, self.ts)
        dx = self.xe - self.x0
        x = self.x_at_s(ts_.s)
        xd = ts_.sd[:, None] * dx
        R = rotations_zyx(x[:, :3])
        w = euler_rate_matrices(x[:, :3]) @ dx[:3] * ts_.sd[:, None]
        twist = np.concatenate([xd[:, 3:], w], axis=1)
        return Trajectory(t, ts_.s, ts_.sd, x, xd, R, x[:, 3:].copy(), twist)

    def times(self, dt: float = DT) -> Array:
        """Sample times 0, dt, ..., tf; tf / dt must be an integer (to 1e-9)."""
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be > 0, got {dt!r}")
        n = self.tf / dt
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            raise ValueError(f"tf / dt must be an integer, got tf={self.tf!r}, dt={dt!r}")
        return np.linspace(0.0, self.tf, int(round(n)) + 1)

    def sample(self, dt: float = DT) -> Trajectory:
        """The line sampled every ``dt`` seconds from 0 to tf inclusive."""
        return self.at(self.times(dt))


def straight_line(x0: ArrayLike, xe: ArrayLike, tf: float, ts: float,
                  dt: float = DT) -> Trajectory:
    """Sampled straight line from ``x0`` to ``xe`` (see :class:`StraightLine`)."""
    return StraightLine(np.asarray(x0, float), np.asarray(xe, float), tf, ts).sample(dt)


def pose_coordinates(pose: pin.SE3) -> Array:
    """The eq. (4) coordinates (alpha, beta, gamma, Px, Py, Pz) of a pose."""
    return np.concatenate([kinematics.euler_zyx(pose.rotation), pose.translation])


# --------------------------------------------------------------------------- IK tracking
_SIGN_TOL = 1e-7  # |k| (m) above which a factor's sign is remembered for branch tie-breaks
_WRIST_FREE = 1e-8  # |s5| under which th4 is taken from the prediction (only th4 + th6 defined)
def _wrist_given_th4(R3t_R: Array, th4: float) -> tuple[float, float]:
    """(th5, th6) that best realise 3R6 = ``R3t_R`` with th4 fixed (exact where s5 → 0).

    With A4 = Rx(-90°) Rz(th4): A4ᵀ 3R6 = Ry(-th5) Rz(th6).
    """
    M = (rot_x(-math.pi / 2) @ rot_z(th4)).T @ R3t_R
    th5 = math.atan2(-M[0, 2], M[2, 2])
    N = rot_y(th5) @ M
    return th5, math.atan2(N[1, 0], N[0, 0])


def _wrapf(x: float) -> float:
    return math.pi - (math.pi - x) % (2.0 * math.pi)


def _select(dh: kinematics.DH, sols: Array, prev: Array, pred: Array, R: Array,
            signs: list[float]) -> Array:
    """One sample of :func:`track_ik`: the candidate continuing the previous ones."""
    # arm branch: nearest in joints 1-3; a near tie (the two elbow solutions merge at k2 = 0)
    # is broken by the remembered signs of k1, k2, so a tangent touch keeps its branch.
    p0, p1, p2 = float(prev[0]), float(prev[1]), float(prev[2])
    arms: list[tuple[float, int]] = []
    for i, s in enumerate(sols):
        arms.append((math.sqrt(_wrapf(s[0] - p0) ** 2 + _wrapf(s[1] - p1) ** 2
                               + _wrapf(s[2] - p2) ** 2), i))
    dmin = min(a[0] for a in arms)
    near = [a for a in arms if a[0] <= 1.5 * dmin + 1e-12]
    if len({(round(sols[i][0], 9), round(sols[i][1], 9), round(sols[i][2], 9))
            for _, i in near}) > 1:
        def mismatch(i: int) -> int:
            k = singular_factors(dh.a1, dh.a2, dh.a3, dh.d4, sols[i][1], sols[i][2], 0.0)
            return sum(1 for j in (0, 1) if signs[j] != 0.0 and k[j] * signs[j] < 0.0)
        best = min(near, key=lambda a: (mismatch(a[1]), a[0]))[1]
    else:
        best = min(near)[1]
    qa = sols[best][:3]
    wrists = [s[3:] for s in sols if abs(_wrapf(s[0] - qa[0])) + abs(_wrapf(s[1] - qa[1]))
              + abs(_wrapf(s[2] - qa[2])) <= 1e-9]
    # wrist: continuity of the signed th5 (predicted linearly), then of th4
    p3, p4 = float(pred[3]), float(pred[4])
    qw = min(wrists, key=lambda w: (round(abs(_wrapf(w[1] - p4)), 12), abs(_wrapf(w[0] - p3))))
    if abs(math.sin(qw[1])) < _WRIST_FREE:  # th4 ill-defined: continue it, re-solve th5, th6
        th5, th6 = _wrist_given_th4(kinematics.r03(qa).T @ R, p3)
        qw = np.array([p3, th5, th6])
    return np.concatenate([qa, qw])


def _newton_ik(arm: Arm, pose: pin.SE3, q: Array, tol: float = 1e-13,
               iters: int = 50) -> Array:
    """Newton iterations on the tool pose from ``q`` (arms without closed-form IK)."""
    e = np.full(6, np.inf)
    for _ in range(iters):
        T = arm.fk(q)
        e = np.concatenate([pose.translation - T.translation,
                            pin.log3(pose.rotation @ T.rotation.T)])
        if np.linalg.norm(e) < tol:
            return q
        J = arm.jacobian(q)
        q = q + J.T @ np.linalg.solve(J @ J.T + 1e-12 * np.eye(6), e)
    raise UnreachablePose(f"{arm.name}: Newton IK did not converge "
                          f"(residual {np.linalg.norm(e):.2e})")


def _limit_shift(arm: Arm, q: Array, prev: Array) -> Array:
    """``q`` with each joint at its 2π image nearest ``prev``; off the limits, the images that
    fit (:meth:`Arm.nearest_solution`, which raises UnreachablePose if none does)."""
    shifted = prev + wrap(q - prev)
    if np.all(shifted >= arm.q_min) and np.all(shifted <= arm.q_max):
        return shifted
    return arm.nearest_solution(q[None, :], prev)


def track_ik(arm: Arm, traj: Trajectory, q0: ArrayLike) -> Array:
    """Joint path (N, 6) following the sampled path ``traj`` on one continuous IK branch.

    Sample 0 takes the IK solution continuing ``q0`` (normally ``q0`` itself); each later sample
    the one continuing its predecessors: arm branch (joints 1-3) nearest the previous sample
    (ties at k2 = 0 keep the signs of k1, k2, so a path tangent to the boundary stays on its
    elbow branch), wrist solution by continuity of the signed th5 (so a th5 = 0 crossing keeps
    th4 continuous instead of jumping families), free angles (th1 on axis 1, th4 at s5 = 0)
    continued from the previous samples; each joint is moved to the 2π image nearest the
    previous sample that fits the limits (:meth:`Arm.nearest_solution`). Arms without a DH
    table use Newton iterations from the predicted configuration.

    Raises:
        UnreachablePose: if a sample is out of reach or off the limits on this branch.
    """
    q0 = _validate.vector(q0, 6, "q0")
    n = len(traj)
    Q = np.empty((n, 6))
    prev, prev2 = q0, q0
    dh = arm.dh
    signs = [0.0, 0.0]
    if dh is not None:
        C, free = kinematics.ik_candidates(dh, traj.rotation, traj.position)
        k = singular_factors(dh.a1, dh.a2, dh.a3, dh.d4, q0[1], q0[2], q0[4])
        signs = [math.copysign(1.0, k[j]) if abs(k[j]) > _SIGN_TOL else 0.0 for j in (0, 1)]
    for i in range(n):
        pred = prev + (prev - prev2)
        try:
            if dh is None:
                q = _limit_shift(arm, _newton_ik(arm, traj.pose(i), pred), prev)
            else:
                if free[i]:
                    sols = arm.ik(traj.pose(i), prev)
                else:
                    sols = C[i][~np.isnan(C[i, :, 0])]
                if len(sols) == 0:
                    raise UnreachablePose("pose out of reach")
                q = _limit_shift(arm, _select(dh, sols, prev, pred, traj.rotation[i], signs),
                                 prev)
                k = singular_factors(dh.a1, dh.a2, dh.a3, dh.d4, q[1], q[2], q[4])
                for j in (0, 1):
                    if abs(k[j]) > _SIGN_TOL:
                        signs[j] = math.copysign(1.0, k[j])
        except UnreachablePose as exc:
            raise UnreachablePose(
                f"{arm.name}: the path leaves the workspace of the tracked branch at sample {i} "
                f"(t = {traj.t[i]:.6g} s, x = {np.array2string(traj.x[i], precision=6)}): {exc}"
            ) from None
        Q[i] = q
        prev2, prev = prev, q
    return Q


# --------------------------------------------------------------------------- events
class Events(NamedTuple):
    """Singular events of a tracked path (times in s, lengths in m).

    boundary_time, boundary_k2: time of min |k2| (the boundary touch) and k2 there.
    wrist_crossings: times where k3 = sin th5 changes sign (linear interpolation).
    k1_min, k1_min_time: min |k1| and its time. shoulder_crossings: times where k1 changes sign.
    elbow_crossings: times where k2 changes sign. factors: (N, 3) [k1, k2, k3] along the path.
    """

    boundary_time: float
    boundary_k2: float
    wrist_crossings: Array
    k1_min: float
    k1_min_time: float
    shoulder_crossings: Array
    elbow_crossings: Array
    factors: Array


def sign_changes(t: ArrayLike, k: ArrayLike) -> Array:
    """Times where ``k`` changes sign: linear interpolation between the two samples, or the
    middle of a run of exact zeros between samples of opposite signs."""
    t = np.asarray(t, dtype=float)
    k = np.asarray(k, dtype=float)
    nz = np.flatnonzero(k != 0.0)
    if len(nz) < 2:
        return np.zeros(0)
    a, b = nz[:-1], nz[1:]
    i = np.flatnonzero(k[a] * k[b] < 0.0)
    a, b = a[i], b[i]
    lin = t[a] + (t[b] - t[a]) * k[a] / (k[a] - k[b])
    mid = 0.5 * (t[np.minimum(a + 1, len(t) - 1)] + t[np.maximum(b - 1, 0)])
    return np.where(b == a + 1, lin, mid)


def events(arm: Arm, traj: Trajectory, Q: ArrayLike) -> Events:
    """Boundary touch, wrist and shoulder crossings of the joint path ``Q`` along ``traj``."""
    Q = _validate.batch(Q, 6, "Q")
    if len(Q) != len(traj):
        raise ValueError(f"Q has {len(Q)} samples, traj has {len(traj)}")
    K = np.array([arm.factors(q) for q in Q])
    t = traj.t
    ib = int(np.argmin(np.abs(K[:, 1])))
    i1 = int(np.argmin(np.abs(K[:, 0])))
    return Events(float(t[ib]), float(K[ib, 1]), sign_changes(t, K[:, 2]),
                  float(abs(K[i1, 0])), float(t[i1]), sign_changes(t, K[:, 0]),
                  sign_changes(t, K[:, 1]), K)
