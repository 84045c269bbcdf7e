"""The PUMA family: arms with z1 ⊥ z2, z2 ∥ z3 and a spherical wrist (the paper's arms).

* :mod:`~singav.arms.puma.family` — :class:`PumaDH` (the paper's closed forms on a modified-DH
  table) and :class:`PumaCoordinateFree` (any PUMA-pattern URDF, compiled);
* :mod:`~singav.arms.puma.kinematics` — the closed-form kinematics (eqs. 1-14) of the DH table
  :class:`DH`;
* :mod:`~singav.arms.puma.pattern` — the pattern read from a model (:func:`check_pattern`);
* :mod:`~singav.arms.puma.dh_identify` — an equivalent DH table of a PUMA-pattern URDF;
* :mod:`~singav.arms.puma.tracking` — closed-form IK branch following;
* :mod:`~singav.arms.puma.robots`, :mod:`~singav.arms.puma.urdf_gen`,
  :mod:`~singav.arms.puma.from_dh` — the shipped DH tables, their generated URDFs, an arm from
  a user's own table;
* ``_kernels``, ``_chain`` (private) — the compiled separated inverses (DH closed form,
  identified DH table, coordinate-free on the compiled chain), whose entry points are
  re-exported here.
"""

from singav.arms.puma._chain import (
    PUMA_CHAIN,
    chain_constants,
    separated_chain_puma,
    separated_chain_puma_batch,
)
from singav.arms.puma._kernels import (
    DH_C,
    DIRECTION,
    MAPPED_C,
    PAPER,
    dh_constants,
    separated_dh,
    separated_dh_batch,
    separated_dh_mapped,
    separated_dh_mapped_batch,
)
from singav.arms.puma.family import PumaCoordinateFree, PumaDH
from singav.arms.puma.kinematics import DH
from singav.arms.puma.pattern import PumaPattern, check_pattern

__all__ = [
    "DH",
    "DH_C",
    "DIRECTION",
    "MAPPED_C",
    "PAPER",
    "PUMA_CHAIN",
    "PumaCoordinateFree",
    "PumaDH",
    "PumaPattern",
    "chain_constants",
    "check_pattern",
    "dh_constants",
    "separated_chain_puma",
    "separated_chain_puma_batch",
    "separated_dh",
    "separated_dh_batch",
    "separated_dh_mapped",
    "separated_dh_mapped_batch",
]
