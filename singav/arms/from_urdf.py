"""``singav.from_urdf``: an :class:`~singav.Arm` from a URDF, with its family detected.

Each family of :data:`URDF_FAMILIES` is tried in turn; the first whose geometric conditions hold
serves the arm. An arm no family can separate is refused with each family's failed condition.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from singav.arms.arm import Arm
from singav.arms.family import ArmFamily
from singav.arms.puma import PumaCoordinateFree
from singav.arms.ur import URCoordinateFree
from singav.exceptions import PatternError

#: The families that can serve an arm read from a URDF, tried in this order. A new family is
#: one module plus one line here.
URDF_FAMILIES: list[type[ArmFamily]] = [PumaCoordinateFree, URCoordinateFree]


def actuated_joints(model: pin.Model) -> tuple[int, ...]:
    """Ids of the one-DOF joints of ``model`` in chain order (must be six)."""
    ids = tuple(j for j in range(1, model.njoints) if model.joints[j].nv == 1)
    if len(ids) != 6:
        raise PatternError(f"expected 6 one-DOF joints, found {len(ids)}")
    return ids


def detect_family(model: pin.Model, joint_ids: tuple[int, ...]) -> ArmFamily:
    """The first family of :data:`URDF_FAMILIES` that accepts the model.

    Raises:
        PatternError: naming, for each family, the condition that fails.
    """
    reasons = []
    for fam in URDF_FAMILIES:
        try:
            return fam.detect(model, joint_ids)
        except PatternError as exc:
            reasons.append(f"{fam.name}: {exc}")
    raise PatternError("no arm family can separate this arm; " + "; ".join(reasons))


def from_urdf(path: str | Path, tool_frame: str, name: str | None = None,
              qd_max: NDArray[np.float64] | None = None) -> Arm:
    """Build an :class:`~singav.Arm` from a URDF whose arm fits one of :data:`URDF_FAMILIES`.

    Args:
        path: URDF file. tool_frame: name of the tool frame in it. name: robot name
            (default: the URDF's). qd_max: joint velocity limits (rad/s) if the URDF has none.

    Raises:
        PatternError (a ``ValueError``): if no family fits, saying which condition fails and by
            how much.
        ValueError: if the file or the frame does not exist.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no URDF file at {path}")
    model = pin.buildModelFromUrdf(str(path))
    joints = actuated_joints(model)
    family = detect_family(model, joints)
    if qd_max is None and np.any(model.velocityLimit <= 0):
        raise ValueError(f"{path.name} has no velocity limits; pass qd_max")
    return Arm(name or model.name, model, tool_frame, path, family=family, qd_max=qd_max,
               joint_ids=joints)
