"""Simulation modes of section 4: joint rates along the reference path, and closed loop.

* :func:`along_path` (Fig. 4): each solver's joint rates at the configurations of the
  reference path (closed-form IK on one continuous branch,
  :func:`singav.experiments.trajectory.track_ik`).
* :func:`closed_loop` (section 4.2, Figs. 6-7): resolved-rate control integrated at 1/dt
  (1 kHz by default), q̇ = solver(q, ẋ_d + K e) with the pose error e, optional seeded
  measurement noise, the same joint-velocity limiting for every solver. A solver that raises,
  returns non-finite rates or diverges is reported as failed at that time.

Both accept any path singav makes: a :class:`~singav.experiments.trajectory.StraightLine` or a
sampled :class:`~singav.experiments.trajectory.Trajectory` (what ``straight_line()`` returns);
:func:`closed_loop` also a twist callback ``f(t, q) -> twist`` (teleoperation, visual servoing;
singav's own extension, not the paper's), integrated open loop with the same velocity limits.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.exceptions import SingavError
from singav.experiments.trajectory import DT, StraightLine, Trajectory
from singav.solver import VelocitySolver

Array = NDArray[np.float64]

#: A twist callback ``f(t, q) -> twist``: time (s) and joint angles (rad, (6,)) to the commanded
#: tool twist [v; w] in the base frame (m/s, rad/s), (6,).
TwistCallback = Callable[[float, Array], ArrayLike]
#: What :func:`closed_loop` follows.
Path = StraightLine | Trajectory | TwistCallback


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


def _uniform_dt(t: Array, name: str) -> float:
    """The sampling period of the sample times ``t`` (s), refused unless uniform (to 1e-9)."""
    if t.ndim != 1 or len(t) < 2 or not np.all(np.isfinite(t)):
        raise ValueError(f"{name}.t must hold at least two finite sample times")
    d = np.diff(t)
    dt = float(d[0])
    if not dt > 0.0 or np.max(np.abs(d - dt)) > 1e-9 * max(dt, 1.0):
        raise ValueError(f"{name}.t must be increasing with a constant step")
    return dt


def along_path(solver: VelocitySolver, traj: Trajectory | StraightLine, Q: ArrayLike) -> PathRun:
    """Joint rates of ``solver`` at the path configurations ``Q`` (rad, (N, 6)) for the path's
    twists.

    Args:
        solver: the velocity solver (:class:`singav.VelocitySolver`).
        traj: a sampled :class:`Trajectory` with N samples, or a :class:`StraightLine`, then
            evaluated at N times evenly spaced over [0, tf] (``line.sample(tf / (N - 1))``).
        Q: the configurations, e.g. from :func:`singav.experiments.trajectory.track_ik`.

    Raises:
        ValueError: if ``traj`` is neither, or ``Q`` does not match its samples.
    """
    Q = _validate.batch(Q, solver.arm.n_joints, "Q")
    if isinstance(traj, StraightLine):
        if len(Q) < 2:
            raise ValueError(f"Q must have at least 2 samples along a StraightLine, got {len(Q)}")
        traj = traj.at(np.linspace(0.0, traj.tf, len(Q)))
    elif not isinstance(traj, Trajectory):
        raise ValueError(f"traj must be a Trajectory or a StraightLine, got "
                         f"{type(traj).__name__}")
    if len(Q) != len(traj):
        raise ValueError(f"Q has {len(Q)} samples, the trajectory {len(traj)}")
    n = len(Q)
    QD = np.full((n, Q.shape[1]), np.nan)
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
    velocity limiting every solver gets in :func:`closed_loop`.
    """
    r = float(np.max(np.abs(qd) / qd_max))
    if r > 1.0:
        return qd / r, True
    return qd, False


def _reference(path: StraightLine | Trajectory, dt: float | None) -> tuple[Array, Trajectory]:
    """Sample times and reference of a pose path for :func:`closed_loop`."""
    if isinstance(path, StraightLine):
        t = path.times(DT if dt is None else dt)
        return t, path.at(t)
    dt_path = _uniform_dt(np.asarray(path.t, dtype=float), "path")
    if dt is not None and abs(float(dt) - dt_path) > 1e-9 * dt_path:
        raise ValueError(f"dt = {dt!r} s differs from the sampled path's step {dt_path!r} s; "
                         "leave dt out to run at the path's own step")
    return np.asarray(path.t, dtype=float), path


def closed_loop(
    solver: VelocitySolver,
    path: Path,
    q0: ArrayLike,
    *,
    dt: float | None = None,
    gain: tuple[float, float] = (10.0, 10.0),
    limit: bool = True,
    noise: tuple[float, float] = (0.0, 0.0),
    seed: int = 0,
    diverge: tuple[float, float] = (0.05, 0.5),
    tf: float | None = None,
    qd_max: ArrayLike | None = None,
) -> LoopRun:
    """Resolved-rate control from ``q0`` (rad) along ``path``, Euler-integrated every ``dt``.

    Args:
        solver: the velocity solver (:class:`singav.VelocitySolver`); its arm is simulated.
        path: what to follow: a :class:`StraightLine` (sampled every ``dt``, default 1e-3 s);
            a sampled :class:`Trajectory` such as ``straight_line()`` returns (run at its own
            uniform step; ``dt``, if given, must equal it); or a twist callback
            ``f(t, q) -> twist`` (m/s, rad/s, base frame) run for ``tf`` seconds: the command
            is the callback's twist alone (no pose reference, so ``gain``, ``noise`` and
            ``diverge`` do not apply and ``pos_err``/``ori_err`` are NaN). A callback that
            raises or returns a non-finite twist stops the run with the error reported.
        q0: the start configuration (rad).
        dt: the control period (s); default 1e-3 for a line, the trajectory's own step.
        gain: (K_p, K_o) in 1/s: command = ẋ_d + [K_p (p_d - p); K_o log(R_d Rᵀ)].
        limit: scale q̇ uniformly to the velocity limits (:func:`limit_rates`).
        noise: standard deviations of the measured position (m) and orientation (rad, a
            random rotation vector), drawn from ``numpy.random.default_rng(seed)``.
        seed: the seed of the measurement noise.
        diverge: position (m) and orientation (rad) errors beyond which the run is stopped and
            the solver reported as failed at that time.
        tf: duration (s) of a callback run (required then, refused otherwise); tf / dt must be
            an integer.
        qd_max: joint velocity limits (rad/s, (6,), > 0) used by ``limit``; default the arm's
            ``qd_max``.

    Raises:
        ValueError: for a path of another type, a bad ``dt``, ``tf``, ``qd_max``, gain or
            noise, naming the argument.
    """
    arm = solver.arm
    n_joints = arm.n_joints
    q = _validate.vector(q0, n_joints, "q0").copy()
    if dt is not None:
        dt = _validate.positive(dt, "dt")
    kp, ko, sp, so, qd_max = _loop_settings(arm, gain, noise, qd_max)
    t, ref, callback, dt = _loop_clock(path, dt, tf)
    rng = np.random.default_rng(seed)
    n = len(t)
    Q = np.full((n, n_joints), np.nan)
    QD = np.full((n, n_joints), np.nan)
    ep = np.full(n, np.nan)
    eo = np.full(n, np.nan)
    lim = np.zeros(n, dtype=bool)
    step = np.zeros(n)
    clock = time.perf_counter_ns
    failed, err = None, None
    cmd = np.empty(6)
    for i in range(n):
        Q[i] = q
        if callback is not None:
            try:
                tw = np.asarray(callback(float(t[i]), q.copy()), dtype=float)
            except Exception as exc:  # the user's code: report it as the run's failure
                failed, err = float(t[i]), f"twist callback: {type(exc).__name__}: {exc}"
                break
            if tw.shape != (6,) or not np.all(np.isfinite(tw)):
                failed, err = float(t[i]), (f"twist callback returned {tw!r}, not 6 finite "
                                            "values")
                break
            cmd[:] = tw
        else:
            T = arm.fk(q)
            p, R = T.translation, T.rotation
            e_p = ref.position[i] - p
            e_o = pin.log3(ref.rotation[i] @ R.T)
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


def _loop_settings(arm, gain: tuple[float, float], noise: tuple[float, float],
                   qd_max: ArrayLike | None) -> tuple[float, float, float, float, Array]:
    """The checked gains (1/s), noise levels (m, rad) and velocity limits (rad/s) of
    :func:`closed_loop`.
    """
    kp, ko = (float(g) for g in gain)
    if not (kp >= 0 and ko >= 0 and np.isfinite(kp) and np.isfinite(ko)):
        raise ValueError(f"gains must be finite and >= 0, got {gain}")
    sp, so = (float(s) for s in noise)
    if not (sp >= 0 and so >= 0 and np.isfinite(sp) and np.isfinite(so)):
        raise ValueError(f"noise must be finite and >= 0, got {noise}")
    if qd_max is None:
        limits = arm.qd_max
    else:
        limits = _validate.vector(qd_max, arm.n_joints, "qd_max")
        if not np.all(limits > 0):
            raise ValueError(f"qd_max must be > 0 for every joint, got {limits}")
    return kp, ko, sp, so, limits


def _loop_clock(path: Path, dt: float | None, tf: float | None,
                ) -> tuple[Array, Trajectory | None, Callable | None, float]:
    """(times (s), the sampled reference or None, the twist callback or None, the step (s))
    of a :func:`closed_loop` run along ``path``.
    """
    if isinstance(path, (StraightLine, Trajectory)):
        if tf is not None:
            raise ValueError("tf applies to a twist callback only; a path has its own duration")
        t, ref = _reference(path, dt)
        if dt is None:  # a line at the default step, a sampled path at its own
            dt = DT if isinstance(path, StraightLine) else float(t[1] - t[0])
        return t, ref, None, dt
    if callable(path):
        if tf is None:
            raise ValueError("tf (s) is required with a twist callback")
        tf = _validate.positive(tf, "tf")
        dt = DT if dt is None else dt
        t = StraightLine(np.zeros(6), np.zeros(6), tf, tf / 2.0).times(dt)
        return t, None, path, dt
    raise ValueError(f"path must be a StraightLine, a Trajectory or a callable "
                     f"f(t, q) -> twist, got {type(path).__name__}")
