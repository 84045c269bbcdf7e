"""SRS kinematics against Pinocchio on the raw iiwa URDF: FK and Jacobian (1e-12), the arm
angle against its definition from the URDF's S, E, W, its Jacobian against finite differences,
and the closed-form IK for a given ψ by FK round trip (1e-10) on 10⁴ random configurations."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from singav.arms.srs import iiwa_urdf
from singav.arms.srs import kinematics as K
from singav.arms.srs.pattern import check_srs_model, srs_geometry
from singav.exceptions import UnreachablePose

N = 10_000


@pytest.fixture(scope="module")
def iiwa():
    model = pin.buildModelFromUrdf(str(iiwa_urdf.urdf_path()))
    return model, check_srs_model(model, "tool0")


@pytest.fixture(scope="module")
def qs() -> np.ndarray:
    return np.random.default_rng(11).uniform(-math.pi, math.pi, (N, 7))


def _wrap(x):
    return (np.asarray(x) + math.pi) % (2 * math.pi) - math.pi


def _psi_definition(model, data, q) -> float:
    """ψ = atan2(u·(r × e), r·e) of docs/srs.md, eq. 2, from the URDF's own S, E, W (the
    origins of joints 2, 4, 6 in this description) and z0 = the root's z axis."""
    pin.forwardKinematics(model, data, q)
    S, E, W = (data.oMi[j].translation for j in (2, 4, 6))
    u = (W - S) / np.linalg.norm(W - S)
    e = (E - S) - u * ((E - S) @ u)
    z0 = np.array([0.0, 0.0, 1.0])
    r = z0 - u * (z0 @ u)
    return math.atan2(u @ np.cross(r, e), r @ e)


def test_fk_and_jacobian_equal_pinocchio(iiwa, qs):
    model, g = iiwa
    data = model.createData()
    worst_p = worst_J = 0.0
    for q in qs:
        pin.framesForwardKinematics(model, data, q)
        ref = data.oMf[g.frame_id]
        R, p = K.fk(g, q)
        worst_p = max(worst_p, np.abs(p - ref.translation).max(),
                      np.abs(R - ref.rotation).max())
        Jr = pin.computeFrameJacobian(model, data, q, g.frame_id, pin.LOCAL_WORLD_ALIGNED)
        worst_J = max(worst_J, np.abs(K.jacobian(g, q) - Jr).max())
    assert worst_p < 1e-12 and worst_J < 1e-12, (worst_p, worst_J)


def test_points_are_the_shoulder_elbow_wrist(iiwa, qs):
    model, g = iiwa
    data = model.createData()
    for q in qs[:500]:
        pin.framesForwardKinematics(model, data, q)
        P = K.points(g, q)
        for row, j in ((0, 2), (1, 4), (2, 6)):
            np.testing.assert_allclose(P[row], data.oMi[j].translation, atol=1e-14)
        np.testing.assert_allclose(P[3], data.oMf[g.frame_id].translation, atol=1e-14)


def test_arm_angle_is_the_definition(iiwa, qs):
    """Eq. 3 (the frame-1 closed form with the elbow-axis continuation) equals eq. 2 wherever
    eq. 2 is well conditioned (|sin θ4|, |u × z0| > 1e-3)."""
    model, g = iiwa
    data = model.createData()
    worst, n = 0.0, 0
    for q in qs:
        k = K.factors(g, q)
        if abs(k[1]) < 1e-3 or k[3] < 1e-3:
            continue
        n += 1
        worst = max(worst, abs(_wrap(K.arm_angle(g, q) - _psi_definition(model, data, q))))
    assert n > 9000 and worst < 1e-10, (n, worst)


def test_arm_angle_does_not_depend_on_joint_1_or_the_wrist(iiwa):
    """ψ is measured about S→W from the plane of z0 = axis 1: turning the arm about axis 1,
    and moving the wrist, leave it unchanged."""
    _, g = iiwa
    rng = np.random.default_rng(5)
    for _ in range(200):
        q = rng.uniform(-math.pi, math.pi, 7)
        p = rng.uniform(-math.pi, math.pi, 7)
        p[1:4] = q[1:4]
        assert abs(_wrap(K.arm_angle(g, p) - K.arm_angle(g, q))) < 1e-14


def test_arm_angle_jacobian_equals_finite_differences(iiwa, qs):
    """Jψ (eq. 8) against the 5-point central difference of ψ (h = 2e-4 rad: truncation
    ~h⁴ ψ⁽⁵⁾/30, rounding ~1e-16/h), where the factors exceed 0.05."""
    _, g = iiwa
    h = 2e-4
    worst, n = 0.0, 0
    for q in qs[:3000]:
        k = K.factors(g, q)
        if np.min(np.abs(k)) < 0.05:
            continue
        n += 1
        Jp = K.arm_angle_jacobian(g, q)
        assert Jp[0] == 0.0 and np.all(Jp[4:] == 0.0)
        fd = np.empty(7)
        for j in range(7):
            e = np.zeros(7)
            e[j] = h
            f = [K.arm_angle(g, q + m * e) for m in (-2, -1, 1, 2)]
            d = _wrap(np.array(f) - K.arm_angle(g, q))
            fd[j] = (d[0] - 8 * d[1] + 8 * d[2] - d[3]) / (12 * h)
        worst = max(worst, np.abs(fd - Jp).max() / max(1.0, np.abs(Jp).max()))
    assert n > 2000 and worst < 1e-8, (n, worst)


def test_arm_angle_undefined_on_the_reference_axis(iiwa):
    """The candle (q = 0): W on axis 1, u ∥ z0; ψ and Jψ raise naming the reference factor."""
    _, g = iiwa
    q = np.zeros(7)
    assert K.factors(g, q)[3] < 1e-15
    for f in (K.arm_angle, K.arm_angle_jacobian):
        with pytest.raises(ValueError, match="reference axis"):
            f(g, q)
    assert math.isnan(K.arm_angle_c(q, g.constants))


def test_arm_angle_at_the_stretched_elbow_continues_each_branch(iiwa):
    """At sin θ4 = 0 (e = 0, eq. 2 undefined) eq. 3 takes the k_elbow ≥ 0 branch (the branch
    flag +1); the two branches' angles differ by π there (the elbow offset direction flips)."""
    _, g = iiwa
    q = K.configuration_with_factors(g, np.array([0.3, 0.7, -0.4, 0.0, 0.2, 0.5, 0.1]),
                                     k_elbow=0.0)
    assert K.factors(g, q)[1] == 0.0
    psi0 = K.arm_angle(g, q)
    for d in (1e-12, 1e-9, 1e-6):
        plus = K.configuration_with_factors(g, q, k_elbow=d)
        minus = K.configuration_with_factors(g, q, k_elbow=-d)
        assert abs(_wrap(K.arm_angle(g, plus) - psi0)) < 10 * d
        assert abs(abs(_wrap(K.arm_angle(g, minus) - psi0)) - math.pi) < 10 * d


def test_ik_round_trip(iiwa, qs):
    """ik(fk(q), ψ(q), flags(q)) reproduces the pose (1e-10) and ψ, and q itself wherever the
    shoulder and wrist are not at their Euler singularity."""
    _, g = iiwa
    worst_pose = worst_psi = worst_q = 0.0
    for q in qs:
        R, p = K.fk(g, q)
        psi = K.arm_angle(g, q)
        q2 = K.ik(g, R, p, psi, K.branch_flags(g, q))
        R2, p2 = K.fk(g, q2)
        worst_pose = max(worst_pose, np.abs(p2 - p).max(), np.abs(R2 - R).max())
        worst_psi = max(worst_psi, abs(_wrap(K.arm_angle(g, q2) - psi)))
        k = K.factors(g, q)
        if min(abs(k[0]), abs(k[2])) > 1e-3:
            worst_q = max(worst_q, np.abs(_wrap(q2 - q)).max())
    assert worst_pose < 1e-10 and worst_psi < 1e-10 and worst_q < 1e-9, \
        (worst_pose, worst_psi, worst_q)


def test_ik_on_a_general_geometry():
    """A geometry with a turned base, joint signs and offsets, a tool off axis 7: the round trip
    still reproduces pose, ψ and q."""
    rng = np.random.default_rng(8)
    Rb = pin.rpy.rpyToMatrix(0.3, -0.8, 1.9)
    g = srs_geometry(0.5, 0.35, base_rotation=Rb, shoulder=(0.1, -0.2, 0.4),
                     signs=(1, -1, 1, -1, -1, 1, -1), offsets=rng.uniform(-1.5, 1.5, 7),
                     tool_offset=(0.02, -0.03, 0.15),
                     tool_rotation=pin.rpy.rpyToMatrix(0.5, 0.1, -0.7))
    for _ in range(2000):
        q = rng.uniform(-math.pi, math.pi, 7)
        k = K.factors(g, q)
        if min(abs(k[0]), abs(k[2]), k[3]) < 1e-3:
            continue
        R, p = K.fk(g, q)
        q2 = K.ik(g, R, p, K.arm_angle(g, q), K.branch_flags(g, q))
        assert np.abs(_wrap(q2 - q)).max() < 1e-9


def test_ik_at_the_shoulder_and_wrist_singularities(iiwa):
    """k_shoulder = 0 (k_wrist = 0): only θ1 + θ3 (θ5 + θ7) is defined; the IK returns θ1 = 0
    (θ5 = 0) and the pose."""
    _, g = iiwa
    q = K.configuration_with_factors(g, np.array([0.4, 0.0, 0.3, 1.0, 0.6, 0.0, -0.2]),
                                     k_shoulder=0.0, k_wrist=0.0)
    R, p = K.fk(g, q)
    q2 = K.ik(g, R, p, K.arm_angle(g, q), (1, 1, 1))
    R2, p2 = K.fk(g, q2)
    assert np.abs(p2 - p).max() < 1e-12 and np.abs(R2 - R).max() < 1e-12
    assert abs(g.signs[0] * q2[0] + g.offsets[0]) < 1e-15
    assert abs(g.signs[4] * q2[4] + g.offsets[4]) < 1e-15


def test_ik_refusals(iiwa):
    _, g = iiwa
    R = np.eye(3)
    with pytest.raises(UnreachablePose, match="out of reach"):
        K.ik(g, R, np.array([0.0, 0.0, 2.5]), 0.0)
    with pytest.raises(ValueError, match="reference axis"):
        K.ik(g, R, np.array([0.0, 0.0, 1.0]), 0.0)  # W right above S
    with pytest.raises(ValueError, match="three signs"):
        K.ik(g, R, np.array([0.3, 0.2, 0.9]), 0.0, (1, 0, 1))
    with pytest.raises(ValueError, match="finite"):
        K.ik(g, R, np.array([0.3, 0.2, 0.9]), math.nan)
    with pytest.raises(ValueError, match="rotation matrix"):
        K.ik(g, 1.01 * R, np.array([0.3, 0.2, 0.9]), 0.0)
    with pytest.raises(ValueError, match="rotation matrix"):
        K.ik(g, np.diag([1.0, 1.0, -1.0]), np.array([0.3, 0.2, 0.9]), 0.0)


def test_configuration_with_factors_is_exact(iiwa):
    _, g = iiwa
    """Exact on the branch through θ = 0; on the branch through π within the rounding of
    π - asin(k) to a float near π (half an ulp, 2.2e-16) plus sin of the float nearest π
    (1.2e-16)."""
    q0 = np.array([0.3, 0.2, -0.4, -1.1, 0.2, 0.9, 0.1])  # cos θ2, cos θ4, cos θ6 > 0
    q1 = np.array([0.3, 2.0, -0.4, -2.5, 0.2, 1.9, 0.1])  # cos θ2, cos θ4, cos θ6 < 0
    for k in (0.0, 1e-300, -1e-300, 1e-12, -1e-8, -0.3, 0.999):
        q = K.configuration_with_factors(g, q0, k, k, k)
        if abs(k) <= 1e-8:  # asin and sin return their argument: exact
            np.testing.assert_array_equal(K.factors(g, q)[:3], [k, k, k])
        np.testing.assert_allclose(K.factors(g, q)[:3], [k, k, k], rtol=2.3e-16, atol=0)
        assert np.array_equal(q[[0, 2, 4, 6]], q0[[0, 2, 4, 6]])
        q = K.configuration_with_factors(g, q1, k, k, k)
        np.testing.assert_allclose(K.factors(g, q)[:3], [k, k, k], rtol=1e-15, atol=3.5e-16)
        assert np.all(np.cos(q[[1, 3, 5]]) < 0)  # stayed on q1's branch
    with pytest.raises(ValueError, match="factor"):
        K.configuration_with_factors(g, q0, k_wrist=1.5)


def test_bad_q_is_refused(iiwa):
    _, g = iiwa
    for bad, msg in ((np.zeros(6), "shape"), (np.full(7, np.nan), "finite"),
                     (np.full(7, 2e6), "exceeds")):
        with pytest.raises(ValueError, match=msg):
            K.fk(g, bad)
    with pytest.raises(ValueError, match="SRSGeometry"):
        K.fk(np.zeros(3), np.zeros(7))
