"""Damping parameters and presets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from singav._validate import TWIST_MAX
from singav.params import EPS_RANGE, LAM0_RANGE, DampingParams, preset, presets, resolve
from singav.reciprocals import peak_reciprocal


def test_paper_preset_in_metres():
    p = preset("paper")
    assert p.eps == (1.5e-3, 1.5e-3, 0.05)
    assert p.lam0 == (0.5e-3, 0.5e-3, 0.5)


def test_presets_listed_and_valid(arm):
    assert {"paper", "default"} <= set(presets())
    for name in presets():
        assert isinstance(preset(name, arm), DampingParams)


def test_default_needs_arm():
    with pytest.raises(ValueError, match="arm"):
        preset("default")


def test_default_rule_meets_its_rate_targets(arm):
    """The per-robot default keeps B_i x (s x nominal command) at the velocity limits (its
    definition), with one scale s <= 1 for the three factors: 1 where the unscaled regions
    cover at most 22 % of the rule's joint-space sample, else the scale at which they do.
    """
    from singav.params import region_coverage
    from singav.separation import SeparationSolver

    p = preset("default", arm)
    assert p.lam0 == pytest.approx(tuple(e / 2 for e in p.eps))
    B = SeparationSolver(arm, "edr", params=p).reciprocal_bounds()
    L = np.hypot(arm.family.dh.a3, arm.family.dh.d4)
    s = np.array([B[0] * 0.1 / arm.qd_max[0],
                  B[1] * L / arm.family.dh.a2 * 0.1 / min(arm.qd_max[1:3]),
                  B[2] * 0.5 / min(arm.qd_max[3], arm.qd_max[5])])
    np.testing.assert_allclose(s, s[0], rtol=1e-9)  # B ∝ 1/ε: one scale of the command
    s = 1.0 / s[0]
    assert s <= 1.0 + 1e-12
    assert region_coverage(arm, p.eps) <= 0.22
    unscaled = region_coverage(arm, tuple(e / s for e in p.eps))
    assert (unscaled > 0.22) == (s < 1.0 - 1e-12)


def test_unknown_preset():
    with pytest.raises(ValueError, match="paper"):
        preset("nope")


@pytest.mark.parametrize(
    "eps,lam0",
    [((0.0, 1, 1), (1, 1, 1)), ((-1, 1, 1), (1, 1, 1)), ((1, 1, 1), (1, -0.1, 1)),
     ((1, math.nan, 1), (1, 1, 1)), ((1, 1, 1), (1, 1, math.inf)), ((1, 1), (1, 1, 1))],
)
def test_invalid_params(eps, lam0):
    with pytest.raises(ValueError):
        DampingParams(eps, lam0)


@pytest.mark.parametrize(
    "eps,lam0,match",
    [((1e-300,) * 3, (1e-300,) * 3, r"eps \(\[0\], k1\)"),
     ((1e308,) * 3, (1e308,) * 3, r"eps \(\[0\], k1\)"),
     ((1, 1, 1), (1, 1e-13, 1), r"lam0 \(\[1\], k2\)"),
     ((1, 1, 1), (1, 1, 1e4), r"lam0 \(\[2\], k3\)"),
     ((1, 1, 1 + 1j), (1, 1, 1), r"eps \(\[2\], k3\) must be a real number"),
     ((1, 1, True), (1, 1, 1), "real number"),
     ((1, 1, "1"), (1, 1, 1), "real number"),
     (1.0, (1, 1, 1), "sequences")],
)
def test_params_outside_the_documented_ranges(eps, lam0, match):
    with pytest.raises(ValueError, match=match):
        DampingParams(eps, lam0)


def test_range_ends_accepted_and_bounds_finite(paper6r):
    """At every corner of the accepted ranges the reciprocal and rate bounds are finite."""
    from singav.separation import SeparationSolver

    lo, hi = EPS_RANGE
    for e in (lo, hi):
        for v in (0.0, LAM0_RANGE[0], LAM0_RANGE[1]):
            p = DampingParams((e,) * 3, (v,) * 3)
            for kind in ("dr", "edr"):
                B = peak_reciprocal(kind, e, v)
                assert B == math.inf if v == 0.0 else (0.0 < B < 1e13)
                if v > 0.0:
                    s = SeparationSolver(paper6r, reciprocal=kind, params=p)
                    tw = np.full(6, TWIST_MAX)
                    assert np.all(np.isfinite(s.rate_bound(tw)))


def test_frozen_and_resolve():
    p = DampingParams((1e-3, 1e-3, 0.1), (0.0, 1e-4, 0.1))
    with pytest.raises(AttributeError):
        p.eps = (1, 1, 1)
    assert resolve(p) is p and resolve("paper") == preset("paper")
    with pytest.raises(ValueError):
        resolve(3)
