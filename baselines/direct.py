"""Direct inverse ``q̇ = J⁻¹ ẋ``: the undamped reference (the paper's direct inversion)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from singav.baselines._base import (
    Array,
    PinocchioSolver,
    check_positive,
    check_twist,
    jacobian_matrix,
)
from singav.baselines._compiled import check_backend, kernel_for
from singav.baselines.nullspace import QD0
from singav.exceptions import SingularConfiguration

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: Default singularity threshold: J counts as singular when σ_6 < RCOND · σ_1.
RCOND = 1e-12


def direct_rates(J: ArrayLike, twist: ArrayLike, rcond: float = RCOND) -> Array:
    """``J⁻¹ twist`` (rad/s) by ``np.linalg.solve`` (6 joints), or the minimum-norm ``J⁺ twist``
    by ``np.linalg.pinv`` (n > 6 joints), refusing (numerically) singular ``J``.

    Args:
        J: 6 x n Jacobian, rows [v; w] (m/rad, rad/rad).
        twist: ``[v; w]`` (m/s, rad/s).
        rcond: relative threshold (dimensionless): ``J`` is declared singular when its smallest
            singular value is below ``rcond · σ_1`` (condition number above ``1/rcond``).

    Raises:
        SingularConfiguration: if ``σ_6 < rcond · σ_1`` (or ``J = 0``), or if LAPACK reports an
            exactly singular matrix.
        ValueError: if ``J`` is not a finite (6, n ≥ 6) array or ``twist`` not a finite (6,)
            array.
    """
    J = jacobian_matrix(J)
    twist = check_twist(twist)
    s = np.linalg.svd(J, compute_uv=False)
    if not s[-1] >= rcond * s[0] or s[0] == 0.0:
        raise SingularConfiguration(
            f"Jacobian is singular: σ_min/σ_max = {s[-1] / s[0] if s[0] else 0.0:.3g} "
            f"< {rcond:g}")
    if J.shape[1] > 6:
        return np.asarray(np.linalg.pinv(J, rcond=0.0) @ twist, dtype=np.float64)
    try:
        return np.asarray(np.linalg.solve(J, twist), dtype=np.float64)
    except np.linalg.LinAlgError as exc:  # pragma: no cover - caught by the σ test first
        raise SingularConfiguration(f"Jacobian is singular: {exc}") from None


class DirectInverse(PinocchioSolver):
    """Direct inverse ``q̇ = J⁻¹ ẋ`` of the Pinocchio Jacobian (no damping); on a redundant arm
    (n > 6) the pseudo-inverse ``q̇ = J⁺ ẋ + N q̇_0`` (Whitney 1969; the null-space term
    with ``qd0``, :mod:`singav.baselines.nullspace`).

    Reference: the undamped resolved-rate scheme (Whitney 1969), the "direct inversion"
    baseline of Cui et al. (2017).

    At a singularity it does not return garbage: it raises
    :class:`singav.SingularConfiguration` when ``σ_6 < rcond · σ_1``, i.e. when the condition
    number exceeds ``1/rcond`` (default ``rcond = 1e-12``, so κ > 10¹²). This threshold only
    catches configurations that are singular to rounding (at exactly singular configurations
    built from the closed forms σ_6/σ_1 is about 1e-16 here); near — but not at — a singularity
    the rates are returned, large as they are, because showing them is the point of this
    baseline.

    The reference backend solves with ``np.linalg.solve``; the compiled kernel (the default)
    with the SVD it tests σ_6 with,
    ``q̇ = V Σ⁻¹ Uᵀ ẋ``; it and ``np.linalg.solve`` differ by rounding, up to about
    κ(J) ε_mach relative.

    Args:
        arm: the arm.
        rcond: relative singularity threshold (dimensionless, in (0, 1)); default 1e-12.
        qd0: the null-space task q̇_0 (rad/s, (n,)) or a function of q; default none.
        backend: ``"compiled"`` (default): the compiled kernel of
            :mod:`singav.baselines._compiled`; ``"reference"``: :func:`direct_rates`
            (``np.linalg.solve``), the numpy code the compiled kernel is checked against.
    """

    name = "direct"
    PARAMS = ("rcond", "backend")
    NULL_SPACE = True
    nominal_call_us = 23.0

    def __init__(self, arm: Arm, *, rcond: float = RCOND, backend: str = "compiled",
                 qd0: QD0 = None) -> None:
        super().__init__(arm, qd0=qd0)
        rcond = check_positive(rcond, "rcond")
        if rcond >= 1.0:
            raise ValueError(f"rcond must be in (0, 1), got {rcond!r}")
        self.rcond = rcond
        self.backend = check_backend(backend)

    def _step_spec(self) -> tuple[str, tuple[float, ...]] | None:
        return ("direct", (self.rcond,)) if self.backend == "compiled" else None

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        if self.backend == "reference":
            return self.with_null_space(direct_rates(J, twist, self.rcond), J, q, True)
        qd = kernel_for(self, "direct", (self.rcond,), self.name).solve(J, twist)
        return self.with_null_space(qd, J, q)
