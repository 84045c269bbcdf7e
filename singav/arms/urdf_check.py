"""Refuse, at load, every URDF whose arm is not a serial chain of n ≥ 6 revolute joints.

:func:`serial_chain` accepts: a tree whose moving joints on the path from the root link to the
tool frame are n ≥ 6 revolute or continuous joints (fixed joints anywhere); every moving joint
off that path — a gripper's fingers, prismatic or mimic or revolute, joints below the tool
frame, a branch — is locked (:mod:`singav.arms.locking`: at 0 or at a given value, with one
line saying which). Every other URDF is refused with a ``ValueError`` that names the first
blocker on the path from the root link, before any rate is computed: a prismatic, planar or
floating joint on the path, a mimic joint on it (read from the XML with :mod:`xml.etree`:
Pinocchio ignores ``<mimic>`` and would treat the joint as free), fewer than six joints on it.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import NamedTuple

import pinocchio as pin

from singav.arms.chain import ChainCheck, ChainData, chain_from_model, verify_chain
from singav.arms.locking import lock_joints

#: The fewest joints an arm may have (a twist has six components).
MIN_JOINTS = 6

#: URDF joint types accepted as one of the arm's joints, and the ones that do not move.
REVOLUTE = ("revolute", "continuous")
FIXED = "fixed"
_KNOWN = ("revolute", "continuous", "prismatic", "fixed", "planar", "floating")
_N_FRAMES_LISTED = 8


class SerialChain(NamedTuple):
    """A URDF accepted by :func:`serial_chain`.

    Attributes:
        model: the Pinocchio model built from the file.
        joint_ids: Pinocchio ids of the arm's joints 1..n, root to tool.
        joint_names: their URDF names.
        continuous: whether each joint is continuous (Pinocchio nq = 2: cos, sin).
        tool_frame_id: Pinocchio id of the tool frame. tool_frame: its name.
        root_link: the URDF root link (the base frame of every twist and pose).
        path: the URDF file.
        locked: the joints off the path locked in ``model``, name → value (rad or m).
    """

    model: pin.Model
    joint_ids: tuple[int, ...]
    joint_names: tuple[str, ...]
    continuous: tuple[bool, ...]
    tool_frame_id: int
    tool_frame: str
    root_link: str
    path: Path
    locked: dict[str, float] = {}


class _Joint(NamedTuple):
    name: str
    type: str
    parent: str
    child: str
    mimic: str | None


def _read_xml(path: Path) -> tuple[dict[str, _Joint], list[str]]:
    """Joints by name and link names, in file order; refuses what Pinocchio cannot tell."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"{path}: not a readable URDF (XML error: {exc})") from None
    if root.tag != "robot":
        raise ValueError(f"{path}: not a URDF (root element <{root.tag}>, expected <robot>)")
    links = [e.get("name", "") for e in root.findall("link")]
    joints: dict[str, _Joint] = {}
    for e in root.findall("joint"):
        name, jtype = e.get("name", ""), e.get("type", "")
        parent, child = e.find("parent"), e.find("child")
        if parent is None or child is None:
            raise ValueError(f"{path}: joint {name!r} lacks a <parent> or <child> link")
        if jtype not in _KNOWN:
            raise ValueError(f"{path}: joint {name!r} has the unknown type {jtype!r}")
        mimic = e.find("mimic")
        joints[name] = _Joint(name, jtype, parent.get("link", ""), child.get("link", ""),
                              None if mimic is None else mimic.get("joint", "?"))
    return joints, links


def _link_parents(joints: dict[str, _Joint]) -> dict[str, _Joint]:
    """Child link -> the joint that carries it."""
    return {j.child: j for j in joints.values()}


def _links_to_root(link: str, carrier: dict[str, _Joint]) -> list[str]:
    out = [link]
    while link in carrier:
        link = carrier[link].parent
        out.append(link)
    return out


def _tool_link(frame: pin.Frame, joints: dict[str, _Joint], root_link: str) -> str:
    """The URDF link that carries a Pinocchio frame."""
    if frame.type == pin.BODY:
        return frame.name
    if frame.name in joints:
        return joints[frame.name].child
    return root_link  # "universe" or the root joint


def _frame_id(model: pin.Model, path: Path, tool_frame: str) -> int:
    if model.existFrame(tool_frame, pin.BODY):
        return model.getFrameId(tool_frame, pin.BODY)
    if model.existFrame(tool_frame):
        return model.getFrameId(tool_frame)
    bodies = [f.name for f in model.frames if f.type == pin.BODY]
    listed = ", ".join(repr(n) for n in bodies[:_N_FRAMES_LISTED])
    more = f", ... ({len(bodies)} links in all)" if len(bodies) > _N_FRAMES_LISTED else ""
    raise ValueError(f"{path.name}: no frame named {tool_frame!r}; its links are {listed}{more}")


def serial_chain(path: str | os.PathLike, tool_frame: str,
                 locked: Mapping[str, float] | None = None) -> SerialChain:
    """Load a URDF and check that its arm is a serial chain of n ≥ 6 revolute joints.

    Args:
        path: the URDF file.
        tool_frame: a link (or joint) name of the URDF; the tool point is its origin.
        locked: values (rad for revolute joints, m for prismatic ones) at which to lock joints
            off the path from the root link to the tool frame; the others are locked at 0
            (:mod:`singav.arms.locking`). Every joint named must be such a joint.

    Returns:
        The model (with every joint off the path locked) with the arm's joints in chain order
        and the tool frame's id; ``locked`` lists the joints locked, with their values.

    Raises:
        ValueError: naming the joint, link or frame and the first condition that fails, from
            the root link towards the tool (module docstring).
    """
    if not isinstance(path, str | os.PathLike):
        raise ValueError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    if not isinstance(tool_frame, str):
        raise ValueError(f"tool_frame must be a str (a link name), got "
                         f"{type(tool_frame).__name__}")
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no URDF file at {path}")
    joints, links = _read_xml(path)
    carrier = _link_parents(joints)
    roots = [name for name in links if name not in carrier]
    if len(roots) != 1:
        raise ValueError(f"{path.name}: expected one root link, found {roots}")
    root_link = roots[0]
    try:
        full = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        raise ValueError(f"{path.name}: Pinocchio cannot build a model from it: {exc}") from None
    tool_link = _tool_link(full.frames[_frame_id(full, path, tool_frame)], joints, root_link)
    on_path = [carrier[link] for link in reversed(_links_to_root(tool_link, carrier)[:-1])]
    moving = [j for j in on_path if j.type != FIXED]
    where = f"the path from the root link {root_link!r} to the tool frame {tool_frame!r}"
    for k, j in enumerate(moving, start=1):
        if j.type not in REVOLUTE:
            raise ValueError(f"{path.name}: joint {j.name!r} (moving joint {k} on {where}) is "
                             f"{j.type}: only revolute or continuous joints are supported on "
                             "the arm's path (joints off it are locked)")
        if j.mimic is not None:
            raise ValueError(f"{path.name}: joint {j.name!r} (moving joint {k} on {where}) "
                             f"mimics joint {j.mimic!r}: mimic joints are not supported on the "
                             "arm's path (all its angles must be free)")
    off = [j.name for j in joints.values() if j.type != FIXED and j not in on_path]
    model, values = lock_joints(full, path.name, off, [j.name for j in moving], locked)
    names = [j.name for j in moving]
    if len(names) < MIN_JOINTS:
        unlocked = f" ({len(values)} joints off it locked)" if values else ""
        raise ValueError(f"{path.name}: expected at least {MIN_JOINTS} revolute or continuous "
                         f"joints on {where}, found {len(names)}: {names}{unlocked}")
    ids = tuple(model.getJointId(n) for n in names)
    for j in ids:  # the XML said revolute or continuous; Pinocchio must agree
        if model.joints[j].nv != 1:
            raise ValueError(f"{path.name}: joint {model.names[j]!r} is not a one-DOF "
                             "revolute joint in Pinocchio's model")
    if model.nv != len(ids):  # pragma: no cover - every other joint is locked above
        raise ValueError(f"{path.name}: {model.nv} velocity DOF for {len(ids)} arm joints")
    fid = _frame_id(model, path, tool_frame)
    return SerialChain(model, ids, tuple(names), tuple(model.joints[j].nq == 2 for j in ids),
                       fid, tool_frame, root_link, path, values)


class LoadedChain(NamedTuple):
    """:func:`load_chain`'s result: the checked URDF, its compiled chain and their agreement."""

    serial: SerialChain
    chain: ChainData
    check: ChainCheck


def load_chain(path: str | os.PathLike, tool_frame: str) -> LoadedChain:
    """Check a URDF (:func:`serial_chain`), fold it into a chain and verify it against Pinocchio.

    The chain's FK and Jacobian must equal Pinocchio's to :data:`~singav.arms.chain.VERIFY_TOL`
    at q = 0 and random q (:func:`~singav.arms.chain.verify_chain`). The wrist centre is the
    common point of axes 4-6 (refused if they do not meet).

    Raises:
        ValueError: from :func:`serial_chain`, :func:`~singav.arms.chain.chain_from_model` or
            :func:`~singav.arms.chain.verify_chain`, naming the joint or frame and the condition.
    """
    serial = serial_chain(path, tool_frame)
    if len(serial.joint_ids) != 6:
        raise ValueError(f"{Path(path).name}: the compiled chain folds 6 joints, the arm has "
                         f"{len(serial.joint_ids)}")
    chain = chain_from_model(serial.model, serial.joint_ids, serial.tool_frame_id)
    return LoadedChain(serial, chain, verify_chain(chain, serial.model))
