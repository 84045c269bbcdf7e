"""The orientation loss on a wrist near miss: the estimates and the rate-set bound against
numerical integration, and EDR on paper-nearmiss against the bound."""

from __future__ import annotations

import math

import numpy as np
import pytest

from singav.experiments import wrist_loss as W


def _loss(eta, delta: float, upper: float) -> float:
    """2 δ ∫_δ^upper η(k)/√(k² − δ²) dk with k = δ cosh u (no singular integrand)."""
    u = np.linspace(0.0, math.acosh(upper / delta), 400_001)
    f = eta(delta * np.cosh(u))
    return float(2.0 * delta * np.sum((f[1:] + f[:-1]) / 2.0 * np.diff(u)))


@pytest.mark.parametrize("delta, lam", [(1e-3, 0.5), (1e-4, 0.05), (1e-3, 0.02)])
def test_the_estimates_are_the_integrals_of_their_schedules(delta, lam):
    hard = _loss(lambda k: np.ones_like(k), delta, lam)
    assert W.hard_cut_estimate(delta, lam) == pytest.approx(hard, rel=1e-6)
    edr = _loss(lambda k: np.exp(-(k / lam) ** 2), delta, 12 * lam)
    # the Bessel-K0 expansion holds to O((δ/λ)² ln(λ/δ))
    assert W.edr_constant_estimate(delta, lam) == pytest.approx(edr, rel=0.01)


@pytest.mark.parametrize("delta, v, q", [(1e-3, 0.0326, 7.85), (1e-4, 0.1, 3.0), (1e-2, 0.5, 1.0)])
def test_the_bound_is_the_loss_of_the_best_rate_limited_reciprocal(delta, v, q):
    lam = math.sqrt(v * delta / q)
    best = _loss(lambda k: np.clip(1.0 - (k / lam) ** 2, 0.0, 1.0), delta, lam)
    assert W.loss_bound(delta, v, q) == pytest.approx(best, rel=1e-6)
    # and it is the least: any other η within the rate limit loses more
    worse = _loss(lambda k: np.clip(1.2 - (k / lam) ** 2, 0.0, 1.0), delta, 1.1 * lam)
    assert worse > W.loss_bound(delta, v, q)
    assert W.loss_bound(delta, v, v / delta) == 0.0  # a limit the exact swing meets


def test_edr_on_the_near_miss_loses_at_least_the_bound_and_near_it_when_narrow():
    res = W.sweep()
    assert res["delta"] == pytest.approx(1e-3, rel=1e-6)
    ratios = {(r["eps3"], r["lam0"]): r["loss_over_bound"] for r in res["rows"]}
    # the bound holds to the accuracy of the k3 = sqrt(δ² + v²t²) model (1 %)
    assert min(ratios.values()) > 0.99
    # narrow wrist regions whose peak wrist rate is set by the swing: within 7 % of the bound
    for key in ((0.01, 0.005), (0.005, 0.0025), (0.004, 0.002)):
        assert ratios[key] < 1.07
    paper = next(r for r in res["rows"] if r["lam0"] == 0.5)
    near_limit = next(r for r in res["rows"] if r["eps3"] == 0.004)
    assert near_limit["peak_over_limit"] == pytest.approx(1.0, abs=0.05)
    assert paper["loss_deg"] / near_limit["loss_deg"] > 5.0
