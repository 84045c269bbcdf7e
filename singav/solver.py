"""The one interface every velocity solver satisfies (the registry that builds them all is
:mod:`singav.baselines.registry`), and its two optional hooks.

A solver maps a configuration ``q`` (rad, shape (n,) for an arm of n joints) and a desired
tool twist ``twist = [v; w]`` (m/s, rad/s, shape (6,); tool point, base frame; Pinocchio
``LOCAL_WORLD_ALIGNED``) to joint rates (rad/s, shape (n,)). Bad input (wrong shape, NaN, inf)
raises ``ValueError`` naming the argument and the expected shape.

The null-space task: a solver of a redundant arm that supports one takes it as ``qd0`` at
construction, a secondary joint velocity q̇_0 (rad/s, (n,)) or a function ``q ↦ q̇_0(q)``
(:mod:`singav.baselines.nullspace`); a solver that does not refuses ``qd0`` by name.

Optional hooks (solver-neutral; the harness asks any solver for them, :func:`compiled_step_of`,
:func:`halt_reason`):

* ``compiled_step() -> CompiledStep | None`` — the solver's step as a compiled call with one
  signature, ``step(q, twist, c, out) -> status`` (:data:`singav.jit.STEP_SIGNATURE`; arms of
  six joints), the very code its ``joint_velocity`` runs; the compiled loops
  (:mod:`singav.experiments.simulate`) run it without Python in between. ``None``: no compiled
  step (the loops call ``joint_velocity``).
* ``halted(q, twist) -> str | None`` — for a solver that halts by design (zero joint rates on
  purpose, e.g. MoveIt Servo at its hard stop): why it halts at ``q`` for ``twist``, as a short
  text (e.g. ``"κ = 417 ≥ 30"``), or ``None`` where it does not halt. The harness asks when the
  rates are all zero, and a compiled step reports a halt with the status :data:`HALTED`. A
  halted run is reported as halted at that time, not as a tracking failure.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: Status of a compiled step that halted by design (zero rates written): ask ``halted``.
HALTED = 6


@runtime_checkable
class VelocitySolver(Protocol):
    """Resolved-rate solver: ``joint_velocity(q, twist) -> qd``."""

    name: str
    arm: Arm

    def joint_velocity(self, q: ArrayLike, twist: ArrayLike) -> NDArray[np.float64]:
        """Joint rates (rad/s, (n,)) for the tool twist ``[v; w]`` (m/s, rad/s) at ``q`` (rad)."""
        ...


class CompiledStep(NamedTuple):
    """A solver's step as a compiled call (the optional hook ``compiled_step``).

    Attributes:
        step: ``step(q, twist, c, out) -> status``, compiled for
            :data:`singav.jit.STEP_SIGNATURE`: q (6,) rad, twist (6,) [v; w] (m/s, rad/s),
            c the constants, out (6,) the joint rates (rad/s). Status 0: the rates; HALTED: a
            halt by design (zero rates); anything else: what ``joint_velocity`` raises for the
            same input.
        constants: the constant array c (a copy of the solver's: the step may write scratch
            into it).
    """

    step: Any
    constants: NDArray[np.float64]


def compiled_step_of(solver: object) -> CompiledStep | None:
    """The solver's :class:`CompiledStep`, or ``None`` if it offers none (module docstring)."""
    hook = getattr(solver, "compiled_step", None)
    return hook() if callable(hook) else None


def halt_reason(solver: object, q: NDArray[np.float64], twist: NDArray[np.float64]) -> str | None:
    """Why ``solver`` halts at ``q`` for ``twist`` (its ``halted`` hook), or ``None``."""
    hook = getattr(solver, "halted", None)
    return hook(q, twist) if callable(hook) else None


def check_inputs(q: ArrayLike, twist: ArrayLike, n: int = 6,
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate ``q`` as finite (n,) joint angles (rad, within
    :data:`~singav._validate.ANGLE_MAX`) and ``twist`` as a finite (6,) twist (within
    :data:`~singav._validate.TWIST_MAX`); ``ValueError`` naming the argument and the expected
    shape otherwise. ``n`` is the arm's number of joints (``arm.n_joints``).
    """
    return _validate.angles(q, "q", n), _validate.twist(twist, "twist")
