"""The null-space task of redundant arms: one argument, ``qd0``, for every solver that takes it.

A redundant arm (n > 6 joints) has joint velocities that do not move the tool: the null space
of its 6 x n Jacobian J. A solver can use it for a secondary task, given as ``qd0``:

* a joint velocity q̇_0 (rad/s, (n,)), the same at every configuration, or
* a function ``q ↦ q̇_0(q)`` (rad → rad/s), e.g. :func:`posture` (towards a rest posture) or
  :func:`manipulability_task` (up the gradient of Yoshikawa's manipulability).

Each solver that supports it says how it uses q̇_0 (``NULL_SPACE = True``; the others refuse a
``qd0`` by name). The SVD methods (direct/pseudo-inverse, DLS, selective damping, J-PARSE) add
the projection :func:`project` of q̇_0 onto the null space, ``N q̇_0`` with ``N = I - V Vᵀ``, V
the n x 6 right singular vectors of J's thin SVD: ``N = I - J⁺J`` wherever J has rank 6, and
J-PARSE's own ``I - J_safety⁺ J_safety`` (armlabstanford/jparse) everywhere; ``J N q̇_0 = 0``
to rounding, so the secondary task never disturbs the tool (singav's choice of projector for
the damped methods, which the cited papers leave open). The task-priority solver projects
through the damped null space (Chiaverini 1997), the QP and pink take q̇_0 as a posture task
in their cost.

Also here, for the manipulability-gradient method (Yoshikawa 1985): the measure
``w = sqrt(det(J Jᵀ)) = Π σ_i`` (:func:`manipulability`) and its gradient in closed form
(:func:`manipulability_gradient`) from the derivatives of the Jacobian of a revolute chain.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]
#: What ``qd0`` may be: a joint velocity (rad/s, (n,)), a function of q (rad) giving one, or
#: ``None`` (no null-space task).
QD0 = Union[ArrayLike, Callable[[Array], ArrayLike], None]  # noqa: UP007 - a runtime alias


def check_qd0(qd0: QD0, n: int, name: str = "qd0") -> Array | Callable[[Array], ArrayLike] | None:
    """``qd0`` checked: a constant as a finite float64 (n,) array, a function kept as it is.

    Raises:
        ValueError: naming ``name`` and the expected size ``(n,)`` for a constant of another
            shape or with non-finite entries.
    """
    if qd0 is None or callable(qd0):
        return qd0
    return _validate.vector(qd0, n, name).copy()


def evaluate(qd0: Array | Callable[[Array], ArrayLike] | None, q: Array | None,
             n: int) -> Array | None:
    """q̇_0 (rad/s, (n,)) at ``q`` (rad), or ``None`` without a task.

    Raises:
        ValueError: for a function ``qd0`` without ``q``, or one that returns anything but n
            finite numbers (naming ``qd0(q)`` and the size).
    """
    if qd0 is None:
        return None
    if not callable(qd0):
        return qd0
    if q is None:
        raise ValueError("qd0 is a function of q: give q (joint_velocity), not the Jacobian "
                         "alone")
    return _validate.vector(qd0(q.copy()), n, "qd0(q)")


def describe_qd0(qd0: Array | Callable[[Array], ArrayLike]) -> str:
    """A short text for ``describe()`` and ``summary.json``."""
    if callable(qd0):
        return getattr(qd0, "description", None) or f"function {getattr(qd0, '__name__', qd0)}"
    return "constant " + np.array2string(np.asarray(qd0), precision=4)


def project(V: Array, qd0: Array) -> Array:
    """``N q̇_0 = q̇_0 - V (Vᵀ q̇_0)`` (rad/s): q̇_0 minus its part in the row space of J.

    Args:
        V: (n, 6) right singular vectors of J's thin SVD (orthonormal columns).
        qd0: (n,) the secondary joint velocity (rad/s).
    """
    return qd0 - V @ (V.T @ qd0)


def null_space_term(J: Array, qd0: Array) -> Array:
    """``N q̇_0`` (rad/s) for the Jacobian J (6, n) by the compiled thin SVD (:func:`project`)."""
    from singav.baselines._compiled import svd

    return project(svd(J)[2], qd0)


class Posture:
    """The posture task ``q̇_0(q) = K (q_rest - q)`` (rad/s): pull towards a rest posture.

    Args:
        q_rest: the rest posture (rad, (n,)).
        gain: K (1/s, ≥ 0).
    """

    def __init__(self, q_rest: ArrayLike, gain: float = 1.0) -> None:
        self.q_rest = _validate.vector(q_rest, np.asarray(q_rest).size, "q_rest").copy()
        self.gain = _validate.positive(gain, "gain", allow_zero=True)
        self.description = f"posture: {self.gain:g} (q_rest - q), q_rest = " + np.array2string(
            self.q_rest, precision=4)

    def __call__(self, q: Array) -> Array:
        """q̇_0 (rad/s) at the joint angles ``q`` (rad)."""
        return self.gain * (self.q_rest - q)


def posture(arm: Arm, gain: float = 1.0, q_rest: ArrayLike | None = None) -> Posture:
    """:class:`Posture` towards ``q_rest`` (default: the middle of each joint's range, 0 for a
    joint without limits) with gain ``gain`` (1/s).
    """
    if q_rest is None:
        lo, hi = arm.q_min, arm.q_max
        q_rest = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
    return Posture(_validate.vector(q_rest, arm.n_joints, "q_rest"), gain)


def manipulability(J: ArrayLike) -> float:
    """Yoshikawa's manipulability ``w = sqrt(det(J Jᵀ)) = Π σ_i`` of a 6 x n Jacobian (the
    product of its singular values; units of J to the sixth).
    """
    return float(np.prod(np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)))


def jacobian_derivatives(J: ArrayLike) -> Array:
    """``H[i] = ∂J/∂q_i`` (n, 6, n) of the tool Jacobian of a chain of revolute joints.

    From J alone (rows [v; w] of the tool point, base frame; column j the joint's
    ``[ω_j × (p - p_j); ω_j]``): for i ≤ j, ``∂J_j/∂q_i = [ω_i × v_j; ω_i × ω_j]``; for
    i > j, ``∂J_j/∂q_i = [ω_j × v_i; 0]`` (joint i moves the tool point, not axis j).
    """
    J = np.asarray(J, dtype=float)
    n = J.shape[1]
    v, w = J[:3].T, J[3:].T  # (n, 3) each
    H = np.zeros((n, 6, n))
    for i in range(n):
        H[i, :3, i:] = np.cross(w[i], v[i:]).T
        H[i, 3:, i:] = np.cross(w[i], w[i:]).T
        H[i, :3, :i] = np.cross(w[:i], v[i]).T
    return H


def manipulability_gradient(J: ArrayLike) -> Array:
    """∇w (n,): the gradient of ``w = Π σ_i`` over the joint angles (units of w per rad).

    ``∂w/∂q_i = Σ_k (Π_{l≠k} σ_l) u_kᵀ (∂J/∂q_i) v_k`` (the derivative of each σ_k is
    ``u_kᵀ ∂J v_k``), finite also where σ_6 = 0 (where ``w · tr(J⁺ ∂J)`` is not); the
    derivatives of :func:`jacobian_derivatives`.
    """
    J = np.asarray(J, dtype=float)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    others = np.array([np.prod(np.delete(s, k)) for k in range(6)])
    H = jacobian_derivatives(J)
    return np.einsum("k,ak,iab,kb->i", others, U, H, Vt)


class ManipulabilityTask:
    """``q̇_0(q) = k ∇w(q)``: up the gradient of the manipulability (Yoshikawa 1985).

    Args:
        arm: the arm (its Pinocchio Jacobian).
        gain: k (≥ 0; rad/s per unit of ∇w).
    """

    def __init__(self, arm: Arm, gain: float) -> None:
        self.arm = arm
        self.gain = _validate.positive(gain, "gain", allow_zero=True)
        self.description = f"manipulability gradient: {self.gain:g} grad w"

    def __call__(self, q: Array) -> Array:
        """q̇_0 = k ∇w at the joint angles ``q`` (rad)."""
        return self.gain * manipulability_gradient(self.arm.pin_jacobian(q))


def manipulability_task(arm: Arm, gain: float = 1.0) -> ManipulabilityTask:
    """:class:`ManipulabilityTask` of ``arm`` with gain ``gain``."""
    return ManipulabilityTask(arm, gain)
