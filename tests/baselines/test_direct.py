"""DirectInverse: q̇ = J⁻¹ ẋ, refusing exact singularities."""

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

import singav
from singav.baselines import DirectInverse
from singav.baselines.direct import direct_rates


def test_equals_solve_away_from_singularities(arm):
    solver = DirectInverse(arm)
    assert_equals_solve(solver, regular_configurations(arm, 50, seed=1))


@pytest.mark.parametrize("which", SINGULAR_CASES)
def test_raises_at_exact_singularities(arm, which):
    rng = np.random.default_rng(3)
    q = singular_configuration(arm, which, rng)
    with pytest.raises(singav.SingularConfiguration):
        DirectInverse(arm).joint_velocity(q, rng.normal(size=6))


def test_formula_on_synthetic_jacobian():
    rng = np.random.default_rng(4)
    sigma = np.array([1.9, 1.3, 0.8, 0.3, 0.05, 1e-6])
    J, U, V = synthetic(sigma, rng)
    twist = rng.normal(size=6)
    qd = direct_rates(J, twist)
    np.testing.assert_allclose(V.T @ qd, (U.T @ twist) / sigma, rtol=1e-7)
    np.testing.assert_allclose(J @ qd, twist, atol=1e-9)


def test_threshold_is_relative_to_sigma_max():
    rng = np.random.default_rng(5)
    J, _, _ = synthetic([2.0, 1.0, 1.0, 1.0, 1.0, 2.0 * 1e-13], rng)
    with pytest.raises(singav.SingularConfiguration):
        direct_rates(J, np.ones(6))
    assert np.all(np.isfinite(direct_rates(J, np.ones(6), rcond=1e-14)))
    J2, _, _ = synthetic([2.0, 1.0, 1.0, 1.0, 1.0, 2.0 * 1e-11], rng)
    assert np.all(np.isfinite(direct_rates(J2, np.ones(6))))
    with pytest.raises(singav.SingularConfiguration):
        direct_rates(np.zeros((6, 6)), np.ones(6))


def test_bad_jacobian_and_parameters(paper6r):
    with pytest.raises(ValueError):
        direct_rates(np.eye(5), np.ones(6))
    with pytest.raises(ValueError):
        direct_rates(np.full((6, 6), np.nan), np.ones(6))
    for rcond in (0.0, -1e-3, 1.0, np.nan, "x"):
        with pytest.raises(ValueError):
            DirectInverse(paper6r, rcond=rcond)
