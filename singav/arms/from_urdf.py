"""``singav.from_urdf``: an :class:`~singav.Arm` from a URDF, checked once at load.

Loading runs three steps, each refusing with a ``ValueError`` that names the joint or frame
and the condition:

1. :func:`singav.arms.urdf_check.serial_chain`: a serial chain of n ≥ 6 revolute (or
   continuous) joints from the root link to the tool frame; joints off that path (a gripper,
   joints below the tool frame, a branch) are locked (:mod:`singav.arms.locking`);
2. each family of :data:`URDF_FAMILIES` with n joints is tried in turn; the first whose
   geometric conditions hold serves the arm. An arm no family can separate is built
   *baseline-only* (every baseline runs on it; the separation names each family's failed
   condition), or refused with ``require_family=True`` (a :class:`~singav.PatternError`);
3. the family prepares the arm (:meth:`~singav.arms.family.ArmFamily.attach`; the PUMA family
   compiles the chain and checks it against Pinocchio to 1e-10).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from singav.arms.arm import Arm
from singav.arms.family import ArmFamily
from singav.arms.locking import describe_locked
from singav.arms.puma import PumaCoordinateFree
from singav.arms.srs.family import SRSFamily
from singav.arms.tolerance import Tolerance
from singav.arms.tolerance import tolerance as tolerance_from
from singav.arms.ur import URCoordinateFree
from singav.arms.urdf_check import serial_chain
from singav.exceptions import PatternError

#: The families that can serve an arm read from a URDF, tried in this order (each on arms of its
#: own number of joints, :attr:`~singav.arms.family.ArmFamily.n_joints`). A new family, also
#: one of redundant arms, is one folder plus one line here.
URDF_FAMILIES: list[type[ArmFamily]] = [PumaCoordinateFree, URCoordinateFree, SRSFamily]


def detect_family(model: pin.Model, joint_ids: tuple[int, ...],
                  tolerance: Tolerance | None = None) -> ArmFamily:
    """The first family of :data:`URDF_FAMILIES` that accepts the model within the tolerance
    (:mod:`singav.arms.tolerance`; default ``DEFAULT_TOLERANCE``).

    A family is tried only on arms of its own number of joints
    (:attr:`~singav.arms.family.ArmFamily.n_joints`).

    Raises:
        PatternError: naming, for each family, the condition that fails.
    """
    reasons = []
    for fam in URDF_FAMILIES:
        if len(joint_ids) != fam.n_joints:
            reasons.append(f"{fam.name}: serves {fam.n_joints}-joint arms, this one has "
                           f"{len(joint_ids)}")
            continue
        try:
            return fam.detect(model, joint_ids, tolerance)
        except PatternError as exc:
            reasons.append(f"{fam.name}: {exc}")
    raise PatternError("; ".join(reasons))


def urdf_velocity_limits(model: pin.Model, joint_ids: tuple[int, ...]) -> np.ndarray:
    """The joints' URDF velocity limits (rad/s); ``inf`` where the URDF gives none.

    A limit that is absent or 0 (the URDF's placeholder) counts as not given: such an arm loads,
    and what needs the limits (the ``"default"`` damping) says which one is missing.
    """
    out = np.empty(len(joint_ids))
    for k, j in enumerate(joint_ids):
        v = float(model.velocityLimit[model.joints[j].idx_v])
        out[k] = v if math.isfinite(v) and v > 0 else math.inf
    return out


def from_urdf(path: str | os.PathLike, tool_frame: str, name: str | None = None,
              qd_max: ArrayLike | None = None, *, locked: Mapping[str, float] | None = None,
              require_family: bool = False,
              tolerance: float | tuple[float, float] | None = None) -> Arm:
    """Build an :class:`~singav.Arm` from a URDF: any serial arm of n ≥ 6 revolute joints.

    The first family of :data:`URDF_FAMILIES` whose geometric conditions hold within
    ``tolerance`` serves the arm (its separated inverse, singular factors, closed forms); where
    none does, the arm is *baseline-only*: every baseline runs on it (they need only its
    Jacobian), and one line (logged, :data:`LOG`, once per file and process) says why, the
    condition each family found failing (also :attr:`Arm.no_family_reason`, and the message of
    :class:`~singav.SeparationSolver` on it). Joints off the path from the root link to the
    tool frame (a gripper, joints below the tool frame, a branch) are locked, with one line
    saying which (:mod:`singav.arms.locking`).

    Args:
        path: URDF file.
        tool_frame: name of the tool frame (a link, or a joint) in it; the tool point is its
            origin, twists and poses are in the URDF's root link.
        name: robot name (default: the URDF's).
        qd_max: joint velocity limits (rad/s, n finite values > 0) replacing the URDF's;
            default the URDF's, ``inf`` for a joint without one (absent or 0).
        locked: the value (rad or m) at which to lock each named joint off the arm's path;
            the others are locked at 0.
        require_family: refuse, with each family's failed condition (a
            :class:`~singav.PatternError`), an arm that no family separates, instead of
            building it baseline-only.
        tolerance: the largest deviation from a family's pattern accepted: one number (rad
            and m) or (angle rad, distance m); default (0.01 rad, 0.01 m), which accepts
            factory calibrations (:mod:`singav.arms.tolerance`). Within 1e-10 the nominal
            arm's kernel serves the arm; beyond, the true arm is served through the nominal
            separation (docs/derivations.md, section 8) and ``arm.describe()`` reports the
            deviation and the accuracy measured at load.

    Raises:
        ValueError: naming the joint or frame and the first condition that fails: wrong type of
            argument, missing file or frame, a prismatic/planar/floating or mimic joint on the
            arm's path, fewer than six moving joints on it, a compiled chain that disagrees with
            Pinocchio, bad ``qd_max`` or ``locked``.
        PatternError (a ``ValueError``): with ``require_family``, if no family fits, saying
            which condition fails and by how much.
    """
    return build_from_urdf(path, tool_frame, name, qd_max, locked=locked,
                           require_family=require_family, tolerance=tolerance, announce=True)


#: The logger of the lines ``from_urdf`` writes (joints locked, baseline-only arms); without a
#: logging configuration they reach stderr as one line each (Python's last-resort handler).
LOG = logging.getLogger("singav.arms")
#: The lines already written, with their file: each is written once per process (a scenario
#: loads its arm several times).
_SAID: set[tuple[str, str]] = set()


def _say(level: int, file: Path, line: str) -> None:
    if (str(file), line) not in _SAID:
        _SAID.add((str(file), line))
        LOG.log(level, line)


def build_from_urdf(path: str | os.PathLike, tool_frame: str, name: str | None = None,
                    qd_max: ArrayLike | None = None, *,
                    locked: Mapping[str, float] | None = None, require_family: bool = False,
                    tolerance: float | tuple[float, float] | None = None,
                    announce: bool = True) -> Arm:
    """:func:`from_urdf`, with the lines it writes at WARNING level (``announce``) or at INFO
    (the catalogue's arms, whose locked joints and family are listed by ``singav robots``).
    """
    if name is not None and not isinstance(name, str):
        raise ValueError(f"name must be a str or None, got {type(name).__name__}")
    tol = tolerance_from(tolerance)
    serial = serial_chain(path, tool_frame, locked)
    model = serial.model
    label = name or model.name
    level = logging.WARNING if announce else logging.INFO
    if serial.locked:
        _say(level, serial.path, describe_locked(serial.locked, label))
    try:
        family: ArmFamily | None = detect_family(model, serial.joint_ids, tol)
        reason = None
    except PatternError as exc:
        if require_family:
            raise PatternError(f"no arm family can separate this arm; {exc}") from None
        family, reason = None, str(exc)
        _say(level, serial.path, f"{label}: baseline-only arm ({len(serial.joint_ids)} joints): "
                                 f"no arm family separates it ({reason}); every baseline runs "
                                 "on it")
    if qd_max is None:
        qd_max = urdf_velocity_limits(model, serial.joint_ids)
    return Arm(label, model, tool_frame, Path(serial.path), family=family,
               qd_max=qd_max, joint_ids=serial.joint_ids, tool_frame_id=serial.tool_frame_id,
               no_family_reason=reason, locked=serial.locked)
