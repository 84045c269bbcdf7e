"""Singularity-robust task priority (Chiaverini 1997): the twist first, a joint task after it."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from singav.baselines._base import (
    Array,
    PinocchioSolver,
    check_arm,
    check_nonnegative,
    check_positive,
    damped_gains,
    damping_schedule,
)
from singav.baselines._compiled import svd
from singav.baselines.dls import EPS, LAMBDA_MAX
from singav.baselines.nullspace import QD0, posture

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: Gain (1/s) of the default secondary task, the posture task towards the middle of the range.
POSTURE_GAIN = 1.0
#: The projectors of the secondary task.
PROJECTORS = ("damped", "exact")


class TaskPriority(PinocchioSolver):
    """Chiaverini's singularity-robust task-priority redundancy resolution.

    ``q̇ = J^# ẋ + (I - J^# J) q̇_0``

    with the primary task the tool twist ẋ through the damped least-squares inverse
    ``J^# = Σ σ_i/(σ_i² + λ²) v_i u_iᵀ`` (λ² = (1 - (σ_6/ε)²) λ_max² for σ_6 < ε, else 0:
    the variable damping of :class:`~singav.baselines.DLS`), and the secondary task a
    joint-space task, the joint velocity q̇_0 (``qd0``; default the posture task
    ``K (q_mid - q)`` towards the middle of each joint's range, K = 1 1/s,
    :func:`~singav.baselines.nullspace.posture`), solved on its own (its Jacobian is I, so its
    inverse is q̇_0 itself) and then projected into the null space of the primary task:
    the singularity-robust form of S. Chiaverini, "Singularity-robust task-priority redundancy
    resolution for real-time kinematic control of robot manipulators", IEEE Trans. Robot.
    Autom. 13(3), 1997 (eq. 34 with the damped inverse of its section on kinematic
    singularities), which drops the secondary task's compensation of the primary one so that
    no algorithmic singularity arises.

    Projector (``projector``): ``"damped"`` (default) the damped null space
    ``I - J^# J = I - V diag(σ_i²/(σ_i² + λ²)) Vᵀ``: outside the damped region (λ = 0) the
    exact projector onto the null space of J, inside it also lets the secondary task act
    along the damped singular directions (where the primary task gives up accuracy anyway);
    ``"exact"``: ``I - V Vᵀ`` everywhere (J (I - V Vᵀ) = 0).

    Units: λ_max and ε in the mixed units of J (:mod:`singav.baselines._base`), q̇_0 rad/s.

    Args:
        arm: the arm.
        lambda_max: maximum damping λ_max (units of J, ≥ 0); default 0.05 (as DLS).
        eps: singular-region width ε on σ_6 (units of J, > 0); default 0.05 (as DLS).
        projector: ``"damped"`` (default) or ``"exact"``.
        qd0: the secondary task q̇_0 (rad/s, (n,)) or a function of q; default the posture
            task towards the middle of the joint ranges with gain 1 1/s.
    """

    name = "task-priority"
    PARAMS = ("lambda_max", "eps", "projector")
    NULL_SPACE = True
    nominal_call_us = 40.0

    def __init__(self, arm: Arm, *, lambda_max: float = LAMBDA_MAX, eps: float = EPS,
                 projector: str = "damped", qd0: QD0 = None) -> None:
        check_arm(arm)  # before the default task reads it
        super().__init__(arm, qd0=posture(arm, POSTURE_GAIN) if qd0 is None else qd0)
        self.lambda_max = check_nonnegative(lambda_max, "lambda_max")
        self.eps = check_positive(eps, "eps")
        if projector not in PROJECTORS:
            raise ValueError(f"projector must be one of {PROJECTORS}, got {projector!r}")
        self.projector = projector

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        U, s, V = svd(J)
        gains = damped_gains(s, damping_schedule(s[-1], self.eps, self.lambda_max))
        qd = V @ (gains * (U.T @ twist))
        x0 = self.secondary(q)
        assert x0 is not None  # a task is always set
        kept = s * gains if self.projector == "damped" else np.ones(6)  # J^# J = V diag Vᵀ
        return qd + x0 - V @ (kept * (V.T @ x0))
