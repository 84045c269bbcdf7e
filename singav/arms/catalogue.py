"""``singav.load`` / ``singav.robots``: the arms singav knows by name."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path

import pinocchio as pin

from singav.arms.arm import Arm
from singav.arms.files import urdf_dir
from singav.arms.from_urdf import from_urdf
from singav.arms.puma import PumaDH
from singav.arms.puma.robots import DH_ROBOTS, robot_spec


def _load_dh(name: str) -> Arm:
    spec = robot_spec(name)
    path = urdf_dir() / f"{name}.urdf"
    model = pin.buildModelFromUrdf(str(path))
    return Arm(name, model, "tool", path, family=PumaDH(spec.dh), q_min=spec.q_min,
               q_max=spec.q_max, qd_max=spec.qd_max)


#: example-robot-data's Kinova Jaco2 (j2s6s200): URDF inside the example-robot-data wheel.
JACO2_URDF = "kinova_description/robots/kinova.urdf"
JACO2_TOOL = "j2s6s200_end_effector"


def jaco2_urdf_path() -> Path:
    """Path of example-robot-data's Kinova Jaco2 URDF (no download: it ships in the wheel)."""
    from example_robot_data.robots_loader import getModelPath

    return Path(getModelPath(JACO2_URDF)) / JACO2_URDF


def _load_jaco2() -> Arm:
    return from_urdf(jaco2_urdf_path(), JACO2_TOOL, name="jaco2")


#: UR-pattern arms (singav's extension, docs/ur.md): example-robot-data's URDFs, tool ``tool0``.
#: The real UR3 is ``ur3_robot.urdf`` (``example_robot_data.load("ur3")`` returns the UR5).
UR_URDFS = {"ur3": "ur_description/urdf/ur3_robot.urdf",
            "ur5": "ur_description/urdf/ur5_robot.urdf",
            "ur10": "ur_description/urdf/ur10_robot.urdf"}
UR_TOOL = "tool0"
#: Unitree Z1 (UR pattern with axes 4, 5 skew by 0.07 m): its gripper joint is locked at 0.
Z1_URDF = "z1_description/urdf/z1.urdf"
Z1_TOOL = "gripperStator"
#: The Z1's tool frame in singav: a copy of the body frame :data:`Z1_TOOL`.
Z1_FRAME = "tool"


def ur_urdf_path(name: str) -> Path:
    """Path of example-robot-data's URDF of ``name`` in :data:`UR_URDFS` or ``"z1"``."""
    from example_robot_data.robots_loader import getModelPath

    sub = Z1_URDF if name == "z1" else UR_URDFS[name]
    return Path(getModelPath(sub)) / sub


def _load_ur(name: str) -> Arm:
    return from_urdf(ur_urdf_path(name), UR_TOOL, name=name)


def _load_z1() -> Arm:
    """The Z1 arm: its seventh joint (the gripper, which does not carry the tool frame) is
    locked at 0 rad, then the UR family serves the six arm joints.
    """
    from singav.arms.ur import URCoordinateFree  # noqa: I001

    path = ur_urdf_path("z1")
    full = pin.buildModelFromUrdf(str(path))
    model = pin.buildReducedModel(full, [full.getJointId("jointGripper")], pin.neutral(full))
    # the URDF names a body and a fixed joint "gripperStator" (same placement): one tool frame
    f = model.frames[model.getFrameId(Z1_TOOL, pin.BODY)]
    model.addFrame(pin.Frame(Z1_FRAME, f.parentJoint, f.placement, pin.OP_FRAME))
    return Arm("z1", model, Z1_FRAME, path,
               family=URCoordinateFree.detect(model, (1, 2, 3, 4, 5, 6)))


_LOADERS: dict[str, Callable[[], Arm]] = {n: partial(_load_dh, n) for n in DH_ROBOTS}
_LOADERS["jaco2"] = _load_jaco2
_LOADERS.update({n: partial(_load_ur, n) for n in UR_URDFS})
_LOADERS["z1"] = _load_z1


def robots() -> list[str]:
    """Names accepted by :func:`load`."""
    return list(_LOADERS)


def load(name: str) -> Arm:
    """Load a named arm (see :func:`robots`).

    Raises:
        ValueError: for a name that is not a string, or an unknown one, listing the known ones.
    """
    if not isinstance(name, str):
        raise ValueError(f"name must be a robot name (str), got {type(name).__name__} "
                         f"{name!r}; known robots: {', '.join(robots())}")
    if name not in _LOADERS:
        raise ValueError(f"unknown robot {name!r}; known robots: {', '.join(robots())}")
    return _LOADERS[name]()
