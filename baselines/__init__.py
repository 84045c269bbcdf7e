"""Pinocchio-based comparison solvers behind singav's :class:`singav.VelocitySolver` interface.

Each baseline takes ``q`` (rad, (n,) for an arm of n ≥ 6 joints) and the tool twist ``[v; w]``
(m/s, rad/s; tool point, base frame, Pinocchio ``LOCAL_WORLD_ALIGNED``) and returns joint rates
(rad/s, (n,)), with the
Jacobian from :meth:`singav.Arm.pin_jacobian`. The registry (:mod:`singav.baselines.registry`)
builds each with its documented defaults; see ``docs/baselines.md`` for references and
parameters.
"""

from __future__ import annotations

from singav.baselines import nullspace
from singav.baselines._base import PinocchioSolver
from singav.baselines.casadi_qp import CasadiQP
from singav.baselines.direct import DirectInverse
from singav.baselines.dls import DLS
from singav.baselines.jparse import JParse
from singav.baselines.manipulability import ManipulabilityGradient
from singav.baselines.pink_ik import PinkIK
from singav.baselines.registry import BASELINES, names, solver_factories, solvers
from singav.baselines.sdls import SDLS
from singav.baselines.selective import SelectiveDamping
from singav.baselines.servo import ServoScaling
from singav.baselines.task_priority import TaskPriority

#: Registry name → factory building the baseline for an arm with its defaults.
ALL = BASELINES

__all__ = [
    "ALL",
    "BASELINES",
    "DLS",
    "SDLS",
    "CasadiQP",
    "DirectInverse",
    "JParse",
    "ManipulabilityGradient",
    "PinkIK",
    "PinocchioSolver",
    "SelectiveDamping",
    "ServoScaling",
    "TaskPriority",
    "names",
    "nullspace",
    "solver_factories",
    "solvers",
]
