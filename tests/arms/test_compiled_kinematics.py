"""Every shipped arm's compiled kinematics: the tool frame bit for bit the Python FK, the
Jacobian Pinocchio's to 1e-12; the chain's interpreted twins the compiled kernels bit for bit."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import write_urdf

import singav
from singav.arms.chain import (
    _fk,
    _geometry,
    _jacobian,
    chain_fk_kernel,
    chain_jacobian_into,
)
from singav.arms.compiled import compiled_kinematics
from singav.jit import FK_SIGNATURE, compiled_for, interpreted

#: The compiled chain and kernels serve the six-joint arms (seven-joint arms run Pinocchio's
#: Jacobian and the Python loops); the compiled FK comes from a family.
ARMS = [name for name in singav.robots() if singav.load(name).n_joints == 6]
FAMILY_ARMS = [name for name in ARMS if singav.load(name).family is not None]


def _configurations(arm: singav.Arm, n: int, seed: int) -> np.ndarray:
    """n random configurations, every tenth with θ5 = 0 and every seventh with θ3 = 0."""
    Q = arm.random_configurations(n, np.random.default_rng(seed))
    Q[::10, 4] = 0.0
    Q[::7, 2] = 0.0
    return Q


@pytest.mark.parametrize("name", FAMILY_ARMS)
def test_compiled_fk_is_the_python_fk_bit_for_bit(name):
    arm = singav.load(name)
    fk = compiled_kinematics(arm).fk
    assert fk is not None
    kernel = compiled_for(fk.kernel, FK_SIGNATURE)
    R, p = np.empty((3, 3)), np.empty(3)
    for q in _configurations(arm, 2000, 1):
        assert kernel(q, fk.constants, R, p) == 0
        T = arm.fk(q)
        assert np.array_equal(R, T.rotation) and np.array_equal(p, T.translation), q


@pytest.mark.parametrize("name", ARMS)
def test_compiled_jacobian_is_pinocchios(name):
    """The chain's Jacobian (the baselines' compiled steps) equals Pinocchio's
    LOCAL_WORLD_ALIGNED tool Jacobian to 1e-12 (entries in m/rad and rad/rad)."""
    arm = singav.load(name)
    chain = compiled_kinematics(arm).chain
    assert chain is not None
    J = np.empty((6, 6))
    worst = 0.0
    for q in _configurations(arm, 1000, 2):
        chain_jacobian_into(q, chain, J)
        worst = max(worst, float(np.max(np.abs(J - arm.pin_jacobian(q)))))
    assert worst <= 1e-12


def test_an_arm_without_a_family_has_a_jacobian_but_no_compiled_fk(tmp_path):
    path = write_urdf(tmp_path)
    arm = singav.Arm("plain", pin.buildModelFromUrdf(str(path)), "tool", path, family=None)
    ck = compiled_kinematics(arm)
    assert ck.fk is None and ck.chain is not None
    J = np.empty((6, 6))
    for q in arm.random_configurations(50, 3):
        chain_jacobian_into(q, ck.chain, J)
        assert np.max(np.abs(J - arm.pin_jacobian(q))) <= 1e-12
    assert compiled_kinematics(arm) is ck  # built once per arm


@pytest.mark.parametrize("name", ["jaco2", "ur5"])
def test_interpreted_chain_is_the_compiled_chain(name):
    """The load-time checks run the chain's formulas interpreted: the same numbers."""
    arm = singav.load(name)
    c = compiled_kinematics(arm).chain
    R, p = np.empty((3, 3)), np.empty(3)
    for q in _configurations(arm, 60, 4):
        for tool in (True, False):
            a, b = _fk(q, c, tool), interpreted(_fk)(q, c, tool)
            assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
        assert np.array_equal(_jacobian(q, c), interpreted(_jacobian)(q, c))
        assert all(np.array_equal(x, y) for x, y in
                   zip(_geometry(q, c), interpreted(_geometry)(q, c), strict=True))
        assert chain_fk_kernel(q, c, R, p) == 0
        assert np.array_equal(R, interpreted(_fk)(q, c, True)[0])


def test_seven_joint_arms_have_no_compiled_chain():
    """A seven-joint arm has neither compiled chain nor compiled FK (the Python loops and
    Pinocchio's Jacobian serve it), so nothing six-joint runs on it."""
    for name in singav.robots():
        arm = singav.load(name)
        if arm.n_joints != 6:
            ck = compiled_kinematics(arm)
            assert ck.chain is None and ck.fk is None, name
