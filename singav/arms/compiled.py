"""An arm's kinematics as compiled calls: the tool frame (closed loop) and the Jacobian (baselines).

:func:`compiled_kinematics` gives, once per arm (cached), what the compiled solver steps and the
compiled loops need from the arm:

* ``chain`` — the chain array (:mod:`singav.arms.chain`) folded from the arm's Pinocchio model,
  for every arm of six revolute joints (a family or none): the compiled geometric Jacobian
  :func:`singav.arms.chain.chain_jacobian_into` of the tool point, rows [v; w] in the base
  frame, Pinocchio's ``LOCAL_WORLD_ALIGNED`` Jacobian to rounding (checked against Pinocchio
  when the chain is built, :func:`~singav.arms.chain.verify_chain`, and to 1e-12 in the tests);
  ``None`` for other arms (their baselines run Pinocchio's Jacobian);
* ``fk`` — the family's compiled forward kinematics (:meth:`~singav.arms.family.ArmFamily.
  compiled_fk`), bit for bit :meth:`singav.Arm.fk`; ``None`` for an arm without a family or
  without one (the closed loop then runs in Python).
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav.arms.chain import chain_from_model, verify_chain
from singav.arms.family import CompiledFK

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


class CompiledKinematics(NamedTuple):
    """The compiled kinematics of one arm (module docstring).

    Attributes:
        chain: the chain array of the arm's model (:data:`singav.arms.chain.CHAIN` layout), or
            ``None`` if the arm is not a chain of six revolute joints.
        fk: the tool frame's compiled FK with its constants, or ``None``.
    """

    chain: Array | None
    fk: CompiledFK | None


_CACHE: weakref.WeakKeyDictionary[Arm, CompiledKinematics] = weakref.WeakKeyDictionary()


def compiled_kinematics(arm: Arm) -> CompiledKinematics:
    """The arm's :class:`CompiledKinematics`, built (and its chain verified against Pinocchio)
    at the first call for the arm.
    """
    hit = _CACHE.get(arm)
    if hit is None:
        hit = _CACHE[arm] = CompiledKinematics(_chain(arm), _fk(arm))
    return hit


def _chain(arm: Arm) -> Array | None:
    if arm.n_joints != 6:
        return None
    try:
        # the wrist point is not read by the FK or the Jacobian: a point of axis 6
        chain = chain_from_model(arm.model, arm.joint_ids, arm.tool_frame_id, np.zeros(3))
        verify_chain(chain, arm.model)
    except ValueError:  # not six revolute joints in a chain: Pinocchio's Jacobian serves
        return None
    return chain.data


def _fk(arm: Arm) -> CompiledFK | None:
    # the compiled loops serve six-joint arms; a seven-joint family's own FK is not used here
    if arm.family is None or arm.n_joints != 6:
        return None
    return arm.family.compiled_fk(arm)
