"""SRS-pattern detection and the extracted geometry, on the iiwa URDF and on variants written here
(a rotated base, negated axes, axes written along y, joint zero offsets, a tool offset), and
the refusals, each naming its condition and by how much."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from singav.arms.srs import iiwa_urdf
from singav.arms.srs import kinematics as K
from singav.arms.srs.pattern import (
    ANGLE_TOL,
    DIST_TOL,
    check_srs_axes,
    check_srs_model,
    srs_geometry,
)
from singav.exceptions import PatternError

J = iiwa_urdf.JOINTS
HP = math.pi / 2


def _model(text: str) -> pin.Model:
    return pin.buildModelFromXML(text)


def _joints(**changes) -> tuple:
    """JOINTS with joint i (1-based key j<i>) replaced by (xyz, rpy) given as a pair."""
    out = list(J)
    for key, (xyz, rpy) in changes.items():
        i = int(key[1:]) - 1
        out[i] = (xyz, rpy, *J[i][2:])
    return tuple(out)


def _turned(rpy: tuple, angle: float) -> tuple:
    """The rpy of R(rpy) Rz(angle): the child frame turned about the joint's own axis."""
    R = pin.rpy.rpyToMatrix(*rpy) @ pin.rpy.rpyToMatrix(0.0, 0.0, angle)
    return tuple(float(x) for x in pin.rpy.matrixToRpy(R))


def _mounted(text: str, xyz: tuple, rpy: tuple) -> str:
    """The URDF with a new root link ``world`` and a fixed mount joint to iiwa_link_0."""
    mount = (f'  <link name="world"/>\n  <joint name="mount" type="fixed"><parent link="world"/>'
             f'<child link="iiwa_link_0"/><origin xyz="{" ".join(map(repr, xyz))}" '
             f'rpy="{" ".join(map(repr, rpy))}"/></joint>')
    return text.replace('<robot name="iiwa14">', '<robot name="iiwa14">\n' + mount, 1)


def _negated(text: str, joint: int) -> str:
    """The URDF with joint ``joint``'s axis written as 0 0 -1."""
    head, tail = text.split(f'<joint name="iiwa_joint_{joint}"', 1)
    return head + f'<joint name="iiwa_joint_{joint}"' + tail.replace(
        '<axis xyz="0 0 1"/>', '<axis xyz="0 0 -1"/>', 1)


def _y_axes_urdf() -> str:
    """An iiwa written the other common way: every frame upright (rpy 0), axes along z and
    ±y (z, y, z, -y, z, y, z), joint origins straight up; no inertias (kinematics only)."""
    z = [0.1575, 0.2025, 0.2045, 0.2155, 0.1845, 0.2155, 0.081]
    axes = ["0 0 1", "0 1 0", "0 0 1", "0 -1 0", "0 0 1", "0 1 0", "0 0 1"]
    out = ['<robot name="iiwa_y">', '<link name="b"/>']
    for i in range(7):
        parent = "b" if i == 0 else f"l{i}"
        out += [f'<link name="l{i + 1}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" '
                f'ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>',
                f'<joint name="j{i + 1}" type="revolute"><parent link="{parent}"/>'
                f'<child link="l{i + 1}"/><origin xyz="0 0 {z[i]}" rpy="0 0 0"/>'
                f'<axis xyz="{axes[i]}"/><limit lower="-3" upper="3" velocity="1" effort="1"/>'
                f'</joint>']
    out += ['<link name="tool0"/>', '<joint name="jt" type="fixed"><parent link="l7"/>'
            '<child link="tool0"/><origin xyz="0 0 0.045" rpy="0 0 0"/></joint>', "</robot>"]
    return "\n".join(out)


def _agrees_with_pinocchio(model: pin.Model, geom, n: int = 300, seed: int = 1) -> None:
    """Canonical FK and Jacobian equal Pinocchio's at n random q (1e-12)."""
    data = model.createData()
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.uniform(-math.pi, math.pi, 7)
        pin.framesForwardKinematics(model, data, q)
        ref = data.oMf[geom.frame_id]
        R, p = K.fk(geom, q)
        np.testing.assert_allclose(p, ref.translation, rtol=0, atol=1e-12)
        np.testing.assert_allclose(R, ref.rotation, rtol=0, atol=1e-12)
        Jr = pin.computeFrameJacobian(model, data, q, geom.frame_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(K.jacobian(geom, q), Jr, rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def iiwa():
    model = _model(iiwa_urdf.urdf_text())
    return model, check_srs_model(model, "tool0")


# ----------------------------------------------------------------------------- the iiwa
def test_iiwa_geometry(iiwa):
    model, g = iiwa
    np.testing.assert_array_equal(g.signs, [1, 1, 1, -1, 1, 1, 1])
    assert np.all(g.offsets == 0.0)  # the URDF's rounding of π/2 in its rpy (6e-17) taken as 0
    assert abs(g.d_se - 0.42) < 1e-15 and abs(g.d_ew - 0.40) < 1e-15
    np.testing.assert_allclose(g.shoulder, [0, 0, 0.36], atol=1e-15)
    np.testing.assert_array_equal(g.tool_offset, [0.0, 0.0, g.tool_offset[2]])
    assert abs(g.tool_offset[2] - 0.126) < 1e-15
    assert g.constants[K.ON_AXIS] == 1.0
    np.testing.assert_allclose(g.base_rotation, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(g.tool_rotation, np.eye(3), atol=1e-15)
    assert g.joint_ids == tuple(range(1, 8)) and g.frame_id == model.getFrameId("tool0")
    assert g.angle_dev < 1e-15 and g.dist_dev < 1e-15
    assert g.rho_min == pytest.approx(0.02, abs=1e-15) and g.rho_max == pytest.approx(0.82)


def test_iiwa_agrees_with_pinocchio(iiwa):
    _agrees_with_pinocchio(*iiwa)


# ----------------------------------------------------------------------------- variants
VARIANTS = {
    "rotated base": lambda: _mounted(iiwa_urdf.urdf_text(), (0.3, -0.2, 0.8), (0.4, -1.1, 2.3)),
    "axis 3 negated": lambda: _negated(iiwa_urdf.urdf_text(), 3),
    "axes 1, 4, 6 negated": lambda: _negated(_negated(_negated(iiwa_urdf.urdf_text(), 1), 4), 6),
    "axes along y": _y_axes_urdf,
    "zero offsets": lambda: iiwa_urdf.urdf_text(joints=_joints(
        j1=(J[0][0], _turned(J[0][1], 0.3)), j2=(J[1][0], _turned(J[1][1], -0.7)),
        j3=(J[2][0], _turned(J[2][1], 1.1)), j4=(J[3][0], _turned(J[3][1], 0.9)),
        j5=(J[4][0], _turned(J[4][1], -2.0)), j6=(J[5][0], _turned(J[5][1], 0.4)),
        j7=(J[6][0], _turned(J[6][1], 2.5)))),
    "tool offset": lambda: iiwa_urdf.urdf_text(flange=(0.03, -0.02, 0.1),
                                               flange_rpy=(0.2, -0.4, 1.0)),
}


@pytest.mark.parametrize("name", list(VARIANTS))
def test_variants_are_detected_and_agree_with_pinocchio(name):
    model = _model(VARIANTS[name]())
    g = check_srs_model(model, "tool0")
    assert abs(g.d_se - 0.42) < 1e-14 and abs(g.d_ew - 0.40) < 1e-14
    _agrees_with_pinocchio(model, g)


def test_variant_signs_offsets_and_tool():
    """The extraction finds what the variants changed."""
    g = check_srs_model(_model(VARIANTS["axis 3 negated"]()), "tool0")
    np.testing.assert_array_equal(g.signs, [1, 1, -1, -1, 1, 1, 1])
    g = check_srs_model(_model(VARIANTS["axes along y"]()), "tool0")
    np.testing.assert_array_equal(g.signs, [1, 1, 1, -1, 1, 1, 1])
    assert np.max(np.abs(g.offsets)) == 0.0  # no rpy: the zero pose exactly canonical
    g = check_srs_model(_model(VARIANTS["zero offsets"]()), "tool0")
    assert np.max(np.abs(g.offsets[1:6])) > 0.3  # the turned joints' zero poses
    assert np.all(np.abs(g.offsets) <= math.pi / 2 + 1e-12)  # free signs keep |o| ≤ π/2
    g = check_srs_model(_model(VARIANTS["tool offset"]()), "tool0")
    assert g.constants[K.ON_AXIS] == 0.0
    # link 7's frame is the canonical one on the iiwa: t = flange + joint 7's 0.081 m from W
    np.testing.assert_allclose(g.tool_offset, [0.03, -0.02, 0.181], atol=1e-15)
    np.testing.assert_allclose(g.tool_rotation, pin.rpy.rpyToMatrix(0.2, -0.4, 1.0), atol=1e-15)
    g = check_srs_model(_model(VARIANTS["rotated base"]()), "tool0")
    np.testing.assert_allclose(g.base_rotation[:, 2], pin.rpy.rpyToMatrix(0.4, -1.1, 2.3)[:, 2],
                               atol=1e-15)  # z0 = axis 1


# ----------------------------------------------------------------------------- refusals
REFUSALS = {
    "shoulder offset": (lambda: iiwa_urdf.urdf_text(joints=_joints(
        j3=((0.01, 0.2045, 0.0), J[2][1]))), "axes 1, 2, 3 do not meet (no spherical shoulder): "
                                             "10 mm apart"),
    "non-spherical wrist": (lambda: iiwa_urdf.urdf_text(joints=_joints(
        j7=((0.0032, 0.081, 0.0), J[6][1]))), "axes 5, 6, 7 do not meet (no spherical wrist): "
                                              "3.2 mm apart (tolerance 1e-09 m)"),
    "elbow offset": (lambda: iiwa_urdf.urdf_text(joints=_joints(
        j4=((0.005, 0.0, 0.2155), J[3][1]))), "axes 3, 4, 5 do not meet"),
    "tilted axis 2": (lambda: iiwa_urdf.urdf_text(joints=_joints(
        j2=(J[1][0], (HP + 0.01, 0.0, math.pi)))), "axes 1 and 2 are not perpendicular: off by "
                                                  "0.01 rad"),
    "equal arm lengths": (lambda: iiwa_urdf.urdf_text(joints=_joints(
        j5=((0.0, 0.2045, 0.0), J[4][1]))), "degenerate: |d_se - d_ew|"),
    "6 joints": (lambda: iiwa_urdf.urdf_text().replace(
        '<joint name="iiwa_joint_7" type="revolute">', '<joint name="iiwa_joint_7" type="fixed">'),
        "6 joints support 'tool0', expected 7"),
    "a prismatic joint": (lambda: iiwa_urdf.urdf_text().replace(
        '<joint name="iiwa_joint_5" type="revolute">',
        '<joint name="iiwa_joint_5" type="prismatic">'), "joint 'iiwa_joint_5' (JointModelPZ) is "
                                                         "not a one-DOF revolute joint"),
}


@pytest.mark.parametrize("name", list(REFUSALS))
def test_refusals_name_the_condition(name):
    text, message = REFUSALS[name]
    with pytest.raises(PatternError, match="not an SRS arm") as err:
        check_srs_model(_model(text()), "tool0")
    assert message in str(err.value), str(err.value)


def test_unknown_frame_and_bad_arguments(iiwa):
    model, _ = iiwa
    with pytest.raises(ValueError, match="no frame 'flange'"):
        check_srs_model(model, "flange")
    with pytest.raises(ValueError, match="angle_tol"):
        check_srs_model(model, "tool0", angle_tol=0.0)
    with pytest.raises(ValueError, match="axis 2 is not a unit vector"):
        check_srs_axes(np.vstack([[0, 0, 1], [0, 2, 0], np.eye(3)[[2, 1, 2, 1, 2]]]),
                       np.zeros((7, 3)))


def test_tolerances_accept_a_small_deviation_and_report_it():
    """A wrist 1e-10 m off: accepted by the default 1e-9 m, reported; refused at 1e-11 m."""
    text = iiwa_urdf.urdf_text(joints=_joints(j7=((1e-10, 0.081, 0.0), J[6][1])))
    g = check_srs_model(_model(text), "tool0")
    assert 0.9e-10 < g.dist_dev < 1.1e-10
    assert DIST_TOL == 1e-9 and ANGLE_TOL == 1e-9
    with pytest.raises(PatternError, match="axes 5, 6, 7 do not meet"):
        check_srs_model(_model(text), "tool0", dist_tol=1e-11)


def test_geometry_from_numbers_equals_the_urdf(iiwa):
    """srs_geometry with the iiwa's numbers gives the URDF's kinematics (to its rounding)."""
    _, g = iiwa
    h = srs_geometry(0.42, 0.40, shoulder=(0, 0, 0.36), signs=(1, 1, 1, -1, 1, 1, 1),
                     tool_offset=(0, 0, 0.126))
    rng = np.random.default_rng(4)
    for _ in range(100):
        q = rng.uniform(-math.pi, math.pi, 7)
        np.testing.assert_allclose(K.fk(h, q)[1], K.fk(g, q)[1], atol=1e-14)
        np.testing.assert_allclose(K.jacobian(h, q), K.jacobian(g, q), atol=1e-14)
    with pytest.raises(ValueError, match="must differ"):
        srs_geometry(0.4, 0.4)
    with pytest.raises(ValueError, match="signs must be ±1"):
        srs_geometry(0.42, 0.4, signs=(1, 1, 1, 0, 1, 1, 1))
    with pytest.raises(ValueError, match="base_rotation must be a rotation"):
        srs_geometry(0.42, 0.4, base_rotation=2 * np.eye(3))
