"""MoveIt 2 Servo-style singularity scaling of the undamped pseudo-inverse."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.baselines._base import Array, PinocchioSolver, check_positive, check_twist, svd
from singav.baselines._compiled import check_backend, kernel_for
from singav.baselines._compiled import servo_scale as _servo_scale
from singav.baselines.nullspace import QD0

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: MoveIt Servo defaults (``servo_parameters.yaml``): condition numbers and step.
KAPPA_LOW = 17.0
KAPPA_HARD = 30.0
LEAVING_MULTIPLIER = 2.0
STEP_SCALE = 0.01


def condition_number(s: ArrayLike) -> float:
    """``κ = σ_1/σ_6`` of descending singular values (``inf`` if σ_6 = 0)."""
    s = np.asarray(s, dtype=np.float64)
    return float(s[0] / s[-1]) if s[-1] > 0.0 else np.inf


def servo_scale(kappa: float, towards: bool, kappa_low: float = KAPPA_LOW,
                kappa_hard: float = KAPPA_HARD,
                leaving_multiplier: float = LEAVING_MULTIPLIER) -> float:
    """MoveIt's velocity scale (dimensionless, in [0, 1]) for condition number ``kappa``.

    ``κ ≤ κ_low``: 1. ``κ_low < κ < κ_hard``: ``1 - (κ - κ_low)/(κ_up - κ_low)`` with
    ``κ_up = κ_hard`` when moving towards the singularity, and
    ``κ_up = κ_low + (κ_hard - κ_low) · leaving_multiplier`` when moving away (so the factor
    falls more slowly). ``κ ≥ κ_hard``: 0 (halt) in either direction, as in MoveIt. The one
    formula, :func:`singav.baselines._compiled.servo_scale` (also compiled into the step).
    """
    return _servo_scale(kappa, towards, kappa_low, kappa_hard, leaving_multiplier)


def pinv_rates(U: Array, s: Array, Vt: Array, twist: Array) -> Array:
    """Undamped pseudo-inverse ``V Σ⁺ Uᵀ twist`` (zero singular values dropped)."""
    inv = np.zeros_like(s)
    np.divide(1.0, s, out=inv, where=s > 0.0)
    return Vt.T @ (inv * (U.T @ twist))


def servo_rates(J: ArrayLike, twist: ArrayLike, towards: bool, kappa_low: float = KAPPA_LOW,
                kappa_hard: float = KAPPA_HARD,
                leaving_multiplier: float = LEAVING_MULTIPLIER) -> Array:
    """``scale · J⁺ ẋ`` (rad/s) with the direction (``towards``) given; see :func:`servo_scale`."""
    U, s, Vt = svd(J)
    twist = check_twist(twist)
    scale = servo_scale(condition_number(s), towards, kappa_low, kappa_hard, leaving_multiplier)
    if scale == 0.0:
        return np.zeros(Vt.shape[1])
    return scale * pinv_rates(U, s, Vt, twist)


class ServoScaling(PinocchioSolver):
    """Undamped pseudo-inverse scaled down near singularities, as MoveIt 2 Servo does.

    Reference: MoveIt 2, ``moveit_servo`` ``velocityScalingFactorForSingularity``
    (``moveit_ros/moveit_servo/src/utils/common.cpp``; BSD-3) and its parameters
    ``lower_singularity_threshold = 17``, ``hard_stop_singularity_threshold = 30``,
    ``leaving_singularity_threshold_multiplier = 2``, ``singularity_step_scale = 0.01``
    (the defaults here). Reimplemented from its documented behaviour:

    1. ``q̇₀ = J⁺ ẋ = V Σ⁻¹ Uᵀ ẋ`` (undamped, via the SVD) and ``κ = σ_1/σ_6``.
    2. Direction: ``u_6`` (last column of U) has an arbitrary sign (here fixed: its entry of
       largest magnitude positive, so that every SVD starts the probe alike; where κ grows
       both ways the probe's answer depends on that sign). Take the small task step
       ``δx = step_scale · u_6`` (step_scale in m or rad, the units of the twist rows), move
       to ``q + J⁺ δx``, evaluate the Jacobian there (the arm's Pinocchio Jacobian, the same
       one the solver inverts) and its κ; if κ did not grow, flip ``u_6``. The command moves
       towards the singularity when ``u_6 · ẋ > 0``. (Only computed for κ_low < κ < κ_hard,
       the only band where the direction changes the result.)
    3. Scale (:func:`servo_scale`): 1 up to κ_low; linear to 0 at κ_hard when approaching;
       when leaving, the line ends at ``κ_low + 2 (κ_hard - κ_low) = 43`` instead, so the arm
       leaves faster than it came. At ``κ ≥ κ_hard`` the command is zero in either direction
       (MoveIt halts there; an arm driven past κ_hard stays halted).

    Units: κ and all thresholds are dimensionless condition numbers of the SI Jacobian. On a
    redundant arm J⁺ is the minimum-norm pseudo-inverse; MoveIt Servo has no null-space task,
    so a ``qd0`` is refused.

    Halting: at κ ≥ κ_hard the rates are zero by design; :meth:`halted` names the reason
    (``"κ = 417 ≥ 30"``), the hook through which the harness reports the run as halted
    (:mod:`singav.solver`), not as a tracking failure.

    Backends: ``"compiled"`` (default) runs the compiled step of
    :mod:`singav.baselines._compiled` (:func:`~singav.baselines._compiled.servo_step`): the
    arm's Jacobian from its compiled chain, one SVD for ``J⁺ ẋ`` and κ, and for
    κ_low < κ < κ_hard the direction probe with the compiled Jacobian at the probe's
    configuration and a second SVD, all in one call (:meth:`solve_jacobian`, given J, takes
    ``J⁺ ẋ`` and κ from the compiled kernel on J). ``"reference"`` is the numpy code
    throughout (:func:`servo_rates`, :func:`pinv_rates`, Pinocchio's Jacobian), the one the
    compiled code is checked against; the two agree to rounding where the rates are applied
    (scale > 0, so κ < κ_hard).

    Args:
        arm: the arm.
        kappa_low: condition number where the slowdown starts (≥ 1); default 17.
        kappa_hard: condition number of the hard stop (> kappa_low); default 30.
        leaving_multiplier: stretch of the slowdown band when leaving (≥ 1); default 2.
        step_scale: length of the direction probe step (m or rad, > 0); default 0.01.
        backend: ``"compiled"`` (default) or ``"reference"`` (see Backends above).
    """

    name = "servo"
    PARAMS = ("kappa_low", "kappa_hard", "leaving_multiplier", "step_scale", "backend")
    REGION = "κ > κ_low (slowdown or hard stop)"
    PACKAGE_DEFAULTS = {"kappa_low": KAPPA_LOW, "kappa_hard": KAPPA_HARD}

    def damping_region(self, sigma: ArrayLike) -> NDArray[np.bool_]:
        """Where MoveIt's scaling slows the command (or stops it): κ = σ1/σ6 > κ_low."""
        s = np.asarray(sigma, dtype=float)
        return s[:, 0] > self.kappa_low * s[:, -1]
    nominal_call_us = 28.0

    def __init__(self, arm: Arm, *, kappa_low: float = KAPPA_LOW,
                 kappa_hard: float = KAPPA_HARD, leaving_multiplier: float = LEAVING_MULTIPLIER,
                 step_scale: float = STEP_SCALE, backend: str = "compiled",
                 qd0: QD0 = None) -> None:
        super().__init__(arm, qd0=qd0)  # refuses a null-space task by name
        self.kappa_low = check_positive(kappa_low, "kappa_low")
        self.kappa_hard = check_positive(kappa_hard, "kappa_hard")
        if self.kappa_low < 1.0:
            raise ValueError(f"kappa_low must be ≥ 1 (a condition number), got {kappa_low!r}")
        if self.kappa_low >= self.kappa_hard:
            raise ValueError(f"kappa_low ({kappa_low!r}) must be < kappa_hard ({kappa_hard!r})")
        self.leaving_multiplier = check_positive(leaving_multiplier, "leaving_multiplier")
        if self.leaving_multiplier < 1.0:
            raise ValueError("leaving_multiplier must be ≥ 1 (else the scale turns negative "
                             f"before kappa_hard), got {leaving_multiplier!r}")
        self.step_scale = check_positive(step_scale, "step_scale")
        self.backend = check_backend(backend)

    def moving_towards(self, q: ArrayLike, twist: ArrayLike, J: ArrayLike | None = None) -> bool:
        """Whether ``twist`` (m/s, rad/s) at ``q`` (rad) moves towards the nearest singularity.

        MoveIt's probe: step ``step_scale · u_6`` through ``J⁺``, compare κ, fix the sign of
        u_6, then test ``u_6 · twist > 0``. ``J`` defaults to the Pinocchio Jacobian at ``q``.
        """
        q, twist = _validate.angles(q, "q", self.n), check_twist(twist)
        J = self.jacobian(q) if J is None else J
        return self._towards(q, *svd(J), twist)

    def _towards(self, q: Array, U: Array, s: Array, Vt: Array, twist: Array) -> bool:
        u6 = U[:, -1].copy()
        if u6[np.argmax(np.abs(u6))] < 0.0:  # the SVD's sign is arbitrary: fix it
            u6 = -u6
        q_next = q + pinv_rates(U, s, Vt, self.step_scale * u6)
        if condition_number(svd(self.jacobian(q_next))[1]) <= condition_number(s):
            u6 = -u6
        return bool(u6 @ twist > 0.0)

    def _scale(self, q: Array, U: Array, s: Array, Vt: Array, twist: Array) -> float:
        kappa = condition_number(s)
        # the direction only matters strictly inside the band (κ_low, κ_hard)
        towards = (True if kappa <= self.kappa_low or kappa >= self.kappa_hard
                   else self._towards(q, U, s, Vt, twist))
        return servo_scale(kappa, towards, self.kappa_low, self.kappa_hard,
                           self.leaving_multiplier)

    def scale_factor(self, q: ArrayLike, twist: ArrayLike, J: ArrayLike | None = None) -> float:
        """The velocity scale (dimensionless, [0, 1]) applied at ``q`` (rad) for ``twist``."""
        q, twist = _validate.angles(q, "q", self.n), check_twist(twist)
        J = self.jacobian(q) if J is None else J
        return self._scale(q, *svd(J), twist)

    def solve_jacobian(self, J: ArrayLike, twist: ArrayLike, towards: bool = True) -> Array:
        """Joint rates (rad/s) for the twist with the given Jacobian and direction flag."""
        if self.backend == "reference":
            return servo_rates(J, twist, towards, self.kappa_low, self.kappa_hard,
                               self.leaving_multiplier)
        J, twist = self.check_jacobian(J), check_twist(twist)
        return self._compiled_rates(J, twist, lambda: towards)

    def _compiled_rates(self, J: Array, twist: Array, towards: Callable[[], bool]) -> Array:
        """``scale · J⁺ ẋ`` with J⁺ ẋ and κ from the compiled kernel; ``towards()`` is asked
        only for κ_low < κ < κ_hard.
        """
        kernel = kernel_for(self, "pinv", (), self.name)
        status, qd = kernel.call(J, twist)
        kappa = condition_number(kernel.sigma)
        towards_ = True if kappa <= self.kappa_low or kappa >= self.kappa_hard else towards()
        scale = servo_scale(kappa, towards_, self.kappa_low, self.kappa_hard,
                            self.leaving_multiplier)
        if scale == 0.0:
            return np.zeros(self.n)
        kernel.check(status, twist, qd)
        return scale * qd

    def _step_spec(self) -> tuple[str, tuple[float, ...]] | None:
        if self.backend != "compiled":
            return None
        return "servo", (self.kappa_low, self.kappa_hard, self.leaving_multiplier,
                         self.step_scale)

    def halted(self, q: ArrayLike, twist: ArrayLike) -> str | None:
        """Why the solver halts at ``q`` (rad) for ``twist``: MoveIt's hard stop, κ ≥ κ_hard
        (zero rates by design), as ``"κ = 417 ≥ 30"``; ``None`` where it moves. κ is the one
        :meth:`joint_velocity` uses (the hook of :mod:`singav.solver`).
        """
        q, twist = _validate.angles(q, "q", self.n), check_twist(twist)
        step = self._step()
        if step is not None:
            step.run(np.ascontiguousarray(q), np.ascontiguousarray(twist))
            kappa = condition_number(step.sigma)
        else:
            kappa = condition_number(svd(self.jacobian(q))[1])
        if kappa >= self.kappa_hard:
            return f"κ = {kappa:.3g} ≥ {self.kappa_hard:g}"
        return None

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        if q is None:  # the scale looks along the motion from q (solve_jacobian takes a flag)
            raise ValueError("ServoScaling needs q: use solve_jacobian(J, twist, towards)")
        if self.backend == "compiled":
            return self._compiled_rates(J, twist, lambda: self._towards(q, *svd(J), twist))
        U, s, Vt = svd(J)
        scale = self._scale(q, U, s, Vt, twist)
        if scale == 0.0:
            return np.zeros(self.n)
        return scale * pinv_rates(U, s, Vt, twist)
