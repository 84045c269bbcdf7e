"""singav: singularity separation + exponential damped reciprocal for PUMA-type 6-DOF arms.

Cui, Li, Han, Li, "A novel avoid-singularity algorithm for 6-DOF manipulators",
China Mechanical Engineering 28(11), 2017. Units: m, rad, s; twists [v; w] in the base frame.
"""

from . import kinematics
from .arm import Arm
from .exceptions import (
    PatternError,
    SingavError,
    SingularConfiguration,
    SolverFailure,
    UnreachablePose,
)
from .kinematics import DH, euler_zyx, rotation_zyx
from .loading import load, robots
from .params import DampingParams
from .pattern import from_urdf
from .separation import SeparationResult, SeparationSolver
from .solver import VelocitySolver, solver_factories, solvers

__version__ = "0.1.0"

__all__ = [
    "DH",
    "DampingParams",
    "Arm",
    "PatternError",
    "SeparationResult",
    "SeparationSolver",
    "SingavError",
    "SingularConfiguration",
    "SolverFailure",
    "UnreachablePose",
    "VelocitySolver",
    "euler_zyx",
    "from_urdf",
    "kinematics",
    "load",
    "robots",
    "rotation_zyx",
    "solver_factories",
    "solvers",
]
