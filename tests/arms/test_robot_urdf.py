"""``singav.robot_urdf``: the catalogue's URDF file and tool frame of each named robot."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import singav


@pytest.mark.parametrize("name", singav.robots())
def test_file_and_frame_build_the_named_arm(name):
    path, tool = singav.robot_urdf(name)
    assert path.is_file() and path.suffix == ".urdf"
    assert pin.buildModelFromUrdf(str(path)).existFrame(tool)
    mine, named = singav.from_urdf(path, tool), singav.load(name)
    assert mine.n_joints == named.n_joints
    rng = np.random.default_rng(3)
    lo, hi = np.maximum(named.q_min, -np.pi), np.minimum(named.q_max, np.pi)
    for q in rng.uniform(lo, hi, (5, named.n_joints)):
        np.testing.assert_allclose(mine.fk(q).homogeneous, named.fk(q).homogeneous, atol=1e-10)


def test_example_robot_data_files_are_its_wheels():
    import example_robot_data

    wheel = example_robot_data.robots_loader.getModelPath("ur_description/urdf/ur5_robot.urdf")
    ur5 = singav.robot_urdf("ur5")
    assert ur5.tool_frame == "tool0" and str(ur5.path).startswith(str(wheel))


@pytest.mark.parametrize("bad", ["ur6", "", 5, None])
def test_unknown_robot_is_refused_listing_the_known_ones(bad):
    with pytest.raises(ValueError, match="unknown robot.*known robots: paper6r"):
        singav.robot_urdf(bad)
