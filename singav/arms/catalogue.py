"""``singav.load`` / ``singav.robots``: the arms singav knows by name."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pinocchio as pin

from singav.arms.arm import Arm
from singav.arms.from_urdf import from_urdf
from singav.arms.puma import PumaDH
from singav.arms.robots import DH_ROBOTS, robot_spec, urdf_dir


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


_LOADERS: dict[str, Callable[[], Arm]] = {n: (lambda n=n: _load_dh(n)) for n in DH_ROBOTS}
_LOADERS["jaco2"] = _load_jaco2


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
