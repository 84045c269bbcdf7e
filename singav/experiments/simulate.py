"""Simulation modes of section 4: joint rates along the reference path, and closed loop.

* :func:`along_path` (Fig. 4): each solver's joint rates at the configurations of the
  reference path (closed-form IK on one continuous branch,
  :func:`singav.experiments.trajectory.track_ik`).
* :func:`closed_loop` (section 4.2, Figs. 6-7): resolved-rate control integrated at 1/dt
  (1 kHz by default), q̇ = solver(q, ẋ_d + K e) with the pose error e, optional seeded
  measurement noise, the same joint-velocity limiting for every solver. A solver that raises,
  returns non-finite rates or diverges is reported as failed at that time.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.exceptions import SingavError
from singav.experiments.trajectory import StraightLine, Trajectory
from singav.solver import VelocitySolver

Array = NDArray[np.float64]


class PathRun(NamedTuple):
    """Joint rates of one solver along a reference path.

    t (N,) s; Q (N, 6) rad, the reference configurations; QD (N, 6) rad/s, NaN where the solver
    raised or returned non-finite rates (``failed`` (N,) marks those samples; ``error`` is the
    first message); step_ns (N,) compute time per call (0 where failed). Each sample is
    independent of the others, so a failure at one sample does not stop the run.
    """

    name: str
    t: Array
    Q: Array
    QD: Array
    step_ns: Array
    failed: NDArray[np.bool_]
    error: str | None

    @property
    def failed_times(self) -> Array:
        """Times (s) of the failed samples."""
        return self.t[self.failed]


def along_path(solver: VelocitySolver, traj: Trajectory, Q: ArrayLike) -> PathRun:
    """Joint rates of ``solver`` at the path configurations ``Q`` for the path's twists."""
    Q = _validate.batch(Q, 6, "Q")
    if len(Q) != len(traj):
        raise ValueError(f"Q has {len(Q)} samples, the trajectory {len(traj)}")
    n = len(Q)
    QD = np.full((n, 6), np.nan)
    step = np.zeros(n)
    failed = np.zeros(n, dtype=bool)
    TW = np.ascontiguousarray(traj.twist)
    Qc = np.ascontiguousarray(Q)
    f = solver.joint_velocity
    clock = time.perf_counter_ns
    err = None
    for i in range(n):
        t0 = clock()
        try:
            qd = f(Qc[i], TW[i])
        except (SingavError, ArithmeticError, np.linalg.LinAlgError) as exc:
            failed[i] = True
            err = err or f"t = {traj.t[i]:.4f} s: {type(exc).__name__}: {exc}"
            continue
        step[i] = clock() - t0
        if not np.all(np.isfinite(qd)):
            failed[i] = True
            err = err or f"t = {traj.t[i]:.4f} s: non-finite joint rates"
            continue
        QD[i] = qd
    return PathRun(solver.name, traj.t, Q, QD, step[~failed], failed, err)


class LoopRun(NamedTuple):
    """A closed-loop run of one solver.

    t (N,) s; Q (N, 6) rad; QD (N, 6) rad/s applied (after limiting); pos_err (N,) m and
    ori_err (N,) rad, the true pose error before each step; limited (N,) bool, whether the
    velocity limit scaled the command; step_ns solver time per call; failed_at (s) or None.
    Rows after a failure are NaN.
    """

    name: str
    t: Array
    Q: Array
    QD: Array
    pos_err: Array
    ori_err: Array
    limited: NDArray[np.bool_]
    step_ns: Array
    failed_at: float | None
    error: str | None

    @property
    def n_ok(self) -> int:
        """Number of samples before the failure (all of them if none)."""
        return int(np.searchsorted(self.t, self.failed_at)) if self.failed_at is not None \
            else len(self.t)


def limit_rates(qd: Array, qd_max: Array) -> tuple[Array, bool]:
    """Scale ``qd`` uniformly so that |qd_i| ≤ qd_max_i (keeps the direction); the one
    velocity limiting every solver gets in :func:`closed_loop`."""
    r = float(np.max(np.abs(qd) / qd_max))
    if r > 1.0:
        return qd / r, True
    return qd, False


def closed_loop(
    solver: VelocitySolver,
    line: StraightLine,
    q0: ArrayLike,
    *,
    dt: float = 1e-3,
    gain: tuple[float, float] = (10.0, 10.0),
    limit: bool = True,
    noise: tuple[float, float] = (0.0, 0.0),
    seed: int = 0,
    diverge: tuple[float, float] = (0.05, 0.5),
) -> LoopRun:
    """Resolved-rate control along ``line`` from ``q0`` (rad).

    Args:
        gain: (K_p, K_o) in 1/s: command = ẋ_d + [K_p (p_d - p); K_o log(R_d Rᵀ)].
        limit: scale q̇ uniformly to the arm's velocity limits (:func:`limit_rates`).
        noise: standard deviations of the measured position (m) and orientation (rad, a
            random rotation vector), drawn from ``numpy.random.default_rng(seed)``.
        diverge: position (m) and orientation (rad) errors beyond which the run is stopped and
            the solver reported as failed at that time.
    """
    arm = solver.arm
    q = _validate.vector(q0, 6, "q0").copy()
    dt = _validate.positive(dt, "dt")
    kp, ko = (float(g) for g in gain)
    if kp < 0 or ko < 0:
        raise ValueError(f"gains must be >= 0, got {gain}")
    sp, so = (float(s) for s in noise)
    rng = np.random.default_rng(seed)
    t = line.times(dt)
    ref = line.at(t)
    n = len(t)
    Q = np.full((n, 6), np.nan)
    QD = np.full((n, 6), np.nan)
    ep = np.full(n, np.nan)
    eo = np.full(n, np.nan)
    lim = np.zeros(n, dtype=bool)
    step = np.zeros(n)
    clock = time.perf_counter_ns
    qd_max = arm.qd_max
    failed, err = None, None
    cmd = np.empty(6)
    for i in range(n):
        T = arm.fk(q)
        p, R = T.translation, T.rotation
        e_p = ref.position[i] - p
        e_o = pin.log3(ref.rotation[i] @ R.T)
        Q[i] = q
        ep[i] = np.linalg.norm(e_p)
        eo[i] = np.linalg.norm(e_o)
        if ep[i] > diverge[0] or eo[i] > diverge[1]:
            failed, err = float(t[i]), (f"diverged: position error {ep[i] * 1e3:.1f} mm, "
                                        f"orientation error {np.degrees(eo[i]):.1f} deg")
            break
        if sp or so:  # measured pose
            e_p = ref.position[i] - (p + rng.normal(0.0, sp, 3))
            e_o = pin.log3(ref.rotation[i] @ (pin.exp3(rng.normal(0.0, so, 3)) @ R).T)
        cmd[:3] = ref.twist[i, :3] + kp * e_p
        cmd[3:] = ref.twist[i, 3:] + ko * e_o
        t0 = clock()
        try:
            qd = solver.joint_velocity(q, cmd)
        except (SingavError, ArithmeticError, np.linalg.LinAlgError) as exc:
            failed, err = float(t[i]), f"{type(exc).__name__}: {exc}"
            break
        step[i] = clock() - t0
        if not np.all(np.isfinite(qd)):
            failed, err = float(t[i]), "non-finite joint rates"
            break
        if limit:
            qd, lim[i] = limit_rates(qd, qd_max)
        QD[i] = qd
        q = q + qd * dt
    m = n if failed is None else i
    return LoopRun(solver.name, t, Q, QD, ep, eo, lim, step[:m], failed, err)
