"""Joint axes and points of an arm read from its Pinocchio model, and the tolerances of the
geometric checks of every arm family.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

ANGLE_TOL = 1e-6  # rad: |cos| of a right angle, |sin| of a parallel pair
DIST_TOL = 1e-6  # m: distance of each wrist axis from the wrist centre
#: Pinocchio joint models of one revolute degree of freedom (bounded or continuous, any axis).
REVOLUTE_MODELS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
                   "JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
                   "JointModelRevoluteUnboundedUnaligned")


def pinocchio_configuration(model: pin.Model, joint_ids: tuple[int, ...], q: ArrayLike,
                            ) -> Array:
    """Pinocchio configuration of the six joint angles ``q`` (rad) of the joints ``joint_ids``
    (revolute: the angle; continuous: cos, sin); other joints at the neutral.
    """
    angles = np.asarray(q, dtype=np.float64)
    q_pin = pin.neutral(model)
    for k, j in enumerate(joint_ids):
        i = model.joints[j].idx_q
        if model.joints[j].nq == 1:
            q_pin[i] = angles[k]
        else:
            q_pin[i], q_pin[i + 1] = math.cos(angles[k]), math.sin(angles[k])
    return q_pin


def axes_and_points(model: pin.Model, data: pin.Data, q_pin: Array,
                    joint_ids: tuple[int, ...]) -> tuple[Array, Array]:
    """Joint axes Z (6, 3) and their origins P (6, 3) in the base frame at ``q_pin``."""
    pin.computeJointJacobians(model, data, q_pin)
    Z = np.empty((6, 3))
    P = np.empty((6, 3))
    for k, j in enumerate(joint_ids):
        Z[k] = data.J[3:, model.joints[j].idx_v]
        P[k] = data.oMi[j].translation
    return Z, P


def line_distance(p: Array, z: Array, x: Array) -> float:
    """Distance (m) of the point ``x`` from the line through ``p`` along the unit vector ``z``."""
    d = x - p
    return float(np.linalg.norm(d - np.dot(d, z) * z))
