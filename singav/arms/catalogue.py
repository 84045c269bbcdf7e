"""``singav.load`` / ``singav.robots``: the arms singav knows by name."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import NamedTuple

import pinocchio as pin

from singav.arms.arm import Arm
from singav.arms.files import urdf_dir
from singav.arms.from_urdf import build_from_urdf, detect_family
from singav.arms.puma import PumaDH
from singav.arms.puma.robots import DH_ROBOTS, robot_spec
from singav.arms.urdf_check import serial_chain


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
    return erd_path(JACO2_URDF)


def _load_jaco2() -> Arm:
    return build_from_urdf(jaco2_urdf_path(), JACO2_TOOL, name="jaco2", announce=False)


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


def erd_path(sub: str) -> Path:
    """Path of the file ``sub`` in example-robot-data's robots folder (ships in its wheel)."""
    from example_robot_data.robots_loader import getModelPath

    return Path(getModelPath(sub)) / sub


def ur_urdf_path(name: str) -> Path:
    """Path of example-robot-data's URDF of ``name`` in :data:`UR_URDFS` or ``"z1"``."""
    return erd_path(Z1_URDF if name == "z1" else UR_URDFS[name])


def _load_ur(name: str) -> Arm:
    return build_from_urdf(ur_urdf_path(name), UR_TOOL, name=name, announce=False)


def _load_z1() -> Arm:
    """The Z1 arm: its gripper joint (which does not carry the tool frame) is locked at 0 rad
    as every joint off an arm's path is (:mod:`singav.arms.locking`), then the UR family
    serves the six arm joints; the tool frame ``tool`` is a copy of the body frame
    ``gripperStator`` (the URDF also names a fixed joint so).
    """
    serial = serial_chain(ur_urdf_path("z1"), Z1_TOOL)
    model = serial.model
    f = model.frames[serial.tool_frame_id]
    model.addFrame(pin.Frame(Z1_FRAME, f.parentJoint, f.placement, pin.OP_FRAME))
    return Arm("z1", model, Z1_FRAME, serial.path,
               family=detect_family(model, serial.joint_ids), joint_ids=serial.joint_ids,
               locked=serial.locked)


#: Redundant and other arms no family separates (baseline-only), by name: (file, tool frame,
#: source). Files of example-robot-data ship in its wheel; ``iiwa14`` is singav's own URDF
#: (``urdf/iiwa14.urdf``, written from KUKA's published dimensions; cylinders stand in for
#: the meshes). Grippers are locked as in every URDF (:mod:`singav.arms.locking`).
BASELINE_ARMS: dict[str, tuple[str, str, str]] = {
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand_tcp",
              "Franka Emika Panda, example-robot-data (fingers locked)"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "link_eef",
              "UFactory xArm7, example-robot-data"),
    "iiwa14": ("iiwa14.urdf", "tool0",
               "KUKA LBR iiwa 14 R820, singav's URDF from KUKA's published dimensions"),
    "bravo7": ("bravo7_description/urdf/bravo7_gripper.urdf", "grasping_poing",
               "Reach Robotics Bravo 7 (6 arm joints; gripper jaws locked), example-robot-data"),
}


def baseline_arm_path(name: str) -> Path:
    """The URDF of the arm ``name`` of :data:`BASELINE_ARMS`."""
    sub = BASELINE_ARMS[name][0]
    return urdf_dir() / sub if "/" not in sub else erd_path(sub)


def _load_baseline(name: str) -> Arm:
    return build_from_urdf(baseline_arm_path(name), BASELINE_ARMS[name][1], name=name,
                           announce=False)


_LOADERS: dict[str, Callable[[], Arm]] = {n: partial(_load_dh, n) for n in DH_ROBOTS}
_LOADERS["jaco2"] = _load_jaco2
_LOADERS.update({n: partial(_load_ur, n) for n in UR_URDFS})
_LOADERS["z1"] = _load_z1
_LOADERS.update({n: partial(_load_baseline, n) for n in BASELINE_ARMS})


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


class RobotURDF(NamedTuple):
    """Where a named robot's URDF is (:func:`robot_urdf`).

    Attributes:
        path: the URDF file (singav's own ``urdf/`` folder or its installed copy, or the file
            inside the example-robot-data wheel).
        tool_frame: the frame of that file singav uses as the tool frame
            (``singav.from_urdf(path, tool_frame)``).
    """

    path: Path
    tool_frame: str


def _catalogue_urdf(name: str) -> tuple[Path, str]:
    if name in DH_ROBOTS:
        return urdf_dir() / f"{name}.urdf", "tool"
    if name == "jaco2":
        return jaco2_urdf_path(), JACO2_TOOL
    if name in UR_URDFS:
        return ur_urdf_path(name), UR_TOOL
    if name == "z1":
        return ur_urdf_path("z1"), Z1_TOOL
    return baseline_arm_path(name), BASELINE_ARMS[name][1]


def robot_urdf(name: str) -> RobotURDF:
    """The URDF file and tool frame of the named robot ``name`` (see :func:`robots`).

    The files of example-robot-data's arms (``jaco2``, ``ur3``, ``ur5``, ``ur10``, ``z1``,
    ``panda``, ``xarm7``, ``bravo7``) are those inside its installed wheel (no download), the
    others singav's own. ``singav.from_urdf(*robot_urdf(name))`` builds the arm from the file
    alone (the Z1's tool frame is the file's ``gripperStator``, which :func:`load` copies as
    ``tool``).

    Raises:
        ValueError: for a name that is not a known robot's, listing the known ones.
    """
    if not isinstance(name, str) or name not in _LOADERS:
        raise ValueError(f"unknown robot {name!r}; known robots: {', '.join(robots())}")
    path, tool = _catalogue_urdf(name)
    return RobotURDF(path, tool)
