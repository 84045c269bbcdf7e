"""Helpers shared by the tests (plain functions and constants; fixtures live in conftest.py).

Sections: arms and singular configurations; the baselines' synthetic Jacobians; URDFs written
by the tests (a six-joint arm, puma560 re-expressed in rotated link frames); UR models with their
checked geometry; figures and the browser (Chromium through Playwright).
"""

from __future__ import annotations

import io
import math
import os
import shutil
import signal
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import example_robot_data as erd
import numpy as np
import pinocchio as pin
import pytest
from example_robot_data.robots_loader import getModelPath
from PIL import Image

import singav
from singav.arms.dh_table import DHTable, load_table, table_urdf
from singav.arms.files import urdf_dir
from singav.arms.geometry import axes_and_points
from singav.arms.ur import check_ur_model, ur_factors


# ------------------------------------------------------------------- singular configurations
def singular_configuration(arm: singav.Arm, which: str, rng: np.random.Generator) -> np.ndarray:
    """A random configuration made exactly singular in the named factors ('k1', 'k2', 'k3')."""
    zeros = {k: 0.0 for k in ("k1", "k2", "k3") if k in which}
    return configuration_with_factors(arm, rng, **zeros)


def configuration_with_factors(arm: singav.Arm, rng: np.random.Generator, k1=None, k2=None,
                               k3=None) -> np.ndarray:
    """A random configuration whose named singular factors take exactly the given values
    (:meth:`singav.Arm.configuration_with_factors`, closed form on a DH arm, on random draws
    until reachable)."""
    for _ in range(1000):
        q = arm.configuration_with_factors(arm.random_configurations(1, rng)[0],
                                           k1=k1, k2=k2, k3=k3)
        if q is not None:
            return q
    raise RuntimeError("could not place the factors")


# ----------------------------------------------------------------------------- baselines
#: The exactly singular cases of singular_configuration exercised by every baseline.
SINGULAR_CASES = ("k1", "k2", "k3", "k1k3")


#: Inputs that every solver must refuse with ValueError.
BAD_VECTORS = (np.zeros(5), np.zeros(7), np.zeros((6, 1)), np.array([0, 0, np.nan, 0, 0, 0]),
               np.array([0, np.inf, 0, 0, 0, 0]), "abcdef")


def orthogonal(rng: np.random.Generator) -> np.ndarray:
    """A random 6x6 orthogonal matrix (QR of a Gaussian matrix, signs fixed)."""
    Q, R = np.linalg.qr(rng.normal(size=(6, 6)))
    return Q * np.sign(np.diag(R))


def synthetic(sigma, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(J, U, V)`` with ``J = U diag(sigma) Vᵀ`` for random orthogonal U, V."""
    U, V = orthogonal(rng), orthogonal(rng)
    return U @ np.diag(np.asarray(sigma, dtype=float)) @ V.T, U, V


def regular_configurations(arm: singav.Arm, n: int, seed: int = 0, smin: float = 0.08,
                           kappa_max: float = np.inf) -> np.ndarray:
    """``n`` random configurations with σ_6 ≥ ``smin`` and σ_1/σ_6 ≤ ``kappa_max``."""
    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    while len(out) < n:
        for q in arm.random_configurations(64, rng):
            s = np.linalg.svd(arm.pin_jacobian(q), compute_uv=False)
            if s[-1] >= smin and s[0] / s[-1] <= kappa_max:
                out.append(q)
                if len(out) == n:
                    break
    return np.array(out)


def twist_within_limits(arm: singav.Arm, q: np.ndarray, rng: np.random.Generator,
                        fraction: float = 0.5) -> np.ndarray:
    """A random twist whose exact joint rates are ``fraction`` of the velocity limits."""
    J = arm.pin_jacobian(q)
    t = rng.normal(size=6)
    return t * fraction / np.max(np.abs(np.linalg.solve(J, t)) / arm.qd_max)


def assert_equals_solve(solver, configs: np.ndarray, seed: int = 0) -> None:
    """``solver`` equals J⁻¹ẋ (Pinocchio's J) to 1e-8 relative at ``configs``, random twists."""
    rng = np.random.default_rng(seed)
    for q in configs:
        twist = rng.normal(size=6)
        ref = np.linalg.solve(solver.arm.pin_jacobian(q), twist)
        np.testing.assert_allclose(solver.joint_velocity(q, twist), ref, rtol=1e-8,
                                   atol=1e-8 * np.max(np.abs(ref)))


# ----------------------------------------------------------------------------- URDFs
# (name, parent link, child link, origin xyz, origin rpy) of a six-joint PUMA-like arm (m, rad)
ARM = [
    ("j1", "base", "l1", "0 0 0", "0 0 0"),
    ("j2", "l1", "l2", "0 0 0", "-1.5707963267948966 0 0"),
    ("j3", "l2", "l3", "0.4 0 0", "0 0 0"),
    ("j4", "l3", "l4", "0.02 0.43 0", "-1.5707963267948966 0 0"),
    ("j5", "l4", "l5", "0 0 0", "1.5707963267948966 0 0"),
    ("j6", "l5", "l6", "0 0 0", "-1.5707963267948966 0 0"),
]


def write_urdf(tmp_path: Path, types: dict[str, str] | None = None,
               parents: dict[str, str] | None = None, extra: str = "",
               mimic: dict[str, str] | None = None, joints=ARM) -> Path:
    """An arm URDF: ``types`` retypes joints, ``parents`` re-parents them, ``mimic`` adds
    ``<mimic joint=...>`` tags, ``extra`` is appended inside <robot>; a tool link hangs from
    l6 through a fixed joint."""
    types, parents, mimic = types or {}, parents or {}, mimic or {}
    links = {"base", "tool"} | {j[2] for j in joints}
    out = ['<?xml version="1.0"?>', '<robot name="arm">']
    out += [f'  <link name="{n}"/>' for n in sorted(links)]
    for name, parent, child, xyz, rpy in joints:
        kind = types.get(name, "revolute")
        body = f'<origin xyz="{xyz}" rpy="{rpy}"/>'
        if kind not in ("fixed", "floating"):
            body += '<axis xyz="0 0 1"/>'
        if kind in ("revolute", "prismatic"):
            body += '<limit lower="-3" upper="3" velocity="2" effort="10"/>'
        if name in mimic:
            body += f'<mimic joint="{mimic[name]}" multiplier="1" offset="0"/>'
        out.append(f'  <joint name="{name}" type="{kind}"><parent link="'
                   f'{parents.get(name, parent)}"/><child link="{child}"/>{body}</joint>')
    out.append('  <joint name="tool_joint" type="fixed"><parent link="l6"/><child link="tool"/>'
               '<origin xyz="0 0 0.1" rpy="0 0 0"/></joint>')
    out.append(extra)
    out.append("</robot>")
    path = tmp_path / "arm.urdf"
    path.write_text("\n".join(out) + "\n")
    return path

def _f(x: float) -> str:
    return repr(float(x))


def _origin(M: pin.SE3) -> str:
    xyz = " ".join(_f(v) for v in M.translation)
    rpy = " ".join(_f(v) for v in pin.rpy.matrixToRpy(M.rotation))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _puma_placements() -> tuple[list[pin.SE3], pin.SE3]:
    """Joint origins of urdf/puma560.urdf (joint1..joint6) and of its tool joint."""
    root = ET.parse(urdf_dir() / "puma560.urdf").getroot()
    out = {}
    for e in root.findall("joint"):
        o = e.find("origin")
        xyz = np.array([float(v) for v in o.get("xyz").split()])
        rpy = np.array([float(v) for v in o.get("rpy").split()])
        out[e.get("name")] = pin.SE3(pin.rpy.rpyToMatrix(rpy), xyz)
    return [out[f"joint{i}"] for i in range(1, 7)], out["tool_joint"]


def _rot_to(axis: str) -> np.ndarray:
    """A link-frame rotation Q after which the joint axis (old local z) reads ``axis``."""
    return {"x": pin.rpy.rpyToMatrix(0.0, -math.pi / 2, 0.0),  # Q^T e_z = e_x
            "y": pin.rpy.rpyToMatrix(math.pi / 2, 0.0, 0.0),  # Q^T e_z = e_y
            "z": np.eye(3)}[axis]


def rotated_puma(Q: list[np.ndarray], signs: list[int], base: pin.SE3, tool: pin.SE3,
                 types: list[str]) -> str:
    """puma560.urdf with link i's frame re-expressed as L_i Q_i (Q_i a rotation).

    Joint i's origin becomes Q_{i-1}^T O_i Q_i, its axis signs[i] Q_i^T e_z (a negative axis
    reverses the angle), the base hangs from a root link ``world`` at ``base`` and the tool at
    ``tool`` from the (re-expressed) link 6.
    """
    O, _ = _puma_placements()
    lines = ['<?xml version="1.0"?>', '<robot name="puma_rotated">', '  <link name="world"/>']
    lines += [f'  <link name="{n}"/>' for n in
              ["base_link"] + [f"link{i}" for i in range(1, 7)] + ["tool"]]
    lines.append('  <joint name="base_joint" type="fixed"><parent link="world"/>'
                 f'<child link="base_link"/>{_origin(base)}</joint>')
    prev = np.eye(3)
    for i in range(6):
        Qi = pin.SE3(Q[i], np.zeros(3))
        M = pin.SE3(prev, np.zeros(3)).inverse() * O[i] * Qi
        axis = signs[i] * Q[i].T[:, 2]
        parent = "base_link" if i == 0 else f"link{i}"
        limit = ('<limit lower="-3.14" upper="3.14" velocity="2.0" effort="10.0"/>'
                 if types[i] == "revolute" else '<limit velocity="2.0" effort="10.0"/>')
        lines.append(
            f'  <joint name="j{i + 1}" type="{types[i]}"><parent link="{parent}"/>'
            f'<child link="link{i + 1}"/>{_origin(M)}'
            f'<axis xyz="{" ".join(_f(a) for a in axis)}"/>{limit}</joint>')
        prev = Q[i]
    M = pin.SE3(prev, np.zeros(3)).inverse() * tool
    lines.append('  <joint name="tool_joint" type="fixed"><parent link="link6"/>'
                 f'<child link="tool"/>{_origin(M)}</joint>')
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    return pin.exp3(rng.normal(size=3))


def rotated_puma_cases() -> dict[str, str]:
    rng = np.random.default_rng(7)
    shift = pin.SE3(pin.rpy.rpyToMatrix(0.4, -0.3, 1.1), np.array([0.5, -0.2, 0.8]))
    along = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.12]))  # tool on axis 6 (old link-6 z)
    across = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.5), np.array([0.03, -0.02, 0.1]))
    rev = ["revolute"] * 6
    return {
        "axes_x": rotated_puma([_rot_to("x")] * 6, [1] * 6, shift, along, rev),
        "mixed": rotated_puma(
            [_rot_to(a) @ pin.rpy.rpyToMatrix(0.0, 0.0, 0.3 * (i + 1)) if a == "z" else _rot_to(a)
             for i, a in enumerate("zyxxyz")],
            [-1, 1, -1, 1, -1, -1], shift, across,
            ["revolute", "revolute", "revolute", "continuous", "revolute", "continuous"]),
        "oblique": rotated_puma([_random_rotation(rng) for _ in range(6)],
                                [1, -1, 1, 1, -1, 1], shift, across, rev),
    }


# ----------------------------------------------------------------------------- UR models
UR_TOOL = {"ur3": "tool0", "ur5": "tool0", "ur10": "tool0", "z1": "gripperStator"}


#: published UR DH tables (m): d1, a2, a3, d4, d5, d6 (docs/ur.md)
UR_DH = {"ur3": (0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
      "ur5": (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
      "ur10": (0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922)}


def ur_model(name: str) -> pin.Model:
    if name == "ur3":  # the real UR3, not load("ur3")
        base = getModelPath("ur_description/urdf/ur3_robot.urdf")
        return pin.buildModelFromUrdf(base + "/ur_description/urdf/ur3_robot.urdf")
    return erd.load(name).model


class Rig:
    """A model with its checked UR geometry and fast evaluation of Z, P, p_w, p_e, J."""

    def __init__(self, name: str, model: pin.Model | None = None) -> None:
        self.name = name
        self.model = ur_model(name) if model is None else model
        self.data = self.model.createData()
        self.ur = check_ur_model(self.model, UR_TOOL[name])
        self.ids = self.ur.joint_ids
        self.cols = [self.model.joints[j].idx_v for j in self.ids]
        self.q0 = pin.neutral(self.model)

    def full(self, q: np.ndarray) -> np.ndarray:
        qp = self.q0.copy()
        qp[self.cols] = q
        return qp

    def at(self, q: np.ndarray):
        """Z, P, p_w, p_e (base frame, m) and the 6x6 tool Jacobian at the arm angles q."""
        qp = self.full(q)
        Z, P = axes_and_points(self.model, self.data, qp, self.ids)
        pw = self.data.oMi[self.ids[4]].act(self.ur.wrist_local)
        J = pin.computeFrameJacobian(self.model, self.data, qp, self.ur.frame_id,
                                     pin.LOCAL_WORLD_ALIGNED)[:, self.cols]
        pe = self.data.oMf[self.ur.frame_id].translation.copy()
        return np.ascontiguousarray(Z), np.ascontiguousarray(P), pw, pe, J

    def at_fast(self, q: np.ndarray):
        """:meth:`at` from one ``computeFrameJacobian`` call (its placements oMi give Z, P)."""
        if not hasattr(self, "_local"):
            Z, _ = axes_and_points(self.model, self.data, self.q0, self.ids)
            R = [self.data.oMi[j].rotation for j in self.ids]
            self._local = [Rj.T @ z for Rj, z in zip(R, Z, strict=True)]
        J = pin.computeFrameJacobian(self.model, self.data, self.full(q), self.ur.frame_id,
                                     pin.LOCAL_WORLD_ALIGNED)[:, self.cols]
        oM = [self.data.oMi[j] for j in self.ids]
        Z = np.array([M.rotation @ z for M, z in zip(oM, self._local, strict=True)])
        P = np.array([M.translation for M in oM])
        pw = oM[4].act(self.ur.wrist_local)
        return Z, P, pw, self.data.oMf[self.ur.frame_id].translation.copy(), J


@cache
def rig(name: str) -> Rig:
    return Rig(name)


_JOINT_OF = (1, 2, 4)  # k1 set through q2, k2 through q3, k3 through q5 (0-based indices)


def place(r: Rig, q: np.ndarray, i: int, target: float) -> np.ndarray | None:
    """q with joint _JOINT_OF[i] moved so that k_i = target, or None if out of reach.

    k1 is affine in (cos q2, sin q2), k2 in (cos q3, sin q3), k3 in (cos q5, sin q5) (a rotation
    about one axis moves p_w, u3 or z6 on a circle); three evaluations give the sinusoid, two
    Newton steps on the model polish the root. k2, k3 do not depend on q2: set k3, k2, then k1.
    """
    j = _JOINT_OF[i]

    def f(x):
        qq = q.copy()
        qq[j] = x
        return ur_factors(*r.at(qq)[:3])[i]

    f0, f1, f2 = f(0.0), f(0.5 * np.pi), f(np.pi)
    C, A = 0.5 * (f0 + f2), 0.5 * (f0 - f2)
    B = f1 - C
    R, phi = math.hypot(A, B), math.atan2(B, A)
    c = (target - C) / R
    if abs(c) > 1.0:
        return None
    x = phi + (1 if q[j] > 0 else -1) * math.acos(c)
    for _ in range(2):
        d = -A * math.sin(x) + B * math.cos(x)
        if d != 0.0:
            x -= (f(x) - target) / d
    out = q.copy()
    out[j] = x
    return out


def configurations_with_factors(r: Rig, rng, which: tuple[int, ...], eps: np.ndarray, n: int):
    """n configurations with k_i (i in which) drawn from {0, ±1e-13, ±ε/2, ±ε, ±1.2 ε}."""
    fr = np.array([0.0, 1e-13, -1e-13, 0.5, -0.5, 1.0, -1.0, 1.2, -1.2])
    found = []
    while len(found) < n:
        q = rng.uniform(-np.pi, np.pi, 6)
        targets = {}
        for i in sorted(which, reverse=True):
            t = rng.choice(fr)
            t = t if abs(t) < 1e-12 else t * eps[i]
            targets[i] = t
            q = place(r, q, i, t)
            if q is None:
                break
        if q is not None:
            found.append((q, targets))
    return found


SUBSETS = [(0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2)]


# ----------------------------------------------------------------------------- real arms
# URDFs written the way vendors and ROS packages write them (the numbers: the published tables
# of singav/data/dh_tables.json and the ROS-Industrial / vendor description packages they cite;
# TM5-900: TechmanRobotInc/tmr_ros2 tm_description/urdf/tm5-900-nominal.urdf; Doosan M1013:
# DoosanRobotics/doosan-robot2 dsr_description2/xacro/macro.m1013.white.xacro; Yaskawa GP8:
# ros-industrial/motoman motoman_gp8_support/urdf/gp8_macro.xacro).
def vendor_urdf(name: str, joints: list[tuple[str, str, str]], tools: list[tuple[str, str]],
                types: dict[int, str] | None = None, extra: str = "") -> str:
    """URDF text: joints k = 1.. as (origin xyz, origin rpy, axis) strings, a chain base_link →
    link_1 → … → link_n, then fixed frames ``tools`` (name, "xyz|rpy") each below the previous
    (the first below link_n); ``types`` retypes joint k (1-based)."""
    types = types or {}
    n = len(joints)
    out = ['<?xml version="1.0"?>', f'<robot name="{name}">', '  <link name="base_link"/>']
    out += [f'  <link name="link_{k + 1}"/>' for k in range(n)]
    out += [f'  <link name="{t}"/>' for t, _ in tools]
    for k, (xyz, rpy, axis) in enumerate(joints):
        kind = types.get(k + 1, "revolute")
        parent = "base_link" if k == 0 else f"link_{k}"
        lim = ('<limit lower="-3.1" upper="3.1" velocity="3.0" effort="100"/>'
               if kind in ("revolute", "prismatic") else '<limit velocity="3.0" effort="100"/>')
        out.append(f'  <joint name="joint_{k + 1}" type="{kind}"><parent link="{parent}"/>'
                   f'<child link="link_{k + 1}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
                   f'<axis xyz="{axis}"/>{lim}</joint>')
    parent = f"link_{n}"
    for t, origin in tools:
        xyz, rpy = origin.split("|")
        out.append(f'  <joint name="{parent}-{t}" type="fixed"><parent link="{parent}"/>'
                   f'<child link="{t}"/><origin xyz="{xyz}" rpy="{rpy}"/></joint>')
        parent = t
    out += [extra, "</robot>", ""]
    return "\n".join(out)


_D90 = repr(math.pi / 2)
#: ROS-Industrial style (every link frame aligned with base_link at q = 0, axes along ±x/±y/±z).
ROS_I = {
    "kuka_kr6_r900": ([("0 0 0.400", "0 0 0", "0 0 -1"), ("0.025 0 0", "0 0 0", "0 1 0"),
                       ("0.455 0 0", "0 0 0", "0 1 0"), ("0 0 0.035", "0 0 0", "-1 0 0"),
                       ("0.420 0 0", "0 0 0", "0 1 0"), ("0.080 0 0", "0 0 0", "-1 0 0")],
                      [("tool0", f"0 0 0|0 {_D90} 0")]),
    "abb_irb120": ([("0 0 0", "0 0 0", "0 0 1"), ("0 0 0.29", "0 0 0", "0 1 0"),
                    ("0 0 0.27", "0 0 0", "0 1 0"), ("0 0 0.07", "0 0 0", "1 0 0"),
                    ("0.302 0 0", "0 0 0", "0 1 0"), ("0.072 0 0", "0 0 0", "1 0 0")],
                   [("flange", "0 0 0|0 0 0"), ("tool0", f"0 0 0|0 {_D90} 0")]),
    "fanuc_lrmate200id": ([("0 0 0.330", "0 0 0", "0 0 1"), ("0.050 0 0", "0 0 0", "0 1 0"),
                           ("0 0 0.330", "0 0 0", "0 -1 0"), ("0 0 0.035", "0 0 0", "-1 0 0"),
                           ("0.335 0 0", "0 0 0", "0 -1 0"), ("0.080 0 0", "0 0 0", "-1 0 0")],
                          [("tool0", f"0 0 0|{math.pi!r} {-math.pi / 2!r} 0")]),
    "staubli_tx2_60": ([("0 0 0.375", "0 0 0", "0 0 1"), ("0 0 0", "0 0 0", "0 1 0"),
                        ("0 0.02 0.29", "0 0 0", "0 1 0"), ("0 0 0", "0 0 0", "0 0 1"),
                        ("0 0 0.31", "0 0 0", "0 1 0"), ("0 0 0.07", "0 0 0", "0 0 1")],
                       [("flange", f"0 0 0|0 {-math.pi / 2!r} 0"),
                        ("tool0", f"0 0 0|0 {_D90} 0")]),
    "yaskawa_gp8": ([("0 0 0.330", "0 0 0", "0 0 1"), ("0.040 0 0", "0 0 0", "0 1 0"),
                     ("0 0 0.345", "0 0 0", "0 -1 0"), ("0.340 0 0.040", "0 0 0", "-1 0 0"),
                     ("0 0 0", "0 0 0", "0 -1 0"), ("0 0 0", "0 0 0", "-1 0 0")],
                    [("flange", "0.080 0 0|0 0 0"),
                     ("tool0", f"0 0 0|{math.pi!r} {-math.pi / 2!r} 0")]),
}
#: Vendor files that write π/2 rounded (as printed in the source files cited above).
ROUNDED = {
    "tm5_900": ([("0 0 0.1451", "0 0 0", "0 0 1"), ("0 0 0", "-1.570796 -1.570796 0", "0 0 1"),
                 ("0.429 0 0", "0 0 0", "0 0 1"), ("0.4115 0 -0.1222", "0 0 1.570796", "0 0 1"),
                 ("0 -0.106 0", "1.570796 0 0", "0 0 1"), ("0 -0.1144 0", "1.570796 0 0",
                                                           "0 0 1")],
                [("flange", "0 0 0|0 0 0")]),
    "doosan_m1013": ([("0 0 0.1525", "0 0 0", "0 0 1"), ("0 0.0345 0", "0 -1.571 -1.571", "0 0 1"),
                      ("0.62 0 0", "0 0 1.571", "0 0 1"), ("0 -0.559 0", "1.571 0 0", "0 0 1"),
                      ("0 0 0", "-1.571 0 0", "0 0 1"), ("0 -0.121 0", "1.571 0 0", "0 0 1")],
                     [("tool0", "0 0 0|0 0 0")]),
}


def round_rpy(text: str, digits: int) -> str:
    """The URDF text with every origin's rpy value rounded to ``digits`` decimals (as vendor
    files print π/2: 1.5708, 1.571)."""
    import re

    def fix(m: re.Match) -> str:
        vals = " ".join(f"{round(float(v), digits):.{digits}f}".rstrip("0").rstrip(".") or "0"
                        for v in m.group(1).split())
        return f'rpy="{vals}"'

    return re.sub(r'rpy="([^"]*)"', fix, text)


def calibrated_table(name: str, seed: int, delta: float = 2e-3) -> DHTable:
    """A shipped vendor table with every DH parameter moved by up to ``delta`` (rad and m),
    uniformly at random: a factory calibration."""
    t = load_table(name)
    rng = np.random.default_rng(seed)

    def moved(v):
        return np.asarray(v) + rng.uniform(-delta, delta, 6)

    return DHTable(t.convention, moved(t.a), moved(t.alpha), moved(t.d), moved(t.theta_offset),
                   t.direction, t.base_frame, t.tool_frame, name=f"{name}_calibrated")


def ur_ros2_urdf(table: DHTable) -> str:
    """A UR arm the way the ROS 2 UR description writes it from a (calibrated) standard DH
    table: base_link turned by π to base_link_inertia, joint i's origin Tx(a_{i-1})
    Rx(α_{i-1}) Tz(d_i) Rz(θ_off,i) as 'x y z roll pitch yaw' printed to ten digits, flange and
    tool0 as ur_macro.xacro turns them."""
    def origin(M: pin.SE3) -> tuple[str, str]:
        rpy = pin.rpy.matrixToRpy(M.rotation)
        return (" ".join(f"{v:.10g}" for v in M.translation),
                " ".join(f"{v:.10g}" for v in rpy))

    joints = []
    prev = pin.SE3.Identity()
    for i in range(6):
        M = (prev * pin.SE3(np.eye(3), np.array([0.0, 0.0, table.d[i]]))
             * pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, table.theta_offset[i]), np.zeros(3)))
        joints.append((*origin(M), "0 0 1"))
        prev = (pin.SE3(np.eye(3), np.array([table.a[i], 0.0, 0.0]))
                * pin.SE3(pin.rpy.rpyToMatrix(table.alpha[i], 0.0, 0.0), np.zeros(3)))
    xyz, rpy = origin(prev * table.tool_frame)
    text = vendor_urdf(table.name, joints, [
        ("wrist_3_end", f"{xyz}|{rpy}"), ("flange", f"0 0 0|0 {-math.pi / 2!r} {-math.pi / 2!r}"),
        ("tool0", f"0 0 0|{math.pi / 2!r} 0 {math.pi / 2!r}")])
    # base_link → base_link_inertia (Rz(π)) → the arm
    return text.replace('<joint name="joint_1" type="revolute"><parent link="base_link"/>',
                        '<link name="base_link_inertia"/><joint name="base_link-inertia" '
                        'type="fixed"><parent link="base_link"/>'
                        '<child link="base_link_inertia"/>'
                        f'<origin xyz="0 0 0" rpy="0 0 {math.pi!r}"/></joint>\n'
                        '  <joint name="joint_1" type="revolute">'
                        '<parent link="base_link_inertia"/>')


def _ceiling(text: str) -> str:
    """The arm hung from a ceiling: a root link ``world`` 2.5 m above, turned by π about x."""
    return text.replace('<link name="base_link"/>', '<link name="world"/><link name="base_link"/>'
                        '<joint name="ceiling" type="fixed"><parent link="world"/><child '
                        f'link="base_link"/><origin xyz="0.3 -0.2 2.5" rpy="{math.pi!r} 0 0.4"/>'
                        '</joint>', 1)


def _seven(name: str) -> str:
    joints, tools = ROS_I[name]
    return vendor_urdf(name + "_7dof", joints + [("0.05 0 0", "0 0 0", "1 0 0")], tools)


def _case(text: str, tool: str, kind: str, match: str = "") -> tuple[str, str, str, str]:
    return text, tool, kind, match


def real_arm_cases() -> dict[str, tuple[str, str, str, str]]:
    """The test set of URDFs: name → (text, tool frame, "exact" | "true" | "refused", the
    refusal's message pattern)."""
    c = {}
    for name, (joints, tools) in ROS_I.items():
        c[f"{name}_ros_i"] = _case(vendor_urdf(name, joints, tools), "tool0", "exact")
    c["ur5e_dh"] = _case(table_urdf(load_table("ur5e"), qd_max=[3.0] * 6), "tool", "exact")
    c["ur5e_ros2_default"] = _case(ur_ros2_urdf(load_table("ur5e")), "tool0", "exact")
    c["ur5e_ros2_calibrated"] = _case(ur_ros2_urdf(calibrated_table("ur5e", 1)), "tool0",
                                      "true")
    c["kuka_kr6_calibrated"] = _case(table_urdf(calibrated_table("kuka_kr6_r900", 2),
                                                qd_max=[3.0] * 6), "tool", "true")
    c["fanuc_lrmate_calibrated"] = _case(table_urdf(calibrated_table("fanuc_lrmate200id", 3),
                                                    qd_max=[3.0] * 6), "tool", "true")
    stb = table_urdf(load_table("staubli_tx2_60"), qd_max=[3.0] * 6)
    for digits, label in ((4, "1.5708"), (3, "1.571"), (6, "1.570796")):
        c[f"staubli_tx2_60_rounded_{label}"] = _case(round_rpy(stb, digits), "tool", "true")
    for name, (joints, tools) in ROUNDED.items():  # the TM5's rounding keeps the UR pattern
        c[name] = _case(vendor_urdf(name, joints, tools), tools[-1][0],
                        "exact" if name == "tm5_900" else "true")
    erd = singav.arms.catalogue.ur_urdf_path("ur5").read_text()
    c["ur5_ros_i_rounded_1.5708"] = _case(erd.replace("1.570796325", "1.5708"), "tool0",
                                          "exact")
    c["abb_irb120_ceiling"] = _case(_ceiling(vendor_urdf("abb_irb120", *ROS_I["abb_irb120"])),
                                    "tool0", "exact")
    j, _ = ROS_I["fanuc_lrmate200id"]
    c["fanuc_off_axis_tcp"] = _case(vendor_urdf("fanuc_tcp", j, [("tcp", "0.12 0.03 -0.02|0.3 "
                                                                  "-0.2 0.5")]), "tcp", "exact")
    j, t = ROS_I["kuka_kr6_r900"]
    c["kuka_continuous_wrist"] = _case(vendor_urdf("kuka_cont", j, t, types={4: "continuous",
                                                                           6: "continuous"}),
                                       "tool0", "exact")
    c["kuka_7_joints"] = _case(_seven("kuka_kr6_r900"), "tool0", "refused",
                               r"puma: serves 6-joint arms, this one has 7; .*srs: not an SRS"
                               r" arm: ")
    c["gantry_prismatic"] = _case(vendor_urdf("gantry", [("0 0 0.5", "0 0 0", "1 0 0")]
                                              + ROS_I["abb_irb120"][0][:5], [("tool0",
                                                                              "0 0 0|0 0 0")],
                                              types={1: "prismatic"}),
                                  "tool0", "refused",
                                  r"joint 'joint_1' \(moving joint 1 .*\) is prismatic")
    j, t = ROS_I["abb_irb120"]
    offset = j[:4] + [("0.302 0.06 0", "0 0 0", "0 1 0")] + j[5:]
    c["abb_wrist_offset_6cm"] = _case(vendor_urdf("abb_offset", offset, t), "tool0", "refused",
                                      r"puma: not a spherical wrist.*tolerance 0\.01 m; singav"
                                      r"\.from_urdf\(\.\.\., tolerance=\.\.\.\).*ur: ")
    j, t = ROS_I["fanuc_lrmate200id"]
    tilted = j[:2] + [("0 0 0.330", "0.05 0 0", "0 -1 0")] + j[3:]
    c["fanuc_axis3_tilted_3deg"] = _case(vendor_urdf("fanuc_tilt", tilted, t), "tool0",
                                         "refused", r"puma: not a PUMA-pattern arm: z2 ∥ z3 "
                                                    r"fails by 0\.05 rad.*tolerance=")
    return c


# ----------------------------------------------------------------------------- figures, browser
def check_png(path, min_bytes: int = 20_000, min_size=(800, 400)) -> tuple[int, int]:
    """A figure file worth opening: exists, not tiny, at least ``min_size`` pixels."""
    assert path.is_file(), path
    assert path.stat().st_size >= min_bytes, path
    with Image.open(path) as im:
        w, h = im.size
        assert w >= min_size[0] and h >= min_size[1], (path, im.size)
        px = np.asarray(im.convert("L"))
    assert px.std() > 10, path  # not a blank canvas
    return w, h

CHROMIUM = "/usr/bin/chromium"


CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                 "--enable-unsafe-swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


VIEWPORT = {"width": 1280, "height": 720}


def synthetic_runs(arm: singav.Arm):
    """A 4 s joint-space path of paper6r whose theta5 crosses 0 at t = 2 s, for two solvers.

    |sin(theta5)| <= 0.05 for |t - 2| <= 0.167 s; k1, k2 stay far from 0 all along.
    """
    t = np.linspace(0.0, 4.0, 401)
    s = (t / 4.0)[:, None]
    qa = np.array([-0.6, -0.4, 0.5, 0.3, 0.6, 0.0])
    qb = np.array([0.6, -0.1, 0.2, -0.3, -0.6, 0.8])
    q1 = qa + s * (qb - qa)
    q2 = q1 + 0.03 * np.sin(3 * np.pi * s) * np.array([1.0, -1.0, 1.0, 0.5, 0.0, 1.0])
    desired = np.array([arm.fk(q).translation for q in q1])
    return t, {"exp-DLS": q1, "pinv baseline": q2}, desired


def require_chromium():
    reason = None
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        reason = "playwright is not installed (pip install '.[test]')"
    if reason is None and not (os.path.exists(CHROMIUM) and shutil.which(CHROMIUM)):
        reason = f"{CHROMIUM} is missing (apt-get install -y chromium; .ci/run does it)"
    if reason is not None:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"browser tests need Chromium: {reason}")
        pytest.skip(reason)


# Seek the animation: actions must be playing (scheduled in the mixer) to be applied, so
# play() then pause() (stops the clock), then seek() sets every action's time and updates the
# mixer; render() draws the frame right away.
SEEK_JS = """(t) => {
    const a = viewer.animator;
    if (!a.playing) { a.play(); }
    a.pause();
    a.seek(t);
    viewer.render();
    return a.actions.length;
}"""


def png_pixels(data: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).astype(int)


#: A seventh joint after the six of :data:`ARM`, and a tool link ``tip`` on link 7.
J7 = ("j7", "l6", "l7", "0 0 0.05", "1.5707963267948966 0 0")
TIP = ('  <joint name="t7" type="fixed"><parent link="l7"/><child link="tip"/>'
       '<origin xyz="0 0.03 0.08" rpy="0 0 0"/></joint>\n  <link name="tip"/>')


def write_urdf7(tmp_path: Path) -> Path:
    """A seven-joint arm: :data:`ARM`, then ``j7``; its tool frame is ``tip``."""
    return write_urdf(tmp_path, joints=[*ARM, J7], extra=TIP)


def finger(name: str, parent: str, kind: str = "prismatic", mimic: str | None = None,
           axis: str = "0 1 0") -> str:
    """URDF text of a gripper finger joint ``name`` (and its link) hung from ``parent``."""
    tag = f'<mimic joint="{mimic}" multiplier="1" offset="0"/>' if mimic else ""
    return (f'  <link name="{name}_link"/><joint name="{name}" type="{kind}"><parent '
            f'link="{parent}"/><child link="{name}_link"/><origin xyz="0 0 0.05" rpy="0 0 0"/>'
            f'<axis xyz="{axis}"/><limit lower="0" upper="0.04" velocity="0.2" effort="5"/>'
            f'{tag}</joint>')
def singular_points(arm: singav.Arm, rng: np.random.Generator, n: int,
                    joints: tuple[int, ...] = (1, 2, 4)) -> list[np.ndarray]:
    """``n`` configurations where det J (Pinocchio's) changes sign between adjacent floats of
    one joint (chosen among ``joints``, 0-based): on the true arm's singular surfaces."""
    def det(q):
        return np.linalg.det(arm.pin_jacobian(q))

    out: list[np.ndarray] = []
    while len(out) < n:
        q = arm.random_configurations(1, rng)[0]
        j = int(rng.choice(joints))
        xs = np.linspace(-np.pi, np.pi, 33)
        ds = []
        for x in xs:
            q[j] = x
            ds.append(det(q))
        flips = np.flatnonzero(np.sign(ds[:-1]) != np.sign(ds[1:]))
        if not len(flips):
            continue
        lo, hi, s_lo = xs[flips[0]], xs[flips[0] + 1], np.sign(ds[flips[0]])
        while True:
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            q[j] = mid
            if np.sign(det(q)) == s_lo:
                lo = mid
            else:
                hi = mid
        q[j] = lo
        out.append(q.copy())
    return out


def sigint_as_from_a_terminal() -> None:
    """``preexec_fn`` of a child the tests interrupt: SIGINT at its default disposition, as a
    command started from a terminal has it. A shell without job control starts background
    commands with SIGINT ignored, and Python keeps an ignored SIGINT, so without this the
    tests' Ctrl-C would depend on how the test run itself was started."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def short_scenario_file(folder: Path, tf: float, name: str = "shoulder") -> Path:
    """A stored scenario's line (robot, x0, xe, q0) shortened to ``tf`` seconds (ts 1 s, dt 1 ms),
    written as ``folder/short.toml``: a scenario file for the CLI tests."""
    from singav.experiments import scenarios

    sc = scenarios.get(name)
    path = folder / "short.toml"
    path.write_text(f'robot = "{sc.robot}"\nx0 = {sc.x0.tolist()}\nxe = {sc.xe.tolist()}\n'
                    f"tf = {tf!r}\nts = 1.0\ndt = 0.001\nq0 = {sc.q0.tolist()}\n")
    return path
