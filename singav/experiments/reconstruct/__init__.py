"""Offline reconstruction of the stored scenario poses (``singav scenarios --reconstruct``).

The paper's x0, xe are lost: each stored pose is **reconstructed** by the construction named in
its entry (docs/scenarios.md), one module per robot family: :mod:`~.puma` (paper6r, puma560,
jaco2), :mod:`~.ur` (ur5, singav's own) and :mod:`~.redundant` (panda, iiwa14: baseline-only
arms, singav's own). :func:`reconstruct` rebuilds an entry from its
construction and :func:`rebuild` writes the data file.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

from singav.experiments.reconstruct import puma, redundant, ur
from singav.experiments.reconstruct.puma import (
    reconstruct_jaco2,
    reconstruct_paper_nearmiss,
    reconstruct_paper_poses,
    reconstruct_puma,
    reconstruct_shoulder,
)
from singav.experiments.reconstruct.ur import (
    reconstruct_ur5_elbow,
    reconstruct_ur5_shoulder,
    reconstruct_ur5_wrist,
)
from singav.experiments.scenarios import _table

#: Every stored scenario with a construction: name → construction, per family.
RECONSTRUCT = {**puma.SCENARIOS, **ur.SCENARIOS, **redundant.SCENARIOS}


def reconstruct(name: str) -> dict[str, Any]:
    """Rebuild the data entry of a stored scenario from its construction."""
    if name not in RECONSTRUCT:
        raise ValueError(f"no construction for {name!r}; known: {', '.join(RECONSTRUCT)}")
    return RECONSTRUCT[name]()


def _data_path() -> Path:
    return Path(str(resources.files("singav.data").joinpath("scenarios.json")))


def rebuild(todo: list[str] | None = None, *, write: bool = False) -> dict[str, Any]:
    """Rebuild the named scenarios (all with a construction when ``None``), print each as JSON
    and, with ``write``, store them in ``singav/data/scenarios.json``.
    """
    todo = list(RECONSTRUCT) if todo is None else todo
    unknown = [n for n in todo if n not in RECONSTRUCT]
    if unknown:
        raise ValueError(f"no construction for {unknown}; known: {', '.join(RECONSTRUCT)}")
    path = _data_path()
    tab = json.loads(path.read_text()) if path.exists() else {}
    for n in todo:
        tab[n] = reconstruct(n)
        print(json.dumps({n: tab[n]}, indent=1))
    if write:
        tab.setdefault("_doc", _DOC)
        ordered = {"_doc": tab.pop("_doc"), **tab}
        path.write_text(json.dumps(ordered, indent=1) + "\n")
        _table.cache_clear()
    return tab


_DOC = ("Straight-line test paths in eq. (4) pose coordinates x = (alpha, beta, gamma, Px, Py, "
        "Pz) (Z-Y-X Euler angles in rad, position in m, base frame), trapezoidal time scaling "
        "(tf, ts in s), sampling dt (s), q0 (rad) the start of the tracked IK branch. All poses "
        "are reconstructed (the paper's x0, xe are lost): 'construction' says how each was "
        "found; singav scenarios --reconstruct NAME rebuilds it. docs/scenarios.md.")


__all__ = [
    "RECONSTRUCT",
    "rebuild",
    "reconstruct",
    "reconstruct_jaco2",
    "reconstruct_paper_nearmiss",
    "reconstruct_paper_poses",
    "reconstruct_puma",
    "reconstruct_shoulder",
    "reconstruct_ur5_elbow",
    "reconstruct_ur5_shoulder",
    "reconstruct_ur5_wrist",
]
