"""singav.from_dh with vendor tables as printed (standard and modified conventions, joint
offsets and directions, base and tool transforms): a round trip against Pinocchio.

Each table of singav/data/dh_tables.json (KUKA KR 6 R900, ABB IRB 120, UR5e, FANUC LR Mate
200iD, Stäubli TX2-60; sources in the file) gives an arm whose tool pose equals, at the same
controller joint vector q: the table's own forward kinematics (numpy), Pinocchio on the URDF
written from the table, and Pinocchio on a URDF written independently in the vendor's ROS style
(tests/helpers.py: ROS_I, ur_ros2_urdf).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers import ROS_I, regular_configurations, ur_ros2_urdf, vendor_urdf

import singav
from singav.arms.dh_table import DHTable, load_table, table_fk, table_names, table_urdf

VENDOR = {"kuka_kr6_r900": "puma", "abb_irb120": "puma", "ur5e": "ur",
          "fanuc_lrmate200id": "puma", "staubli_tx2_60": "puma"}


def _independent(name: str) -> tuple[pin.Model, int]:
    """Pinocchio's model of the vendor-style URDF of the same arm and its tool frame id."""
    if name == "ur5e":
        text, tool = ur_ros2_urdf(load_table("ur5e")), "tool0"
        root_shift = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, math.pi), np.zeros(3))
    else:
        text, tool = vendor_urdf(name, *ROS_I[name]), "tool0"
        root_shift = pin.SE3.Identity()
    model = pin.buildModelFromXML(text)
    return model, model.getFrameId(tool), root_shift


def test_the_four_required_tables_are_shipped_with_their_sources():
    assert set(VENDOR) <= set(table_names())
    for name in VENDOR:
        t = load_table(name)
        assert t.source and t.convention in ("standard", "modified")
    assert {load_table(n).convention for n in VENDOR} == {"standard", "modified"}


@pytest.mark.parametrize("name", list(VENDOR))
def test_round_trip_against_pinocchio(name):
    table = load_table(name)
    arm = singav.from_dh(name, qd_max=[3.0] * 6)
    assert arm.family.name == VENDOR[name] and arm.name == name
    model, fid, shift = _independent(name)
    data = model.createData()
    rng = np.random.default_rng(0)
    for q in rng.uniform(-math.pi, math.pi, size=(20, 6)):
        ref = table_fk(table, q)
        assert np.max(np.abs(arm.pin_fk(q).homogeneous - ref.homogeneous)) < 1e-12
        assert np.max(np.abs(arm.fk(q).homogeneous - ref.homogeneous)) < 1e-12
        pin.framesForwardKinematics(model, data, q)
        other = shift.actInv(data.oMf[fid]) if name == "ur5e" else data.oMf[fid]
        # the vendor file's rounding (UR: π/2 to ten digits) bounds this comparison
        assert np.max(np.abs(other.homogeneous - ref.homogeneous)) < 1e-8


@pytest.mark.parametrize("name", list(VENDOR))
def test_served_by_a_closed_form_kernel_exactly(name):
    arm = singav.from_dh(name, qd_max=[3.0] * 6)
    s = singav.SeparationSolver(arm, "exact", params="paper")
    assert s.form.single.__name__ in ("separated_dh_mapped", "separated_ur_planar")
    rng = np.random.default_rng(1)
    for q in regular_configurations(arm, 10, seed=2, smin=0.02):
        tw = rng.normal(size=6)
        ref = np.linalg.solve(arm.pin_jacobian(q), tw)
        assert np.linalg.norm(s.joint_velocity(q, tw) - ref) <= 1e-10 * np.linalg.norm(ref)


def test_the_columns_as_printed_give_the_same_arm():
    t = load_table("kuka_kr6_r900")
    a = singav.from_dh(convention="standard", a=t.a, alpha=t.alpha, d=t.d,
                       theta_offset=t.theta_offset, direction=t.direction,
                       tool=t.tool_frame.homogeneous, name="kr6")
    b = singav.from_dh(t)
    q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    assert a.name == "kr6" and a.fk(q).isApprox(b.fk(q), 1e-15)


def test_base_transform_and_directions_are_the_controllers():
    """A table mounted upside down, joint 2 counted the other way: q stays the controller's."""
    t = load_table("abb_irb120")
    base = pin.SE3(pin.rpy.rpyToMatrix(math.pi, 0.0, 0.3), np.array([0.2, 0.1, 2.4]))
    flipped = DHTable(t.convention, t.a, t.alpha, t.d, t.theta_offset,
                      (1, -1, 1, 1, 1, 1), base, t.tool_frame, name="abb_flipped")
    arm = singav.from_dh(flipped, qd_max=[3.0] * 6)
    q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    upright = table_fk(t, q * np.array([1, -1, 1, 1, 1, 1]))
    assert arm.fk(q).isApprox(base * upright, 1e-12)


def test_the_paper_table_call_still_works():
    arm = singav.from_dh(singav.DH(a1=0.05, a2=0.33, a3=0.035, d3=0.0, d4=0.335))
    assert arm.family.name == "puma-dh"


@pytest.mark.parametrize("kwargs,match", [
    ({"convention": "craig", "a": [0] * 6, "alpha": [0] * 6, "d": [0] * 6}, "convention"),
    ({"convention": "standard", "a": [0] * 5, "alpha": [0] * 6, "d": [0] * 6}, "a"),
    ({"convention": "standard", "alpha": [0] * 6, "d": [0] * 6}, r"needs \['a'\]"),
    ({"convention": "standard", "a": [0] * 6, "alpha": [0] * 6, "d": [0] * 6,
      "direction": [1, 1, 2, 1, 1, 1]}, r"direction .* joint 3"),
    ({"convention": "standard", "a": [0] * 6, "alpha": [0] * 6, "d": [0] * 6,
      "base": np.diag([1.0, 1.0, -1.0, 1.0])}, "base"),
    ({"a": [0] * 6}, "convention"),
    ({"dh": "kuka_kr7"}, "unknown DH table"),
])
def test_bad_tables_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        singav.from_dh(**kwargs)


def test_table_urdf_writes_the_controllers_joints():
    text = table_urdf(load_table("kuka_kr6_r900"))
    assert text.count('<axis xyz="0 0 -1.0"/>') == 3  # A1, A4, A6 counted about -z
