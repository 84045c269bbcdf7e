"""J-PARSE (Guptasarma et al. 2025) against its defining matrices."""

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

from singav.baselines import JParse
from singav.baselines.jparse import GAMMA, jparse_matrix, jparse_rates


def reference_matrix(J, gamma, kp, kw):
    """J_parse = J_safety⁺ J_proj J_proj⁺ + J_safety⁺ Φ, built literally with np.linalg.pinv."""
    U, s, Vt = np.linalg.svd(J)
    thr = gamma * s[0]
    keep = s > thr
    J_safety = U @ np.diag(np.where(keep, s, thr)) @ Vt
    J_proj = U[:, keep] @ np.diag(s[keep]) @ Vt[keep]
    K = np.diag([kp] * 3 + [kw] * 3)
    Us = U[:, ~keep]
    Phi = Us @ np.diag(s[~keep] / thr) @ Us.T @ K
    Jsp = np.linalg.pinv(J_safety)
    return Jsp @ J_proj @ np.linalg.pinv(J_proj, rcond=1e-12) + Jsp @ Phi


def test_equals_solve_when_no_direction_is_singular(arm):
    solver = JParse(arm)
    # J-PARSE is the exact inverse only where every σ_i > γ σ_1, i.e. κ < 1/γ = 10
    assert_equals_solve(solver, regular_configurations(arm, 30, seed=1, kappa_max=0.99 / GAMMA))


@pytest.mark.parametrize("which", SINGULAR_CASES)
def test_finite_at_exact_singularities(arm, which):
    rng = np.random.default_rng(3)
    q = singular_configuration(arm, which, rng)
    twist = rng.normal(size=6)
    qd = JParse(arm).joint_velocity(q, twist)
    assert np.all(np.isfinite(qd))
    # every gain is at most 1/(γ σ_1)
    s1 = np.linalg.svd(arm.pin_jacobian(q), compute_uv=False)[0]
    assert np.linalg.norm(qd) <= np.linalg.norm(twist) / (GAMMA * s1) * (1 + 1e-9)


@pytest.mark.parametrize("gains", [(1.0, 1.0), (2.0, 0.5), (0.0, 0.0)])
def test_formula_on_synthetic_jacobian(gains):
    rng = np.random.default_rng(4)
    sigma = np.array([2.0, 1.5, 1.0, 0.5, 0.1, 0.01])  # γσ_1 = 0.2: last two singular
    J, U, V = synthetic(sigma, rng)
    kp, kw = gains
    twist = rng.normal(size=6)
    qd = jparse_rates(J, twist, 0.1, kp, kw)
    comp = V.T @ qd
    np.testing.assert_allclose(comp[:4], (U.T @ twist)[:4] / sigma[:4], rtol=1e-9)
    K = np.array([kp] * 3 + [kw] * 3)
    np.testing.assert_allclose(comp[4:], sigma[4:] / 0.2**2 * (U.T @ (K * twist))[4:],
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(jparse_matrix(J, 0.1, kp, kw), reference_matrix(J, 0.1, kp, kw),
                               rtol=1e-9, atol=1e-10)


def test_gain_is_continuous_at_the_threshold():
    rng = np.random.default_rng(5)
    U, V = synthetic(np.ones(6), rng)[1:]
    gains = []
    for s6 in (0.2 * (1 - 1e-9), 0.2 * (1 + 1e-9)):
        J = U @ np.diag([2.0, 1.5, 1.0, 0.5, 0.4, s6]) @ V.T
        gains.append(V[:, 5] @ jparse_matrix(J) @ U[:, 5])
    assert gains[0] == pytest.approx(gains[1], rel=1e-6)
    assert gains[0] == pytest.approx(1 / 0.2, rel=1e-6)


def test_zero_jacobian():
    assert np.all(jparse_rates(np.zeros((6, 6)), np.ones(6)) == 0)


def test_defaults(paper6r):
    s = JParse(paper6r)
    assert (s.gamma, s.gain_position, s.gain_angular, s.name) == (0.1, 1.0, 1.0, "jparse")
    assert JParse(paper6r, singular_direction_gain=2.0).gain_angular == 2.0
    assert JParse(paper6r, singular_direction_gain_angular=3.0).gain_angular == 3.0


@pytest.mark.parametrize("kw", [{"gamma": 0.0}, {"gamma": 1.0}, {"gamma": -0.1},
                                {"gamma": np.nan}, {"gamma": "x"},
                                {"singular_direction_gain": -1.0},
                                {"singular_direction_gain_angular": np.inf}])
def test_bad_parameters(paper6r, kw):
    with pytest.raises(ValueError):
        JParse(paper6r, **kw)
