"""The UR family: arms with axes 2, 3, 4 parallel and axes 5, 6 meeting (singav's extension).

* :mod:`~singav.arms.ur.family` — :class:`URCoordinateFree` (an arm read from its URDF);
* :mod:`~singav.arms.ur.geometry` — detection, constant geometry, error directions, the
  joint-rate bound;
* ``_kernels`` (private) — the compiled separated inverse (coordinate-free, chain and planar
  forms), whose entry points are re-exported here.
"""

from singav.arms.ur._kernels import (
    PLANAR,
    UR_CHAIN,
    planar_constants,
    separated_ur,
    separated_ur_batch,
    separated_ur_cf,
    separated_ur_planar,
    separated_ur_planar_batch,
    ur_cf_rates,
    ur_constants,
    ur_factors,
)
from singav.arms.ur.family import PLANAR_TOL, URCoordinateFree, planar_agrees
from singav.arms.ur.geometry import (
    URDampingLengths,
    URGeometry,
    URModel,
    check_ur_joints,
    check_ur_model,
    check_ur_pattern,
    ur_damping_lengths,
    ur_error_directions,
    ur_rate_bound,
    ur_wrist_point,
)

__all__ = [
    "PLANAR",
    "PLANAR_TOL",
    "UR_CHAIN",
    "URCoordinateFree",
    "URDampingLengths",
    "URGeometry",
    "URModel",
    "check_ur_joints",
    "check_ur_model",
    "check_ur_pattern",
    "planar_agrees",
    "planar_constants",
    "separated_ur",
    "separated_ur_batch",
    "separated_ur_cf",
    "separated_ur_planar",
    "separated_ur_planar_batch",
    "ur_cf_rates",
    "ur_constants",
    "ur_damping_lengths",
    "ur_error_directions",
    "ur_factors",
    "ur_rate_bound",
    "ur_wrist_point",
]
