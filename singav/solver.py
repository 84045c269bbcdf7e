"""The one interface every velocity solver satisfies (the registry that builds them all is
:mod:`singav.baselines.registry`).

A solver maps a configuration ``q`` (rad, shape (6,)) and a desired tool twist
``twist = [v; w]`` (m/s, rad/s; tool point, base frame; Pinocchio ``LOCAL_WORLD_ALIGNED``)
to joint rates (rad/s, shape (6,)). Bad input (wrong shape, NaN, inf) raises ``ValueError``.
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
        """Joint rates (rad/s, (6,)) for the tool twist ``[v; w]`` (m/s, rad/s) at ``q`` (rad)."""
        ...


def check_inputs(q: ArrayLike, twist: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate ``q`` and ``twist`` as finite (6,) float arrays (``ValueError`` otherwise)."""
    return _validate.vector(q, 6, "q"), _validate.vector(twist, 6, "twist")
