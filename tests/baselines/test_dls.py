"""DLS with SVD and variable damping (Nakamura & Hanafusa 1986; Chiaverini et al. 1994)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import (
    SINGULAR_CASES,
    assert_equals_solve,
    regular_configurations,
    singular_configuration,
    synthetic,
)

from singav.baselines import DLS, SelectiveDamping
from singav.baselines._base import damping_schedule
from singav.baselines.dls import EPS, LAMBDA_MAX, dls_rates


def test_equals_solve_away_from_singularities(arm):
    solver = DLS(arm)
    assert_equals_solve(solver, regular_configurations(arm, 50, seed=1, smin=max(0.08, EPS)))


@pytest.mark.parametrize("which", SINGULAR_CASES)
def test_finite_and_bounded_at_exact_singularities(arm, which):
    rng = np.random.default_rng(3)
    q = singular_configuration(arm, which, rng)
    twist = rng.normal(size=6)
    for solver in (DLS(arm), DLS.constant_lambda(arm, 0.01)):
        qd = solver.joint_velocity(q, twist)
        assert np.all(np.isfinite(qd))
        # every gain σ/(σ²+λ²) ≤ 1/(2λ) with λ = λ_max at σ_6 ≈ 0
        assert np.linalg.norm(qd) <= np.linalg.norm(twist) / (2 * solver.lambda_max) * (1 + 1e-9)


def test_schedule():
    lm, eps = 0.05, 0.05
    assert damping_schedule(0.0, eps, lm) == pytest.approx(lm**2)
    assert damping_schedule(0.03, eps, lm) == pytest.approx((1 - 0.36) * lm**2)
    assert damping_schedule(eps, eps, lm) == 0.0
    assert damping_schedule(0.2, eps, lm) == 0.0
    assert damping_schedule(0.7, np.inf, lm) == pytest.approx(lm**2)
    s = np.linspace(0, 2 * eps, 201)  # continuous at σ = ε, monotone decreasing
    lam2 = damping_schedule(s, eps, lm)
    assert np.all(np.diff(lam2) <= 0) and np.max(np.abs(np.diff(lam2))) < 0.02 * lm**2


@pytest.mark.parametrize("sigma6", [0.0, 1e-9, 0.01, 0.03, 0.049])
def test_formula_on_synthetic_jacobian(paper6r, sigma6):
    rng = np.random.default_rng(4)
    sigma = np.array([1.8, 1.2, 0.7, 0.3, 0.1, sigma6])
    J, U, V = synthetic(sigma, rng)
    twist = rng.normal(size=6)
    lam2 = (1 - (sigma6 / EPS) ** 2) * LAMBDA_MAX**2  # σ_6 < ε: damping on
    qd = dls_rates(J, twist)
    # component along every v_i: σ_i/(σ_i² + λ²) u_iᵀ ẋ, one λ for all i
    np.testing.assert_allclose(V.T @ qd, sigma / (sigma**2 + lam2) * (U.T @ twist),
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(DLS(paper6r).solve_jacobian(J, twist), qd, rtol=1e-12)
    # the same as the normal equations (JᵀJ + λ²I)⁻¹ Jᵀ ẋ
    np.testing.assert_allclose(qd, np.linalg.solve(J.T @ J + lam2 * np.eye(6), J.T @ twist),
                               rtol=1e-7, atol=1e-9)


def test_undamped_when_sigma6_above_eps():
    rng = np.random.default_rng(5)
    sigma = np.array([1.8, 1.2, 0.7, 0.3, 0.1, 0.06])
    J, U, V = synthetic(sigma, rng)
    twist = rng.normal(size=6)
    np.testing.assert_allclose(dls_rates(J, twist), np.linalg.solve(J, twist), rtol=1e-10)


def test_constant_lambda_is_eps_inf(paper6r):
    rng = np.random.default_rng(6)
    sigma = np.array([1.8, 1.2, 0.7, 0.3, 0.1, 0.06])
    J, U, V = synthetic(sigma, rng)
    twist = rng.normal(size=6)
    s = DLS.constant_lambda(paper6r, 0.2)
    assert s.eps == np.inf and s.lambda_max == 0.2
    np.testing.assert_allclose(V.T @ s.solve_jacobian(J, twist),
                               sigma / (sigma**2 + 0.04) * (U.T @ twist), rtol=1e-10)
    assert s.damping(1.5) == pytest.approx(0.04)


def test_defaults(paper6r):
    s = DLS(paper6r)
    assert (s.lambda_max, s.eps, s.name) == (LAMBDA_MAX, EPS, "dls")


@pytest.mark.parametrize("kw", [{"lambda_max": -0.1}, {"lambda_max": np.nan},
                                {"lambda_max": np.inf}, {"eps": 0.0}, {"eps": -1.0},
                                {"eps": np.nan}, {"eps": "wide"}])
def test_bad_parameters(paper6r, kw):
    with pytest.raises(ValueError):
        DLS(paper6r, **kw)


def test_bad_jacobian():
    with pytest.raises(ValueError):
        dls_rates(np.ones((6, 5)), np.ones(6))
    with pytest.raises(ValueError):
        dls_rates(np.full((6, 6), np.inf), np.ones(6))


def test_epsilon_is_the_deprecated_spelling_of_eps(paper6r):
    """DLS(epsilon=), SelectiveDamping(epsilon=), .epsilon and dls.EPSILON still work and warn;
    summary.json keeps the key 'epsilon' (describe())."""
    from singav.baselines import dls

    with pytest.warns(DeprecationWarning, match="epsilon= is deprecated, use eps="):
        s = DLS(paper6r, epsilon=0.02)
    assert s.eps == 0.02 and s.describe() == {"lambda_max": LAMBDA_MAX, "epsilon": 0.02,
                                              "backend": "compiled", "thresholds": "custom"}
    assert DLS(paper6r).describe()["thresholds"] == "package default"
    assert repr(s) == "DLS('paper6r', lambda_max=0.05, eps=0.02, backend='compiled')"
    with pytest.warns(DeprecationWarning, match=r"DLS.epsilon is deprecated, use eps"):
        assert s.epsilon == 0.02
    with pytest.warns(DeprecationWarning, match=r"dls.EPSILON is deprecated, use EPS"):
        assert dls.EPSILON == EPS
    with pytest.warns(DeprecationWarning, match="epsilon= is deprecated"):
        t = SelectiveDamping(paper6r, epsilon=0.03)
    assert t.eps == 0.03 and t.describe()["epsilon"] == 0.03
