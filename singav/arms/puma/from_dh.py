"""``singav.from_dh``: an :class:`~singav.Arm` from a user's own modified-DH table.

The table is that of :class:`~singav.arms.puma.kinematics.DH` (the PUMA pattern of the paper: alpha
= (0, -90°, 0, -90°, 90°, -90°), lengths a1, a2, a3, d3, d4, d6 in m). The arm is served by the
:class:`~singav.arms.puma.PumaDH` family (the paper's closed forms); its Pinocchio model (the
reference and the baselines' kinematics) is built from the URDF that
:func:`singav.arms.puma.urdf_gen.urdf_xml` writes for the table.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from numbers import Real

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from singav import _validate
from singav.arms.arm import Arm
from singav.arms.puma.family import PumaDH
from singav.arms.puma.kinematics import DH
from singav.arms.puma.urdf_gen import urdf_xml
from singav.arms.urdf_text import write_generated

_LENGTHS = ("a1", "a2", "a3", "d3", "d4", "d6")


def _dh_table(dh: DH | Mapping[str, float]) -> DH:
    """A :class:`DH` from an instance or a mapping of the six lengths (m)."""
    if isinstance(dh, DH):
        return dh
    if not isinstance(dh, Mapping):
        raise ValueError(f"dh must be a singav.DH or a mapping of the lengths {_LENGTHS}, got "
                         f"{type(dh).__name__}")
    unknown = sorted(set(dh) - set(_LENGTHS), key=str)
    if unknown:
        raise ValueError(f"dh: unknown keys {unknown}; the lengths are {_LENGTHS} (m)")
    missing = [k for k in _LENGTHS if k not in dh]
    if missing:
        raise ValueError(f"dh: missing lengths {missing}; give all of {_LENGTHS} (m)")
    values: dict[str, float] = {}
    for k in _LENGTHS:
        v = dh[k]
        if isinstance(v, bool) or not isinstance(v, Real):
            raise ValueError(f"dh[{k!r}] must be a real number (m), got {type(v).__name__}")
        values[k] = float(v)
    return DH(**values)


def _limits(q_min: ArrayLike | None, q_max: ArrayLike | None,
            qd_max: ArrayLike | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lo = np.full(6, -math.pi) if q_min is None else _validate.vector(q_min, 6, "q_min")
    hi = np.full(6, math.pi) if q_max is None else _validate.vector(q_max, 6, "q_max")
    bad = np.flatnonzero(lo >= hi)
    if bad.size:
        j = int(bad[0])
        raise ValueError(f"q_min must be < q_max: joint {j + 1} has q_min = {lo[j]!r} ≥ "
                         f"q_max = {hi[j]!r} (rad)")
    if qd_max is None:
        vel = np.full(6, math.inf)
    else:
        vel = _validate.vector(qd_max, 6, "qd_max")
        bad = np.flatnonzero(vel <= 0)
        if bad.size:
            j = int(bad[0])
            raise ValueError(f"qd_max must be > 0: joint {j + 1} has {vel[j]!r} rad/s")
    return lo, hi, vel


def from_dh(dh: DH | Mapping[str, float], q_min: ArrayLike | None = None,
            q_max: ArrayLike | None = None, qd_max: ArrayLike | None = None,
            name: str = "custom", urdf_out: str | os.PathLike | None = None) -> Arm:
    """An :class:`~singav.Arm` of the PUMA pattern from its modified-DH lengths.

    Args:
        dh: a :class:`~singav.DH`, or a mapping with the six lengths ``a1, a2, a3, d3, d4, d6``
            (m; a2 > 0).
        q_min: lower joint position limits (rad), six finite values, q_min < q_max; default -π.
        q_max: upper joint position limits (rad), six finite values; default π.
        qd_max: joint velocity limits (rad/s), six finite values > 0; default none (``inf``:
            the ``"default"`` damping then asks for them).
        name: robot name (the URDF's robot name too).
        urdf_out: where to write the generated URDF; default a file named by its content in
            the user's private cache folder (``~/.cache/singav/from-dh/``, mode 0700, checked
            before each use: :mod:`singav.utils.private_files`), which viewers read.

    Returns:
        The arm; its family is :class:`~singav.arms.puma.PumaDH` and its Pinocchio model is
        built from the generated URDF (tool frame ``"tool"``, base frame ``base_link``).

    Raises:
        ValueError: naming the argument and the condition (a dh that is neither a DH nor a
            mapping of the six real lengths, non-finite lengths, a2 ≤ 0, limits of the wrong
            shape, non-finite, q_min ≥ q_max or qd_max ≤ 0, a name that is not a non-empty
            XML-safe str).
    """
    if not isinstance(name, str) or not name or any(ch in name for ch in '<>&"\''):
        raise ValueError(f"name must be a non-empty str without <>&\"', got {name!r}")
    table = _dh_table(dh)
    lo, hi, vel = _limits(q_min, q_max, qd_max)
    # velocity 0 in the URDF for "no limit" (read back as none by singav.from_urdf)
    text = urdf_xml(name, table, tuple(lo), tuple(hi),
                    tuple(v if math.isfinite(v) else 0.0 for v in vel))
    path = write_generated(text, name, urdf_out)
    model = pin.buildModelFromXML(text)
    return Arm(name, model, "tool", path, family=PumaDH(table), q_min=lo, q_max=hi,
               qd_max=vel)
