"""CasadiQP: damped least squares with joint limits, one casadi conic built per solver."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from helpers import (
    SINGULAR_CASES,
    regular_configurations,
    singular_configuration,
    synthetic,
    twist_within_limits,
)

import singav
from singav.baselines import DLS, CasadiQP
from singav.baselines._boxqp import box_qp
from singav.baselines.casadi_qp import DAQP_PRIMAL_TOL, LAMBDA, PLUGIN, daqp_tolerance, qp_matrices

#: Near-singular puma560 inputs (q rad, twist m/s and rad/s) where DAQP reported success on a
#: point violating the velocity bounds by 3e-5 … 5e-4 rad/s (which used to raise
#: SolverFailure): the first from an earlier scan, the others from
#: ``singav qp-search`` (an earlier version of its generator) with seeds 0 and 1.
DAQP_VIOLATION_CASES = [
    ([1.1289709839343272, 0.8829296487536324, -0.1489913269406844, 1.0265319006280822,
      -1.3050768218700768, -0.007646373871907031],
     [0.43283869410681824, 2.930380288819919, 4.225436141547955, 0.07307995161702825,
      4.333180395732669, 0.9807103039185228]),
    ([-2.1324455708727204, -1.4795979310784184, -1.5238184081334816, -0.9936896005334896,
      -0.39348946173721777, -2.755732258081043],
     [3.6823174301851065, 4.967420055036557, -4.1990036315411245, -1.5541483475743902,
      -1.272107452442918, 3.9485243117563744]),
    ([0.0521305396755225, -1.5707940121861292, -1.5238207237787742, 0.42697314754677906,
      1.374306127751631, 0.9512849219462947],
     [3.915180071016934, 2.767091911802064, -3.4034936404556215, 0.19444485822323543,
      -0.274976205807679, -2.6871118818460005]),
    ([1.5006533258792607, -2.5900841552056386, 0.5129664668627232, 1.9512803699970735,
      1.3977714587971948, 1.0650128016085745],
     [-3.0020805357721017, -2.3930610725423564, -3.805512265672747, -1.7941688529155297,
      1.9916565328542548, -1.9603119738448926]),
    ([-2.3444199276946653, -1.9499454204013038, -0.7659597499447806, 0.8121066726647275,
      1.2652877649549998, 1.9981836941872189],
     [2.0991724109230736, -3.8662318051784195, 3.362043138865271, -1.1938027379567973,
      -4.21268853172692, -3.8361153335808207]),
    ([-1.5139580861198698, -0.9110528455143254, -1.5261317444707752, -0.24992826704419402,
      0.5677643261612519, -1.5283406085686857],
     [4.696188081858221, -0.11316930997785857, 2.850360839648589, 1.9674416783256365,
      2.3910552036384622, -0.4524529027320323]),
]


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


FAKES = [
    _FakeSolver(np.zeros(6), {"success": False, "return_status": "infeasible"}),
    _FakeSolver(np.zeros(6), {}),
    _FakeSolver(np.full(6, np.nan), {"success": True}),
    _FakeSolver(np.full(6, 100.0), {"success": True}),  # "success" beyond the bounds
    _FakeSolver(None, {}, RuntimeError("conic failed")),
]
FAKE_IDS = ["status", "no-status", "nan", "infeasible-point", "exception"]


def assert_box_kkt(x, H, g, lo, hi, rel=1e-9):
    """x solves min ½xᵀHx + gᵀx on [lo, hi]: feasible exactly, KKT signs to ``rel``."""
    assert np.all(x >= lo) and np.all(x <= hi)
    grad = H @ x + g
    scale = max(np.max(np.abs(g)), 1.0)
    free = (x > lo) & (x < hi)
    assert np.all(np.abs(grad[free]) <= rel * scale)
    assert np.all(grad[x == hi] <= rel * scale) and np.all(grad[x == lo] >= -rel * scale)


@pytest.mark.parametrize("fake", FAKES, ids=FAKE_IDS)
def test_status_check_path_strict(paper6r, monkeypatch, fake):
    """fallback=False: every kind of plugin failure raises SolverFailure."""
    qp = CasadiQP(paper6r, fallback=False)
    monkeypatch.setattr(qp, "_solver", fake)
    with pytest.raises(singav.SolverFailure):
        qp.joint_velocity(np.zeros(6), np.ones(6))


@pytest.mark.parametrize("fake", FAKES, ids=FAKE_IDS)
def test_plugin_failure_falls_back_to_the_exact_box_qp(paper6r, monkeypatch, fake):
    """Default: a failed plugin call is answered by the box QP, the same optimum as DAQP's."""
    q, twist = np.full(6, 0.3), 10 * np.ones(6)  # far beyond the limits: bounds active
    reference = CasadiQP(paper6r).joint_velocity(q, twist)
    qp = CasadiQP(paper6r)
    monkeypatch.setattr(qp, "_solver", fake)
    x = qp.joint_velocity(q, twist)
    assert qp.last.source == "fallback"
    H, g = qp_matrices(paper6r.pin_jacobian(q), twist, LAMBDA)
    assert_box_kkt(x, H, g, -paper6r.qd_max, paper6r.qd_max)
    np.testing.assert_allclose(x, reference, atol=1e-9)


@pytest.mark.parametrize("case", range(len(DAQP_VIOLATION_CASES)))
def test_near_singular_regression_cases_never_abort(puma560, qps, case):
    """The plugin's bound violation is clipped within DAQP's own tolerance, or solved exactly
    by the fallback; either way the rates are feasible and optimal to that tolerance."""
    q, twist = (np.array(v) for v in DAQP_VIOLATION_CASES[case])
    qp = qps["puma560"]
    x = qp.joint_velocity(q, twist)
    lo, hi = -puma560.qd_max, puma560.qd_max
    assert np.all(x >= lo) and np.all(x <= hi)  # exactly, not to a tolerance
    H, g = qp_matrices(puma560.pin_jacobian(q), twist, LAMBDA)
    exact = box_qp(H, g, lo, hi)
    assert exact.converged
    assert_box_kkt(exact.x, H, g, lo, hi)
    assert qp.last.source in ("plugin", "clipped")
    assert qp.last.violation <= np.max(1e-6 + daqp_tolerance(H))
    # clipped, then refined: the exact optimum (to rounding: the same active set)
    assert_box_kkt(x, H, g, lo, hi)
    np.testing.assert_allclose(x, exact.x, rtol=0, atol=1e-12)
    # with the old acceptance (feas_tol only, no fallback) these inputs raise
    if qp.last.source == "clipped":
        strict = CasadiQP(puma560, fallback=False)
        strict._primal_tol = None  # the plugin's own tolerance not applied: as before
        with pytest.raises(singav.SolverFailure, match="violates the bounds"):
            strict.joint_velocity(q, twist)


def test_daqp_tolerance_formula():
    """primal_tol · sqrt((H⁻¹)_ii); for H = 2(JᵀJ + λ²I) at σ_6 = 0 about 1e-6/(√2 λ)."""
    rng = np.random.default_rng(11)
    A = rng.normal(size=(6, 6))
    H = A @ A.T + 0.1 * np.eye(6)
    np.testing.assert_allclose(daqp_tolerance(H, 1e-6),
                               1e-6 * np.sqrt(np.diag(np.linalg.inv(H))), rtol=1e-10)
    sigma = np.array([1.9, 1.2, 0.8, 0.3, 0.05, 0.0])
    J, _, V = synthetic(sigma, rng)
    H, _ = qp_matrices(J, np.zeros(6), LAMBDA)
    tol = daqp_tolerance(H)
    assert np.max(tol) <= DAQP_PRIMAL_TOL / (np.sqrt(2) * LAMBDA) * (1 + 1e-9)
    assert np.max(tol) >= DAQP_PRIMAL_TOL / (np.sqrt(2) * LAMBDA) * np.max(np.abs(V[:, -1]))
    assert np.all(daqp_tolerance(np.zeros((6, 6))) == np.inf)


def test_box_qp_agrees_with_enumeration():
    """Random 4-D box QPs: the active-set result equals the best of all 3⁴ face solutions."""
    import itertools

    rng = np.random.default_rng(12)
    for _ in range(30):
        A = rng.normal(size=(4, 4))
        H, g = A @ A.T + 0.05 * np.eye(4), 5 * rng.normal(size=4)
        lo, hi = -rng.random(4), rng.random(4)
        res = box_qp(H, g, lo, hi)
        assert res.converged
        assert_box_kkt(res.x, H, g, lo, hi)
        best = np.inf
        for face in itertools.product((0, 1, 2), repeat=4):
            x = np.choose(face, [np.zeros(4), lo, hi]).astype(float)
            F = [i for i in range(4) if face[i] == 0]
            B = [i for i in range(4) if face[i] != 0]
            if F:
                x[F] = np.linalg.solve(H[np.ix_(F, F)], -(g[F] + H[np.ix_(F, B)] @ x[B]))
            if np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12):
                best = min(best, 0.5 * x @ H @ x + g @ x)
        f = 0.5 * res.x @ H @ res.x + g @ res.x
        assert f <= best + 1e-12 * max(1.0, abs(best))


def test_box_qp_refuses_empty_box_and_keeps_equalities():
    with pytest.raises(ValueError, match="empty box"):
        box_qp(np.eye(2), np.zeros(2), [0.0, 1.0], [1.0, 0.0])
    res = box_qp(np.eye(2), np.array([5.0, -5.0]), [0.3, -1.0], [0.3, 1.0])
    assert res.converged and res.x[0] == 0.3 and res.x[1] == 1.0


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
                                {"dt": -0.01}, {"dt": np.inf}, {"feas_tol": 0.0},
                                {"lambda_": 1e-3 + 0j}, {"fallback": "yes"},
                                {"options": ["daqp"]}])
def test_bad_parameters(paper6r, kw):
    with pytest.raises(ValueError):
        CasadiQP(paper6r, **kw)
