"""Pinocchio-based comparison solvers behind singav's :class:`singav.VelocitySolver` interface.

Each baseline takes ``q`` (rad, (6,)) and the tool twist ``[v; w]`` (m/s, rad/s; tool point,
base frame, Pinocchio ``LOCAL_WORLD_ALIGNED``) and returns joint rates (rad/s, (6,)), with the
Jacobian from :meth:`singav.Arm.pin_jacobian`. :data:`ALL` builds each with its documented
defaults; see ``docs/baselines.md`` for references and parameters.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from ._base import PinocchioSolver
from .casadi_qp import CasadiQP
from .direct import DirectInverse
from .dls import DLS
from .jparse import JParse
from .sdls import SDLS
from .selective import SelectiveDamping
from .servo import ServoScaling

if TYPE_CHECKING:
    from singav.arm import Arm
    from singav.solver import VelocitySolver

#: Registry name → factory building the baseline for an arm with its defaults.
ALL: dict[str, Callable[[Arm], VelocitySolver]] = {
    "direct": lambda arm: DirectInverse(arm),
    "dls": lambda arm: DLS(arm),
    "selective": lambda arm: SelectiveDamping(arm),
    "sdls": lambda arm: SDLS(arm),
    "qp": lambda arm: CasadiQP(arm),
    "jparse": lambda arm: JParse(arm),
    "servo": lambda arm: ServoScaling(arm),
}

__all__ = [
    "ALL",
    "DLS",
    "SDLS",
    "CasadiQP",
    "DirectInverse",
    "JParse",
    "PinocchioSolver",
    "SelectiveDamping",
    "ServoScaling",
]
