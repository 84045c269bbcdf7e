"""The one interface every velocity solver satisfies (the registry that builds them all is
:mod:`singav.baselines.registry`).

A solver maps a configuration ``q`` (rad, shape (n,) for an arm of n joints) and a desired
tool twist ``twist = [v; w]`` (m/s, rad/s, shape (6,); tool point, base frame; Pinocchio
``LOCAL_WORLD_ALIGNED``) to joint rates (rad/s, shape (n,)). Bad input (wrong shape, NaN, inf)
raises ``ValueError`` naming the argument and the expected shape.

The null-space task: a solver of a redundant arm that supports one takes it as ``qd0`` at
construction, a secondary joint velocity q̇_0 (rad/s, (n,)) or a function ``q ↦ q̇_0(q)``
(:mod:`singav.baselines.nullspace`); a solver that does not refuses ``qd0`` by name.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate

if TYPE_CHECKING:
    from singav.arms.arm import Arm


@runtime_checkable
class VelocitySolver(Protocol):
    """Resolved-rate solver: ``joint_velocity(q, twist) -> qd``."""

    name: str
    arm: Arm

    def joint_velocity(self, q: ArrayLike, twist: ArrayLike) -> NDArray[np.float64]:
        """Joint rates (rad/s, (n,)) for the tool twist ``[v; w]`` (m/s, rad/s) at ``q`` (rad)."""
        ...


def check_inputs(q: ArrayLike, twist: ArrayLike, n: int = 6,
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate ``q`` as finite (n,) joint angles (rad, within
    :data:`~singav._validate.ANGLE_MAX`) and ``twist`` as a finite (6,) twist (within
    :data:`~singav._validate.TWIST_MAX`); ``ValueError`` naming the argument and the expected
    shape otherwise. ``n`` is the arm's number of joints (``arm.n_joints``).
    """
    return _validate.angles(q, "q", n), _validate.twist(twist, "twist")
