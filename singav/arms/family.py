"""The arm-family interface: what an arm family gives the rest of singav.

An arm family knows the geometry of one pattern of arm (the PUMA pattern: axes 2 ∥ 3 and a
spherical wrist, :mod:`singav.arms.puma`; the UR pattern: axes 2 ∥ 3 ∥ 4, :mod:`singav.arms.ur`)
and provides, for one arm of that pattern:

* kinematics: :meth:`ArmFamily.fk`, :meth:`ArmFamily.jacobian`, :meth:`ArmFamily.ik`, and IK
  tracking of a sampled pose path (:meth:`ArmFamily.track_ik`);
* the three singular factors k1 (shoulder), k2 (elbow), k3 (wrist) (:meth:`ArmFamily.factors`),
  configurations with chosen factor values (:meth:`ArmFamily.configuration_with_factors`) and,
  where derived, the twists a damped factor loses (:meth:`ArmFamily.error_directions`);
* the tool frame's forward kinematics as a compiled kernel (:meth:`ArmFamily.compiled_fk`, for
  the compiled loops), the separated inverse as compiled kernels (:meth:`ArmFamily.separated`),
  the joint-rate bound
  (:meth:`ArmFamily.rate_bound`) and the lengths that size the default damping
  (:meth:`ArmFamily.sizing`);
* for listings and constructions on named arms: its named parameters
  (:meth:`ArmFamily.parameters`) and whether it has the paper's closed forms
  (:attr:`ArmFamily.closed_form`).

:class:`~singav.Arm` holds its family (or none) and asks it; :class:`~singav.SeparationSolver`,
the damping presets and the experiment harness ask the family, never the arm's type or the
family's own fields. The defaults here (Newton IK, Newton tracking, bisection of the factors)
serve any family; a family with closed forms overrides them. A new family is one folder
``singav/arms/<family>/`` with a subclass of :class:`ArmFamily` (and, to be found in URDFs, a
``detect`` classmethod registered in :data:`singav.arms.from_urdf.URDF_FAMILIES`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms import singular, tracking
from singav.arms.tolerance import Tolerance
from singav.exceptions import PatternError
from singav.reciprocals import SINGULAR_TOL
from singav.spatial import check_rotations, wrap

if TYPE_CHECKING:
    from singav.arms.arm import Arm
    from singav.params import DampingParams

Array = NDArray[np.float64]


class SeparatedForm(NamedTuple):
    """The compiled separated inverse of one arm with fixed reciprocal, variant and damping.

    Attributes:
        single: ``single(q, twist, c, out) -> status`` for float64 (6,) vectors; writes the
            joint rates (rad/s) into ``out`` and the diagnostics [k1, k2, k3, λ1, λ2, λ3] into
            ``c[-6:]``.
        batch: ``batch(Q, TWIST, c, OUT, DIAG) -> status`` row by row on (N, 6) arrays;
            ``DIAG`` is (N, 6) for per-row diagnostics or (1, 6) as scratch.
        constants: the constant array ``c`` (geometry, damping, codes; the family's layout).
        params_at: the offset of p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] in ``constants``.
        row: the row function the single call runs, ``row(q, twist, c, diag) -> (status,
            rates)`` (numba, with its ``py_func``), for operation counts; ``None`` for forms
            whose single call has no separate row function.
        task_at: the offset in ``constants`` of the extra task coordinate's rate (a redundant
            family's :meth:`ArmFamily.separated_task`, rad/s), or ``None``.

    Status: 0 ok, 1 non-finite input, 2 non-finite output (an exact reciprocal at a singular
    configuration), 3 arguments that are not (6,) vectors (single call only).
    """

    single: Callable[..., int]
    batch: Callable[..., int]
    constants: Array
    params_at: int
    row: Callable[..., tuple] | None = None
    task_at: int | None = None


class CompiledFK(NamedTuple):
    """The tool frame's forward kinematics of one arm as a compiled call.

    Attributes:
        kernel: ``kernel(q, c, R, p) -> 0`` (:data:`singav.jit.FK_SIGNATURE`): R (3, 3) and
            p (3,) (m) of the tool frame in the base frame at q (rad), with the rounding of the
            family's :meth:`ArmFamily.fk` (bit for bit).
        constants: the constant array ``c`` (the family's layout).
    """

    kernel: Callable[..., int]
    constants: Array


class Sizing(NamedTuple):
    """Lengths (m) of the default damping rule (docs/derivations.md, section 6).

    Attributes:
        a2: the length that divides the elbow reciprocal (PUMA: the upper arm a2).
        L: the lever of the elbow rates (PUMA: hypot(a3, d4), the wrist centre's distance from
            axis 3).
    """

    a2: float
    L: float


class ArmFamily(ABC):
    """One pattern of arm: its kinematics, singular factors and separated inverse.

    Methods take the :class:`~singav.Arm` they serve (for its Pinocchio model and limits) and
    joint angles ``q`` (rad, (6,)). Twists are ``[v; w]`` of the tool point in the base frame
    (m/s, rad/s).
    """

    #: Short family name, e.g. ``"puma-dh"``.
    name: ClassVar[str]
    #: The number of joints of the arms the family serves (six for the PUMA and UR patterns;
    #: a family of redundant arms sets its own).
    n_joints: ClassVar[int] = 6
    #: ``variant`` values of :class:`~singav.SeparationSolver` this family implements.
    variants: ClassVar[tuple[str, ...]] = ("paper", "direction")
    #: Units of (k1, k2, k3).
    factor_units: ClassVar[tuple[str, str, str]] = ("m", "m", "1")
    #: Whether the family has the paper's closed forms: every IK solution (eq. 5, so IK
    #: tracking follows any direction through a singular configuration) and configurations
    #: with chosen factors placed exactly (eq. 14 inverted). False: Newton IK and bisection.
    closed_form: ClassVar[bool] = False
    #: How :meth:`parameters` are labelled in listings, e.g. ``"DH (m)"``.
    parameters_label: ClassVar[str] = "parameters"
    #: The extra task coordinate of a redundant family's separated inverse (e.g. the SRS
    #: arm angle), whose rate :meth:`separated_task` takes; empty for the six-joint families.
    task_coordinate: ClassVar[str] = ""

    @property
    def description(self) -> str:
        """One line for listings (``singav robots``)."""
        return self.name

    @classmethod
    def detect(cls, model: pin.Model, joint_ids: tuple[int, ...],
               tolerance: Tolerance | None = None) -> ArmFamily:
        """The family serving a Pinocchio model whose joints ``joint_ids`` (base to tool) have
        the family's pattern within ``tolerance`` (:mod:`singav.arms.tolerance`; default
        :data:`~singav.arms.tolerance.DEFAULT_TOLERANCE`), for
        :data:`singav.arms.from_urdf.URDF_FAMILIES`: the nominal form when the deviation is
        within :data:`~singav.arms.tolerance.EXACT`, else the family's true-arm form.

        Raises:
            PatternError: naming the condition that fails; by default, that the family is not
                detected in URDFs.
        """
        raise PatternError(f"the {cls.name} family is not detected in URDFs")

    def attach(self, arm: Arm) -> None:
        """Prepare the family for the arm it serves, once, when the :class:`~singav.Arm` is
        built (e.g. compile and verify its kinematics); ``ValueError`` if it cannot serve it.
        The default does nothing.
        """
        return None

    def parameters(self, arm: Arm) -> dict[str, float]:
        """The family's named geometric parameters of the arm (m, rad), e.g. a PUMA arm's DH
        lengths, for listings and for constructions on named arms; empty by default.
        """
        return {}

    @abstractmethod
    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame in the base frame."""

    def compiled_fk(self, arm: Arm) -> CompiledFK | None:
        """:meth:`fk` as a compiled call giving the same tool frame bit for bit, for kernels
        that run the arm (the compiled closed loop); ``None`` (the default) where the family
        has none.
        """
        return None

    @abstractmethod
    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Geometric Jacobian (6x6) of the tool point, rows [v; w] in the base frame."""

    @abstractmethod
    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """Singular factors [k1, k2, k3] in :attr:`factor_units`."""

    @abstractmethod
    def separated(self, arm: Arm, code: int, variant: str, p: Array) -> SeparatedForm:
        """The separated inverse with reciprocal ``code`` (EXACT/DR/EDR of
        :mod:`singav.reciprocals`), ``variant`` and damping p = [ε1, λ0_1, ε2, λ0_2, ε3,
        λ0_3].
        """

    def separated_task(self, arm: Arm, code: int, variant: str, p: Array, task_rate: float,
                       rule: Any) -> SeparatedForm:
        """:meth:`separated` with the rate of the family's extra task coordinate
        (:attr:`task_coordinate`; rad/s) held in the constants, and the family's rule on it
        (``rule``, or None), for families of redundant arms. ``ValueError`` by default.
        """
        raise ValueError(f"{arm.name}: the {self.name} family has no extra task coordinate")

    def task_rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str,
                        task_rate: float, rule_gain: float) -> Array:
        """:meth:`rate_bound` with the extra task coordinate's rate and the rule's gain
        (:meth:`separated_task`). ``ValueError`` by default.
        """
        raise ValueError(f"{arm.name}: the {self.name} family has no extra task coordinate")

    def task_rule(self) -> Any:
        """The family's default rule on its extra task coordinate (the registry's ``-psi``
        solvers), or None (the default: no such rule).
        """
        return None

    def damping_preset(self, arm: Arm, name: str) -> DampingParams | None:
        """The family's own damping preset ``name`` ("paper", "default") where its factors
        need their own sizing, or None (the default): the presets of :mod:`singav.params`.
        """
        return None

    @abstractmethod
    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        """Per-joint bound (rad/s) on |q̇_i| at any configuration for the twist, given
        |ρ_i| ≤ B_i (1/m, 1/m, 1). ``ValueError`` where the family has not derived one.
        """

    @abstractmethod
    def sizing(self, arm: Arm) -> Sizing:
        """The lengths of the default damping rule."""

    def shoulder_radius(self, arm: Arm) -> float:
        """Radius (m) of the cylinder about axis 1 that holds the wrist centre at the shoulder
        singularity k1 = 0 (0: axis 1 itself). ``ValueError`` where the family has not
        derived it (the default).
        """
        raise ValueError(f"{arm.name}: the shoulder radius is not derived for the "
                         f"{self.name} family")

    def error_directions(self, arm: Arm, q: ArrayLike) -> Array:
        """The three twists (rows, [v; w] at the tool point, base frame) that the damped
        shoulder, elbow and wrist factors lose at q. ``ValueError`` where the family has not
        derived them (the default).
        """
        raise ValueError(f"{arm.name}: error directions are not derived for the {self.name} "
                         "family")

    def singular_at(self, arm: Arm, q: ArrayLike) -> bool:
        """Whether the arm's Jacobian is singular at q, as the exact reciprocal sees it: here
        a factor below :data:`~singav.reciprocals.SINGULAR_TOL` (true arms: a pivot of the
        true Jacobian).
        """
        return bool(np.min(np.abs(self.factors(arm, q))) < SINGULAR_TOL)

    def damping_warnings(self, arm: Arm, params: DampingParams) -> list[str]:
        """Reasons the damping ``params`` may not do what they promise on this arm (one line
        each); none by default (true arms: regions narrower than the model's deviation).
        """
        return []

    def describe(self, arm: Arm) -> dict[str, Any]:
        """What serves the arm and how far it is from the family's exact pattern (for
        ``Arm.describe`` and ``singav robots``): here the family, its form, its named
        parameters and the model's own deviations (``deviations`` where the family records
        them).
        """
        out: dict[str, Any] = {"family": self.name, "form": "nominal (exact pattern)"}
        params = self.parameters(arm)
        if params:
            out["nominal"] = params
        devs = getattr(self, "deviations", ())
        if devs:
            out["deviation"] = [{"condition": d.condition, "value": d.value, "unit": d.unit}
                                for d in devs]
        return out

    def ik(self, arm: Arm, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
        """IK solutions, shape (n, 6): here the one that Newton's method on the Pinocchio model
        reaches from ``q_ref`` (default 0) to 1e-12, or none (:func:`newton_ik`; families with
        a closed form override it).
        """
        return newton_ik(arm, pose, q_ref)

    def track_ik(self, arm: Arm, rotations: Array, positions: Array, q0: Array) -> Array:
        """Joint path (N, 6) following the poses (R (N, 3, 3), p (N, 3) m) on one continuous
        IK branch from ``q0`` (rad): here Newton's method from each predicted configuration
        (:func:`singav.arms.tracking.track_newton`; families with a closed form override it).

        Raises:
            singav.arms.tracking.TrackingFailure: at the first sample out of reach or off the
                limits on the branch (an :class:`~singav.UnreachablePose`).
        """
        return tracking.track_newton(arm, rotations, positions, q0)

    def configuration_with_factors(self, arm: Arm, q: ArrayLike, k1: float | None = None,
                                   k2: float | None = None, k3: float | None = None, *,
                                   rng: np.random.Generator | int | None = None,
                                   ) -> Array | None:
        """``q`` (rad) with joints moved so that the named factors take the given values.

        Here by bisection (:func:`singav.arms.singular.place_factors`): each named factor is
        set by a joint that moves no factor set before it, to adjacent floats of that joint,
        within the joint limits; factors left ``None`` may change. ``rng`` (default seed 0)
        picks among several roots. Returns ``None`` where a value is not reached. Families with
        the inverse of their factors in closed form override it (exact values, the others
        kept).
        """
        return singular.place_factors(arm, q, (k1, k2, k3), rng)


def newton_ik(arm: Arm, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
    """IK by Newton's method on the arm's Pinocchio model, from ``q_ref`` (rad, default 0).

    Returns the solution (1, n) reached to 1e-12 (``log6`` of the pose error, m and rad),
    angles wrapped to (-π, π], or (0, n) if 100 iterations do not reach it.

    Raises:
        ValueError: for a pose that is not a ``pinocchio.SE3`` with a proper rotation, or a
            bad ``q_ref``.
    """
    if not isinstance(pose, pin.SE3):
        raise ValueError(f"pose must be a pinocchio.SE3, got {type(pose).__name__}")
    check_rotations(pose.rotation, "pose.rotation")
    _validate.vector(pose.translation, 3, "pose.translation")
    n = arm.n_joints
    q = np.zeros(n) if q_ref is None else _validate.angles(q_ref, "q_ref", n).copy()
    for _ in range(100):
        err = pin.log6(arm.pin_fk(q).actInv(pose)).vector
        if np.linalg.norm(err) < 1e-12:
            return wrap(q)[None, :]
        J = pin.computeFrameJacobian(arm.model, arm.data, arm.to_pinocchio(q),
                                     arm.tool_frame_id, pin.LOCAL)
        q = q + np.linalg.solve(J.T @ J + 1e-12 * np.eye(n), J.T @ err)
    return np.zeros((0, n))
