"""Shared pieces of the baselines: the Pinocchio-backed solver base class and the SVD helpers.

Every baseline maps a configuration ``q`` (rad, (6,)) and a desired tool twist ``[v; w]`` (m/s,
rad/s; tool point, base frame, Pinocchio ``LOCAL_WORLD_ALIGNED``) to joint rates (rad/s, (6,)). The
Jacobian ``J`` is the 6x6 Pinocchio tool-frame Jacobian (:meth:`singav.Arm.pin_jacobian`), rows
``[v; w]``: its first three rows are in m/rad, the last three are dimensionless (rad/rad). Its
singular values ``σ_1 ≥ … ≥ σ_6`` therefore carry no single unit; the baselines treat them as plain
numbers of this SI Jacobian (as every cited method does for its own robot), so thresholds such as
``ε`` (``eps``) or ``λ_max`` are in the same mixed units — for a position-dominated singular
direction σ is in m/rad, for an orientation one it is dimensionless.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.compiled import compiled_kinematics
from singav.baselines._compiled import Step
from singav.exceptions import SolverFailure
from singav.solver import CompiledStep

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


def svd(J: ArrayLike) -> tuple[Array, Array, Array]:
    """Full SVD ``J = U diag(s) Vᵀ`` of a finite 6x6 Jacobian, ``s`` sorted descending.

    Returns:
        ``(U, s, Vt)`` with ``U``, ``Vt`` orthogonal 6x6 and ``s`` (6,) ≥ 0 (units of J).

    Raises:
        ValueError: if ``J`` is not a finite 6x6 array.
    """
    J = _validate.matrix(J, (6, 6), "J")
    U, s, Vt = np.linalg.svd(J)
    return U, s, Vt


def damping_schedule(sigma: ArrayLike, eps: float, lambda_max: float) -> Array:
    """Squared damping ``λ² = (1 - (σ/ε)²) λ_max²`` for ``σ < ε``, else ``0``.

    The variable-damping schedule of Nakamura & Hanafusa (1986) and Chiaverini, Siciliano &
    Egeland (1994), applied elementwise. ``eps = inf`` gives the constant ``λ_max²``.

    Args:
        sigma: singular value(s), units of J.
        eps: width ε of the singular region, units of J (> 0, may be ``inf``).
        lambda_max: damping at σ = 0, units of J (≥ 0).

    Returns:
        ``λ²`` with the shape of ``sigma`` (units of J squared).
    """
    s = np.asarray(sigma, dtype=np.float64)
    ratio = s / eps  # 0 for eps = inf
    return np.where(s < eps, (1.0 - ratio * ratio) * lambda_max**2, 0.0)


def damped_gains(s: ArrayLike, lam2: ArrayLike) -> Array:
    """Per-direction gains ``σ_i / (σ_i² + λ_i²)`` (0 where both vanish, i.e. σ_i = λ_i = 0)."""
    s = np.asarray(s, dtype=np.float64)
    den = s * s + np.asarray(lam2, dtype=np.float64)
    out = np.zeros_like(s)
    np.divide(s, den, out=out, where=den > 0.0)
    return out


def apply_gains(U: Array, gains: Array, Vt: Array, twist: Array) -> Array:
    """``Σ_i gains_i v_i (u_iᵀ twist)``: joint rates (rad/s) of a filtered SVD inverse."""
    return Vt.T @ (gains * (U.T @ twist))


def check_twist(twist: ArrayLike, name: str = "twist") -> Array:
    """Validate a twist (m/s, rad/s) as a real, finite (6,) array with every
    ``|component| ≤ singav._validate.TWIST_MAX`` (``ValueError`` naming ``name`` otherwise).
    """
    return _validate.twist(twist, name)


def check_nonnegative(x: float, name: str) -> float:
    """``x`` as float if real, finite and ≥ 0, else ``ValueError``."""
    return _validate.positive(x, name, allow_zero=True)


def check_positive(x: float, name: str, *, allow_inf: bool = False) -> float:
    """``x`` as float if real and > 0 (finite unless ``allow_inf``), else ``ValueError``."""
    v = _validate.real_number(x, name)
    if allow_inf and v == np.inf:
        return v
    return _validate.positive(v, name)


def check_arm(arm: object) -> Arm:
    """``arm`` itself if it is a :class:`singav.Arm`, else ``ValueError`` (e.g. for ``None``)."""
    from singav.arms.arm import Arm

    if not isinstance(arm, Arm):
        raise ValueError(f"arm must be a singav.Arm (e.g. singav.load('puma560')), "
                         f"got {type(arm).__name__}")
    return arm


def check_rates(qd: ArrayLike, solver: str) -> Array:
    """The solver's joint rates (rad/s) as a finite float64 (6,) array.

    The last guard of :meth:`PinocchioSolver.joint_velocity`: inputs are validated before
    (:data:`singav._validate.ANGLE_MAX`, :data:`singav._validate.TWIST_MAX`), so a non-finite
    result is a failure of the solver, not of the input.

    Raises:
        SolverFailure: if ``qd`` is not a (6,) array of finite numbers.
    """
    out = qd if type(qd) is np.ndarray and qd.dtype == np.float64 else np.asarray(qd, float)
    if out.shape != (6,) or not all(map(math.isfinite, out.tolist())):
        raise SolverFailure(f"{solver} returned non-finite or malformed joint rates {out}")
    return out


class PinocchioSolver:
    """Base class of the baselines: validation, the Jacobian, then the method.

    Subclasses set :attr:`name` and :attr:`PARAMS` and implement ``_solve(J, twist, q) -> qd``;
    ``J`` is :meth:`singav.Arm.pin_jacobian` at ``q`` (6x6, rows [v; w], m/rad and rad/rad) and
    ``q`` is ``None`` when the caller gives the Jacobian itself (:meth:`solve_jacobian`).

    A subclass with a compiled step (``_step_spec`` gives its method and parameters, for
    ``backend="compiled"``) runs it instead on an arm of six revolute joints: the Jacobian of
    the arm's compiled chain (:func:`singav.arms.compiled.compiled_kinematics`, Pinocchio's to
    rounding), the SVD and the method in one compiled call
    (:class:`singav.baselines._compiled.Step`), which :meth:`compiled_step` hands to the
    compiled loops.

    Attributes:
        arm: the :class:`singav.Arm` whose Pinocchio model gives the Jacobian.
        name: registry-style name of the solver.
        PARAMS: names of the attributes that define the solver (:meth:`describe`, ``repr``).
        STORED_NAMES: attribute → the key :meth:`describe` gives it, for an attribute renamed
            after runs were stored (``summary.json`` keeps its keys).
        bench_calls: timed calls per solver in ``singav bench`` (fewer for slow solvers).
        nominal_call_us: order of magnitude of one call (µs), used to start the slowest runs
            of an experiment first.
    """

    name: str = "pinocchio"
    PARAMS: ClassVar[tuple[str, ...]] = ()
    STORED_NAMES: ClassVar[dict[str, str]] = {}
    bench_calls: ClassVar[int] = 3000
    nominal_call_us: ClassVar[float] = 30.0

    def __init__(self, arm: Arm, *, name: str | None = None) -> None:
        self.arm = check_arm(arm)
        if name is not None:
            self.name = str(name)

    def describe(self) -> dict[str, Any]:
        """The solver's parameters by name (units in each class's docstring), under the keys
        ``summary.json`` stores them with (:attr:`STORED_NAMES`).
        """
        return {self.STORED_NAMES.get(k, k): getattr(self, k) for k in self.PARAMS}

    def jacobian(self, q: ArrayLike) -> Array:
        """Pinocchio tool Jacobian (6x6, rows [v; w], LOCAL_WORLD_ALIGNED) at ``q`` (rad)."""
        return self.arm.pin_jacobian(q)

    def _step_spec(self) -> tuple[str, tuple[float, ...]] | None:
        """(method, parameters) of the compiled step (:data:`singav.baselines._compiled.
        STEP_PARAMS`), or ``None``: no compiled step (the default, and ``backend="reference"``).
        """
        return None

    def _step(self) -> Step | None:
        """The compiled step serving :meth:`joint_velocity`, rebuilt when a parameter (or the
        name) changed; ``None`` without a step spec or for an arm without a compiled chain.
        """
        spec = self._step_spec()
        if spec is None:
            return None
        step = self.__dict__.get("_compiled_step")
        if step is None or step.params != spec[1] or step.name != self.name:
            chain = compiled_kinematics(self.arm).chain
            if chain is None:
                return None
            step = self.__dict__["_compiled_step"] = Step(spec[0], spec[1], chain, self.name)
        return step

    def compiled_step(self) -> CompiledStep | None:
        """The compiled step (:class:`singav.solver.CompiledStep`) that :meth:`joint_velocity`
        runs, or ``None`` where it runs Python (module :mod:`singav.solver`).
        """
        step = self._step()
        return None if step is None else step.compiled()

    def joint_velocity(self, q: ArrayLike, twist: ArrayLike) -> Array:
        """Joint rates (rad/s, (6,)) for the tool twist ``[v; w]`` (m/s, rad/s) at ``q`` (rad).

        Every baseline returns finite rates or raises.

        Raises:
            ValueError: if ``q`` or ``twist`` is not a real, finite (6,) array, or is beyond
                the accepted magnitudes (``|q_i| ≤`` :data:`singav._validate.ANGLE_MAX` rad,
                ``|twist_i| ≤`` :data:`singav._validate.TWIST_MAX`), naming the argument.
            singav.SingavError: a solver failure not caused by the input (e.g.
                :class:`singav.SolverFailure`, :class:`singav.SingularConfiguration` of the
                undamped inverse).
        """
        step = self._step()
        if step is not None:
            return step.joint_velocity(q, twist)
        q, twist = _validate.angles(q, "q"), check_twist(twist)
        return check_rates(self._solve(self.jacobian(q), twist, q), self.name)

    def solve_jacobian(self, J: ArrayLike, twist: ArrayLike) -> Array:
        """Joint rates (rad/s) for the twist (m/s, rad/s) with the given 6x6 Jacobian.

        Raises:
            ValueError: if ``J`` is not a finite 6x6 array or ``twist`` not a finite (6,) one.
        """
        return self._solve(_validate.matrix(J, (6, 6), "J"), check_twist(twist), None)

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:  # pragma: no cover
        raise NotImplementedError

    def __repr__(self) -> str:
        args = "".join(f", {k}={getattr(self, k)!r}" for k in self.PARAMS)
        return f"{type(self).__name__}({self.arm.name!r}{args})"
