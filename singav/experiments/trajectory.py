"""Reference paths of section 4: trapezoidal time scaling, pose-space straight lines, IK tracking.

A pose is x = (alpha, beta, gamma, Px, Py, Pz) (eq. 4): Z-Y-X Euler angles (rad) and the tool
point's position (m) in the base frame. A straight line interpolates all six coordinates
linearly in the trapezoidal time scaling s(t) (0 → 1 over tf, acceleration and deceleration
time ts). The desired twist is ``[P'; w]`` with ``w = E(alpha, beta, gamma) (alpha', beta',
gamma')`` (base frame; :func:`singav.spatial.euler_rate_matrix`).

:func:`track_ik` follows one IK branch along a sampled path, as the arm's family tracks it
(docs/scenarios.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.arm import Arm
from singav.arms.tracking import TrackingFailure
from singav.exceptions import UnreachablePose
from singav.spatial import euler_zyx

Array = NDArray[np.float64]

#: Default sampling period of a sampled path (s): the paper's 1 kHz.
DT = 1e-3
#: Accepted durations (s) of tf, ts and the sampling step dt: shorter ones are no physical
#: motion (the trapezoid's acceleration 1/((tf - ts) ts) would overflow), longer ones no run.
TIME_RANGE = (1e-6, 1e7)
#: Most samples of one sampled path (2000 s at 1 kHz).
MAX_SAMPLES = 2_000_000


# --------------------------------------------------------------------------- time scaling
class TimeScaling(NamedTuple):
    """s(t), ṡ(t) (1/s) and s̈(t) (1/s²) of a time scaling, arrays shaped like t."""

    s: Array
    sd: Array
    sdd: Array


def _check_time(x: float, name: str) -> float:
    """``x`` (s) as a float within :data:`TIME_RANGE`, else ``ValueError`` naming it."""
    v = _validate.real_number(x, name)
    lo, hi = TIME_RANGE
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be finite, within [{lo:g}, {hi:g}] s, got {x!r}")
    return v


def _check_timing(tf: float, ts: float) -> tuple[float, float]:
    tf, ts = _check_time(tf, "tf"), _check_time(ts, "ts")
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

    The vectorised form of :func:`singav.spatial.euler_rate_matrix` (held equal to it by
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

    The vectorised form of :func:`singav.spatial.rotation_zyx`.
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
        loop running on its own clock.
        """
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
        dt = _check_time(dt, "dt")
        n = self.tf / dt
        if n + 1 > MAX_SAMPLES:
            raise ValueError(f"tf / dt = {n:.3g} samples, more than the {MAX_SAMPLES:g} of one "
                             f"path; shorten tf or coarsen dt (tf={self.tf!r}, dt={dt!r})")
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
    return np.concatenate([euler_zyx(pose.rotation), pose.translation])


def pose_from_coordinates(x: ArrayLike) -> pin.SE3:
    """The pose of eq. (4) coordinates (alpha, beta, gamma, Px, Py, Pz) (rad, m)."""
    x = _validate.vector(x, 6, "x")
    return pin.SE3(rotations_zyx(x[None, :3])[0], x[3:].copy())


# --------------------------------------------------------------------------- IK tracking
def track_ik(arm: Arm, traj: Trajectory, q0: ArrayLike) -> Array:
    """Joint path (N, 6) following the sampled path ``traj`` on one continuous IK branch.

    Sample 0 takes the IK solution continuing ``q0`` (normally ``q0`` itself); each later
    sample the one continuing its predecessors, as the arm's family tracks them
    (:meth:`singav.arms.family.ArmFamily.track_ik`): the PUMA DH family follows its closed-form
    branches (arm branch nearest the previous sample, ties at k2 = 0 kept on the signs of k1,
    k2, the wrist by continuity of the signed th5, free angles continued;
    :mod:`singav.arms.puma.tracking`), other families use Newton iterations from the predicted
    configuration (:mod:`singav.arms.tracking`). Each joint is moved to the 2π image nearest the
    previous sample that fits the limits (:meth:`Arm.nearest_solution`).

    Raises:
        UnreachablePose: if a sample is out of reach or off the limits on this branch, naming
            the sample, its time and pose.
    """
    q0 = _validate.vector(q0, arm.n_joints, "q0")
    try:
        return arm.track_ik(traj.rotation, traj.position, q0)
    except TrackingFailure as exc:
        i = exc.sample
        raise UnreachablePose(
            f"{arm.name}: the path leaves the workspace of the tracked branch at sample {i} "
            f"(t = {traj.t[i]:.6g} s, x = {np.array2string(traj.x[i], precision=6)}): "
            f"{exc.reason}") from None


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
    middle of a run of exact zeros between samples of opposite signs.
    """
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
    Q = _validate.batch(Q, arm.n_joints, "Q")
    if len(Q) != len(traj):
        raise ValueError(f"Q has {len(Q)} samples, traj has {len(traj)}")
    K = np.array([arm.factors(q) for q in Q])
    t = traj.t
    ib = int(np.argmin(np.abs(K[:, 1])))
    i1 = int(np.argmin(np.abs(K[:, 0])))
    return Events(float(t[ib]), float(K[ib, 1]), sign_changes(t, K[:, 2]),
                  float(abs(K[i1, 0])), float(t[i1]), sign_changes(t, K[:, 0]),
                  sign_changes(t, K[:, 1]), K)
