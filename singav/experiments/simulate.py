"""Simulation modes of section 4: joint rates along the reference path, and closed loop.

* :func:`along_path` (Fig. 4): each solver's joint rates at the configurations of the
  reference path (closed-form IK on one continuous branch,
  :func:`singav.experiments.trajectory.track_ik`).
* :func:`closed_loop` (section 4.2, Figs. 6-7): resolved-rate control integrated at 1/dt
  (1 kHz by default), q̇ = solver(q, ẋ_d + K e) with the pose error e, optional seeded
  measurement noise, the same joint-velocity limiting for every solver.

Outcomes (:data:`OUTCOMES`), as the methods' authors would report them: a run is *tracked*;
or the solver *halted* (zero rates by design, e.g. MoveIt Servo at its hard stop: the
solver's ``halted`` hook, :mod:`singav.solver`, names the reason, e.g. κ = 417 ≥ 30); or it
*refused* (an exact inverse raising :class:`~singav.SingularConfiguration` at a singular
configuration); or it *failed* (another exception, non-finite rates, or in closed loop a pose
error beyond the divergence limits). A closed loop stops at the first of these, so its errors
end there (never a reference walking away from a standing arm); along the path each sample
has its own outcome.

Engines: a solver that offers a compiled step (:func:`singav.solver.compiled_step_of`) runs in
one compiled loop (:mod:`singav.experiments.loop_kernels`; in closed loop on an arm whose
family has a compiled FK), which gives the same run as the Python loop bit for bit (the same
FK, pose error, command, step, limiting, integration and noise) at a fraction of the cost;
the others run the Python loop. ``engine="python"`` forces the Python loop. ``step_ns`` is the
compute time of each solver step: inside the compiled loop the compiled step alone (a
monotonic clock around the call), in the Python loop the ``joint_velocity`` call.

Both accept any path singav makes: a :class:`~singav.experiments.trajectory.StraightLine` or a
sampled :class:`~singav.experiments.trajectory.Trajectory` (what ``straight_line()`` returns);
:func:`closed_loop` also a twist callback ``f(t, q) -> twist`` (teleoperation, visual servoing;
singav's own extension, not the paper's), integrated open loop with the same velocity limits.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.compiled import compiled_kinematics
from singav.exceptions import SingavError, SingularConfiguration
from singav.experiments import loop_kernels as K
from singav.experiments.plant import DynamicPlant, PlantRecord, PlantSettings
from singav.experiments.trajectory import DT, StraightLine, Trajectory
from singav.jit import FK_SIGNATURE, compiled_for
from singav.solver import HALTED, CompiledStep, VelocitySolver, compiled_step_of, halt_reason

Array = NDArray[np.float64]

#: A twist callback ``f(t, q) -> twist``: time (s) and joint angles (rad, (6,)) to the commanded
#: tool twist [v; w] in the base frame (m/s, rad/s), (6,).
TwistCallback = Callable[[float, Array], ArrayLike]
#: What :func:`closed_loop` follows.
Path = StraightLine | Trajectory | TwistCallback
#: The outcomes of a run or a sample (module docstring), by code.
OUTCOMES = ("tracked", "halted", "refused", "failed")
TRACKED, HALTED_OUTCOME, REFUSED, FAILED = range(4)
#: Values of ``engine``.
ENGINES = ("auto", "python", "compiled")
#: Values of ``plant``: the commanded rates integrated exactly (the paper's simulation), or a
#: joint-velocity controller on the arm's rigid-body model (:mod:`singav.experiments.plant`).
PLANTS = ("kinematic", "dynamic")
#: What a solver may raise and the loops report (refusal or failure) instead of propagating.
_REPORTED = (SingavError, ArithmeticError, np.linalg.LinAlgError)


class PathRun(NamedTuple):
    """Joint rates of one solver along a reference path.

    t (N,) s; Q (N, 6) rad, the reference configurations; QD (N, 6) rad/s, NaN where the solver
    refused, raised or returned non-finite rates, 0 where it halted; ``outcome`` (N,) each
    sample's outcome code (:data:`OUTCOMES`); ``failed`` (N,) the failed samples, ``error``
    the first failure's message; ``reasons`` the first (time s, reason) of each outcome other
    than tracked; step_ns the compute time (ns) of the calls that returned rates (tracked and
    halted samples); ``compiled`` whether the compiled loop ran. Each sample is independent of
    the others, so a failure at one sample does not stop the run.
    """

    name: str
    t: Array
    Q: Array
    QD: Array
    step_ns: Array
    failed: NDArray[np.bool_]
    error: str | None
    outcome: NDArray[np.int8] | None = None
    reasons: dict[str, tuple[float, str]] | None = None
    compiled: bool = False

    @property
    def failed_times(self) -> Array:
        """Times (s) of the failed samples."""
        return self.t[self.failed]

    @property
    def no_rates(self) -> NDArray[np.bool_]:
        """The samples without rates: refused or failed (NaN in QD)."""
        return ~np.all(np.isfinite(self.QD), axis=1)

    def times_of(self, outcome: str) -> Array:
        """Times (s) of the samples with ``outcome`` (one of :data:`OUTCOMES`)."""
        codes = self.outcome if self.outcome is not None else np.where(self.failed, FAILED,
                                                                        TRACKED)
        return self.t[codes == OUTCOMES.index(outcome)]


def _uniform_dt(t: Array, name: str) -> float:
    """The sampling period of the sample times ``t`` (s), refused unless uniform (to 1e-9)."""
    if t.ndim != 1 or len(t) < 2 or not np.all(np.isfinite(t)):
        raise ValueError(f"{name}.t must hold at least two finite sample times")
    d = np.diff(t)
    dt = float(d[0])
    if not dt > 0.0 or np.max(np.abs(d - dt)) > 1e-9 * max(dt, 1.0):
        raise ValueError(f"{name}.t must be increasing with a constant step")
    return dt


def along_path(solver: VelocitySolver, traj: Trajectory | StraightLine, Q: ArrayLike, *,
               engine: str = "auto") -> PathRun:
    """Joint rates of ``solver`` at the path configurations ``Q`` (rad, (N, 6)) for the path's
    twists.

    Args:
        solver: the velocity solver (:class:`singav.VelocitySolver`).
        traj: a sampled :class:`Trajectory` with N samples, or a :class:`StraightLine`, then
            evaluated at N times evenly spaced over [0, tf] (``line.sample(tf / (N - 1))``).
        Q: the configurations, e.g. from :func:`singav.experiments.trajectory.track_ik`.
        engine: ``"auto"`` (the compiled loop where the solver offers a compiled step),
            ``"python"`` or ``"compiled"`` (refused where there is none); the same result.

    Raises:
        ValueError: if ``traj`` is neither, ``Q`` does not match its samples, or for a bad
            ``engine``.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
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
    compiled = compiled_step_of(solver) if engine != "python" and Q.shape[1] == 6 else None
    if engine == "compiled" and compiled is None:
        raise ValueError(f"engine='compiled': {solver.name} offers no compiled step")
    TW = np.require(traj.twist, np.float64, ["C", "W"])
    Qc = np.require(Q, np.float64, ["C", "W"])
    if compiled is not None:
        QD, codes, step, reasons = _along_path_compiled(solver, compiled, Qc, TW, traj.t)
    else:
        QD, codes, step, reasons = _along_path_python(solver, Qc, TW, traj.t)
    failed = codes == FAILED
    error = None if "failed" not in reasons else (f"t = {reasons['failed'][0]:.4f} s: "
                                                  f"{reasons['failed'][1]}")
    return PathRun(solver.name, traj.t, Q, QD, step[codes <= HALTED_OUTCOME], failed, error,
                   codes, reasons, compiled is not None)


def _along_path_python(solver: VelocitySolver, Q: Array, TW: Array, t: Array,
                       ) -> tuple[Array, NDArray[np.int8], Array, dict[str, tuple[float, str]]]:
    """(QD, outcome codes, step times (ns), first reasons) of the Python loop."""
    n = len(Q)
    QD = np.full((n, Q.shape[1]), np.nan)
    step = np.zeros(n)
    codes = np.zeros(n, dtype=np.int8)
    reasons: dict[str, tuple[float, str]] = {}
    f = solver.joint_velocity
    clock = time.perf_counter_ns
    for i in range(n):
        t0 = clock()
        try:
            qd = f(Q[i], TW[i])
        except _REPORTED as exc:
            codes[i] = REFUSED if isinstance(exc, SingularConfiguration) else FAILED
            reasons.setdefault(OUTCOMES[codes[i]], (float(t[i]), f"{type(exc).__name__}: {exc}"))
            continue
        step[i] = clock() - t0
        if not np.all(np.isfinite(qd)):
            codes[i] = FAILED
            reasons.setdefault("failed", (float(t[i]), "non-finite joint rates"))
            continue
        QD[i] = qd
        if not np.any(qd):
            why = halt_reason(solver, Q[i], TW[i])
            if why is not None:
                codes[i] = HALTED_OUTCOME
                reasons.setdefault("halted", (float(t[i]), why))
    return QD, codes, step, reasons


def _along_path_compiled(solver: VelocitySolver, compiled: CompiledStep, Q: Array, TW: Array,
                         t: Array,
                         ) -> tuple[Array, NDArray[np.int8], Array, dict[str, tuple[float, str]]]:
    """The compiled loop (:func:`~singav.experiments.loop_kernels.along_path_kernel`); a sample
    whose step returned a status other than 0 and ``halted`` is run once more through
    ``joint_velocity``, whose exception classifies it as the Python loop would.
    """
    n = len(Q)
    QD = np.full((n, 6), np.nan)
    ST = np.zeros(n, dtype=np.int64)
    step = np.zeros(n)
    kernel = compiled_for(K.along_path_kernel, K.ALONG_PATH_SIGNATURE, frozen=True)
    kernel(compiled.step, compiled.constants, Q, TW, QD, ST, step)
    codes = np.zeros(n, dtype=np.int8)
    reasons: dict[str, tuple[float, str]] = {}
    halted = np.flatnonzero(ST == HALTED)
    if halted.size:
        codes[halted] = HALTED_OUTCOME
        QD[halted] = 0.0
        i = int(halted[0])
        reasons["halted"] = (float(t[i]), halt_reason(solver, Q[i], TW[i]) or "halted")
    for i in np.flatnonzero((ST != 0) & (ST != HALTED)):
        code, why = _refusal_or_failure(solver, Q[i], TW[i])
        codes[i] = code
        reasons.setdefault(OUTCOMES[code], (float(t[i]), why))
    return QD, codes, step, reasons


def _refusal_or_failure(solver: VelocitySolver, q: Array, twist: Array) -> tuple[int, str]:
    """(REFUSED or FAILED, message) of a step that returned an error status, from the
    exception ``joint_velocity`` raises for the same input (the Python loop's report).
    """
    try:
        qd = solver.joint_velocity(q.copy(), twist.copy())
    except _REPORTED as exc:
        code = REFUSED if isinstance(exc, SingularConfiguration) else FAILED
        return code, f"{type(exc).__name__}: {exc}"
    if not np.all(np.isfinite(qd)):
        return FAILED, "non-finite joint rates"
    return FAILED, "the compiled step failed where joint_velocity did not"  # pragma: no cover


class LoopRun(NamedTuple):
    """A closed-loop run of one solver.

    t (N,) s; Q (N, 6) rad; QD (N, 6) rad/s applied (after limiting); pos_err (N,) m and
    ori_err (N,) rad, the true pose error before each step; limited (N,) bool, whether the
    velocity limit scaled the command; step_ns the compute time (ns) of each step before the
    stop (module docstring). ``outcome`` (:data:`OUTCOMES`), ``outcome_at`` the time (s) of
    the stop (None: tracked to the end) and ``reason`` why; ``failed_at`` (s) the time of a
    failure (None for the other outcomes) and ``error`` the message of a failure or
    refusal; ``compiled`` whether the compiled loop ran. Rows from the stop on are NaN.
    ``plant`` the dynamic plant's record (:class:`~singav.experiments.plant.PlantRecord`;
    None on the kinematic plant); on the dynamic plant ``QD`` is the velocity reference, the
    actual rates are ``plant.QD``.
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
    outcome: str = "tracked"
    outcome_at: float | None = None
    reason: str | None = None
    compiled: bool = False
    plant: PlantRecord | None = None

    @property
    def stopped_at(self) -> float | None:
        """Time (s) where the run stopped (halted, refused or failed), or None."""
        return self.outcome_at if self.outcome_at is not None else self.failed_at

    @property
    def n_ok(self) -> int:
        """Number of samples before the stop (all of them if none)."""
        stop = self.stopped_at
        return int(np.searchsorted(self.t, stop)) if stop is not None else len(self.t)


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
    engine: str = "auto",
    plant: str = "kinematic",
    plant_settings: PlantSettings | None = None,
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
        engine: ``"auto"``: the compiled loop where the solver offers a compiled step and the
            arm's family a compiled FK (not for a twist callback), else the Python loop;
            ``"python"``; ``"compiled"`` (refused where it is not available). Both loops give
            the same run.
        plant: ``"kinematic"``: q += q̇ dt (the paper's simulation); ``"dynamic"``: q̇ is the
            reference of a joint-velocity controller driving the arm's rigid-body model with
            torque, acceleration and position limits (:mod:`singav.experiments.plant`; the
            Python loop).
        plant_settings: the dynamic plant's settings
            (:class:`~singav.experiments.plant.PlantSettings`; default its defaults).

    Raises:
        ValueError: for a path of another type, a bad ``dt``, ``tf``, ``qd_max``, gain,
            noise, ``engine`` or ``plant``, naming the argument.
        MissingInertias: on the dynamic plant, for an arm without link inertias.
    """
    arm = solver.arm
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    if plant not in PLANTS:
        raise ValueError(f"plant must be one of {PLANTS}, got {plant!r}")
    if plant == "dynamic" and engine == "compiled":
        raise ValueError("engine='compiled' runs the kinematic plant only; the dynamic plant "
                         "runs the Python loop")
    q = _validate.vector(q0, arm.n_joints, "q0").copy()
    if dt is not None:
        dt = _validate.positive(dt, "dt")
    kp, ko, sp, so, qd_max = _loop_settings(arm, gain, noise, qd_max)
    t, ref, callback, dt = _loop_clock(path, dt, tf)
    compiled = None
    if plant == "dynamic":
        dyn = DynamicPlant(arm, q, dt, len(t), plant_settings)
        return _closed_loop_python(solver, t, ref, callback, q,
                                   _Settings(dt, kp, ko, sp, so, limit, qd_max, diverge, seed),
                                   dyn)
    if engine != "python" and callback is None and arm.n_joints == 6:
        fk = compiled_kinematics(arm).fk
        step = compiled_step_of(solver)
        if fk is not None and step is not None:
            compiled = (fk, step)
    if engine == "compiled" and compiled is None:
        raise ValueError(f"engine='compiled' needs a compiled step ({solver.name}) and a "
                         f"compiled FK ({arm.name}) and a pose path, not a callback")
    settings = _Settings(dt, kp, ko, sp, so, limit, qd_max, diverge, seed)
    if compiled is not None:
        assert ref is not None
        return _closed_loop_compiled(solver, *compiled, t, ref, q, settings)
    return _closed_loop_python(solver, t, ref, callback, q, settings)


class _Settings(NamedTuple):
    """The checked settings of a :func:`closed_loop` run (units as its arguments)."""

    dt: float
    kp: float
    ko: float
    sp: float
    so: float
    limit: bool
    qd_max: Array
    diverge: tuple[float, float]
    seed: int


def _stop_fields(outcome: str, at: float | None, why: str | None) -> dict:
    """The LoopRun fields of a stop: failed_at only for a failure, error for a failure or a
    refusal.
    """
    return {"failed_at": at if outcome == "failed" else None,
            "error": why if outcome in ("failed", "refused") else None,
            "outcome": outcome, "outcome_at": at, "reason": why}


def _closed_loop_python(solver: VelocitySolver, t: Array, ref: Trajectory | None,
                        callback: Callable | None, q: Array, s: _Settings,
                        dyn: DynamicPlant | None = None) -> LoopRun:
    """The Python loop of :func:`closed_loop`; with ``dyn`` the commanded rates drive the
    dynamic plant instead of being integrated.
    """
    arm = solver.arm
    n_joints = arm.n_joints
    rng = np.random.default_rng(s.seed)
    n = len(t)
    Q = np.full((n, n_joints), np.nan)
    QD = np.full((n, n_joints), np.nan)
    ep = np.full(n, np.nan)
    eo = np.full(n, np.nan)
    lim = np.zeros(n, dtype=bool)
    step = np.zeros(n)
    clock = time.perf_counter_ns
    outcome, at, why = "tracked", None, None
    cmd = np.empty(6)
    for i in range(n):
        Q[i] = q
        if callback is not None:
            try:
                tw = np.asarray(callback(float(t[i]), q.copy()), dtype=float)
            except Exception as exc:  # the user's code: report it as the run's failure
                outcome, at, why = "failed", float(t[i]), (f"twist callback: "
                                                          f"{type(exc).__name__}: {exc}")
                break
            if tw.shape != (6,) or not np.all(np.isfinite(tw)):
                outcome, at, why = "failed", float(t[i]), (f"twist callback returned {tw!r}, "
                                                          "not 6 finite values")
                break
            cmd[:] = tw
        else:
            assert ref is not None
            T = arm.fk(q)
            p, R = T.translation, T.rotation
            e_p = ref.position[i] - p
            e_o = pin.log3(ref.rotation[i] @ R.T)
            ep[i] = np.linalg.norm(e_p)
            eo[i] = np.linalg.norm(e_o)
            if ep[i] > s.diverge[0] or eo[i] > s.diverge[1]:
                outcome, at, why = "failed", float(t[i]), _diverged(ep[i], eo[i])
                break
            if s.sp or s.so:  # measured pose
                e_p = ref.position[i] - (p + rng.normal(0.0, s.sp, 3))
                e_o = pin.log3(ref.rotation[i] @ (pin.exp3(rng.normal(0.0, s.so, 3)) @ R).T)
            cmd[:3] = ref.twist[i, :3] + s.kp * e_p
            cmd[3:] = ref.twist[i, 3:] + s.ko * e_o
        t0 = clock()
        try:
            qd = solver.joint_velocity(q, cmd)
        except _REPORTED as exc:
            outcome = "refused" if isinstance(exc, SingularConfiguration) else "failed"
            at, why = float(t[i]), f"{type(exc).__name__}: {exc}"
            break
        step[i] = clock() - t0
        if not np.all(np.isfinite(qd)):
            outcome, at, why = "failed", float(t[i]), "non-finite joint rates"
            break
        if not np.any(qd):
            halted = halt_reason(solver, q.copy(), cmd.copy())
            if halted is not None:
                outcome, at, why = "halted", float(t[i]), halted
                break
        if s.limit:
            qd, lim[i] = limit_rates(qd, s.qd_max)
        QD[i] = qd
        if dyn is None:
            q = q + qd * s.dt
        else:
            q = dyn.step(qd)
    m = n if at is None else i
    return LoopRun(solver.name, t, Q, QD, ep, eo, lim, step[:m], **_stop_fields(outcome, at, why),
                   plant=None if dyn is None else dyn.record(m))


def _diverged(ep: float, eo: float) -> str:
    return (f"diverged: position error {ep * 1e3:.1f} mm, orientation error "
            f"{np.degrees(eo):.1f} deg")


def _closed_loop_compiled(solver: VelocitySolver, fk: Any, step: CompiledStep, t: Array,
                          ref: Trajectory, q: Array, s: _Settings) -> LoopRun:
    """The compiled loop of :func:`closed_loop`
    (:func:`~singav.experiments.loop_kernels.closed_loop_kernel`): the same run as
    :func:`_closed_loop_python`; the noise drawn before, from the same generator in the same
    order (each step 3 position then 3 orientation normals, ``loc + scale z``); a step that
    returned an error status is run once more through ``joint_velocity`` for the exception the
    Python loop reports.
    """
    n = len(t)
    if s.sp or s.so:
        z = np.random.default_rng(s.seed).standard_normal((n, 6))
        noise_p = np.ascontiguousarray(0.0 + s.sp * z[:, :3])
        noise_E = np.array([pin.exp3(0.0 + s.so * z[i, 3:]) for i in range(n)])
    else:
        noise_p, noise_E = np.zeros((0, 3)), np.zeros((0, 3, 3))
    Q = np.full((n, 6), np.nan)
    QD = np.full((n, 6), np.nan)
    ep = np.full(n, np.nan)
    eo = np.full(n, np.nan)
    lim = np.zeros(n, dtype=bool)
    step_ns = np.zeros(n)
    cmd = np.zeros(6)
    res = np.zeros(3, dtype=np.int64)
    settings = np.zeros(K.SETTINGS)
    settings[[K.DT, K.KP, K.KO, K.LIMIT, K.DIV_P, K.DIV_O]] = (
        s.dt, s.kp, s.ko, 1.0 if s.limit else 0.0, s.diverge[0], s.diverge[1])
    kernel = compiled_for(K.closed_loop_kernel, K.CLOSED_LOOP_SIGNATURE, frozen=True)
    _w = np.require
    kernel(compiled_for(fk.kernel, FK_SIGNATURE), step.step, _w(fk.constants, np.float64,
           ["C", "W"]), step.constants, _w(q, np.float64, ["C", "W"]),
           _w(ref.position, np.float64, ["C", "W"]), _w(ref.rotation, np.float64, ["C", "W"]),
           _w(ref.twist, np.float64, ["C", "W"]), noise_p, noise_E, settings,
           _w(s.qd_max, np.float64, ["C", "W"]), Q, QD, ep, eo, lim, step_ns, cmd, res)
    m, kind, status = (int(x) for x in res)
    outcome, at, why = "tracked", None, None
    if kind == K.DIVERGED:
        outcome, at, why = "failed", float(t[m]), _diverged(ep[m], eo[m])
    elif kind == K.NONFINITE:
        outcome, at, why = "failed", float(t[m]), "non-finite joint rates"
    elif kind == K.STEP_STATUS and status == HALTED:
        outcome, at = "halted", float(t[m])
        why = halt_reason(solver, Q[m].copy(), cmd.copy()) or f"halted (status {status})"
    elif kind == K.STEP_STATUS:
        code, why = _refusal_or_failure(solver, Q[m], cmd)
        outcome, at = OUTCOMES[code], float(t[m])
    return LoopRun(solver.name, t, Q, QD, ep, eo, lim, step_ns[:m],
                   **_stop_fields(outcome, at, why), compiled=True)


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
