"""The generic Arm: n joints, an optional family, and what the harness asks the family."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest
from helpers import ARM, write_urdf

import singav
from singav.arms import tracking
from singav.arms.files import urdf_dir
from singav.arms.puma import kinematics
from singav.arms.puma.tracking import track_closed_form
from singav.baselines.registry import BASELINES, REDUNDANT
from singav.exceptions import PatternError
from singav.experiments import closed_loop, scenarios, straight_line, track_ik
from singav.experiments.trajectory import pose_coordinates


@pytest.fixture(scope="module")
def bare() -> singav.Arm:
    """puma560's URDF as an arm that no family serves."""
    path = urdf_dir() / "puma560.urdf"
    return singav.Arm("puma560-bare", pin.buildModelFromUrdf(str(path)), "tool", path,
                      family=None)


def test_an_arm_without_a_family_takes_its_kinematics_from_pinocchio(bare, puma560):
    rng = np.random.default_rng(0)
    assert bare.n_joints == 6 and bare.family is None
    for q in bare.random_configurations(5, rng):
        assert bare.fk(q).isApprox(bare.pin_fk(q), 0.0)
        assert np.array_equal(bare.jacobian(q), bare.pin_jacobian(q))
        # the same arm as the PUMA family serves it: closed forms agree with Pinocchio
        assert bare.fk(q).isApprox(puma560.fk(q), 1e-12)
        sols = bare.ik(puma560.fk(q), q + 0.05)  # Newton from nearby
        assert sols.shape == (1, 6)
        assert np.max(np.abs(pin.log6(bare.fk(sols[0]).actInv(puma560.fk(q))).vector)) < 1e-11


def test_an_arm_without_a_family_runs_every_baseline(bare):
    """The registry builds only the baselines for it; each gives finite rates, the direct
    inverse J⁻¹ẋ to 1e-12 relative at a regular configuration."""
    built = singav.solvers(bare)
    assert list(built) == [n for n in BASELINES if n not in REDUNDANT]  # six joints
    q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    twist = np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    ref = np.linalg.solve(bare.pin_jacobian(q), twist)
    for name, s in built.items():
        qd = s.joint_velocity(q, twist)
        assert qd.shape == (6,) and np.all(np.isfinite(qd)), name
    assert np.allclose(built["direct"].joint_velocity(q, twist), ref, rtol=1e-12, atol=0.0)


def test_an_arm_without_a_family_runs_a_closed_loop(bare):
    """A DLS closed loop along a 1 s line, tracked by Newton's method: position error < 1 mm."""
    q0 = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    x0 = pose_coordinates(bare.fk(q0))
    traj = straight_line(x0, x0 + np.array([0.1, -0.1, 0.05, 0.02, 0.01, -0.02]), 1.0, 0.2,
                         dt=1e-3)
    Q = track_ik(bare, traj, q0)
    assert np.max(np.abs(np.diff(Q, axis=0))) < 0.01  # one continuous branch
    run = closed_loop(singav.solvers(bare, ["dls"])["dls"], traj, q0)
    assert run.failed_at is None and run.pos_err.max() < 1e-3


def test_what_needs_a_family_says_why(bare):
    q = np.zeros(6)
    with pytest.raises(PatternError, match="no arm family separates this arm"):
        bare.factors(q)
    with pytest.raises(PatternError, match="no arm family separates this arm"):
        bare.configuration_with_factors(q, k3=0.0)
    with pytest.raises(PatternError, match="the separation is not applicable: no arm family "
                                           "separates this arm"):
        singav.SeparationSolver(bare, "edr")
    with pytest.raises(PatternError, match="no arm family"):
        singav.solvers(bare, ["sep-edr"])


def test_the_arm_takes_its_joint_count_from_the_model(tmp_path):
    """A seven-joint arm (the test arm with a seventh joint on the tool link) loads without a
    family and checks its angles against 7; a family that serves 6 joints refuses it."""
    joints = [*ARM, ("j7", "l6", "l7", "0 0 0.05", "0 0 0")]
    path = write_urdf(tmp_path, joints=joints)
    text = path.read_text().replace('<parent link="l6"/><child link="tool"/>',
                                    '<parent link="l7"/><child link="tool"/>')
    path.write_text(text)
    model = pin.buildModelFromUrdf(str(path))
    arm = singav.Arm("arm7", model, "tool", path, family=None)
    assert arm.n_joints == 7 and arm.q_min.shape == (7,) and arm.joint_ids == tuple(range(1, 8))
    Q = arm.random_configurations(4, 0)
    assert Q.shape == (4, 7) and all(arm.within_limits(q) for q in Q)
    assert arm.jacobian(Q[0]).shape == (6, 7)
    with pytest.raises(ValueError, match=r"q must have shape \(7,\)"):
        arm.fk(np.zeros(6))
    assert np.array_equal(arm.from_pinocchio(arm.to_pinocchio(Q[1])), Q[1])
    with pytest.raises(ValueError, match="serves 6-joint arms"):
        singav.Arm("arm7", model, "tool", path, family=singav.load("paper6r").family)


def test_deprecated_fields_warn_and_name_the_replacement(paper6r):
    d = paper6r.family.dh
    for name in ("a1", "a2", "a3", "d3", "d4", "d6"):
        with pytest.warns(DeprecationWarning, match=rf"use arm.family.dh.{name}"):
            assert getattr(paper6r, name) == getattr(d, name)
    with pytest.warns(DeprecationWarning, match="use arm.family.dh"):
        assert paper6r.dh is d
    q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    with pytest.warns(DeprecationWarning, match=r"arm.family.wrist_blocks\(arm, q\)"):
        blocks = paper6r.wrist_blocks(q)
    for a, b in zip(blocks, paper6r.family.wrist_blocks(paper6r, q), strict=True):
        assert np.array_equal(a, b)
    with pytest.raises(AttributeError):
        paper6r.a7  # noqa: B018 - not a DH length: a plain AttributeError


def test_the_family_interface_defaults_and_overrides(paper6r):
    ur5, jaco2 = singav.load("ur5"), singav.load("jaco2")
    assert paper6r.family.closed_form and not ur5.family.closed_form
    assert not jaco2.family.closed_form
    assert paper6r.family.parameters(paper6r) == {
        "a1": 0.05, "a2": 0.33, "a3": 0.035, "d3": 0.0, "d4": 0.335, "d6": 0.0}
    assert paper6r.family.parameters_label == "DH (m)"
    assert ur5.family.parameters(ur5) == {}
    assert paper6r.family.shoulder_radius(paper6r) == 0.0
    assert singav.load("puma560").family.shoulder_radius(None) == pytest.approx(0.15005)
    with pytest.raises(ValueError, match="shoulder radius is not derived for the ur family"):
        ur5.family.shoulder_radius(ur5)
    with pytest.raises(ValueError, match="error directions are not derived"):
        paper6r.family.error_directions(paper6r, np.zeros(6))
    assert ur5.family.error_directions(ur5, np.zeros(6)).shape == (3, 6)


def test_configuration_with_factors_closed_form_is_exact_and_keeps_the_others(paper6r):
    q0 = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    k0 = paper6r.factors(q0)
    q = paper6r.configuration_with_factors(q0, k2=0.01)
    k = paper6r.factors(q)
    assert abs(k[1] - 0.01) <= 1e-16 and k[2] == k0[2]
    assert np.array_equal(q, kinematics.with_factors(paper6r.family.dh, q0, k2=0.01))
    assert paper6r.configuration_with_factors(q0, k3=1.5) is None  # |sin θ5| ≤ 1


@pytest.mark.parametrize("name", ["jaco2", "ur5"])
def test_configuration_with_factors_by_bisection_elsewhere(name):
    """The default places each named factor to the resolution of its joint (|Δk| < 1e-12 in
    the factor's unit), within the limits, reproducibly for a seed; None out of reach."""
    arm = singav.load(name)
    for q0 in arm.random_configurations(20, 3):  # a start whose joints reach both values
        q = arm.configuration_with_factors(q0, k1=0.002, k3=-0.01, rng=5)
        if q is not None:
            break
    assert q is not None
    k = arm.factors(q)
    assert abs(k[0] - 0.002) < 1e-12 and abs(k[2] + 0.01) < 1e-12 and arm.within_limits(q)
    assert np.array_equal(q, arm.configuration_with_factors(q0, k1=0.002, k3=-0.01, rng=5))
    assert arm.configuration_with_factors(q0, k3=2.0) is None


def test_track_ik_asks_the_family(paper6r):
    """The harness's track_ik is the family's: closed-form branch following on a DH arm,
    Newton elsewhere, bit for bit; a lost branch names the sample, its time and pose."""
    sc = scenarios.get("shoulder")
    traj = sc.trajectory(0.05)
    Q = track_ik(paper6r, traj, sc.q0)
    assert np.array_equal(Q, track_closed_form(paper6r, paper6r.family.dh, traj.rotation,
                                               traj.position, sc.q0))
    ur5 = singav.load("ur5")
    su = scenarios.get("ur5-elbow")
    tu = su.trajectory(0.05)
    assert np.array_equal(track_ik(ur5, tu, su.q0),
                          tracking.track_newton(ur5, tu.rotation, tu.position, su.q0))
    far = straight_line(pose_coordinates(paper6r.fk(sc.q0)),
                        pose_coordinates(paper6r.fk(sc.q0)) + np.r_[0, 0, 0, 5.0, 0, 0], 1.0,
                        0.2, dt=0.05)
    with pytest.raises(singav.UnreachablePose, match=r"leaves the workspace .* at sample \d+ "
                                                     r"\(t = [0-9.]+ s, x = \["):
        track_ik(paper6r, far, sc.q0)


def test_no_deprecated_name_is_used_by_the_package(paper6r):
    """Loading, solving and tracking on every family emits no DeprecationWarning of singav."""
    with warnings.catch_warnings():
        warnings.filterwarnings("error", category=DeprecationWarning, module="singav")
        for name in ("paper6r", "jaco2", "ur5"):
            arm = singav.load(name)
            q = arm.random_configurations(1, 1)[0]
            singav.SeparationSolver(arm, "edr").solve(q, np.ones(6))
            arm.configuration_with_factors(q, k3=0.02)
