"""Null-space manipulability-gradient avoidance (Yoshikawa 1985): steer away from singularities."""

from __future__ import annotations

from typing import TYPE_CHECKING

from singav.baselines._base import (
    Array,
    PinocchioSolver,
    check_arm,
    check_nonnegative,
    check_positive,
)
from singav.baselines._compiled import svd
from singav.baselines.direct import RCOND
from singav.baselines.nullspace import QD0, manipulability_task, project
from singav.exceptions import SingularConfiguration

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: Default gain k of the gradient (rad/s per unit of ∇w; w in the mixed units of J to the
#: sixth): on the Panda and the iiwa |k ∇w| is 0.01-0.2 rad/s at random configurations.
GAIN = 1.0


class ManipulabilityGradient(PinocchioSolver):
    """Gradient projection of the manipulability: ``q̇ = J⁺ ẋ + k (I - J⁺J) ∇w``.

    ``w(q) = sqrt(det(J Jᵀ))`` is Yoshikawa's manipulability (T. Yoshikawa, "Manipulability of
    robotic mechanisms", Int. J. Robot. Res. 4(2), 1985; the gradient projection of Liégeois
    1977): its gradient, projected into the null space of J, moves a redundant arm away from
    the singularities (w = 0) without disturbing the tool. ∇w is computed in closed form from
    the derivatives of the Jacobian (:func:`~singav.baselines.nullspace.manipulability_gradient`).
    The primary inverse is the undamped pseudo-inverse J⁺ (as in the cited method), refused like
    the direct inverse where ``σ_6 < rcond σ_1`` (:class:`~singav.SingularConfiguration`); the
    projector ``I - V Vᵀ`` (:func:`~singav.baselines.nullspace.project`). On a 6-joint arm
    the null space is empty and the method is the direct inverse.

    ``qd0`` replaces the gradient by another secondary task (then this is the pseudo-inverse
    with a null-space task).

    Args:
        arm: the arm.
        gain: k (≥ 0); default 1.0.
        rcond: relative singularity threshold of J⁺ (in (0, 1)); default 1e-12.
        qd0: a secondary joint velocity (rad/s, (n,)) or function of q instead of k ∇w.
    """

    name = "manip-grad"
    PARAMS = ("gain", "rcond")
    NULL_SPACE = True
    nominal_call_us = 60.0

    def __init__(self, arm: Arm, *, gain: float = GAIN, rcond: float = RCOND,
                 qd0: QD0 = None) -> None:
        check_arm(arm)  # before the default task reads it
        super().__init__(arm, qd0=manipulability_task(arm, gain) if qd0 is None else qd0)
        self.gain = check_nonnegative(gain, "gain")
        self.rcond = check_positive(rcond, "rcond")
        if self.rcond >= 1.0:
            raise ValueError(f"rcond must be in (0, 1), got {rcond!r}")

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        U, s, V = svd(J)
        if not s[-1] >= self.rcond * s[0] or s[0] == 0.0:
            raise SingularConfiguration(
                f"Jacobian is singular: σ_min/σ_max = {s[-1] / s[0] if s[0] else 0.0:.3g} "
                f"< {self.rcond:g}")
        x0 = self.secondary(q)
        assert x0 is not None  # a task is always set
        return V @ ((U.T @ twist) / s) + project(V, x0)
