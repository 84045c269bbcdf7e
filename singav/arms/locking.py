"""Locking the joints that are not the arm's: grippers, joints below the tool frame, branches.

A URDF as labs have it carries more than the arm: a gripper's fingers (prismatic, often one of
them a ``<mimic>`` of the other, or independent revolute fingers), joints below the tool frame,
a branch hung from a link of the arm. None of them moves the tool frame, so singav locks each
one (Pinocchio's ``buildReducedModel``) at 0 or at the value the caller gives, and the arm is
the chain of joints from the root link to the tool frame. :func:`lock_joints` does it for
:func:`singav.arms.urdf_check.serial_chain`; :func:`describe_locked` is the one line that says
which joints were locked (``singav.from_urdf`` logs it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from singav import _validate


def _reference(model: pin.Model, name: str, value: float | None, q: np.ndarray,
               file: str) -> float:
    """Write the locked value of joint ``name`` into the configuration ``q``; return it."""
    jm = model.joints[model.getJointId(name)]
    if value is None:
        return 0.0
    if jm.nq == 1 and jm.nv == 1:  # revolute (rad) or prismatic (m)
        q[jm.idx_q] = value
        return value
    if jm.nq == 2 and jm.nv == 1:  # continuous: (cos, sin)
        q[jm.idx_q], q[jm.idx_q + 1] = math.cos(value), math.sin(value)
        return value
    raise ValueError(f"{file}: joint {name!r} has {jm.nv} DOF: it can only be locked at its "
                     "neutral configuration (leave it out of locked)")


def lock_joints(model: pin.Model, file: str, off_path: Sequence[str], on_path: Sequence[str],
                locked: Mapping[str, float] | None = None) -> tuple[pin.Model, dict[str, float]]:
    """The model with every joint of ``off_path`` locked, and the values used.

    Args:
        model: the Pinocchio model of the whole URDF.
        file: the URDF's name, for messages.
        off_path: the moving joints off the path from the root link to the tool frame.
        on_path: the arm's joints (named in the message when one of them is given a value).
        locked: value per joint (rad for revolute or continuous joints, m for prismatic ones);
            a joint of ``off_path`` left out is locked at 0 (its neutral configuration).

    Returns:
        ``(reduced model, {joint name: value})``; the model itself when nothing is locked.

    Raises:
        ValueError: for ``locked`` that is not a mapping of joint names to real, finite
            numbers, or that names a joint that is not off the path (naming it).
    """
    given: dict[str, float] = {}
    if locked is not None:
        if not isinstance(locked, Mapping):
            raise ValueError(f"locked must be a mapping of joint names to values, got "
                             f"{type(locked).__name__}")
        for name, value in locked.items():
            if name in on_path:
                raise ValueError(f"{file}: joint {name!r} is on the arm's path from the root "
                                 "link to the tool frame: only joints off it can be locked")
            if name not in off_path:
                raise ValueError(f"{file}: locked names {name!r}, which is not a moving joint "
                                 f"of the file off the arm's path; those are {list(off_path)}")
            v = _validate.real_number(value, f"locked[{name!r}]")
            if not math.isfinite(v):
                raise ValueError(f"locked[{name!r}] must be finite, got {value!r}")
            given[name] = v
    if not off_path:
        return model, {}
    q_ref = pin.neutral(model)
    values = {n: _reference(model, n, given.get(n), q_ref, file) for n in off_path}
    ids = sorted(model.getJointId(n) for n in off_path)
    return pin.buildReducedModel(model, ids, q_ref), values


def describe_locked(values: Mapping[str, float], arm: str) -> str:
    """One line naming the locked joints and their values, e.g. ``panda: locked 2 joints off
    the arm's path (not moving the tool frame): 'finger1' = 0, 'finger2' = 0``.
    """
    listed = ", ".join(f"{n!r} = {v:g}" for n, v in values.items())
    return (f"{arm}: locked {len(values)} joint{'s' if len(values) != 1 else ''} off the arm's "
            f"path (not moving the tool frame): {listed}")
