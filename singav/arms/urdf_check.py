"""Refuse, at load, every URDF that is not a serial chain of six revolute joints to the tool.

:func:`serial_chain` accepts exactly: a tree whose only moving joints are six revolute or
continuous joints, each the child of the previous one, on the path from the root link to the
tool frame, with the tool frame rigidly carried by the sixth (fixed joints anywhere). Every other
URDF is refused with a ``ValueError`` that names the joint or frame and the condition, before any
rate is computed: prismatic, planar or floating joints, mimic joints (read from the XML with
:mod:`xml.etree`: Pinocchio ignores ``<mimic>`` and would treat the joint as free), fewer or
more than six moving joints, a moving joint off the root-to-tool path (a branch), a tool frame
that joint 6 does not carry.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple

import pinocchio as pin

from singav.arms.chain import ChainCheck, ChainData, chain_from_model, verify_chain

#: URDF joint types accepted as one of the six joints, and the ones that do not move.
REVOLUTE = ("revolute", "continuous")
FIXED = "fixed"
_KNOWN = ("revolute", "continuous", "prismatic", "fixed", "planar", "floating")
_N_FRAMES_LISTED = 8


class SerialChain(NamedTuple):
    """A URDF accepted by :func:`serial_chain`.

    Attributes:
        model: the Pinocchio model built from the file.
        joint_ids: Pinocchio ids of joints 1..6, root to tool.
        joint_names: their URDF names.
        continuous: whether each joint is continuous (Pinocchio nq = 2: cos, sin).
        tool_frame_id: Pinocchio id of the tool frame. tool_frame: its name.
        root_link: the URDF root link (the base frame of every twist and pose).
        path: the URDF file.
    """

    model: pin.Model
    joint_ids: tuple[int, ...]
    joint_names: tuple[str, ...]
    continuous: tuple[bool, ...]
    tool_frame_id: int
    tool_frame: str
    root_link: str
    path: Path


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


def _moving_index(joint: _Joint, carrier: dict[str, _Joint]) -> int:
    """1-based position of ``joint`` among the moving joints from the root down to it."""
    n, j = 1, carrier.get(joint.parent)
    while j is not None:
        n += j.type != FIXED
        j = carrier.get(j.parent)
    return n


def _links_to_root(link: str, carrier: dict[str, _Joint]) -> list[str]:
    out = [link]
    while link in carrier:
        link = carrier[link].parent
        out.append(link)
    return out


def _check_joint_types(path: Path, joints: dict[str, _Joint],
                       carrier: dict[str, _Joint]) -> None:
    for j in joints.values():
        if j.type in ("planar", "floating"):
            raise ValueError(f"{path.name}: joint {j.name!r} is {j.type}: only revolute or "
                             "continuous joints (and fixed ones) are supported")
        if j.type == "prismatic":
            raise ValueError(f"{path.name}: prismatic joint {_moving_index(j, carrier)} "
                             f"({j.name!r}): only revolute or continuous joints are supported")
        if j.mimic is not None:
            raise ValueError(f"{path.name}: joint {j.name!r} mimics joint {j.mimic!r}: mimic "
                             "joints are not supported (all six angles must be free)")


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


def serial_chain(path: str | os.PathLike, tool_frame: str) -> SerialChain:
    """Load a URDF and check it is a serial chain of six revolute joints to ``tool_frame``.

    Args:
        path: the URDF file.
        tool_frame: a link (or joint) name of the URDF; the tool point is its origin.

    Returns:
        The model with the six joints in chain order and the tool frame's id.

    Raises:
        ValueError: naming the joint, link or frame and the condition that fails (module
            docstring).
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
    _check_joint_types(path, joints, carrier)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        raise ValueError(f"{path.name}: Pinocchio cannot build a model from it: {exc}") from None
    fid = _frame_id(model, path, tool_frame)
    frame = model.frames[fid]
    carried_by = frame.parentJoint
    on_path = []
    j = carried_by
    while j != 0:
        on_path.append(j)
        j = model.parents[j]
    on_path.reverse()
    off_path = [j for j in range(1, model.njoints) if j not in on_path]
    below_tool = [j for j in off_path if carried_by in _ancestors(model, j)]
    if carried_by == 0:
        below_tool = off_path
    branches = [j for j in off_path if j not in below_tool]
    if branches:
        name = model.names[branches[0]]
        tool_path = set(_links_to_root(_tool_link(frame, joints, root_link), carrier))
        at = next(link for link in _links_to_root(joints[name].parent, carrier)
                  if link in tool_path)
        raise ValueError(f"{path.name}: joint {name!r} is not on the path from the root link "
                         f"{root_link!r} to the tool frame {tool_frame!r} (branch at link "
                         f"{at!r}): not a serial chain")
    if below_tool:
        holder = (f"joint {len(on_path)} ({model.names[carried_by]!r})" if carried_by
                  else f"the root link {root_link!r}")
        last = "joint 6" if len(on_path) + len(below_tool) == 6 else "the last joint"
        raise ValueError(
            f"{path.name}: tool frame {tool_frame!r} is not below {last}: it is carried by "
            f"{holder}, and joints {[model.names[j] for j in below_tool]} move beyond it")
    names = [model.names[j] for j in on_path]
    if len(names) != 6:
        raise ValueError(f"{path.name}: expected 6 revolute or continuous joints from the root "
                         f"link {root_link!r} to the tool frame {tool_frame!r}, found "
                         f"{len(names)}: {names}")
    for j in on_path:  # the XML said revolute or continuous; Pinocchio must agree
        if model.joints[j].nv != 1 or joints[model.names[j]].type not in REVOLUTE:
            raise ValueError(f"{path.name}: joint {model.names[j]!r} is not a one-DOF "
                             "revolute joint in Pinocchio's model")
    return SerialChain(model, tuple(on_path), tuple(model.names[j] for j in on_path),
                       tuple(model.joints[j].nq == 2 for j in on_path), fid, tool_frame,
                       root_link, path)


def _ancestors(model: pin.Model, j: int) -> set[int]:
    out = set()
    while j != 0:
        j = model.parents[j]
        out.add(j)
    return out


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
    chain = chain_from_model(serial.model, serial.joint_ids, serial.tool_frame_id)
    return LoadedChain(serial, chain, verify_chain(chain, serial.model))
