"""singav: singularity separation + exponential damped reciprocal for 6-DOF robot arms.

The method of Cui, Li, Han, Li, "A novel avoid-singularity algorithm for 6-DOF manipulators",
China Mechanical Engineering 28(11), 2017, for its PUMA-pattern arms (three intersecting wrist
axes) and, as singav's own extension, for UR-pattern arms (three parallel axes), with
Pinocchio-based baselines that run on any serial arm. Units: m, rad, s; twists [v; w] in the
base frame.
"""

from singav import (
    _cache,  # noqa: F401 - numba's cache locator of the kernels, before any kernel
    kinematics,
)
from singav.arms.arm import Arm
from singav.arms.catalogue import RobotURDF, load, robot_urdf, robots
from singav.arms.from_dh import from_dh
from singav.arms.from_urdf import from_urdf
from singav.arms.puma.kinematics import DH
from singav.exceptions import (
    PatternError,
    SingavError,
    SingularConfiguration,
    SolverFailure,
    UnreachablePose,
)
from singav.params import DampingParams
from singav.separation import SeparationResult, SeparationSolver
from singav.solver import VelocitySolver
from singav.spatial import euler_zyx, rotation_zyx

__version__ = "0.1.0"

#: Names served from the solver registry (:mod:`singav.baselines.registry`), a layer above the
#: core: imported on first use, so ``import singav`` loads neither the baselines nor CasADi.
_REGISTRY_NAMES = ("solver_factories", "solvers")


def __getattr__(name: str):
    if name in _REGISTRY_NAMES:
        from singav.baselines import registry

        return getattr(registry, name)
    raise AttributeError(f"module 'singav' has no attribute {name!r}")


__all__ = [
    "DH",
    "DampingParams",
    "Arm",
    "PatternError",
    "RobotURDF",
    "SeparationResult",
    "SeparationSolver",
    "SingavError",
    "SingularConfiguration",
    "SolverFailure",
    "UnreachablePose",
    "VelocitySolver",
    "euler_zyx",
    "from_dh",
    "from_urdf",
    "kinematics",
    "load",
    "robot_urdf",
    "robots",
    "rotation_zyx",
    "solver_factories",
    "solvers",
]
