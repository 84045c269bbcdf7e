"""The robots singav ships: DH tables and limits read from ``singav/data/robots.json``."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np
from numpy.typing import NDArray

from singav.arms.puma.kinematics import DH


@dataclass(frozen=True)
class RobotSpec:
    """A shipped DH robot: table (m), limits (rad, rad/s) and where the numbers come from."""

    name: str
    description: str
    source: str
    dh: DH
    q_min: NDArray[np.float64]
    q_max: NDArray[np.float64]
    qd_max: NDArray[np.float64]
    limits_source: str


@cache
def _table() -> dict:
    return json.loads(resources.files("singav.data").joinpath("robots.json").read_text())


#: Robots defined by a DH table and shipped as URDF under ``urdf/``: the entries of
#: ``robots.json`` (the one list of their names).
DH_ROBOTS: tuple[str, ...] = tuple(k for k in _table() if not k.startswith("_"))


def robot_spec(name: str) -> RobotSpec:
    """The :class:`RobotSpec` of a shipped DH robot (``ValueError`` for an unknown name)."""
    tab = _table()
    if name not in DH_ROBOTS:
        raise ValueError(f"unknown DH robot {name!r}; known: {', '.join(DH_ROBOTS)}")
    e = tab[name]
    deg = math.pi / 180.0
    return RobotSpec(
        name=name,
        description=e["description"],
        source=e["source"],
        dh=DH(**e["dh"]),
        q_min=np.array(e["q_min_deg"]) * deg,
        q_max=np.array(e["q_max_deg"]) * deg,
        qd_max=np.array(e["qd_max_deg_s"]) * deg,
        limits_source=e["limits_source"],
    )


