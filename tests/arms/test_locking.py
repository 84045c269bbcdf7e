"""Grippers and extra joints: every joint off the arm's path is locked, with one line saying
which; a prismatic or mimic joint on the path is refused by name (singav.arms.locking).

Every URDF is written by the test (the six-joint arm of tests/helpers.py with fingers added).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import finger, write_urdf

import singav
from singav.arms.urdf_check import serial_chain

#: A parallel gripper below the tool link: a prismatic finger and its mimic twin, and an
#: independent revolute finger; and a revolute joint hung from link 3 (a branch off the path).
GRIPPER = "\n".join([finger("finger_l", "tool"), finger("finger_r", "tool", mimic="finger_l"),
                     finger("thumb", "tool", kind="revolute", axis="1 0 0"),
                     finger("side", "l3", kind="revolute", axis="1 0 0")])
OFF_PATH = ("finger_l", "finger_r", "thumb", "side")


def _arm_with(tmp_path, extra=GRIPPER):
    return write_urdf(tmp_path, extra=extra)


def test_fingers_and_branches_are_locked_and_named(tmp_path, caplog):
    """The arm keeps its six joints and its family; the one line names the four locked
    joints; the tool frame's pose and Jacobian are those of the URDF without the gripper."""
    path = _arm_with(tmp_path)
    with caplog.at_level("WARNING", logger="singav.arms"):
        arm = singav.from_urdf(path, "tool")
    assert arm.n_joints == 6 and arm.family is not None and arm.family.name == "puma"
    assert arm.locked == dict.fromkeys(OFF_PATH, 0.0)
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 1 and "locked 4 joints off the arm's path" in lines[0]
    assert all(f"'{n}' = 0" in lines[0] for n in OFF_PATH)
    (tmp_path / "bare").mkdir()
    bare = singav.from_urdf(write_urdf(tmp_path / "bare"), "tool")
    q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    assert arm.pin_fk(q).isApprox(bare.pin_fk(q), 1e-14)
    assert np.abs(arm.pin_jacobian(q) - bare.pin_jacobian(q)).max() < 1e-14
    qd = singav.SeparationSolver(arm, "exact").joint_velocity(q, np.ones(6) * 0.1)
    assert np.abs(arm.pin_jacobian(q) @ qd - 0.1).max() < 1e-12


def test_locked_values_are_used(tmp_path):
    """A finger locked at 0.03 m sits there: its link's placement in the reduced model."""
    path = _arm_with(tmp_path)
    sc = serial_chain(path, "tool", locked={"finger_l": 0.03, "thumb": 0.5})
    assert sc.locked == {"finger_l": 0.03, "finger_r": 0.0, "thumb": 0.5, "side": 0.0}
    m = sc.model
    data = m.createData()
    pin.framesForwardKinematics(m, data, pin.neutral(m))
    tool = data.oMf[m.getFrameId("tool")]
    fl = data.oMf[m.getFrameId("finger_l_link")]
    local = tool.actInv(fl).translation
    assert np.allclose(local, [0.0, 0.03, 0.05], atol=1e-14)
    th = tool.actInv(data.oMf[m.getFrameId("thumb_link")]).rotation
    assert np.allclose(th, pin.utils.rotate("x", 0.5), atol=1e-14)


def test_locked_refuses_names_on_the_path_unknown_and_bad_values(tmp_path):
    path = _arm_with(tmp_path)
    with pytest.raises(ValueError, match=r"joint 'j3' is on the arm's path"):
        serial_chain(path, "tool", locked={"j3": 0.1})
    with pytest.raises(ValueError, match=r"locked names 'nope', which is not a moving joint"):
        serial_chain(path, "tool", locked={"nope": 0.1})
    with pytest.raises(ValueError, match=r"locked\['thumb'\] must be a real number"):
        serial_chain(path, "tool", locked={"thumb": "x"})
    with pytest.raises(ValueError, match=r"locked must be a mapping"):
        serial_chain(path, "tool", locked=[("thumb", 0.1)])


def test_a_prismatic_joint_on_the_path_is_the_named_blocker(tmp_path):
    """The tool frame on the finger: the finger is on the path, refused as prismatic."""
    path = _arm_with(tmp_path)
    with pytest.raises(ValueError, match=r"joint 'finger_l' \(moving joint 7 on the path from "
                                         r"the root link 'base' to the tool frame "
                                         r"'finger_l_link'\) is prismatic"):
        singav.from_urdf(path, "finger_l_link")


def test_a_mimic_joint_on_the_path_is_refused(tmp_path):
    extra = finger("wrist_m", "tool", kind="revolute", mimic="j4", axis="1 0 0")
    path = _arm_with(tmp_path, extra)
    with pytest.raises(ValueError, match=r"joint 'wrist_m' \(moving joint 7 .*\) mimics joint "
                                         r"'j4': mimic joints are not supported on the arm's "
                                         "path"):
        singav.from_urdf(path, "wrist_m_link")
    arm = singav.from_urdf(path, "tool")  # off the path it is locked like any finger
    assert arm.locked == {"wrist_m": 0.0}


def test_the_panda_loads_with_its_fingers_locked_and_the_z1_with_its_gripper():
    """example-robot-data's Panda: refused for its finger before; now 7 joints, baseline-only
    (the reason names the number of joints), fingers locked; the Z1 by the same mechanism."""
    from singav.arms.catalogue import baseline_arm_path

    arm = singav.from_urdf(baseline_arm_path("panda"), "panda_hand_tcp")
    assert arm.n_joints == 7 and arm.family is None
    assert set(arm.locked) == {"panda_finger_joint1", "panda_finger_joint2"}
    assert "serves 6-joint arms, this one has 7" in arm.no_family_reason
    with pytest.raises(singav.PatternError, match=r"no arm family separates this arm \(puma: "
                                                  r"serves 6-joint arms, this one has 7"):
        singav.SeparationSolver(arm)
    z1 = singav.load("z1")
    assert z1.locked == {"jointGripper": 0.0} and z1.family.name == "ur"
