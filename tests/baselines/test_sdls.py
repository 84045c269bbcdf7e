"""SDLS (Buss & Kim 2005) against its defining equations."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import SINGULAR_CASES, regular_configurations, singular_configuration, synthetic

from singav.baselines import SDLS
from singav.baselines.sdls import GAMMA_MAX, clamp_max_abs, sdls_step, sdls_terms


def reference_step(J, e, gamma_max):
    """SDLS written out loop by loop from the paper's algorithm (6-D adaptation)."""
    U, s, Vt = np.linalg.svd(J)
    total = np.zeros(6)
    for i in range(6):
        if s[i] <= 6 * np.finfo(float).eps * s[0]:
            continue
        u, v = U[:, i], Vt[i]
        alpha = u @ e
        N = np.linalg.norm(u[:3]) + np.linalg.norm(u[3:])
        M = sum(abs(v[j]) * (np.linalg.norm(J[:3, j]) + np.linalg.norm(J[3:, j]))
                for j in range(6)) / s[i]
        gamma = min(1.0, N / M) * gamma_max
        phi = alpha / s[i] * v
        if np.max(np.abs(phi)) > gamma:
            phi = gamma * phi / np.max(np.abs(phi))
        total += phi
    if np.max(np.abs(total)) > gamma_max:
        total = gamma_max * total / np.max(np.abs(total))
    return total


def test_equals_solve_for_small_twists_away_from_singularities(arm):
    solver = SDLS(arm)
    rng = np.random.default_rng(0)
    for q in regular_configurations(arm, 10, seed=1):
        twist = rng.normal(size=6)
        twist *= 1e-4 / np.linalg.norm(twist)  # small enough that no clamp acts (σ_6 ≥ 0.08)
        ref = np.linalg.solve(arm.pin_jacobian(q), twist)
        np.testing.assert_allclose(solver.joint_velocity(q, twist), ref, rtol=1e-8,
                                   atol=1e-8 * np.max(np.abs(ref)))


@pytest.mark.parametrize("which", SINGULAR_CASES)
def test_finite_and_clamped_at_exact_singularities(arm, which):
    rng = np.random.default_rng(3)
    q = singular_configuration(arm, which, rng)
    for scale in (0.1, 100.0):
        qd = SDLS(arm).joint_velocity(q, scale * rng.normal(size=6))
        assert np.all(np.isfinite(qd))
        assert np.max(np.abs(qd)) <= GAMMA_MAX * (1 + 1e-12)


@pytest.mark.parametrize("scale", [1e-3, 0.1, 1.0, 10.0])
def test_matches_defining_equations_on_synthetic_jacobian(scale):
    rng = np.random.default_rng(4)
    for sigma in ([1.9, 1.2, 0.8, 0.3, 0.05, 0.002], [1.0, 1.0, 0.5, 0.5, 0.1, 0.0]):
        J, _, _ = synthetic(sigma, rng)
        e = scale * rng.normal(size=6)
        np.testing.assert_allclose(sdls_step(J, e), reference_step(J, e, GAMMA_MAX),
                                   rtol=1e-10, atol=1e-14)


def test_diagonal_jacobian_by_hand():
    # J = diag(σ): u_i = v_i = e_i, N_i = 1, ρ_j = σ_j, M_i = 1, so γ_i = γ_max and each joint
    # moves by e_i/σ_i clamped to ±γ_max, then the whole step is clamped to γ_max.
    sigma = np.array([2.0, 1.5, 1.0, 0.5, 0.1, 0.01])
    J = np.diag(sigma)
    _, s, _, N, M = sdls_terms(J)
    np.testing.assert_allclose(N, 1.0)
    np.testing.assert_allclose(M, 1.0)
    e = np.array([0.1, -0.3, 0.2, 0.1, 0.09, -0.01])  # e/σ = .05, -.2, .2, .2, .9, -1
    expected = np.array([0.05, -0.2, 0.2, 0.2, GAMMA_MAX, -GAMMA_MAX])  # per-direction clamps
    np.testing.assert_allclose(sdls_step(J, e), expected, rtol=1e-12)
    e_small = 1e-3 * e
    np.testing.assert_allclose(sdls_step(J, e_small), e_small / sigma, rtol=1e-12)


def test_global_clamp():
    # two directions sharing joints: each term within γ_i, their sum beyond γ_max
    rng = np.random.default_rng(9)
    J, U, V = synthetic([1.0, 1.0, 1.0, 1.0, 1.0, 1.0], rng)
    e = 10.0 * rng.normal(size=6)
    out = sdls_step(J, e)
    assert np.max(np.abs(out)) == pytest.approx(GAMMA_MAX)
    np.testing.assert_allclose(out, reference_step(J, e, GAMMA_MAX), rtol=1e-10)


def test_n_and_m_split_linear_and_angular_parts():
    rng = np.random.default_rng(7)
    J, U, V = synthetic([1.5, 1.0, 0.6, 0.3, 0.1, 0.05], rng)
    _, s, Vt, N, M = sdls_terms(J)
    for i in range(6):
        assert N[i] == pytest.approx(np.linalg.norm(U[:3, i]) + np.linalg.norm(U[3:, i]))
        rho = np.linalg.norm(J[:3], axis=0) + np.linalg.norm(J[3:], axis=0)
        assert M[i] == pytest.approx(np.abs(Vt[i]) @ rho / s[i])
        assert 1.0 <= N[i] <= np.sqrt(2) + 1e-12


def test_dt_maps_rates_to_steps(paper6r):
    rng = np.random.default_rng(8)
    J, _, _ = synthetic([1.9, 1.2, 0.8, 0.3, 0.05, 0.002], rng)
    twist = rng.normal(size=6)
    for dt in (1.0, 0.01):
        out = SDLS(paper6r, dt=dt).solve_jacobian(J, twist)
        np.testing.assert_allclose(out, sdls_step(J, twist * dt) / dt, rtol=1e-12)
        assert np.max(np.abs(out)) <= GAMMA_MAX / dt * (1 + 1e-12)


def test_clamp_max_abs():
    np.testing.assert_allclose(clamp_max_abs([0.1, -0.2], 0.5), [0.1, -0.2])
    np.testing.assert_allclose(clamp_max_abs([1.0, -2.0], 0.5), [0.25, -0.5])


@pytest.mark.parametrize("kw", [{"gamma_max": 0.0}, {"gamma_max": -1.0}, {"gamma_max": np.inf},
                                {"dt": 0.0}, {"dt": -0.01}, {"dt": np.nan}])
def test_bad_parameters(paper6r, kw):
    with pytest.raises(ValueError):
        SDLS(paper6r, **kw)
