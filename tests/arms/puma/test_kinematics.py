"""Closed-form kinematics (eqs. 2-14) against Pinocchio on the shipped URDFs."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest
from helpers import singular_configuration

import singav
from singav import kinematics

N = 1000


def test_fk_matches_pinocchio(arm):
    for q in arm.random_configurations(N, 1):
        T, Tp = arm.fk(q), arm.pin_fk(q)
        assert np.abs(T.homogeneous - Tp.homogeneous).max() <= 1e-12


def test_dh_frames_are_joint_frames(arm):
    """Joint i's frame in the URDF is the modified-DH frame {i}."""
    for q in arm.random_configurations(200, 2):
        pin.forwardKinematics(arm.model, arm.data, q)
        for i, T in enumerate(kinematics.dh_frames(arm.family.dh, q)):
            assert np.abs(T.homogeneous - arm.data.oMi[i + 1].homogeneous).max() <= 1e-12


def test_jacobian_matches_pinocchio(arm):
    for q in arm.random_configurations(N, 3):
        assert np.abs(arm.jacobian(q) - arm.pin_jacobian(q)).max() <= 1e-12


def test_jacobian_with_tool_offset_matches_finite_differences(arm):
    """A tool offset d6 ≠ 0 shifts the linear rows; check against central differences of FK."""
    d = arm.family.dh
    dh = singav.DH(d.a1, d.a2, d.a3, d.d3, d.d4, d6=0.12)
    h = 1e-6
    for q in arm.random_configurations(50, 4):
        J = kinematics.jacobian(dh, q)
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            Tp, Tm = kinematics.fk(dh, q + e), kinematics.fk(dh, q - e)
            v = (Tp.translation - Tm.translation) / (2 * h)
            w = pin.log3(Tp.rotation @ Tm.rotation.T) / (2 * h)
            assert np.allclose(J[:3, j], v, atol=1e-8)
            assert np.allclose(J[3:, j], w, atol=1e-8)


def test_wrist_blocks_and_determinants(arm):
    for q in arm.random_configurations(N, 5):
        J11, J21, J22 = arm.family.wrist_blocks(arm, q)
        k1, k2, k3 = arm.factors(q)
        J = arm.jacobian(q)
        assert np.abs(J[:3, :3] - J11).max() <= 1e-15 and np.abs(J[:3, 3:]).max() == 0.0
        assert np.abs(J[3:, :3] - J21).max() == 0.0 and np.abs(J[3:, 3:] - J22).max() == 0.0
        assert abs(np.linalg.det(J11) - arm.family.dh.a2 * k1 * k2) <= 1e-12
        assert abs(np.linalg.det(J22) + k3) <= 1e-12
        assert abs(np.linalg.det(J) + arm.family.dh.a2 * k1 * k2 * k3) <= 1e-12


def test_factors_match_paper_definitions(arm):
    d = arm.family.dh
    for q in arm.random_configurations(100, 6):
        k = arm.factors(q)
        assert k[0] == pytest.approx(
            d.a1 + d.a2 * np.cos(q[1]) + d.a3 * np.cos(q[1] + q[2]) - d.d4 * np.sin(q[1] + q[2]),
            abs=1e-15)
        assert k[1] == pytest.approx(d.a3 * np.sin(q[2]) + d.d4 * np.cos(q[2]), abs=1e-15)
        assert k[2] == pytest.approx(np.sin(q[4]), abs=1e-15)


def _pose_err(A: pin.SE3, B: pin.SE3) -> float:
    return float(np.abs(A.homogeneous - B.homogeneous).max())


def test_ik_roundtrip_and_original_among_solutions(arm):
    for q in arm.random_configurations(N, 7):
        T = arm.fk(q)
        S = arm.ik(T)
        assert 1 <= len(S) <= 8 and np.all(np.isfinite(S))
        assert np.all(S > -np.pi) and np.all(S <= np.pi)
        for s in S:
            assert _pose_err(arm.fk(s), T) <= 1e-10
        assert np.min(np.abs(kinematics.wrap(S - q)).max(axis=1)) <= 1e-8


@pytest.mark.parametrize("which", ["k1", "k2", "k3", "k1k2", "k1k3", "k2k3", "k1k2k3"])
def test_ik_at_exact_singularities(arm, which):
    rng = np.random.default_rng(8)
    for _ in range(100):
        q = singular_configuration(arm, which, rng)
        k = arm.factors(q)
        for f in ("k1", "k2", "k3"):
            if f in which:
                assert abs(k[int(f[1]) - 1]) <= 1e-15
        T = arm.fk(q)
        S = arm.ik(T, q_ref=q)
        assert len(S) >= 1 and np.all(np.isfinite(S))
        for s in S:
            assert _pose_err(arm.fk(s), T) <= 1e-10


def test_ik_unreachable_returns_empty(arm):
    far = pin.SE3(np.eye(3), np.array([5.0, 0.0, 0.0]))
    S = arm.ik(far)
    assert S.shape == (0, 6)


def test_ik_nearest_respects_limits_and_reference(arm):
    for q in arm.random_configurations(200, 9):
        s = arm.ik_nearest(arm.fk(q), q)
        assert arm.within_limits(s)
        assert np.abs(s - q).max() <= 1e-8


def test_ik_nearest_unreachable_raises(arm):
    with pytest.raises(singav.UnreachablePose):
        arm.ik_nearest(pin.SE3(np.eye(3), np.array([0.0, 0.0, 9.0])), np.zeros(6))


def test_euler_zyx_roundtrip():
    rng = np.random.default_rng(10)
    for _ in range(1000):
        ang = rng.uniform([-np.pi, -np.pi / 2 + 1e-3, -np.pi], [np.pi, np.pi / 2 - 1e-3, np.pi])
        R = singav.rotation_zyx(ang)
        assert np.allclose(R, kinematics.rot_z(ang[0]) @ kinematics.rot_y(ang[1])
                           @ kinematics.rot_x(ang[2]), atol=1e-15)
        assert np.allclose(singav.euler_zyx(R), ang, atol=1e-12)
        assert np.allclose(singav.rotation_zyx(singav.euler_zyx(R)), R, atol=1e-14)


def test_euler_zyx_gimbal_lock_still_inverts():
    for b in (np.pi / 2, -np.pi / 2):
        R = singav.rotation_zyx([0.4, b, -0.3])
        assert np.allclose(singav.rotation_zyx(singav.euler_zyx(R)), R, atol=1e-12)


def test_euler_rate_matrix_against_finite_differences():
    rng = np.random.default_rng(11)
    h = 1e-6
    for _ in range(200):
        ang = rng.uniform(-1.2, 1.2, 3)
        rate = rng.normal(size=3)
        Rp = singav.rotation_zyx(ang + h * rate)
        Rm = singav.rotation_zyx(ang - h * rate)
        w = pin.log3(Rp @ Rm.T) / (2 * h)
        assert np.allclose(kinematics.euler_rate_matrix(ang) @ rate, w, atol=1e-8)


@pytest.mark.parametrize(
    "bad", [np.zeros(5), np.zeros(7), np.zeros((6, 1)), np.full(6, np.nan),
            np.array([0, 0, np.inf, 0, 0, 0]), "abcdef"],
)
def test_bad_configuration_raises(arm, bad):
    for f in (arm.fk, arm.jacobian, arm.factors,
                 lambda q: arm.family.wrist_blocks(arm, q)):
        with pytest.raises(ValueError, match="q"):
            f(bad)


def test_ik_rejects_non_se3(arm):
    with pytest.raises(ValueError, match="pose"):
        arm.ik(np.eye(4))


@pytest.fixture(scope="module")
def jaco2() -> singav.Arm:
    return singav.load("jaco2")  # a URDF arm without DH table: Pinocchio / coordinate-free path


@pytest.mark.parametrize("bad", [np.full(6, 1e308), np.array([0, 0, 0, 0, -1e7, 0]),
                                 np.ones(6) + 1j, np.ones(6, dtype=bool), ["0.1"] * 6],
                         ids=["1e308", "beyond-1e6", "complex", "bool", "text"])
def test_every_kinematic_function_refuses_bad_angles_alike(arm, jaco2, bad):
    """The same ValueError from the closed forms, the Pinocchio side and the URDF path."""
    fns = [arm.fk, arm.jacobian, arm.factors,
                 lambda q: arm.family.wrist_blocks(arm, q), arm.pin_fk, arm.pin_jacobian,
           arm.to_pinocchio, jaco2.fk, jaco2.factors, jaco2.jacobian,
           lambda q: jaco2.family.geometry(jaco2, q),
           lambda q: kinematics.dh_frames(arm.family.dh, q),
           lambda q: kinematics.wrist_position(arm.family.dh, q), kinematics.joint_axes]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused, not cast or overflowed with a warning
        for f in fns:
            with pytest.raises(ValueError, match=r"^q\b"):
                f(bad)
        with pytest.raises(ValueError, match=r"^q_ref\b"):
            arm.ik(arm.fk(np.zeros(6)), q_ref=bad)


def test_angle_bound_accepts_up_to_1e6(arm):
    """|q| ≤ 1e6 rad is accepted and agrees with Pinocchio (the angles are reduced alike)."""
    q = np.array([1e6, -1e6, 999999.5, 0.25, -1e6, 1e6])
    np.testing.assert_allclose(arm.fk(q).homogeneous, arm.pin_fk(q).homogeneous, atol=1e-10)
    np.testing.assert_allclose(arm.jacobian(q), arm.pin_jacobian(q), atol=1e-10)
    assert np.all(np.isfinite(arm.factors(q)))


@pytest.mark.parametrize("R", [np.diag([1.0, 2.0, 1.0]), np.diag([1.0, 1.0, -1.0]),
                               np.eye(3) + 1e-6, np.zeros((3, 3))],
                         ids=["stretched", "reflection", "perturbed", "zero"])
def test_ik_refuses_non_rotations(arm, jaco2, R):
    pose = pin.SE3.Identity()
    pose.rotation = R
    pose.translation = arm.fk(arm.random_configurations(1, 0)[0]).translation
    for a in (arm, jaco2):
        with pytest.raises(ValueError, match="not a rotation"):
            a.ik(pose)
    with pytest.raises(ValueError, match=r"R\[1\] is not a rotation"):
        kinematics.ik_candidates(arm.family.dh, np.stack([np.eye(3), R]), np.zeros((2, 3)))


def test_ik_accepts_rotations_within_rounding(arm):
    """A rotation off by 1e-12 (far inside ROTATION_TOL) still gives exact solutions."""
    q = arm.random_configurations(1, 3)[0]
    pose = arm.fk(q)
    assert kinematics.ROTATION_TOL == 1e-9
    R = pose.rotation.copy()
    R[0, 0] += 1e-12
    pose.rotation = R
    sols = arm.ik(pose)
    assert len(sols) > 0
    for s in sols:
        np.testing.assert_allclose(arm.fk(s).translation, pose.translation, atol=1e-9)
