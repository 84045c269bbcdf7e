"""Selectively damped least squares, SDLS (Buss & Kim 2005), adapted to one 6-D tool twist."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from singav.baselines._base import Array, PinocchioSolver, check_positive, check_twist, svd
from singav.baselines._compiled import check_backend, kernel_for
from singav.baselines.nullspace import QD0

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: Default per-step joint-angle clamp γ_max (rad), the value used by Buss & Kim (2005).
GAMMA_MAX = np.pi / 4
#: Default step length (s): the twist times ``dt`` is the step, the result divided by ``dt``.
DT = 1.0
#: Singular values at or below ``RANK_TOL · σ_1`` are treated as zero and skipped.
RANK_TOL = 6 * np.finfo(np.float64).eps


def clamp_max_abs(w: ArrayLike, d: float) -> Array:
    """``ClampMaxAbs(w, d)``: ``w`` scaled down (direction kept) so that ``max_j |w_j| ≤ d``."""
    w = np.asarray(w, dtype=np.float64)
    m = float(np.max(np.abs(w))) if w.size else 0.0
    return w * (d / m) if m > d else w


def sdls_terms(J: ArrayLike) -> tuple[Array, Array, Array, Array, Array]:
    """Per-singular-vector quantities of SDLS for a 6 x n Jacobian ``J`` (rows [v; w]).

    Returns:
        ``(U, s, Vt, N, M)`` where ``N_i = ‖u_i[:3]‖ + ‖u_i[3:]‖`` and
        ``M_i = σ_i⁻¹ Σ_j |v_{j,i}| ρ_j`` with ``ρ_j = ‖J[:3, j]‖ + ‖J[3:, j]‖``
        (``M_i = inf`` where σ_i is numerically zero).
    """
    U, s, Vt = svd(J)
    J = np.asarray(J, dtype=np.float64)
    rho = np.linalg.norm(J[:3], axis=0) + np.linalg.norm(J[3:], axis=0)  # (n,) per joint
    N = np.linalg.norm(U[:3], axis=0) + np.linalg.norm(U[3:], axis=0)  # (6,) per u_i
    live = s > RANK_TOL * s[0]
    M = np.full(6, np.inf)
    M[live] = (np.abs(Vt[live]) @ rho) / s[live]
    return U, s, Vt, N, M


def sdls_step(J: ArrayLike, e: ArrayLike, gamma_max: float = GAMMA_MAX) -> Array:
    """One SDLS step ``Δθ`` (rad) for the task-space step ``e = [Δp; Δφ]`` (m, rad).

    ``α_i = u_iᵀ e``; ``γ_i = min(1, N_i/M_i) γ_max``;
    ``φ_i = ClampMaxAbs(σ_i⁻¹ α_i v_i, γ_i)``; ``Δθ = ClampMaxAbs(Σ_i φ_i, γ_max)``,
    the sum over the numerically nonzero σ_i (see :func:`sdls_terms` for N_i and M_i).
    """
    e = check_twist(e)
    U, s, Vt, N, M = sdls_terms(J)
    alpha = U.T @ e
    total = np.zeros(Vt.shape[1])
    for i in range(6):
        if not np.isfinite(M[i]):
            continue  # σ_i = 0 to rounding: SDLS sums only over σ_i ≠ 0
        gamma_i = min(1.0, N[i] / M[i]) * gamma_max
        total += clamp_max_abs(alpha[i] / s[i] * Vt[i], gamma_i)
    return clamp_max_abs(total, gamma_max)


class SDLS(PinocchioSolver):
    """Selectively damped least squares (SDLS): a clamp per singular direction, then overall.

    Reference: S. R. Buss, J.-S. Kim, "Selectively damped least squares for inverse
    kinematics", Journal of Graphics Tools 10(3), 2005. For ``J = Σ σ_i u_i v_iᵀ`` and task
    step ``e``: ``α_i = u_iᵀ e``, ``N_i`` the size of the task response to ``u_i``, ``M_i`` an
    upper estimate of it for the joint change ``σ_i⁻¹ v_i``, ``γ_i = min(1, N_i/M_i) γ_max``,
    ``φ_i = ClampMaxAbs(σ_i⁻¹ α_i v_i, γ_i)`` and ``Δθ = ClampMaxAbs(Σ φ_i, γ_max)``, where
    ``ClampMaxAbs(w, d)`` scales ``w`` so that ``max_j |w_j| ≤ d``.

    Adaptation (the paper has k end-effector *positions*, i.e. 3k task rows): here the single
    tool's twist ``[v; w]`` is treated as two 3-D "end effectors", the tool point's position
    and its orientation, so ``N_i = ‖u_i[:3]‖ + ‖u_i[3:]‖`` and, per joint,
    ``ρ_j = ‖J[:3, j]‖ + ‖J[3:, j]‖``, ``M_i = σ_i⁻¹ Σ_j |v_{j,i}| ρ_j``. These sums add m
    (position) to rad (orientation) — the same SI-mixing every SVD method here does; the paper's
    clamping of the target itself is not used. Singular values ``σ_i ≤ 6 ε_mach σ_1`` count as
    zero and are skipped, as the paper sums over ``σ_i ≠ 0``.

    Rates vs steps: SDLS works on steps, the interface on rates. The step is ``e = ẋ · dt`` and
    the returned rate ``Δθ/dt``; so γ_max is a clamp in rad per step of ``dt`` seconds, i.e.
    a rate clamp of ``γ_max/dt`` (rad/s). Buss & Kim's γ_max bounds the joint change of one
    update, so ``dt`` is the control period: every harness run passes it (the registry's
    ``solvers(arm, period=...)``, :data:`singav.baselines.registry.PERIODIC`): one SDLS step per
    control period in closed loop (``dt`` = the loop's period) and per sample along a path
    (``dt`` = the sampling step). The class default ``dt = 1`` s (``SDLS(arm)``) treats ẋ itself
    as the step and the step as the rate (|q̇_j| ≤ π/4 rad/s overall). Away from singularities
    and for small enough ẋ no clamp is active and SDLS returns ``J⁻¹ ẋ`` (on a redundant arm
    ``J⁺ ẋ``). Buss & Kim's method has no null-space task: a ``qd0`` is refused.

    Args:
        arm: the arm.
        gamma_max: maximum joint change per step (rad, > 0); default π/4 (Buss & Kim).
        dt: step length (s, > 0): the control period (the harness passes it); default 1.0.
        backend: ``"compiled"`` (default): the compiled kernel of
            :mod:`singav.baselines._compiled`; ``"reference"``: :func:`sdls_step`, the numpy code
            the compiled kernel is checked against.
    """

    name = "sdls"
    PARAMS = ("gamma_max", "dt", "backend")
    PACKAGE_DEFAULTS = {"gamma_max": GAMMA_MAX}
    nominal_call_us = 80.0

    def __init__(self, arm: Arm, *, gamma_max: float = GAMMA_MAX, dt: float = DT,
                 backend: str = "compiled", qd0: QD0 = None) -> None:
        super().__init__(arm, qd0=qd0)  # refuses a null-space task by name
        self.gamma_max = check_positive(gamma_max, "gamma_max")
        self.dt = check_positive(dt, "dt")
        self.backend = check_backend(backend)

    def _step_spec(self) -> tuple[str, tuple[float, ...]] | None:
        if self.backend != "compiled":
            return None
        return "sdls", (self.gamma_max, self.dt, RANK_TOL)

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        if self.backend == "reference":
            return sdls_step(J, twist * self.dt, self.gamma_max) / self.dt
        params = (self.gamma_max, self.dt, RANK_TOL)
        return kernel_for(self, "sdls", params, self.name).solve(J, twist)
