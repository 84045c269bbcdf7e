"""Selective damping (Chiaverini 1997): only the singular values below ε are damped."""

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

from singav.baselines import SelectiveDamping
from singav.baselines.dls import dls_rates
from singav.baselines.selective import selective_damping, selective_rates


def test_equals_solve_away_from_singularities(arm):
    solver = SelectiveDamping(arm)
    assert_equals_solve(solver, regular_configurations(arm, 50, seed=1))


@pytest.mark.parametrize("which", SINGULAR_CASES)
def test_finite_at_exact_singularities(arm, which):
    rng = np.random.default_rng(3)
    q = singular_configuration(arm, which, rng)
    twist = rng.normal(size=6)
    for variant in ("per_value", "smallest"):
        qd = SelectiveDamping(arm, variant=variant).joint_velocity(q, twist)
        assert np.all(np.isfinite(qd))


SIGMA = np.array([1.5, 0.9, 0.3, 0.04, 0.01, 0.0])


def test_per_value_formula_on_synthetic_jacobian():
    rng = np.random.default_rng(4)
    J, U, V = synthetic(SIGMA, rng)
    twist = rng.normal(size=6)
    lm, eps = 0.05, 0.05
    qd = selective_rates(J, twist, lm, eps, "per_value")
    comp = V.T @ qd
    alpha = U.T @ twist
    # σ_i ≥ ε: exact inverse
    np.testing.assert_allclose(comp[:3], alpha[:3] / SIGMA[:3], rtol=1e-9)
    # σ_i < ε: own damping λ_i² = (1 - (σ_i/ε)²) λ_max²
    for i in (3, 4, 5):
        lam2 = (1 - (SIGMA[i] / eps) ** 2) * lm**2
        assert comp[i] == pytest.approx(SIGMA[i] / (SIGMA[i] ** 2 + lam2) * alpha[i],
                                        rel=1e-8, abs=1e-12)
    assert abs(comp[5]) < 1e-12  # σ = 0: no motion along v_6


def test_smallest_variant_uses_sigma6_damping():
    rng = np.random.default_rng(5)
    J, U, V = synthetic(SIGMA, rng)
    twist = rng.normal(size=6)
    lm, eps = 0.05, 0.05
    lam2 = lm**2  # σ_6 = 0
    comp = V.T @ selective_rates(J, twist, lm, eps, "smallest")
    alpha = U.T @ twist
    np.testing.assert_allclose(comp[:3], alpha[:3] / SIGMA[:3], rtol=1e-9)
    np.testing.assert_allclose(comp[3:], SIGMA[3:] / (SIGMA[3:] ** 2 + lam2) * alpha[3:],
                               rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(selective_damping(SIGMA, lm, eps, "smallest"),
                               [0, 0, 0, lam2, lam2, lam2])


def test_differs_from_dls_only_in_damped_directions():
    rng = np.random.default_rng(6)
    J, U, V = synthetic(SIGMA, rng)
    twist = rng.normal(size=6)
    sel = V.T @ selective_rates(J, twist)
    dls = V.T @ dls_rates(J, twist)
    alpha = U.T @ twist
    assert np.all(np.abs(sel[:3] - alpha[:3] / SIGMA[:3]) < 1e-9 * np.abs(alpha[:3] / SIGMA[:3]))
    assert np.all(np.abs(dls[:3]) < np.abs(alpha[:3] / SIGMA[:3]))  # DLS damps every σ_i


@pytest.mark.parametrize("kw", [{"lambda_max": -1.0}, {"eps": 0.0}, {"eps": np.inf},
                                {"eps": -0.1}, {"variant": "kdl"}])
def test_bad_parameters(paper6r, kw):
    with pytest.raises(ValueError):
        SelectiveDamping(paper6r, **kw)
    with pytest.raises(ValueError):
        selective_damping(SIGMA, variant="kdl")
