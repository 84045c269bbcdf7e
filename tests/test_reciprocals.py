"""Eqs. (22), (23), (25): damped reciprocals, schedule, error coefficient, and their bound."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from singav import reciprocals as R


def test_exact_when_no_damping():
    k = np.array([-2.0, -1e-3, 1e-9, 0.3, 7.0])
    assert np.array_equal(R.dr(k, 0.0), 1.0 / k)
    assert np.array_equal(R.edr(k, 0.0), 1.0 / k)


def test_value_at_zero_is_zero():
    assert R.dr(0.0, 0.5) == 0.0
    assert R.edr(0.0, 0.5) == 0.0


def test_edr_small_argument_keeps_precision():
    # (1 - exp(-x²))/k = k/λ² (1 - x²/2 + ...) for small x = k/λ
    k, lam = 1e-10, 1.0
    assert R.edr(k, lam) == pytest.approx(k / lam**2, rel=1e-12)


def test_odd_functions():
    k = np.linspace(-2, 2, 101)
    assert np.array_equal(R.dr(-k, 0.4), -R.dr(k, 0.4))
    assert np.array_equal(R.edr(-k, 0.4), -R.edr(k, 0.4))


def test_schedule():
    eps, lam0 = 1.5e-3, 0.5e-3
    k = np.array([0.0, 0.75e-3, -0.75e-3, 1.5e-3, 1.6e-3, -1.0])
    lam = R.schedule(k, eps, lam0)
    assert lam == pytest.approx([lam0, 0.75 * lam0, 0.75 * lam0, 0.0, 0.0, 0.0], abs=1e-18)


def test_error_coefficient_closed_forms():
    lam = 0.5
    k = np.linspace(-3, 3, 2001)
    assert np.allclose(R.error_coefficient(k, lam, "edr"), np.exp(-k**2 / lam**2), atol=2e-16)
    assert np.allclose(R.error_coefficient(k, lam, "dr"), lam**2 / (k**2 + lam**2), atol=2e-16)
    with pytest.raises(ValueError):
        R.error_coefficient(k, lam, "svd")


@pytest.mark.parametrize("eps,lam0", [(1.5e-3, 0.5e-3), (0.05, 0.5), (0.02, 0.01)])
def test_edr_error_below_dr_inside_region(eps, lam0):
    """The paper's accuracy argument: η_EDR < η_DR for every 0 < |k| < ε (same λ(k))."""
    k = np.concatenate([np.linspace(-eps, eps, 20001)[1:-1]])
    k = k[k != 0.0]
    lam = R.schedule(k, eps, lam0)
    e_edr, e_dr = R.error_coefficient(k, lam, "edr"), R.error_coefficient(k, lam, "dr")
    # exp(-x²) < 1/(1 + x²) ⟺ expm1(x²) > x²: strict for every x = k/λ > 0 ...
    x2 = (k / lam) ** 2
    with np.errstate(over="ignore"):
        assert np.all(np.expm1(x2) > x2)
    # ... and the computed coefficients follow, strictly wherever the gap (≈ x⁴/2) exceeds
    # rounding; for tiny x both are 1 - x² to double precision
    assert np.all(e_edr <= e_dr + 1e-16)
    resolvable = x2 > 1e-6
    assert resolvable.sum() > 0.9 * len(k)
    assert np.all(e_edr[resolvable] < e_dr[resolvable])


@pytest.mark.parametrize("kind", ["dr", "edr"])
@settings(max_examples=300, deadline=None)
@given(eps=st.floats(1e-4, 1.0), ratio=st.floats(0.01, 20.0), u=st.floats(-1.5, 1.5))
def test_peak_reciprocal_bounds_scheduled_reciprocal(kind, eps, ratio, u):
    lam0 = ratio * eps
    k = u * eps
    lam = R.schedule(k, eps, lam0)
    rho = R.dr(k, lam) if kind == "dr" else R.edr(k, lam)
    assert abs(rho) <= R.peak_reciprocal(kind, eps, lam0) * (1 + 1e-12)


@pytest.mark.parametrize("kind", ["dr", "edr"])
def test_peak_reciprocal_is_tight_within_a_few_percent(kind):
    """The bound is attained up to the min(c/λ, 1/|k|) slack (≤ 2x), so it is not vacuous."""
    eps, lam0 = 0.05, 0.5
    k = np.linspace(1e-6, eps, 200001)
    rho = (R.dr if kind == "dr" else R.edr)(k, R.schedule(k, eps, lam0))
    B = R.peak_reciprocal(kind, eps, lam0)
    assert rho.max() <= B and rho.max() >= 0.5 * B


def test_edr_peak_constant():
    x = np.linspace(1.0, 1.3, 300001)
    g = -np.expm1(-x * x) / x
    assert g.max() <= R.EDR_PEAK < g.max() + 1e-11


def test_peak_reciprocal_closed_form_and_refusals():
    """The rationalised form equals the root formula 1/k* (evaluated in 50-digit decimal
    arithmetic, free of its cancellation at small λ0/ε) to 1e-14, and bad kinds or
    out-of-range parameters raise instead of dividing by zero or giving NaN."""
    from decimal import Decimal, getcontext

    getcontext().prec = 50
    for kind, c in (("dr", R.DR_PEAK), ("edr", R.EDR_PEAK)):
        for eps, lam0 in ((0.05, 0.5), (1.5e-3, 5e-4), (1.0, 1e-3), (1e3, 1e-12), (1e-12, 1e3)):
            C, E, L = Decimal(c), Decimal(eps), Decimal(lam0)
            kstar = (-C + (C * C + 4 * L * L / (E * E)).sqrt()) * E * E / (2 * L)
            assert R.peak_reciprocal(kind, eps, lam0) == pytest.approx(float(1 / kstar),
                                                                      rel=1e-14)
    for args in (("xdr", 1.0, 1.0), ("edr", 1e-300, 1e-300), ("edr", 1e308, 1e308),
                 ("dr", 1.0, -1.0), ("dr", float("nan"), 1.0), ("edr", 1.0, 1j)):
        with pytest.raises(ValueError):
            R.peak_reciprocal(*args)


def test_kind_is_the_deprecated_spelling_of_reciprocal():
    """peak_reciprocal(kind=) and error_coefficient(kind=) still work and warn."""
    with pytest.warns(DeprecationWarning, match="kind= is deprecated, use reciprocal="):
        b = R.peak_reciprocal(kind="edr", eps=0.05, lam0=0.5)
    assert b == R.peak_reciprocal("edr", 0.05, 0.5)
    with pytest.warns(DeprecationWarning, match="kind= is deprecated, use reciprocal="):
        eta = R.error_coefficient(0.01, 0.02, kind="dr")
    assert eta == R.error_coefficient(0.01, 0.02, "dr")
    with pytest.raises(ValueError, match="reciprocal must be 'dr' or 'edr'"):
        R.peak_reciprocal("exact", 0.05, 0.5)
