"""Damped least squares with SVD (Nakamura & Hanafusa; Wampler) and the σ-based variable damping
of Maciejewski & Klein (reviewed by Chiaverini et al.).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav._deprecation import renamed_attribute, renamed_keyword
from singav.baselines._base import (
    Array,
    PinocchioSolver,
    apply_gains,
    check_nonnegative,
    check_positive,
    check_twist,
    damped_gains,
    damping_schedule,
    svd,
)
from singav.baselines._compiled import check_backend, kernel_for
from singav.baselines.nullspace import QD0

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: Default maximum damping λ_max (units of J, see :mod:`baselines._base`).
LAMBDA_MAX = 0.05
#: Default width ε of the singular region in σ_6 (units of J).
EPS = 0.05


def __getattr__(name: str) -> Any:
    return renamed_attribute(__name__, name, {"EPSILON": ("EPS", EPS)})


def dls_rates(J: ArrayLike, twist: ArrayLike, lambda_max: float = LAMBDA_MAX,
              eps: float = EPS) -> Array:
    """DLS joint rates ``Σ σ_i/(σ_i² + λ²) v_i u_iᵀ ẋ`` with one λ from σ_6 (rad/s).

    ``λ² = (1 - (σ_6/ε)²) λ_max²`` if ``σ_6 < ε`` else 0 (:func:`baselines._base.damping_schedule`).

    Args:
        J: 6 x n Jacobian, rows [v; w] (m/rad, rad/rad).
        twist: ``[v; w]`` (m/s, rad/s).
        lambda_max: maximum damping (units of J, ≥ 0).
        eps: singular-region width ε in σ_6 (units of J, > 0; ``inf`` = constant λ_max).
    """
    U, s, Vt = svd(J)
    twist = check_twist(twist)
    lam2 = damping_schedule(s[-1], eps, lambda_max)
    return apply_gains(U, damped_gains(s, lam2), Vt, twist)


class DLS(PinocchioSolver):
    """Damped least squares via the SVD with variable damping on the smallest singular value.

    ``q̇ = Σ_i σ_i/(σ_i² + λ²) v_i u_iᵀ ẋ`` with ``J = U Σ Vᵀ`` (Pinocchio Jacobian) and
    ``λ² = (1 - (σ_6/ε)²) λ_max²`` if ``σ_6 < ε``, else ``λ = 0`` (the exact inverse).

    References: Y. Nakamura, H. Hanafusa, "Inverse kinematic solutions with singularity
    robustness for robot manipulator control", ASME J. Dyn. Syst. Meas. Control 108 (1986)
    (the damped inverse; their damping follows the manipulability); A. A. Maciejewski,
    C. A. Klein, "Numerical filtering for the operation of robotic manipulators through
    kinematically singular configurations", J. Robotic Systems 5(6), 1988 (the schedule above,
    on the smallest singular value); S. Chiaverini, B. Siciliano, O. Egeland, "Review of the
    damped least-squares inverse kinematics with experiments on an industrial robot
    manipulator", IEEE Trans. Control Syst. Technol. 2(2), 1994 (its review, with a
    σ6 estimate).

    Units: σ_i are the singular values of the SI Jacobian, which mixes m/rad (position rows)
    and rad/rad (orientation rows); ``λ_max`` and ``ε`` are in the same units. The cited papers
    tune ``ε`` and ``λ_max`` to their robots; the package defaults here, ``λ_max = 0.05`` and
    ``ε = 0.05``, are chosen for the two DH arms of this package (σ_1 ≈ 1.5-1.9; random
    configurations have σ_6 ≈ 0.01-0.3): damping acts only in the last few percent of σ_1,
    and the largest gain ``1/(2 λ_max) = 10`` bounds |q̇| by 10 |ẋ| in every direction.

    Constant-λ DLS is the special case ``eps = inf`` (:meth:`constant_lambda`).

    On a redundant arm the null-space task ``qd0`` adds ``N q̇_0`` with the exact projector
    ``N = I - V Vᵀ`` (:mod:`singav.baselines.nullspace`; J N = 0, so the secondary task never
    disturbs the tool, also where the damping acts).

    Args:
        arm: the arm.
        lambda_max: maximum damping λ_max (units of J, ≥ 0); default 0.05.
        eps: singular-region width ε on σ_6 (units of J, > 0 or ``inf``); default 0.05.
        qd0: the null-space task q̇_0 (rad/s, (n,)) or a function of q; default none.
        epsilon: the deprecated spelling of ``eps``.
        backend: ``"compiled"`` (default): the compiled kernel of
            :mod:`singav.baselines._compiled`; ``"reference"``: :func:`dls_rates`, the numpy code
            the compiled kernel is checked against.
    """

    name = "dls"
    PARAMS = ("lambda_max", "eps", "backend")
    STORED_NAMES = {"eps": "epsilon"}
    NULL_SPACE = True
    nominal_call_us = 33.0

    def __init__(self, arm: Arm, *, lambda_max: float = LAMBDA_MAX, eps: float = EPS,
                 epsilon: float | None = None, backend: str = "compiled",
                 qd0: QD0 = None) -> None:
        super().__init__(arm, qd0=qd0)
        eps = renamed_keyword(eps, epsilon, "epsilon", "eps", "DLS")
        self.lambda_max = check_nonnegative(lambda_max, "lambda_max")
        self.eps = check_positive(eps, "eps", allow_inf=True)
        self.backend = check_backend(backend)
        if self.eps == np.inf:
            self.name = "dls-const"

    @property
    def epsilon(self) -> float:
        """Deprecated: :attr:`eps`."""
        return renamed_attribute(type(self).__name__, "epsilon", {"epsilon": ("eps", self.eps)})

    @classmethod
    def constant_lambda(cls, arm: Arm, lambda_: float = LAMBDA_MAX,
                        backend: str = "compiled") -> DLS:
        """Constant-damping DLS ``q̇ = (JᵀJ + λ² I)⁻¹ Jᵀ ẋ`` (``eps = inf``), λ in units of J."""
        return cls(arm, lambda_max=lambda_, eps=np.inf, backend=backend)

    REGION = "σ6 < ε"
    PACKAGE_DEFAULTS = {"lambda_max": LAMBDA_MAX, "eps": EPS}

    def damping_region(self, sigma: ArrayLike) -> NDArray[np.bool_]:
        """Where the variable damping acts: σ6 < ε (all of J's configurations for ε = inf)."""
        return np.asarray(sigma, dtype=float)[:, -1] < self.eps

    def damping(self, sigma_min: float) -> float:
        """Squared damping λ² (units of J²) for the smallest singular value ``sigma_min``."""
        return float(damping_schedule(sigma_min, self.eps, self.lambda_max))

    def _step_spec(self) -> tuple[str, tuple[float, ...]] | None:
        return ("dls", (self.lambda_max, self.eps)) if self.backend == "compiled" else None

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        if self.backend == "reference":
            return self.with_null_space(dls_rates(J, twist, self.lambda_max, self.eps), J, q,
                                        True)
        qd = kernel_for(self, "dls", (self.lambda_max, self.eps), self.name).solve(J, twist)
        return self.with_null_space(qd, J, q)
