"""The arm-family interface: what an arm family gives the rest of singav.

An arm family knows the geometry of one pattern of 6-DOF arm (the PUMA pattern: axes 2 ∥ 3 and
a spherical wrist; later others) and provides, for one arm of that pattern:

* kinematics: :meth:`ArmFamily.fk`, :meth:`ArmFamily.jacobian`, :meth:`ArmFamily.ik`;
* the three singular factors k1 (shoulder), k2 (elbow), k3 (wrist) (:meth:`ArmFamily.factors`);
* the separated inverse as compiled kernels (:meth:`ArmFamily.separated`), the joint-rate bound
  (:meth:`ArmFamily.rate_bound`) and the lengths that size the default damping
  (:meth:`ArmFamily.sizing`).

:class:`~singav.Arm` holds its family and asks it; :class:`~singav.SeparationSolver` and the
damping presets ask the family, never the arm's type. A new family is one module with a subclass
of :class:`ArmFamily` (and, to be found in URDFs, a ``detect`` classmethod registered in
:data:`singav.arms.from_urdf.URDF_FAMILIES`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.kinematics import check_rotations, wrap

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


class SeparatedForm(NamedTuple):
    """The compiled separated inverse of one arm with fixed reciprocal, variant and damping.

    Attributes:
        single: ``single(q, twist, c, out) -> status`` for float64 (6,) vectors; writes the
            joint rates (rad/s) into ``out`` and the diagnostics [k1, k2, k3, λ1, λ2, λ3] into
            ``c[-6:]``.
        batch: ``batch(Q, TW, c, OUT, DIAG) -> status`` row by row on (N, 6) arrays; ``DIAG``
            is (N, 6) for per-row diagnostics or (1, 6) as scratch.
        constants: the constant array ``c`` (geometry, damping, kinds; family-specific layout).

    Status: 0 ok, 1 non-finite input, 2 non-finite output (an exact reciprocal at a singular
    configuration), 3 arguments that are not (6,) vectors (single call only).
    """

    single: Callable[..., int]
    batch: Callable[..., int]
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
    """One pattern of 6-DOF arm: its kinematics, singular factors and separated inverse.

    Methods take the :class:`~singav.Arm` they serve (for its Pinocchio model and limits) and
    joint angles ``q`` (rad, (6,)). Twists are ``[v; w]`` of the tool point in the base frame
    (m/s, rad/s).
    """

    #: Short family name, e.g. ``"puma-dh"``.
    name: ClassVar[str]
    #: ``variant`` values of :class:`~singav.SeparationSolver` this family implements.
    variants: ClassVar[tuple[str, ...]] = ("paper", "direction")
    #: Units of (k1, k2, k3).
    factor_units: ClassVar[tuple[str, str, str]] = ("m", "m", "1")

    @property
    def description(self) -> str:
        """One line for listings (``singav robots``)."""
        return self.name

    def attach(self, arm: Arm) -> None:
        """Prepare the family for the arm it serves, once, when the :class:`~singav.Arm` is
        built (e.g. compile and verify its kinematics); ``ValueError`` if it cannot serve it.
        The default does nothing."""
        return None

    @abstractmethod
    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame in the base frame."""

    @abstractmethod
    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Geometric Jacobian (6x6) of the tool point, rows [v; w] in the base frame."""

    @abstractmethod
    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """Singular factors [k1, k2, k3] in :attr:`factor_units`."""

    @abstractmethod
    def separated(self, arm: Arm, kind: int, variant: str, p: Array) -> SeparatedForm:
        """The separated inverse with reciprocal ``kind`` (EXACT/DR/EDR), ``variant`` and
        damping ``p`` = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3]."""

    @abstractmethod
    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        """Per-joint bound (rad/s) on |q̇_i| at any configuration for the twist, given
        |ρ_i| ≤ B_i (1/m, 1/m, 1). ``ValueError`` where the family has not derived one."""

    @abstractmethod
    def sizing(self, arm: Arm) -> Sizing:
        """The lengths of the default damping rule."""

    def ik(self, arm: Arm, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
        """IK solutions, shape (n, 6): here the one that Newton's method on the Pinocchio model
        reaches from ``q_ref`` (default 0) to 1e-12, or none (families with a closed form
        override it)."""
        if not isinstance(pose, pin.SE3):
            raise ValueError(f"pose must be a pinocchio.SE3, got {type(pose).__name__}")
        check_rotations(pose.rotation, "pose.rotation")
        _validate.vector(pose.translation, 3, "pose.translation")
        q = np.zeros(6) if q_ref is None else _validate.angles(q_ref, "q_ref").copy()
        for _ in range(100):
            err = pin.log6(arm.pin_fk(q).actInv(pose)).vector
            if np.linalg.norm(err) < 1e-12:
                return wrap(q)[None, :]
            J = pin.computeFrameJacobian(arm.model, arm.data, arm.to_pinocchio(q),
                                         arm.tool_frame_id, pin.LOCAL)
            q = q + np.linalg.solve(J.T @ J + 1e-12 * np.eye(6), J.T @ err)
        return np.zeros((0, 6))
