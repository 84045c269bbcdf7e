"""MoveIt Servo-style singularity scaling."""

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

from singav.baselines import ServoScaling
from singav.baselines.servo import (
    KAPPA_HARD,
    KAPPA_LOW,
    condition_number,
    servo_rates,
    servo_scale,
)


def test_equals_solve_below_the_lower_threshold(arm):
    solver = ServoScaling(arm)
    assert_equals_solve(solver, regular_configurations(arm, 50, seed=1, kappa_max=KAPPA_LOW))


@pytest.mark.parametrize("which", SINGULAR_CASES)
def test_halts_at_exact_singularities(arm, which):
    rng = np.random.default_rng(3)
    q = singular_configuration(arm, which, rng)
    qd = ServoScaling(arm).joint_velocity(q, rng.normal(size=6))
    assert np.all(qd == 0.0)


@pytest.mark.parametrize(("kappa", "towards", "expected"), [
    (1.0, True, 1.0), (17.0, True, 1.0), (17.0, False, 1.0),
    (23.5, True, 0.5), (23.5, False, 1 - 6.5 / 26),  # leaving: band stretched to 17 + 2·13
    (29.0, True, 1 / 13), (29.0, False, 1 - 12 / 26),
    (30.0, True, 0.0), (30.0, False, 0.0), (1e9, False, 0.0), (np.inf, True, 0.0),
])
def test_scale_schedule(kappa, towards, expected):
    assert servo_scale(kappa, towards) == pytest.approx(expected)


@pytest.mark.parametrize("towards", [True, False])
@pytest.mark.parametrize("kappa", [10.0, 20.0, 25.0, 35.0])
def test_formula_on_synthetic_jacobian(kappa, towards):
    rng = np.random.default_rng(4)
    sigma = np.array([1.5, 1.2, 0.8, 0.5, 0.3, 1.5 / kappa])
    J, U, V = synthetic(sigma, rng)
    twist = rng.normal(size=6)
    assert condition_number(sigma) == pytest.approx(kappa)
    qd = servo_rates(J, twist, towards)
    scale = servo_scale(kappa, towards)
    np.testing.assert_allclose(V.T @ qd, scale * (U.T @ twist) / sigma, rtol=1e-9, atol=1e-14)


def _in_band_configuration(arm, rng):
    """A configuration with κ_low < κ < κ_hard (wrist angle θ5 shrunk until it is)."""
    for q in regular_configurations(arm, 20, seed=5):
        for q5 in np.geomspace(0.5, 1e-3, 60) * np.sign(q[4]):
            q = q.copy()
            q[4] = q5
            kappa = condition_number(np.linalg.svd(arm.pin_jacobian(q), compute_uv=False))
            if KAPPA_LOW + 2 < kappa < KAPPA_HARD - 2:
                return q
    raise AssertionError("no in-band configuration found")


def test_direction_probe(arm):
    solver = ServoScaling(arm)
    rng = np.random.default_rng(6)
    q = _in_band_configuration(arm, rng)
    J = arm.pin_jacobian(q)
    U, s, Vt = np.linalg.svd(J)
    kappa = s[0] / s[-1]
    u6 = U[:, -1]
    for t in (u6, -u6):
        towards = solver.moving_towards(q, t)
        # ground truth: a small step along the command raises κ iff it moves towards
        q_next = q + 1e-4 * np.linalg.solve(J, t)
        grows = condition_number(np.linalg.svd(arm.pin_jacobian(q_next),
                                               compute_uv=False)) > kappa
        assert towards == grows
    assert solver.moving_towards(q, u6) != solver.moving_towards(q, -u6)
    # approaching is slowed down more than leaving, and both follow servo_scale
    t_in = u6 if solver.moving_towards(q, u6) else -u6
    s_in, s_out = solver.scale_factor(q, t_in), solver.scale_factor(q, -t_in)
    assert s_in == pytest.approx(servo_scale(kappa, True))
    assert s_out == pytest.approx(servo_scale(kappa, False))
    assert 0 < s_in < s_out < 1
    np.testing.assert_allclose(solver.joint_velocity(q, t_in), s_in * np.linalg.solve(J, t_in),
                               rtol=1e-8)


def test_defaults(paper6r):
    s = ServoScaling(paper6r)
    assert (s.kappa_low, s.kappa_hard, s.leaving_multiplier, s.step_scale) == (17, 30, 2, 0.01)


@pytest.mark.parametrize("kw", [{"kappa_low": 30.0}, {"kappa_low": 40.0, "kappa_hard": 30.0},
                                {"kappa_low": 0.5}, {"kappa_hard": -1.0},
                                {"leaving_multiplier": 0.5}, {"leaving_multiplier": 0.0},
                                {"step_scale": 0.0}, {"kappa_hard": np.nan}])
def test_bad_parameters(paper6r, kw):
    with pytest.raises(ValueError):
        ServoScaling(paper6r, **kw)
