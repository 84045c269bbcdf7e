"""PUMA-pattern check of URDF arms (singav.from_urdf)."""

from __future__ import annotations

import example_robot_data as erd
import numpy as np
import pytest

import singav
from singav.arms.puma import PumaCoordinateFree
from singav.arms.urdf_check import serial_chain


def test_ur5_refused_by_puma_with_reason_then_served_by_ur():
    ur5 = erd.load("ur5")
    ids = serial_chain(ur5.urdf, "tool0").joint_ids
    with pytest.raises(ValueError, match=r"axes 4-6 do not meet.*\d+(\.\d+)? m"):
        PumaCoordinateFree.detect(ur5.model, ids)
    assert singav.from_urdf(ur5.urdf, "tool0").family.name == "ur"


def test_pattern_error_is_singav_error():
    with pytest.raises(singav.PatternError):
        PumaCoordinateFree.detect(erd.load("ur5").model, tuple(range(1, 7)))


def test_jaco2_loads_as_pattern_arm():
    arm = singav.load("jaco2")
    assert not arm.family.closed_form and arm.family.pattern.a2 == pytest.approx(0.41, abs=1e-9)
    assert arm.model.nq == 9 and arm.model.nv == 6  # continuous joints as (cos, sin)
    q = np.array([0.3, 2.0, 1.5, -0.4, 2.5, 0.7])
    assert np.allclose(arm.from_pinocchio(arm.to_pinocchio(q)), q, atol=1e-15)
    assert arm.tool_frame == "j2s6s200_end_effector"


def test_missing_file_and_frame(tmp_path):
    with pytest.raises(ValueError, match="no URDF"):
        singav.from_urdf(tmp_path / "none.urdf", "tool")
    with pytest.raises(ValueError, match="frame"):
        singav.from_urdf(singav.load("paper6r").urdf_path, "flange")


def test_pattern_arm_ik_is_numerical_and_exact():
    arm = singav.load("jaco2")
    rng = np.random.default_rng(0)
    for q in arm.random_configurations(20, rng):
        T = arm.fk(q)
        sols = arm.ik(T, q_ref=q + 0.05)
        assert sols.shape == (1, 6)
        assert np.abs(arm.fk(sols[0]).homogeneous - T.homogeneous).max() <= 1e-10
