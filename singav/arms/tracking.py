"""IK tracking of a sampled pose path, the generic form: Newton continuation.

:meth:`singav.arms.family.ArmFamily.track_ik` follows a path of tool poses on one continuous
IK branch. This module holds the default (:func:`track_newton`: Newton's method on the tool
pose from the configuration predicted by the two previous samples) and what every form shares:
:func:`limit_shift` (each joint at the 2π image nearest the previous sample that fits the
limits) and :class:`TrackingFailure` (the sample at which the branch is lost). The PUMA family
overrides the default with closed-form branch following (:mod:`singav.arms.puma.tracking`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from singav.exceptions import UnreachablePose
from singav.spatial import wrap

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


class TrackingFailure(UnreachablePose):
    """A sample of a tracked path is out of reach, or off the limits, on the branch followed.

    Attributes:
        sample: the index of the sample.
        reason: why (the message of the underlying :class:`~singav.UnreachablePose`).
    """

    def __init__(self, sample: int, reason: str) -> None:
        super().__init__(f"sample {sample}: {reason}")
        self.sample = sample
        self.reason = reason


def limit_shift(arm: Arm, q: Array, prev: Array) -> Array:
    """``q`` (rad) with each joint at its 2π image nearest ``prev``; off the limits, the images
    that fit (:meth:`singav.Arm.nearest_solution`, which raises UnreachablePose if none
    does).
    """
    shifted = prev + wrap(q - prev)
    if np.all(shifted >= arm.q_min) and np.all(shifted <= arm.q_max):
        return shifted
    return arm.nearest_solution(q[None, :], prev)


def newton_pose(arm: Arm, pose: pin.SE3, q: Array, tol: float = 1e-13,
                iters: int = 50) -> Array:
    """Newton iterations on the tool pose from ``q`` (rad) with the arm's own FK and Jacobian.

    The error is (p - p(q), log3(R R(q)ᵀ)) (m, rad); each step is the damped least-squares
    step Jᵀ (J Jᵀ + 1e-12 I)⁻¹ e. Returns q once |e| < ``tol``.

    Raises:
        UnreachablePose: if ``iters`` iterations do not reach ``tol``.
    """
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


def track_newton(arm: Arm, rotations: Array, positions: Array, q0: Array) -> Array:
    """Joint path (N, n) following the poses (R (N, 3, 3), p (N, 3) m) from ``q0`` (rad).

    Each sample: Newton's method (:func:`newton_pose`) from the configuration predicted
    linearly from the two previous samples, then :func:`limit_shift` against the previous one.

    Raises:
        TrackingFailure: at the first sample that is out of reach or off the limits.
    """
    n = len(positions)
    Q = np.empty((n, len(q0)))
    prev, prev2 = q0, q0
    for i in range(n):
        pred = prev + (prev - prev2)
        try:
            q = limit_shift(arm, newton_pose(arm, pin.SE3(rotations[i], positions[i]), pred),
                            prev)
        except UnreachablePose as exc:
            raise TrackingFailure(i, str(exc)) from None
        Q[i] = q
        prev2, prev = prev, q
    return Q
