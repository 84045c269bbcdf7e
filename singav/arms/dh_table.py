"""Vendor DH tables as printed: standard or modified convention, offsets, joint directions.

A manufacturer prints its arm as a Denavit-Hartenberg table in one of two conventions, with
the joint zero of its controller and the sense of each joint as the controller counts them.
:class:`DHTable` holds such a table unchanged; :func:`table_fk` is its forward kinematics and
:func:`table_urdf` writes a URDF whose joint vector is the controller's (singav's own writer,
checked against the table by Pinocchio in the tests). Units m and rad; rows i = 1..6.

* ``"standard"`` (classic Denavit-Hartenberg): row i holds (θ_off,i, d_i, a_i, α_i) and
  T_{i-1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i); joint i turns about z_{i-1}.
* ``"modified"`` (Craig): row i holds (α_{i-1}, a_{i-1}, θ_off,i, d_i), stored as
  ``alpha[i-1]``, ``a[i-1]`` of the row, and T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i)
  Tz(d_i); joint i turns about z_i.

In both, θ_i = direction_i · q_i + θ_off,i with q the controller's joint vector and
direction_i = ±1, and the tool frame is T_tool = base · T_01 ⋯ T_56 · tool. Coupled joints
(e.g. a FANUC controller's J2/J3 interaction) are not a DH parameter: q is then the vector of
the table's own joints.

The tables singav ships are in ``singav/data/dh_tables.json`` (:func:`load_table`), each with
its source.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.urdf_text import float_literal, xyz_literal
from singav.spatial import rot_x, rot_z

Array = NDArray[np.float64]

#: The two conventions of :class:`DHTable`.
CONVENTIONS = ("standard", "modified")


def _six(values: ArrayLike, name: str) -> tuple[float, ...]:
    return tuple(float(v) for v in _validate.vector(values, 6, name))


def _transform(value: Any, name: str) -> pin.SE3:
    """A pinocchio.SE3 from an SE3 or a 4x4 homogeneous matrix with a proper rotation."""
    if value is None:
        return pin.SE3.Identity()
    if isinstance(value, pin.SE3):
        return pin.SE3(value)
    M = _validate.matrix(value, (4, 4), name)
    if not np.allclose(M[3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-12):
        raise ValueError(f"{name}: the last row of a homogeneous transform must be (0, 0, 0, 1)")
    R = M[:3, :3]
    if not (np.allclose(R.T @ R, np.eye(3), rtol=0.0, atol=1e-9) and np.linalg.det(R) > 0):
        raise ValueError(f"{name}: the rotation block is not a rotation (orthonormal, det +1)")
    return pin.SE3(R, M[:3, 3].copy())


@dataclass(frozen=True)
class DHTable:
    """A six-joint DH table as a manufacturer prints it (module docstring).

    Args:
        convention: ``"standard"`` or ``"modified"``.
        a: a_i (standard) or a_{i-1} (modified), six values (m).
        alpha: α_i (standard) or α_{i-1} (modified), six values (rad).
        d: d_i, six values (m).
        theta_offset: θ_off,i, six values (rad); default 0.
        direction: the joint senses, six values ±1; default +1.
        base: the table's frame {0} in the arm's root frame (SE3 or 4x4); default identity.
        tool: the tool frame in the table's last frame {6} (SE3 or 4x4); default identity.
        name: the arm's name. source: where the numbers come from.

    Raises:
        ValueError: naming the argument: an unknown convention, not six finite values, a
            direction other than ±1, a base or tool that is not a rigid transform.
    """

    convention: str
    a: Sequence[float]
    alpha: Sequence[float]
    d: Sequence[float]
    theta_offset: Sequence[float] = (0.0,) * 6
    direction: Sequence[float] = (1.0,) * 6
    base: Any = None
    tool: Any = None
    name: str = "dh_arm"
    source: str = ""
    _frames: tuple[pin.SE3, pin.SE3] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.convention not in CONVENTIONS:
            raise ValueError(f"convention must be one of {CONVENTIONS}, got {self.convention!r}")
        for name in ("a", "alpha", "d", "theta_offset", "direction"):
            object.__setattr__(self, name, _six(getattr(self, name), name))
        bad = [i + 1 for i, s in enumerate(self.direction) if s not in (1.0, -1.0)]
        if bad:
            raise ValueError(f"direction must hold +1 or -1 per joint; joint {bad[0]} has "
                             f"{self.direction[bad[0] - 1]!r}")
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty str, got {self.name!r}")
        frames = (_transform(self.base, "base"), _transform(self.tool, "tool"))
        object.__setattr__(self, "_frames", frames)

    @property
    def base_frame(self) -> pin.SE3:
        """The table's frame {0} in the arm's root frame."""
        return pin.SE3(self._frames[0])

    @property
    def tool_frame(self) -> pin.SE3:
        """The tool frame in the table's frame {6}."""
        return pin.SE3(self._frames[1])

    def theta(self, q: ArrayLike) -> Array:
        """The table's joint angles θ = direction ⊙ q + θ_off (rad)."""
        q = _validate.angles(q, "q")
        return np.asarray(self.direction) * q + np.asarray(self.theta_offset)

    def fixed_parts(self) -> list[pin.SE3]:
        """The constant factors F_1 … F_7 with T_tool(q) = F_1 Rz(s_1 q_1) F_2 ⋯ Rz(s_6 q_6) F_7
        (s_i the directions): the origins of the URDF joints of :func:`table_urdf`.
        """
        off = self.theta_offset
        links = []
        for i in range(6):
            if self.convention == "standard":
                links.append(pin.SE3(rot_z(off[i]), np.zeros(3))
                             * pin.SE3(np.eye(3), np.array([0.0, 0.0, self.d[i]]))
                             * pin.SE3(rot_x(self.alpha[i]), np.array([self.a[i], 0.0, 0.0])))
            else:
                links.append(pin.SE3(rot_x(self.alpha[i]), np.zeros(3))
                             * pin.SE3(np.eye(3), np.array([self.a[i], 0.0, 0.0]))
                             * pin.SE3(rot_z(off[i]), np.array([0.0, 0.0, self.d[i]])))
        base, tool = self._frames
        if self.convention == "standard":  # joint i turns before link i's fixed part
            return [base] + links[:5] + [links[5] * tool]
        return [base * links[0]] + links[1:] + [tool]


def table_fk(table: DHTable, q: ArrayLike) -> pin.SE3:
    """Tool frame of the table at the controller's joint vector q (rad), in the root frame."""
    q = _validate.angles(q, "q")
    F = table.fixed_parts()
    T = pin.SE3(F[0])
    for i in range(6):
        T = T * pin.SE3(rot_z(table.direction[i] * q[i]), np.zeros(3)) * F[i + 1]
    return T


def _origin(M: pin.SE3) -> str:
    rpy = pin.rpy.matrixToRpy(M.rotation)
    return f'<origin xyz="{xyz_literal(list(M.translation))}" rpy="{xyz_literal(list(rpy))}"/>'


def table_urdf(table: DHTable, q_min: ArrayLike | None = None, q_max: ArrayLike | None = None,
               qd_max: ArrayLike | None = None, tool_name: str = "tool") -> str:
    """URDF text of the table's arm: root link ``base_link``, links ``link1`` … ``link6``,
    a fixed joint to the tool link ``tool_name``.

    Joint i's origin is the fixed part F_i of :meth:`DHTable.fixed_parts` and its axis
    direction_i · z, so the URDF's joint vector is the controller's q. Limits in rad and rad/s
    (default ±π and no velocity limit; ``inf`` or 0: none, written 0).
    """
    lo = np.full(6, -math.pi) if q_min is None else _validate.vector(q_min, 6, "q_min")
    hi = np.full(6, math.pi) if q_max is None else _validate.vector(q_max, 6, "q_max")
    vel = np.zeros(6) if qd_max is None else np.asarray(qd_max, dtype=float)
    if vel.shape != (6,) or np.any(np.isnan(vel)) or np.any(vel < 0):
        raise ValueError(f"qd_max must hold six values ≥ 0 (rad/s; inf: none), got {qd_max!r}")
    if any(ch in table.name + tool_name for ch in '<>&"\''):
        raise ValueError("name and tool_name must not contain <>&\"'")
    F = table.fixed_parts()
    lines = ['<?xml version="1.0"?>',
             f"<!-- Written by singav from the {table.convention} DH table of {table.name}. -->",
             f'<robot name="{table.name}">', '  <link name="base_link"/>']
    lines += [f'  <link name="link{i + 1}"/>' for i in range(6)] + [f'  <link name="{tool_name}"/>']
    for i in range(6):
        parent = "base_link" if i == 0 else f"link{i}"
        v = vel[i] if math.isfinite(vel[i]) else 0.0
        lines += [f'  <joint name="joint{i + 1}" type="revolute">',
                  f'    <parent link="{parent}"/><child link="link{i + 1}"/>',
                  f"    {_origin(F[i])}",
                  f'    <axis xyz="0 0 {float_literal(table.direction[i])}"/>',
                  f'    <limit lower="{float_literal(lo[i])}" upper="{float_literal(hi[i])}" '
                  f'velocity="{float_literal(v)}" effort="100.0"/>',
                  "  </joint>"]
    lines += ['  <joint name="tool_joint" type="fixed">',
              f'    <parent link="link6"/><child link="{tool_name}"/>',
              f"    {_origin(F[6])}", "  </joint>", "</robot>", ""]
    return "\n".join(lines)


@cache
def _tables() -> dict[str, Any]:
    return json.loads(resources.files("singav.data").joinpath("dh_tables.json").read_text())


def table_names() -> list[str]:
    """Names of the DH tables shipped in ``singav/data/dh_tables.json``."""
    return [k for k in _tables() if not k.startswith("_")]


def load_table(name: str) -> DHTable:
    """A shipped vendor table (:func:`table_names`), angles converted from degrees.

    Raises:
        ValueError: for an unknown name, listing the known ones.
    """
    tabs = _tables()
    if name not in table_names():
        raise ValueError(f"unknown DH table {name!r}; known: {', '.join(table_names())}")
    e = tabs[name]
    deg = math.pi / 180.0

    def frame(spec: dict[str, Any] | None) -> pin.SE3:
        if spec is None:
            return pin.SE3.Identity()
        R = pin.rpy.rpyToMatrix(*(deg * v for v in spec.get("rpy_deg", (0.0, 0.0, 0.0))))
        return pin.SE3(R, np.array(spec.get("xyz", (0.0, 0.0, 0.0)), dtype=float))

    return DHTable(e["convention"], e["a"], [deg * v for v in e["alpha_deg"]], e["d"],
                   [deg * v for v in e.get("theta_offset_deg", [0.0] * 6)],
                   e.get("direction", [1] * 6), frame(e.get("base")), frame(e.get("tool")),
                   name=name, source=e["source"])
