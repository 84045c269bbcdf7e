"""CasadiQP: damped least squares with joint limits, one casadi conic built per solver."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from conftest import singular_configuration
from singav.baselines import DLS, CasadiQP
from singav.baselines.casadi_qp import LAMBDA, PLUGIN, qp_matrices
from test_baselines_support import (
    SINGULAR_CASES,
    regular_configurations,
    synthetic,
    twist_within_limits,
)

import singav


@pytest.fixture(scope="module")
def qps():
    """One default QP per arm (building a conic costs a few ms)."""
    return {name: CasadiQP(singav.load(name)) for name in ("paper6r", "puma560")}


def test_close_to_solve_away_from_singularities(arm, qps):
    solver = qps[arm.name]
    rng = np.random.default_rng(0)
    for q in regular_configurations(arm, 10, seed=1):
        twist = twist_within_limits(arm, q, rng)
        ref = np.linalg.solve(arm.pin_jacobian(q), twist)
        np.testing.assert_allclose(solver.joint_velocity(q, twist), ref, rtol=1e-3,
                                   atol=1e-3 * np.max(np.abs(ref)))


@pytest.mark.parametrize("which", SINGULAR_CASES)
def test_finite_at_exact_singularities(arm, qps, which):
    rng = np.random.default_rng(3)
    q = singular_configuration(arm, which, rng)
    for scale in (0.1, 100.0):
        qd = qps[arm.name].joint_velocity(q, scale * rng.normal(size=6))
        assert np.all(np.isfinite(qd))
        assert np.all(np.abs(qd) <= arm.qd_max + 1e-6)


def test_velocity_limits_hold_for_commands_far_beyond(arm, qps):
    rng = np.random.default_rng(4)
    hit = 0
    for q in arm.random_configurations(20, rng):
        twist = 100 * twist_within_limits(arm, q, rng, fraction=1.0)  # 100x the limits
        qd = qps[arm.name].joint_velocity(q, twist)
        assert np.max(np.abs(qd) - arm.qd_max) <= 1e-6
        hit += np.any(np.abs(qd) > arm.qd_max - 1e-6)
    assert hit == 20  # the limits were active every time


def test_equals_constant_lambda_dls_when_limits_inactive(arm):
    lam = 0.05
    qp, dls = CasadiQP(arm, lambda_=lam), DLS.constant_lambda(arm, lam)
    rng = np.random.default_rng(5)
    for q in arm.random_configurations(10, rng):
        twist = twist_within_limits(arm, q, rng, fraction=0.3)
        ref = dls.joint_velocity(q, twist)
        assert np.all(np.abs(ref) < arm.qd_max)
        np.testing.assert_allclose(qp.joint_velocity(q, twist), ref, rtol=1e-6,
                                   atol=1e-6 * np.max(np.abs(ref)))


def test_formula_on_synthetic_jacobian(paper6r, qps):
    rng = np.random.default_rng(6)
    sigma = np.array([1.9, 1.2, 0.8, 0.3, 0.05, 0.0])
    J, U, V = synthetic(sigma, rng)
    twist = 0.1 * rng.normal(size=6)
    qd = qps["paper6r"].solve_jacobian(J, twist)
    np.testing.assert_allclose(V.T @ qd, sigma / (sigma**2 + LAMBDA**2) * (U.T @ twist),
                               rtol=1e-7, atol=1e-9)
    H, g = qp_matrices(J, twist, LAMBDA)
    np.testing.assert_allclose(H, 2 * (J.T @ J + LAMBDA**2 * np.eye(6)))
    np.testing.assert_allclose(g, -2 * J.T @ twist)


def test_active_limits_solution_is_optimal(puma560):
    """With active bounds, two different plugins agree and KKT holds."""
    rng = np.random.default_rng(7)
    a, b = CasadiQP(puma560), CasadiQP(puma560, plugin="qpoases")
    for q in puma560.random_configurations(5, rng):
        twist = 20 * twist_within_limits(puma560, q, rng, fraction=1.0)
        x = a.joint_velocity(q, twist)
        np.testing.assert_allclose(x, b.joint_velocity(q, twist), atol=1e-6)
        J = puma560.pin_jacobian(q)
        H, g = qp_matrices(J, twist, LAMBDA)
        grad = H @ x + g
        at_upper = x >= puma560.qd_max - 1e-8
        at_lower = x <= -puma560.qd_max + 1e-8
        free = ~(at_upper | at_lower)
        scale = np.max(np.abs(g))
        assert np.all(np.abs(grad[free]) <= 1e-6 * scale)
        assert np.all(grad[at_upper] <= 1e-6 * scale) and np.all(grad[at_lower] >= -1e-6 * scale)


def test_position_limits_with_dt(arm):
    dt = 0.01
    qp = CasadiQP(arm, dt=dt)
    rng = np.random.default_rng(8)
    for j in range(6):
        q = arm.random_configurations(1, rng)[0]
        q[j] = arm.q_max[j] - 1e-3  # 1 mrad below the upper limit
        J = arm.pin_jacobian(q)
        qd_des = np.zeros(6)
        qd_des[j] = 0.5 * arm.qd_max[j]  # would overshoot by far more than 1 mrad in dt
        qd = qp.joint_velocity(q, J @ qd_des)
        assert np.all(q + qd * dt <= arm.q_max + 1e-9)
        assert np.all(q + qd * dt >= arm.q_min - 1e-9)
        assert qd[j] == pytest.approx(1e-3 / dt, rel=1e-6)  # stops exactly at the limit
    with pytest.raises(ValueError):
        qp.solve_jacobian(np.eye(6), np.zeros(6))  # q needed with dt


def test_infeasible_position_bounds_raise_solver_failure(paper6r):
    qp = CasadiQP(paper6r, dt=1e-3)
    q = paper6r.random_configurations(1, 0)[0]
    q[1] = paper6r.q_max[1] + 0.1  # outside: needs q̇ ≤ -100 rad/s, beyond qd_max
    with pytest.raises(singav.SolverFailure):
        qp.joint_velocity(q, np.zeros(6))
    # a feasible call afterwards works again (no stale state)
    q[1] = 0.0
    assert np.all(np.isfinite(qp.joint_velocity(q, np.zeros(6))))


class _FakeSolver:
    def __init__(self, x, stats, exc=None):
        self.x, self._stats, self.exc = x, stats, exc

    def __call__(self, **kw):
        if self.exc is not None:
            raise self.exc
        return {"x": ca.DM(self.x)}

    def stats(self):
        return self._stats


@pytest.mark.parametrize("fake", [
    _FakeSolver(np.zeros(6), {"success": False, "return_status": "infeasible"}),
    _FakeSolver(np.zeros(6), {}),
    _FakeSolver(np.full(6, np.nan), {"success": True}),
    _FakeSolver(np.full(6, 100.0), {"success": True}),  # "success" beyond the bounds
    _FakeSolver(None, {}, RuntimeError("conic failed")),
], ids=["status", "no-status", "nan", "infeasible-point", "exception"])
def test_status_check_path(paper6r, monkeypatch, fake):
    qp = CasadiQP(paper6r)
    monkeypatch.setattr(qp, "_solver", fake)
    with pytest.raises(singav.SolverFailure):
        qp.joint_velocity(np.zeros(6), np.ones(6))


@pytest.mark.parametrize("plugin", ["qpoases", "osqp"])
def test_other_plugins(puma560, plugin):
    qp = CasadiQP(puma560, plugin=plugin, lambda_=0.05)
    dls = DLS.constant_lambda(puma560, 0.05)
    rng = np.random.default_rng(9)
    for q in regular_configurations(puma560, 3, seed=2):
        twist = twist_within_limits(puma560, q, rng, fraction=0.3)
        np.testing.assert_allclose(qp.joint_velocity(q, twist), dls.joint_velocity(q, twist),
                                   rtol=1e-4, atol=1e-6)


def test_defaults(paper6r, qps):
    s = qps["paper6r"]
    assert (s.plugin, s.lambda_, s.dt, s.name) == (PLUGIN, LAMBDA, None, "qp")


@pytest.mark.parametrize("kw", [{"plugin": "hpipm"}, {"plugin": "nonexistent"},
                                {"lambda_": -1e-3}, {"lambda_": np.nan}, {"dt": 0.0},
                                {"dt": -0.01}, {"dt": np.inf}, {"feas_tol": 0.0}])
def test_bad_parameters(paper6r, kw):
    with pytest.raises(ValueError):
        CasadiQP(paper6r, **kw)
