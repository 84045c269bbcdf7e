"""Selective (per-singular-value) damping (Chiaverini 1997)."""

from __future__ import annotations

from typing import TYPE_CHECKING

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
from singav.baselines.dls import EPS, LAMBDA_MAX
from singav.baselines.nullspace import QD0

if TYPE_CHECKING:
    from singav.arms.arm import Arm

VARIANTS = ("per_value", "smallest")


def selective_damping(s: ArrayLike, lambda_max: float = LAMBDA_MAX, eps: float = EPS,
                      variant: str = "per_value") -> Array:
    """Squared damping λ_i² (units of J²) of each singular value ``s`` (sorted descending).

    ``per_value``: ``λ_i² = (1 - (σ_i/ε)²) λ_max²`` for ``σ_i < ε``, else 0.
    ``smallest``: every ``σ_i < ε`` gets the σ_6-based ``λ² = (1 - (σ_6/ε)²) λ_max²``; the
    others 0.
    """
    s = np.asarray(s, dtype=np.float64)
    if variant == "per_value":
        return damping_schedule(s, eps, lambda_max)
    if variant == "smallest":
        return np.where(s < eps, damping_schedule(s[-1], eps, lambda_max), 0.0)
    raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")


def selective_rates(J: ArrayLike, twist: ArrayLike, lambda_max: float = LAMBDA_MAX,
                    eps: float = EPS, variant: str = "per_value") -> Array:
    """``Σ_{σ_i ≥ ε} v_i u_iᵀ ẋ/σ_i + Σ_{σ_i < ε} σ_i/(σ_i² + λ_i²) v_i u_iᵀ ẋ`` (rad/s).

    Args:
        J: 6 x n Jacobian, rows [v; w] (m/rad, rad/rad).
        twist: ``[v; w]`` (m/s, rad/s).
        lambda_max: maximum damping (units of J, ≥ 0).
        eps: threshold ε below which a singular value is damped (units of J, > 0).
        variant: ``"per_value"`` or ``"smallest"`` (see :func:`selective_damping`).
    """
    U, s, Vt = svd(J)
    twist = check_twist(twist)
    lam2 = selective_damping(s, lambda_max, eps, variant)
    return apply_gains(U, damped_gains(s, lam2), Vt, twist)


class SelectiveDamping(PinocchioSolver):
    """Selective damping: damp only the singular values below ε, each with its own λ_i.

    ``q̇ = Σ_{σ_i ≥ ε} v_i u_iᵀ ẋ / σ_i + Σ_{σ_i < ε} σ_i/(σ_i² + λ_i²) v_i u_iᵀ ẋ``.

    Variant (default ``"per_value"``): ``λ_i² = (1 - (σ_i/ε)²) λ_max²`` — each small singular
    value is damped by the schedule of its own size, so a direction that is only mildly
    ill-conditioned is damped only mildly, and directions with ``σ_i ≥ ε`` are inverted exactly.
    ``variant="smallest"`` instead applies the σ_6-based λ of DLS to every ``σ_i < ε``:
    this is what orocos KDL's ``ChainIkSolverVel_wdls::CartToJnt`` does (there with weighting
    matrices, identity here).

    Reference: S. Chiaverini, "Singularity-robust task-priority redundancy resolution for
    real-time kinematic control of robot manipulators", IEEE Trans. Robot. Autom. 13(3), 1997
    (damping confined to the singular subspace, the paper's ref. [4]).

    Defaults ``λ_max = 0.05``, ``ε = 0.05`` (units of J, the same as :class:`baselines.DLS`, so
    that the two differ only in which directions are damped).

    Args:
        arm: the arm.
        lambda_max: maximum damping (units of J, ≥ 0); default 0.05.
        eps: damping threshold ε on each σ_i (units of J, > 0, finite); default 0.05.
        variant: ``"per_value"`` (default) or ``"smallest"``.
        qd0: the null-space task q̇_0 (rad/s, (n,)) or a function of q, added as ``N q̇_0``
            with the exact projector (as :class:`~singav.baselines.DLS`); default none.
        epsilon: the deprecated spelling of ``eps``.
        backend: ``"compiled"`` (default): the compiled kernel of
            :mod:`singav.baselines._compiled`; ``"reference"``: :func:`selective_rates`, the
            numpy code the compiled kernel is checked against.
    """

    name = "selective"
    PARAMS = ("lambda_max", "eps", "variant", "backend")
    STORED_NAMES = {"eps": "epsilon"}
    NULL_SPACE = True
    nominal_call_us = 34.0

    def __init__(self, arm: Arm, *, lambda_max: float = LAMBDA_MAX, eps: float = EPS,
                 variant: str = "per_value", epsilon: float | None = None,
                 backend: str = "compiled", qd0: QD0 = None) -> None:
        super().__init__(arm, qd0=qd0)
        eps = renamed_keyword(eps, epsilon, "epsilon", "eps", "SelectiveDamping")
        self.lambda_max = check_nonnegative(lambda_max, "lambda_max")
        self.eps = check_positive(eps, "eps")
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
        self.variant = variant
        self.backend = check_backend(backend)

    REGION = "σ6 < ε"
    PACKAGE_DEFAULTS = {"lambda_max": LAMBDA_MAX, "eps": EPS}

    def damping_region(self, sigma: ArrayLike) -> NDArray[np.bool_]:
        """Where a singular value is damped: σ6 < ε (some σ_i < ε)."""
        return np.asarray(sigma, dtype=float)[:, -1] < self.eps

    @property
    def epsilon(self) -> float:
        """Deprecated: :attr:`eps`."""
        return renamed_attribute(type(self).__name__, "epsilon", {"epsilon": ("eps", self.eps)})

    def _step_spec(self) -> tuple[str, tuple[float, ...]] | None:
        if self.backend != "compiled":
            return None
        return "selective", (self.lambda_max, self.eps, VARIANTS.index(self.variant))

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        if self.backend == "reference":
            qd = selective_rates(J, twist, self.lambda_max, self.eps, self.variant)
            return self.with_null_space(qd, J, q, True)
        params = (self.lambda_max, self.eps, VARIANTS.index(self.variant))
        qd = kernel_for(self, "selective", params, self.name).solve(J, twist)
        return self.with_null_space(qd, J, q)
