"""Shared pieces of the baselines: the Pinocchio-backed solver base class and the SVD helpers.

Every baseline maps a configuration ``q`` (rad, (n,) for an arm of n ≥ 6 joints) and a desired
tool twist ``[v; w]`` (m/s, rad/s, (6,); tool point, base frame, Pinocchio
``LOCAL_WORLD_ALIGNED``) to joint rates (rad/s, (n,)). The Jacobian ``J`` is the 6 x n Pinocchio
tool-frame Jacobian (:meth:`singav.Arm.pin_jacobian`), rows ``[v; w]``: its first three rows are
in m/rad, the last three are dimensionless (rad/rad). Its singular values
``σ_1 ≥ … ≥ σ_6`` therefore carry no single unit; the baselines treat them as plain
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
from singav.baselines import nullspace
from singav.baselines._compiled import Step
from singav.baselines.nullspace import QD0
from singav.exceptions import SolverFailure
from singav.solver import CompiledStep

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


def jacobian_matrix(J: ArrayLike, name: str = "J") -> Array:
    """``J`` as a finite float64 (6, n) array with n ≥ 6 joints, else ``ValueError`` naming
    ``name``.
    """
    a = _validate.real_array(J, name, "(6, n) with n >= 6")
    if a.ndim != 2 or a.shape[0] != 6 or a.shape[1] < 6:
        raise ValueError(f"{name} must have shape (6, n) with n >= 6 joints, got {a.shape}")
    return _validate.matrix(a, a.shape, name)


def svd(J: ArrayLike) -> tuple[Array, Array, Array]:
    """Thin SVD ``J = U diag(s) Vt`` of a finite 6 x n Jacobian (n ≥ 6), ``s`` descending.

    Returns:
        ``(U, s, Vt)`` with ``U`` orthogonal 6x6, ``s`` (6,) ≥ 0 (units of J) and ``Vt``
        (6, n) with orthonormal rows (``Vt`` is 6x6 orthogonal for n = 6).

    Raises:
        ValueError: if ``J`` is not a finite (6, n ≥ 6) array.
    """
    J = jacobian_matrix(J)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    return U, s, Vt


def damping_schedule(sigma: ArrayLike, eps: float, lambda_max: float) -> Array:
    """Squared damping ``λ² = (1 - (σ/ε)²) λ_max²`` for ``σ < ε``, else ``0``.

    The variable-damping schedule on the singular value of Maciejewski & Klein (1988, "numerical
    filtering"), as reviewed by Chiaverini, Siciliano & Egeland (1994), for the damped inverse
    of Nakamura & Hanafusa (1986) and Wampler (1986); applied elementwise. ``eps = inf`` gives
    the constant ``λ_max²``.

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


def check_rates(qd: ArrayLike, solver: str, n: int = 6) -> Array:
    """The solver's joint rates (rad/s) as a finite float64 (n,) array.

    The last guard of :meth:`PinocchioSolver.joint_velocity`: inputs are validated before
    (:data:`singav._validate.ANGLE_MAX`, :data:`singav._validate.TWIST_MAX`), so a non-finite
    result is a failure of the solver, not of the input.

    Raises:
        SolverFailure: if ``qd`` is not a (n,) array of finite numbers.
    """
    out = qd if type(qd) is np.ndarray and qd.dtype == np.float64 else np.asarray(qd, float)
    if out.shape != (n,) or not all(map(math.isfinite, out.tolist())):
        raise SolverFailure(f"{solver} returned non-finite or malformed joint rates {out}")
    return out


class PinocchioSolver:
    """Base class of the baselines: validation, the Jacobian, then the method.

    Subclasses set :attr:`name` and :attr:`PARAMS` and implement ``_solve(J, twist, q) -> qd``;
    ``J`` is :meth:`singav.Arm.pin_jacobian` at ``q`` (6 x n, rows [v; w], m/rad and rad/rad)
    and ``q`` is ``None`` when the caller gives the Jacobian itself (:meth:`solve_jacobian`).

    The null-space task (:attr:`NULL_SPACE`): a subclass that supports one takes ``qd0``, a
    secondary joint velocity q̇_0 (rad/s, (n,)) or a function ``q ↦ q̇_0(q)``
    (:mod:`singav.baselines.nullspace`), and adds its own null-space term of it to the rates
    (:meth:`secondary` evaluates it at q); the others refuse a ``qd0`` by name.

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
        NULL_SPACE: whether the solver takes a null-space task ``qd0``.
        qd0: the null-space task (a (n,) array, a function of q, or ``None``).
    """

    name: str = "pinocchio"
    PARAMS: ClassVar[tuple[str, ...]] = ()
    NULL_SPACE: ClassVar[bool] = False
    STORED_NAMES: ClassVar[dict[str, str]] = {}
    bench_calls: ClassVar[int] = 3000
    nominal_call_us: ClassVar[float] = 30.0

    def __init__(self, arm: Arm, *, name: str | None = None, qd0: QD0 = None) -> None:
        self.arm = check_arm(arm)
        if name is not None:
            self.name = str(name)
        self.n = self.arm.n_joints
        if qd0 is not None and not self.NULL_SPACE:
            raise ValueError(f"{self.name} ({type(self).__name__}) does not support a null-space "
                             "task: qd0 must be None")
        self.qd0 = nullspace.check_qd0(qd0, self.n)

    #: The thresholds the package ships (its "package default"), by attribute: describe() says
    #: whether the solver runs with them ("thresholds": "package default" or "custom").
    PACKAGE_DEFAULTS: ClassVar[dict[str, float]] = {}
    #: The solver's own damping region in words (``None``: it has none: it damps everywhere,
    #: or nowhere), see :meth:`damping_region`.
    REGION: ClassVar[str | None] = None

    def damping_region(self, sigma: ArrayLike) -> NDArray[np.bool_] | None:
        """Where the solver's own damping (or slowdown, or singular branch) acts, from the
        singular values ``sigma`` (N, 6) of J (units of J, descending) at N configurations:
        a mask (N,), or ``None`` for a solver without such a region (here: none).
        """
        return None

    def describe(self) -> dict[str, Any]:
        """The solver's parameters by name (units in each class's docstring), under the keys
        ``summary.json`` stores them with (:attr:`STORED_NAMES`); whether its thresholds are
        the package defaults (:attr:`PACKAGE_DEFAULTS`, key ``thresholds``); the null-space
        task, if any, as ``qd0`` (its description).
        """
        out = {self.STORED_NAMES.get(k, k): getattr(self, k) for k in self.PARAMS}
        if self.PACKAGE_DEFAULTS:
            same = all(getattr(self, k) == v for k, v in self.PACKAGE_DEFAULTS.items())
            out["thresholds"] = "package default" if same else "custom"
        if self.qd0 is not None:
            out["qd0"] = nullspace.describe_qd0(self.qd0)
        return out

    def secondary(self, q: Array | None) -> Array | None:
        """The null-space task's joint velocity q̇_0 (rad/s, (n,)) at ``q`` (rad), or ``None``
        without one.

        Raises:
            ValueError: if a function ``qd0`` needs ``q`` and none is given (a Jacobian given
                alone), or returns anything but n finite numbers (naming ``qd0(q)``).
        """
        return nullspace.evaluate(self.qd0, q, self.n)

    def with_null_space(self, qd: Array, J: Array, q: Array | None,
                        reference: bool = False) -> Array:
        """``qd + N q̇_0(q)`` with the exact null-space projector ``N = I - V Vᵀ`` of J
        (:func:`singav.baselines.nullspace.project`; ``qd`` itself without a task), the SVD
        from the compiled kernel or, with ``reference``, from numpy.
        """
        x0 = self.secondary(q)
        if x0 is None:
            return qd
        if reference:
            return qd + nullspace.project(np.linalg.svd(J, full_matrices=False)[2].T, x0)
        return qd + nullspace.null_space_term(J, x0)

    def jacobian(self, q: ArrayLike) -> Array:
        """Pinocchio tool Jacobian (6 x n, rows [v; w], LOCAL_WORLD_ALIGNED) at ``q`` (rad)."""
        return self.arm.pin_jacobian(q)

    def _step_spec(self) -> tuple[str, tuple[float, ...]] | None:
        """(method, parameters) of the compiled step (:data:`singav.baselines._compiled.
        STEP_PARAMS`), or ``None``: no compiled step (the default, and ``backend="reference"``).
        """
        return None

    def _step(self) -> Step | None:
        """The compiled step serving :meth:`joint_velocity`, rebuilt when a parameter (or the
        name) changed; ``None`` without a step spec, for an arm without a compiled chain or not
        of six joints, or with a null-space task.
        """
        spec = self._step_spec()
        if spec is None or self.n != 6 or self.qd0 is not None:
            return None  # the compiled steps are those of six joints without a null-space task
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
        """Joint rates (rad/s, (n,)) for the tool twist ``[v; w]`` (m/s, rad/s) at ``q`` (rad).

        Every baseline returns finite rates or raises.

        Raises:
            ValueError: if ``q`` is not a real, finite (n,) array (n = ``arm.n_joints``) or
                ``twist`` not a (6,) one, or either is beyond
                the accepted magnitudes (``|q_i| ≤`` :data:`singav._validate.ANGLE_MAX` rad,
                ``|twist_i| ≤`` :data:`singav._validate.TWIST_MAX`), naming the argument.
            singav.SingavError: a solver failure not caused by the input (e.g.
                :class:`singav.SolverFailure`, :class:`singav.SingularConfiguration` of the
                undamped inverse).
        """
        step = self._step()
        if step is not None:
            return step.joint_velocity(q, twist)
        q, twist = _validate.angles(q, "q", self.n), check_twist(twist)
        return check_rates(self._solve(self.jacobian(q), twist, q), self.name, self.n)

    def solve_jacobian(self, J: ArrayLike, twist: ArrayLike) -> Array:
        """Joint rates (rad/s) for the twist (m/s, rad/s) with the given 6 x n Jacobian.

        Raises:
            ValueError: if ``J`` is not a finite (6, n) array of the arm's n joints or
                ``twist`` not a finite (6,) one.
            singav.SingavError: a solver failure (e.g. non-finite rates from a J whose entries
                are so large that the method's products overflow).
        """
        qd = self._solve(self.check_jacobian(J), check_twist(twist), None)
        return check_rates(qd, self.name, self.n)

    def check_jacobian(self, J: ArrayLike) -> Array:
        """``J`` as a finite (6, n) float64 array for this arm's n joints, else ``ValueError``
        naming the expected shape.
        """
        return _validate.matrix(J, (6, self.n), "J")

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:  # pragma: no cover
        raise NotImplementedError

    def __repr__(self) -> str:
        args = "".join(f", {k}={getattr(self, k)!r}" for k in self.PARAMS)
        return f"{type(self).__name__}({self.arm.name!r}{args})"
