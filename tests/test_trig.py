"""singav._trig: the kernels' sine-cosine pair and its blocked (vectorised) form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

import singav
from singav._trig import SINCOS_MAX, sincos
from singav._validate import ANGLE_MAX
from singav.kernels_common import BLOCK, block_sincos


@njit(cache=True)
def _many(x, S, C):
    for i in range(x.shape[0]):
        S[i], C[i] = sincos(x[i])


def _ulps(got: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """|got - ref| in units of the last place of ref (the spacing at |ref|)."""
    return np.abs(got - ref) / np.spacing(np.abs(ref))


def test_range_covers_the_accepted_angles():
    assert SINCOS_MAX >= ANGLE_MAX + 4 * math.pi  # the mapped kernels add offsets ≤ π


@pytest.mark.parametrize("lim", [0.8, math.pi, 100.0, 1e4, 1e6])
def test_accuracy_against_numpy(lim):
    x = np.random.default_rng(int(lim)).uniform(-lim, lim, 400_000)
    S, C = np.empty_like(x), np.empty_like(x)
    _many(x, S, C)
    rs, rc = np.sin(x), np.cos(x)
    assert np.abs(S - rs).max() <= 2.3e-16 and np.abs(C - rc).max() <= 2.3e-16
    assert _ulps(S, rs).max() <= 2.0 and _ulps(C, rc).max() <= 2.0


def test_reduction_near_multiples_of_half_pi():
    """Where sin or cos is tiny the reduction must keep its digits: k π/2 (as doubles) for
    |k| up to 6e5, and a few ulps beside them."""
    k = np.arange(-600_000, 600_001, 997, dtype=float)
    x = np.concatenate([k * (np.pi / 2), np.nextafter(k * (np.pi / 2), np.inf)])
    S, C = np.empty_like(x), np.empty_like(x)
    _many(x, S, C)
    assert np.abs(S - np.sin(x)).max() <= 2.3e-16 and np.abs(C - np.cos(x)).max() <= 2.3e-16
    tiny = np.abs(np.sin(x)) < 1e-6
    assert tiny.sum() > 1000
    assert _ulps(S[tiny], np.sin(x[tiny])).max() <= 2.0


def test_special_values():
    assert sincos(0.0) == (0.0, 1.0)
    assert sincos(-0.0) == (0.0, 1.0)  # the sign of a zero sine is not kept
    assert sincos(math.pi / 2) == (1.0, pytest.approx(math.cos(math.pi / 2), abs=1e-16))
    for bad in (math.nan, math.inf, -math.inf):
        assert not any(math.isfinite(v) for v in sincos(bad))


@njit(cache=True)
def _blocked(Q, so, c, nang):
    n = Q.shape[0]
    X, S, C = np.zeros(6 * BLOCK), np.empty(6 * BLOCK), np.empty(6 * BLOCK)
    S_out, C_out = np.empty((n, nang)), np.empty((n, nang))
    for i0 in range(0, n, BLOCK):
        m = min(BLOCK, n - i0)
        block_sincos(Q, i0, m, nang, c, so, X, S, C)
        for j in range(m):
            for k in range(nang):
                S_out[i0 + j, k], C_out[i0 + j, k] = S[k * BLOCK + j], C[k * BLOCK + j]
    return S_out, C_out


@pytest.mark.parametrize("mapped", [False, True])
def test_block_equals_scalar_bit_for_bit(mapped):
    """The vectorised block loop computes exactly what the scalar call does (no contraction
    or reassociation), including the affine angle map s q + o of the mapped DH kernel."""
    rng = np.random.default_rng(5)
    Q = rng.uniform(-50, 50, (2 * BLOCK + 7, 6))
    c = np.zeros(12)
    c[:6] = [1, -1, 1, -1, 1, 1]
    c[6:] = rng.uniform(-3, 3, 6)
    S, C = _blocked(Q, 0 if mapped else -1, c, 6)
    th = c[:6] * Q + c[6:] if mapped else Q
    for i in range(Q.shape[0]):
        for k in range(6):
            assert (S[i, k], C[i, k]) == sincos(th[i, k])


@pytest.mark.parametrize("name", ["paper6r", "jaco2", "ur5"])
def test_batch_kernels_equal_single_calls_bit_for_bit(name):
    """Each arm's batch kernel (blocked trig) = its single call (scalar trig), bit for bit, over
    rows that span several blocks and include rows inside the singular regions."""
    arm = singav.load(name)
    s = singav.SeparationSolver(arm, "edr", params="paper")
    rng = np.random.default_rng(6)
    Q = arm.random_configurations(3 * BLOCK + 5, rng)
    Q[::9, 4] = 1e-4  # wrist inside its region (|k3| = |sin q5| ≤ ε3)
    TW = rng.standard_normal(Q.shape)
    res = s.solve(Q, TW)
    qd = s.joint_velocity(Q, TW)
    assert np.array_equal(qd, res.qd)
    for i in range(Q.shape[0]):
        r = s.solve(Q[i], TW[i])
        assert np.array_equal(r.qd, qd[i]) and np.array_equal(r.factors, res.factors[i])
    assert np.any(res.damping[:, 2] > 0)
