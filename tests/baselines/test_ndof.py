"""Every baseline on n joints against an independent computation: numpy on Pinocchio's 6 x n
Jacobian, to 1e-10, on every catalogue arm and on a seven-joint URDF written by the test; the
null-space term; bad input on n-joint arms named with the expected size.

The independent computations are written here from the methods' formulas (np.linalg.svd,
np.linalg.pinv, np.linalg.solve), not with the package's functions.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import write_urdf7

import singav
from singav import baselines
from singav.baselines import nullspace
from singav.baselines.registry import REDUNDANT

TOL = 1e-10
ARMS = singav.robots()


@pytest.fixture(scope="module")
def arm7(tmp_path_factory):
    return singav.from_urdf(write_urdf7(tmp_path_factory.mktemp("arm7")), "tip", name="arm7")


def _arm(name, arm7):
    return arm7 if name == "arm7" else singav.load(name)


def _configurations(arm, seed=3):
    """Two random configurations and one near a singularity (σ6 < 0.05: the damping acts),
    the latter found among random ones moved towards the smallest σ6.
    """
    Q = arm.random_configurations(200, seed)
    s = np.array([np.linalg.svd(arm.pin_jacobian(q), compute_uv=False)[-1] for q in Q])
    return [Q[0], Q[1], Q[int(np.argmin(s))]]


def _close(a, b, tol=TOL):
    return float(np.max(np.abs(a - b))) <= tol * max(1.0, float(np.max(np.abs(b))))


def _ref(name, J, tw, x0, q, arm):
    """The method's rates from numpy on J (the module docstring); x0 the secondary task."""
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    pinv = Vt.T @ np.diag(1.0 / s) @ U.T
    N = np.eye(J.shape[1]) - pinv @ J
    x0 = np.zeros(J.shape[1]) if x0 is None else x0
    lam2 = (1 - (s[-1] / 0.05) ** 2) * 0.05 ** 2 if s[-1] < 0.05 else 0.0
    if name == "direct":
        return pinv @ tw + N @ x0
    if name == "dls":
        return Vt.T @ (s / (s**2 + lam2) * (U.T @ tw)) + N @ x0
    if name == "selective":
        l2 = np.where(s < 0.05, (1 - (s / 0.05) ** 2) * 0.05 ** 2, 0.0)
        return Vt.T @ (s / (s**2 + l2) * (U.T @ tw)) + N @ x0
    if name == "jparse":
        thr = 0.1 * s[0]
        g = np.where(s > thr, 1.0 / s, s / thr**2)
        return Vt.T @ (g * (U.T @ tw)) + N @ x0
    if name == "qp":  # limits inactive for the small twists used
        w2 = 1e-4 if np.any(x0) else 0.0
        n = J.shape[1]
        return np.linalg.solve(J.T @ J + (1e-6 + w2) * np.eye(n), J.T @ tw + w2 * x0)
    if name == "task-priority":
        Jd = Vt.T @ np.diag(s / (s**2 + lam2)) @ U.T
        return Jd @ tw + (np.eye(J.shape[1]) - Jd @ J) @ x0
    if name == "sdls":
        rho = np.linalg.norm(J[:3], axis=0) + np.linalg.norm(J[3:], axis=0)
        total = np.zeros(J.shape[1])
        for i in range(6):
            Ni = np.linalg.norm(U[:3, i]) + np.linalg.norm(U[3:, i])
            Mi = np.abs(Vt[i]) @ rho / s[i]
            phi = (U[:, i] @ tw) / s[i] * Vt[i]
            gi = min(1.0, Ni / Mi) * np.pi / 4
            total += phi * min(1.0, gi / np.max(np.abs(phi)))
        return total * min(1.0, (np.pi / 4) / np.max(np.abs(total)))
    raise AssertionError(name)


NULL = ("direct", "dls", "selective", "jparse", "qp", "task-priority")


@pytest.mark.parametrize("name", [*ARMS, "arm7"])
def test_every_baseline_equals_its_independent_computation(name, arm7):
    """Direct (J⁻¹ or J⁺), DLS, selective, SDLS, J-PARSE, the QP, task priority: each equal to
    numpy on Pinocchio's Jacobian to 1e-10 at regular and near-singular configurations, with
    and (on a redundant arm) without a constant null-space task."""
    arm = _arm(name, arm7)
    rng = np.random.default_rng(1)
    redundant = arm.n_joints > 6
    for q in _configurations(arm):
        J = arm.pin_jacobian(q)
        tw = 1e-3 * rng.normal(size=6)  # small: no QP velocity limit active
        for method in ("direct", "dls", "selective", "sdls", "jparse", "qp", "task-priority"):
            tasks = [None] + ([1e-3 * rng.normal(size=arm.n_joints)]
                              if redundant and method in NULL else [])
            for x0 in tasks:
                kw = {} if x0 is None else {"qd0": x0}
                if method == "task-priority" and x0 is None:
                    kw = {"qd0": np.zeros(arm.n_joints)}
                s = baselines.solvers(arm, [method], **kw)[method]
                got = s.joint_velocity(q, tw)
                assert got.shape == (arm.n_joints,)
                assert _close(got, _ref(method, J, tw, x0, q, arm)), (name, method, x0)


@pytest.mark.parametrize("name", ["panda", "iiwa14", "arm7"])
def test_servo_and_the_manipulability_gradient(name, arm7):
    """Servo: J⁺ẋ where κ ≤ κ_low, zero where κ ≥ κ_hard. The gradient method: J⁺ẋ + k N ∇w,
    ∇w by fourth-order central differences of w = Π σ_i (independent of the closed form)."""
    arm = _arm(name, arm7)
    servo = baselines.ServoScaling(arm)
    grad = baselines.solvers(arm, ["manip-grad"])["manip-grad"]
    w = lambda q: np.prod(np.linalg.svd(arm.pin_jacobian(q), compute_uv=False))  # noqa: E731
    tw = np.array([0.01, -0.02, 0.005, 0.02, 0.0, -0.01])
    seen = set()
    for q in arm.random_configurations(60, 5):
        J = arm.pin_jacobian(q)
        s = np.linalg.svd(J, compute_uv=False)
        kappa = s[0] / s[-1]
        if kappa <= 17 or kappa >= 30:
            ref = np.linalg.pinv(J) @ tw if kappa <= 17 else np.zeros(arm.n_joints)
            assert _close(servo.joint_velocity(q, tw), ref)
            seen.add(kappa <= 17)
        h, E = 1e-4, np.eye(arm.n_joints)
        g = np.array([(-w(q + 2 * h * e) + 8 * w(q + h * e) - 8 * w(q - h * e)
                       + w(q - 2 * h * e)) / (12 * h) for e in E])
        P = np.linalg.pinv(J)
        assert _close(grad.joint_velocity(q, tw), P @ tw + (E - P @ J) @ g)
    assert True in seen  # at least one configuration below κ_low


@pytest.mark.parametrize("name", ["panda", "iiwa14", "xarm7", "arm7"])
def test_the_null_space_term(name, arm7):
    """J q̇_null = 0 to 1e-10 for every solver that projects exactly (also near singular
    configurations, where DLS and J-PARSE damp); a secondary task already in the null space is
    met in full (zero twist): q̇ = q̇_0; the QP's soft posture task gives w²/(λ² + w²) of it."""
    arm = _arm(name, arm7)
    rng = np.random.default_rng(7)
    for q in _configurations(arm, seed=11):
        J = arm.pin_jacobian(q)
        x0 = rng.normal(size=arm.n_joints)
        tw = 0.05 * rng.normal(size=6)
        feasible = x0 - np.linalg.pinv(J) @ (J @ x0)
        for method in ("direct", "dls", "selective", "jparse", "task-priority"):
            kw = {"projector": "exact"} if method == "task-priority" else {}
            s = baselines.solvers(arm, [method])[method] if not kw else \
                baselines.TaskPriority(arm, qd0=x0, **kw)
            if not kw:
                s = baselines.solvers(arm, [method], qd0=x0)[method]
            base = baselines.solvers(arm, [method], qd0=np.zeros(arm.n_joints))[method] \
                if method != "task-priority" else baselines.TaskPriority(
                    arm, qd0=np.zeros(arm.n_joints), **kw)
            null = s.joint_velocity(q, tw) - base.joint_velocity(q, tw)
            assert np.abs(J @ null).max() < 1e-10 * max(1.0, np.abs(null).max()), method
            assert _close(s.joint_velocity(q, np.zeros(6)), feasible), method
        qp = baselines.CasadiQP(arm, qd0=feasible * 1e-3)
        assert _close(qp.joint_velocity(q, np.zeros(6)), feasible * 1e-3 * 1e-4 / (1e-6 + 1e-4),
                      1e-8)


def test_the_damped_projector_equals_the_exact_one_outside_the_region(arm7):
    arm = singav.load("panda")
    q = _configurations(arm)[0]
    s = np.linalg.svd(arm.pin_jacobian(q), compute_uv=False)
    assert s[-1] > 0.05  # λ = 0 there
    x0 = np.linspace(-0.1, 0.1, 7)
    tw = np.array([0.01, 0, 0, 0, 0.02, 0])
    a = baselines.TaskPriority(arm, qd0=x0).joint_velocity(q, tw)
    b = baselines.TaskPriority(arm, qd0=x0, projector="exact").joint_velocity(q, tw)
    assert _close(a, b)


@pytest.mark.parametrize("method", baselines.names())
def test_bad_input_on_a_seven_joint_arm_names_the_argument_and_the_size(method, arm7):
    """A twist of the wrong length, a q of the wrong length, a null-space vector of the wrong
    length: ValueError naming the argument and the expected size."""
    arm = singav.load("panda")
    if method.startswith("sep-"):
        with pytest.raises(singav.PatternError, match="no arm family separates this arm"):
            baselines.solvers(arm, [method])
        with pytest.raises(ValueError, match=r"does not support a null-space task"):
            baselines.solvers(arm, [method], qd0=np.zeros(7))
        return
    s = baselines.solvers(arm, [method])[method]
    q = arm.random_configurations(1, 0)[0]
    with pytest.raises(ValueError, match=r"^twist must have shape \(6,\), got \(7,\)"):
        s.joint_velocity(q, np.zeros(7))
    with pytest.raises(ValueError, match=r"^q must have shape \(7,\), got \(6,\)"):
        s.joint_velocity(q[:6], np.zeros(6))
    cls = type(s)
    if cls.NULL_SPACE:
        with pytest.raises(ValueError, match=r"^qd0 must have shape \(7,\), got \(6,\)"):
            cls(arm, qd0=np.zeros(6))
        bad = cls(arm, qd0=lambda q: np.zeros(6))
        with pytest.raises(ValueError, match=r"^qd0\(q\) must have shape \(7,\), got \(6,\)"):
            bad.joint_velocity(q, np.zeros(6))
    else:
        with pytest.raises(ValueError, match=rf"{method} .* does not support a null-space task"):
            cls(arm, qd0=np.zeros(7))


def test_the_solver_interface_checks_q_against_the_arm():
    from singav.solver import check_inputs

    q, tw = check_inputs(np.zeros(7), np.zeros(6), 7)
    assert q.shape == (7,) and tw.shape == (6,)
    with pytest.raises(ValueError, match=r"^q must have shape \(7,\), got \(6,\)"):
        check_inputs(np.zeros(6), np.zeros(6), 7)
    with pytest.raises(ValueError, match=r"^twist must have shape \(6,\), got \(7,\)"):
        check_inputs(np.zeros(7), np.zeros(7), 7)


def test_redundant_methods_are_offered_on_redundant_arms_only():
    assert set(REDUNDANT) <= set(singav.solvers(singav.load("panda")))
    assert not set(REDUNDANT) & set(singav.solvers(singav.load("ur5")))
    assert set(singav.solvers(singav.load("ur5"), ["task-priority"])) == {"task-priority"}


def test_manipulability_gradient_closed_form_against_differences():
    arm = singav.load("iiwa14")
    q = arm.random_configurations(1, 2)[0]
    H = nullspace.jacobian_derivatives(arm.pin_jacobian(q))
    h = 1e-6
    for i in range(7):
        e = np.eye(7)[i] * h
        fd = (arm.pin_jacobian(q + e) - arm.pin_jacobian(q - e)) / (2 * h)
        assert np.abs(fd - H[i]).max() < 1e-8
