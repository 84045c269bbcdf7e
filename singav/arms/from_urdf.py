"""``singav.from_urdf``: an :class:`~singav.Arm` from a URDF, checked once at load.

Loading runs three steps, each refusing with a ``ValueError`` that names the joint or frame
and the condition:

1. :func:`singav.arms.urdf_check.serial_chain`: a serial chain of exactly six revolute (or
   continuous) joints from the root link to the tool frame, the tool carried by the sixth;
2. each family of :data:`URDF_FAMILIES` is tried in turn; the first whose geometric conditions
   hold serves the arm (an arm no family can separate is refused with each family's failed
   condition, a :class:`~singav.PatternError`);
3. the family prepares the arm (:meth:`~singav.arms.family.ArmFamily.attach`; the PUMA family
   compiles the chain and checks it against Pinocchio to 1e-10).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from singav.arms.arm import Arm
from singav.arms.family import ArmFamily
from singav.arms.puma import PumaCoordinateFree
from singav.arms.tolerance import Tolerance
from singav.arms.tolerance import tolerance as tolerance_from
from singav.arms.ur import URCoordinateFree
from singav.arms.urdf_check import serial_chain
from singav.exceptions import PatternError

#: The families that can serve an arm read from a URDF, tried in this order. A new family is
#: one module plus one line here.
URDF_FAMILIES: list[type[ArmFamily]] = [PumaCoordinateFree, URCoordinateFree]


def detect_family(model: pin.Model, joint_ids: tuple[int, ...],
                  tolerance: Tolerance | None = None) -> ArmFamily:
    """The first family of :data:`URDF_FAMILIES` that accepts the model within the tolerance
    (:mod:`singav.arms.tolerance`; default ``DEFAULT_TOLERANCE``).

    Raises:
        PatternError: naming, for each family, the condition that fails.
    """
    reasons = []
    for fam in URDF_FAMILIES:
        try:
            return fam.detect(model, joint_ids, tolerance)
        except PatternError as exc:
            reasons.append(f"{fam.name}: {exc}")
    raise PatternError("no arm family can separate this arm; " + "; ".join(reasons))


def urdf_velocity_limits(model: pin.Model, joint_ids: tuple[int, ...]) -> np.ndarray:
    """The six joints' URDF velocity limits (rad/s); ``inf`` where the URDF gives none.

    A limit that is absent or 0 (the URDF's placeholder) counts as not given: such an arm loads,
    and what needs the limits (the ``"default"`` damping) says which one is missing.
    """
    out = np.empty(6)
    for k, j in enumerate(joint_ids):
        v = float(model.velocityLimit[model.joints[j].idx_v])
        out[k] = v if math.isfinite(v) and v > 0 else math.inf
    return out


def from_urdf(path: str | os.PathLike, tool_frame: str, name: str | None = None,
              qd_max: ArrayLike | None = None,
              tolerance: float | tuple[float, float] | None = None) -> Arm:
    """Build an :class:`~singav.Arm` from a URDF whose arm fits one of :data:`URDF_FAMILIES`.

    Args:
        path: URDF file.
        tool_frame: name of the tool frame (a link, or a joint) in it; the tool point is its
            origin, twists and poses are in the URDF's root link.
        name: robot name (default: the URDF's).
        qd_max: joint velocity limits (rad/s, six finite values > 0) replacing the URDF's;
            default the URDF's, ``inf`` for a joint without one (absent or 0).
        tolerance: the largest deviation from a family's pattern accepted: one number (rad
            and m) or (angle rad, distance m); default (0.01 rad, 0.01 m), which accepts
            factory calibrations (:mod:`singav.arms.tolerance`). Within 1e-10 the nominal
            arm's kernel serves the arm; beyond, the true arm is served through the nominal
            separation (docs/derivations.md, section 8) and ``arm.describe()`` reports the
            deviation and the accuracy measured at load.

    Raises:
        ValueError: naming the joint or frame and the condition: wrong type of argument,
            missing file or frame, prismatic/planar/floating/mimic joints, fewer or more than
            six moving joints, a branch, a tool frame not carried by joint 6, a compiled chain
            that disagrees with Pinocchio, bad ``qd_max``.
        PatternError (a ``ValueError``): if no family fits, saying which condition fails and
            by how much.
    """
    if name is not None and not isinstance(name, str):
        raise ValueError(f"name must be a str or None, got {type(name).__name__}")
    tol = tolerance_from(tolerance)
    serial = serial_chain(path, tool_frame)
    model = serial.model
    family = detect_family(model, serial.joint_ids, tol)
    if qd_max is None:
        qd_max = urdf_velocity_limits(model, serial.joint_ids)
    return Arm(name or model.name, model, tool_frame, Path(serial.path), family=family,
               qd_max=qd_max, joint_ids=serial.joint_ids, tool_frame_id=serial.tool_frame_id)
