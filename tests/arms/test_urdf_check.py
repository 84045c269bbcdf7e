"""singav.arms.urdf_check.serial_chain: what it accepts, what it locks, one test per refusal.

Every URDF is written by the test: a six-joint arm (paper6r-like dimensions, axes z) whose
joints can be retyped, re-parented, doubled or given a mimic tag (grippers: tests/arms/
test_locking.py).
"""

from __future__ import annotations

import pytest
from helpers import ARM, write_urdf

from singav.arms.chain import chain_from_model, verify_chain
from singav.arms.files import urdf_dir
from singav.arms.urdf_check import load_chain, serial_chain


# ----------------------------------------------------------------------------- accepted
def test_accepts_the_written_arm_and_folds_it_into_a_chain(tmp_path):
    sc = serial_chain(write_urdf(tmp_path), "tool")
    assert sc.joint_names == ("j1", "j2", "j3", "j4", "j5", "j6")
    assert sc.root_link == "base" and sc.tool_frame == "tool"
    assert sc.model.frames[sc.tool_frame_id].name == "tool"
    chain = chain_from_model(sc.model, sc.joint_ids, sc.tool_frame_id)
    check = verify_chain(chain, sc.model)
    assert max(check.fk_rotation, check.fk_position, check.jacobian) < 1e-14


def test_accepts_continuous_joints_and_fixed_joints_between(tmp_path):
    """Continuous joints (Pinocchio nq = 2) are accepted; a fixed joint inside the chain too."""
    joints = [*ARM[:3], ("j3_fixed", "l3", "l3b", "0.01 0 0", "0 0 0.2"),
              ("j4", "l3b", "l4", "0.01 0.43 0", "-1.5707963267948966 0 0"), *ARM[4:]]
    path = write_urdf(tmp_path, types={"j4": "continuous", "j6": "continuous",
                                       "j3_fixed": "fixed"}, joints=joints)
    sc = serial_chain(path, "tool")
    assert sc.continuous == (False, False, False, True, False, True)
    assert sc.model.nq == 8  # 4 revolute + 2 continuous (cos, sin)
    verify_chain(chain_from_model(sc.model, sc.joint_ids, sc.tool_frame_id), sc.model)


def test_load_chain_checks_and_verifies(tmp_path):
    loaded = load_chain(write_urdf(tmp_path), "tool")
    assert loaded.serial.joint_names[5] == "j6"
    assert loaded.check.n_configurations == 6 and loaded.check.jacobian < 1e-14
    with pytest.raises(ValueError, match=r"joint 'j2' \(moving joint 2 .*\) is prismatic"):
        load_chain(write_urdf(tmp_path, types={"j2": "prismatic"}), "tool")


def test_accepts_the_shipped_urdfs():
    for name in ("paper6r", "puma560"):
        sc = serial_chain(urdf_dir() / f"{name}.urdf", "tool")
        assert sc.joint_names == tuple(f"joint{i}" for i in range(1, 7))


# ----------------------------------------------------------------------------- refused
def test_refuses_a_path_that_is_not_a_str_or_pathlike():
    with pytest.raises(ValueError, match="path must be a str or os.PathLike, got int"):
        serial_chain(42, "tool")


def test_refuses_a_missing_file(tmp_path):
    with pytest.raises(ValueError, match="no URDF file at .*missing.urdf"):
        serial_chain(tmp_path / "missing.urdf", "tool")


def test_refuses_a_tool_frame_that_is_not_a_str(tmp_path):
    with pytest.raises(ValueError, match="tool_frame must be a str .*got NoneType"):
        serial_chain(write_urdf(tmp_path), None)


def test_refuses_a_missing_frame_and_lists_some(tmp_path):
    with pytest.raises(ValueError, match="no frame named 'flange'; its links are 'base', 'l1'"):
        serial_chain(write_urdf(tmp_path), "flange")


def test_refuses_a_file_that_is_not_xml(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text("<robot><link name='a'></robot>")
    with pytest.raises(ValueError, match="not a readable URDF .XML error"):
        serial_chain(path, "a")


def test_refuses_xml_that_is_not_a_urdf(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text("<sdf version='1.6'/>")
    with pytest.raises(ValueError, match=r"root element <sdf>, expected <robot>"):
        serial_chain(path, "a")


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_refuses_a_prismatic_joint(tmp_path, n):
    path = write_urdf(tmp_path, types={f"j{n}": "prismatic"})
    with pytest.raises(ValueError, match=rf"joint 'j{n}' \(moving joint {n} on the path from the "
                                         r"root link 'base' to the tool frame 'tool'\) is "
                                         "prismatic: only revolute or continuous joints are "
                                         "supported on the arm's path"):
        serial_chain(path, "tool")


def test_refuses_a_planar_joint(tmp_path):
    path = write_urdf(tmp_path, types={"j2": "planar"})
    with pytest.raises(ValueError, match=r"joint 'j2' \(moving joint 2 .*\) is planar: only "
                                         "revolute or continuous"):
        serial_chain(path, "tool")


def test_refuses_a_floating_joint(tmp_path):
    path = write_urdf(tmp_path, types={"j1": "floating"})
    with pytest.raises(ValueError, match=r"joint 'j1' \(moving joint 1 .*\) is floating: only "
                                         "revolute or continuous"):
        serial_chain(path, "tool")


def test_refuses_a_mimic_joint(tmp_path):
    """Pinocchio ignores <mimic> (j6 would move freely): the XML is read for it."""
    path = write_urdf(tmp_path, mimic={"j6": "j4"})
    with pytest.raises(ValueError, match=r"joint 'j6' \(moving joint 6 .*\) mimics joint 'j4': "
                                         "mimic joints are not supported on the arm's path"):
        serial_chain(path, "tool")


def test_refuses_an_unknown_joint_type(tmp_path):
    path = write_urdf(tmp_path, types={"j3": "spherical"})
    with pytest.raises(ValueError, match="joint 'j3' has the unknown type 'spherical'"):
        serial_chain(path, "tool")


def test_refuses_fewer_than_six_joints(tmp_path):
    path = write_urdf(tmp_path, types={"j5": "fixed"})
    with pytest.raises(ValueError, match=r"expected at least 6 revolute or continuous joints on "
                                         r"the path from the root link 'base' to the tool frame "
                                         r"'tool', found 5: \['j1', 'j2', 'j3', 'j4', 'j6'\]"):
        serial_chain(path, "tool")


def test_accepts_more_than_six_joints(tmp_path):
    joints = [*ARM, ("j7", "l6", "l7", "0 0 0.05", "1.5707963267948966 0 0")]
    path = write_urdf(tmp_path, joints=joints,
                      extra='  <joint name="t7" type="fixed"><parent link="l7"/>'
                            '<child link="tip"/></joint>\n  <link name="tip"/>')
    sc = serial_chain(path, "tip")
    assert sc.joint_names == ("j1", "j2", "j3", "j4", "j5", "j6", "j7") and sc.locked == {}
    assert sc.model.nv == 7


def test_locks_a_branch_hung_from_the_base(tmp_path):
    """The wrist hung from the base: joints 1-3 are off the path, locked; three are left."""
    path = write_urdf(tmp_path, parents={"j4": "base"})
    with pytest.raises(ValueError, match=r"expected at least 6 .* found 3: \['j4', 'j5', 'j6'\] "
                                         r"\(3 joints off it locked\)"):
        serial_chain(path, "tool")


def test_locks_a_side_branch(tmp_path):
    """A seventh joint hung from link 3 beside the wrist is locked; the arm keeps six joints."""
    path = write_urdf(tmp_path, extra=(
        '  <link name="side"/><joint name="side_joint" type="revolute"><parent link="l3"/>'
        '<child link="side"/><axis xyz="1 0 0"/>'
        '<limit lower="-1" upper="1" velocity="1" effort="1"/></joint>'))
    sc = serial_chain(path, "tool", locked={"side_joint": 0.5})
    assert sc.joint_names == ("j1", "j2", "j3", "j4", "j5", "j6")
    assert sc.locked == {"side_joint": 0.5} and sc.model.nv == 6


def test_a_tool_frame_above_the_last_joint_leaves_too_few(tmp_path):
    with pytest.raises(ValueError, match=r"tool frame 'l3', found 3: \['j1', 'j2', 'j3'\] \(3 "
                                         r"joints off it locked\)"):
        serial_chain(write_urdf(tmp_path), "l3")


def test_refuses_the_base_as_tool_frame():
    """paper6r with the tool at its base link (the twist error was 100 %)."""
    with pytest.raises(ValueError, match=r"tool frame 'base_link', found 0: \[\] \(6 joints "
                                         r"off it locked\)"):
        serial_chain(urdf_dir() / "paper6r.urdf", "base_link")

