"""``singav.from_dh``: an arm from a DH table: the paper's PUMA table, or a vendor's as printed.

Two forms, one function:

* ``from_dh(dh=DH(...))`` or a mapping of a1, a2, a3, d3, d4, d6: the paper's modified-DH
  PUMA table, served by the closed forms (:func:`singav.arms.puma.from_dh.from_dh`);
* a vendor table as printed (:class:`singav.arms.dh_table.DHTable`): ``from_dh("ur5e")`` (a
  shipped table, ``singav.arms.dh_table.table_names()``), ``from_dh(DHTable(...))``, or the
  columns themselves, ``from_dh(convention="standard", a=..., alpha=..., d=...,
  theta_offset=..., direction=..., base=..., tool=...)``. The URDF written from the table
  (:func:`singav.arms.dh_table.table_urdf`) is read by :func:`singav.from_urdf`, which finds
  the arm's family; ``q`` is then the controller's joint vector (the table's offsets and
  joint directions are in the URDF's joints).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from singav import _validate
from singav.arms.arm import Arm
from singav.arms.dh_table import DHTable, load_table, table_urdf
from singav.arms.from_urdf import from_urdf
from singav.arms.puma.from_dh import from_dh as from_puma_dh
from singav.arms.puma.kinematics import DH
from singav.arms.urdf_text import write_generated


def _limits(q_min: ArrayLike | None, q_max: ArrayLike | None,
            qd_max: ArrayLike | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lo = np.full(6, -math.pi) if q_min is None else _validate.vector(q_min, 6, "q_min")
    hi = np.full(6, math.pi) if q_max is None else _validate.vector(q_max, 6, "q_max")
    bad = np.flatnonzero(lo >= hi)
    if bad.size:
        raise ValueError(f"q_min must be < q_max: joint {int(bad[0]) + 1}")
    vel = np.full(6, math.inf) if qd_max is None else _validate.vector(qd_max, 6, "qd_max")
    bad = np.flatnonzero(vel <= 0)
    if bad.size:
        raise ValueError(f"qd_max must be > 0: joint {int(bad[0]) + 1} has {vel[bad[0]]!r} rad/s")
    return lo, hi, vel


def _table(dh: Any, name: str | None, columns: dict[str, Any]) -> DHTable | None:
    """The vendor table asked for, or None for the paper's PUMA table."""
    if isinstance(dh, DHTable):
        return dh
    if isinstance(dh, str):
        return load_table(dh)
    if columns["convention"] is None:
        if any(v is not None for v in columns.values()):
            raise ValueError("a vendor table needs convention='standard' or 'modified' "
                             "with a, alpha and d")
        return None
    if dh is not None:
        raise ValueError("give either dh or the columns of a vendor table, not both")
    missing = [k for k in ("a", "alpha", "d") if columns[k] is None]
    if missing:
        raise ValueError(f"a vendor table needs {missing} (six values each)")
    return DHTable(columns["convention"], columns["a"], columns["alpha"], columns["d"],
                   (0.0,) * 6 if columns["theta_offset"] is None else columns["theta_offset"],
                   (1.0,) * 6 if columns["direction"] is None else columns["direction"],
                   columns["base"], columns["tool"], name=name or "dh_arm")  # name checked later


def from_dh(dh: DH | Mapping[str, float] | DHTable | str | None = None,
            q_min: ArrayLike | None = None, q_max: ArrayLike | None = None,
            qd_max: ArrayLike | None = None, name: str | None = None,
            urdf_out: str | os.PathLike | None = None, *, convention: str | None = None,
            a: Sequence[float] | None = None, alpha: Sequence[float] | None = None,
            d: Sequence[float] | None = None, theta_offset: Sequence[float] | None = None,
            direction: Sequence[float] | None = None, base: Any = None, tool: Any = None,
            tolerance: float | tuple[float, float] | None = None) -> Arm:
    """An :class:`~singav.Arm` from a DH table (module docstring).

    Args:
        dh: the paper's PUMA table (a :class:`~singav.DH` or a mapping of a1, a2, a3, d3, d4,
            d6 in m), a vendor :class:`~singav.arms.dh_table.DHTable`, or the name of a
            shipped vendor table; None with ``convention`` and the columns.
        q_min: lower joint limits (rad), default -π.
        q_max: upper joint limits (rad), default π.
        qd_max: velocity limits (rad/s, > 0); default none (``inf``).
        name: the arm's name (default the table's, "custom" for a PUMA table).
        urdf_out: where to write the generated URDF (default the private cache folder).
        convention: ``"standard"`` or ``"modified"`` (a vendor table given by its columns).
        a: a_i, or a_{i-1} of row i in the modified convention (m, six values).
        alpha: α_i, or α_{i-1} (rad, six values).
        d: d_i (m, six values).
        theta_offset: θ_off,i (rad; default 0): θ_i = direction_i q_i + θ_off,i.
        direction: ±1 per joint (default +1).
        base: the table's frame {0} in the arm's root (SE3 or 4x4; default identity).
        tool: the tool frame in the table's frame {6} (SE3 or 4x4; default identity).
        tolerance: as :func:`singav.from_urdf` (a vendor table).

    Raises:
        ValueError: naming the argument (see :class:`~singav.arms.dh_table.DHTable`,
            :func:`singav.arms.puma.from_dh.from_dh`), a table that no family serves
            (:class:`~singav.PatternError`).
    """
    columns = {"convention": convention, "a": a, "alpha": alpha, "d": d,
               "theta_offset": theta_offset, "direction": direction, "base": base,
               "tool": tool}
    table = _table(dh, name, columns)
    if table is None:
        if tolerance is not None:
            raise ValueError("tolerance applies to vendor tables (the PUMA table is exact)")
        if dh is None:
            raise ValueError("from_dh needs a table: dh=DH(...) or a mapping of its lengths, "
                             "a shipped vendor table's name, a DHTable, or convention= with a, "
                             "alpha and d")
        assert not isinstance(dh, DHTable | str)
        return from_puma_dh(dh, q_min, q_max, qd_max, "custom" if name is None else name,
                            urdf_out)
    arm_name = table.name if name is None else name
    if not isinstance(arm_name, str) or not arm_name or any(ch in arm_name for ch in '<>&"\''):
        raise ValueError(f"name must be a non-empty str without <>&\"', got {arm_name!r}")
    lo, hi, vel = _limits(q_min, q_max, qd_max)
    text = table_urdf(DHTable(table.convention, table.a, table.alpha, table.d,
                              table.theta_offset, table.direction, table.base_frame,
                              table.tool_frame, name=arm_name, source=table.source), lo, hi,
                      vel)
    path = write_generated(text, arm_name, urdf_out)
    return from_urdf(path, "tool", name=arm_name, tolerance=tolerance)
