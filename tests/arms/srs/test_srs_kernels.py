"""The compiled SRS separated inverse: exact mode against Pinocchio on the raw iiwa URDF
(J q̇ = twist and Jψ q̇ = ψ̇ to 1e-10, dψ/dt by finite differences of ψ(q), |det [J; Jψ]| =
d_se d_ew |sin θ2 sin θ4 sin θ6| |W - S|) on 10⁴ random configurations, single call = batch bit
for bit, damped = exact bit for bit outside every region, and the status codes."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from singav.arms.srs import iiwa_urdf
from singav.arms.srs import kinematics as K
from singav.arms.srs.kernels import C_SIZE, DIAG, srs_constants, srs_rates, srs_rates_batch
from singav.arms.srs.pattern import check_srs_model
from singav.reciprocals import DR, EDR, EXACT

N = 12_000
P0 = np.zeros(8)
P1 = np.array([0.1, 0.05, 0.1, 0.05, 0.1, 0.05, 0.1, 0.05])  # ε, λ0 per factor


def _variant() -> str:
    """The iiwa on a turned mount, axis 3 negated, a tool off axis 7 and turned."""
    text = iiwa_urdf.urdf_text(flange=(0.03, -0.02, 0.1), flange_rpy=(0.2, -0.4, 1.0))
    mount = ('  <link name="world"/>\n  <joint name="mount" type="fixed"><parent link="world"/>'
             '<child link="iiwa_link_0"/><origin xyz="0.3 -0.2 0.8" rpy="0.4 -1.1 2.3"/></joint>')
    text = text.replace('<robot name="iiwa14">', '<robot name="iiwa14">\n' + mount, 1)
    head, tail = text.split('<joint name="iiwa_joint_3"', 1)
    return head + '<joint name="iiwa_joint_3"' + tail.replace('<axis xyz="0 0 1"/>',
                                                              '<axis xyz="0 0 -1"/>', 1)


@pytest.fixture(scope="module", params=["iiwa", "variant"])
def arm(request):
    text = iiwa_urdf.urdf_text() if request.param == "iiwa" else _variant()
    model = pin.buildModelFromXML(text)
    return request.param, model, check_srs_model(model, "tool0")


@pytest.fixture(scope="module")
def sample():
    rng = np.random.default_rng(21)
    return (rng.uniform(-math.pi, math.pi, (N, 7)), rng.normal(size=(N, 6)),
            rng.normal(size=N))


def _batch(c, Q, TW, P):
    out, diag = np.empty((len(Q), 7)), np.empty((len(Q), 9))
    st = srs_rates_batch(Q, TW, P, c, out, diag)
    return st, out, diag


def test_exact_mode_tracks_twist_and_arm_angle_rate(arm, sample):
    """Wherever the factors (and the reference factor) exceed 1e-3: J q̇ = twist and Jψ q̇ = ψ̇
    to 1e-10 relative to |twist| + |ψ̇| (Pinocchio's J, the analytic Jψ), on ≥ 10⁴ configs."""
    name, model, g = arm
    Q, TW, P = sample
    c = srs_constants(g.constants, P0, EXACT)
    keep = np.array([np.min(np.abs(K.factors(g, q))) > 1e-3 for q in Q])
    assert keep.sum() >= 10_000
    st, out, _ = _batch(c, Q[keep], TW[keep], P[keep])
    assert st == 0
    data = model.createData()
    worst_t = worst_p = 0.0
    for q, tw, p, qd in zip(Q[keep], TW[keep], P[keep], out, strict=True):
        J = pin.computeFrameJacobian(model, data, q, g.frame_id, pin.LOCAL_WORLD_ALIGNED)
        scale = np.linalg.norm(tw) + abs(p)
        worst_t = max(worst_t, np.linalg.norm(J @ qd - tw) / scale)
        worst_p = max(worst_p, abs(K.arm_angle_jacobian(g, q) @ qd - p) / scale)
    assert worst_t < 1e-10 and worst_p < 1e-10, (name, worst_t, worst_p)


def test_exact_mode_arm_angle_rate_by_finite_differences(arm, sample):
    """The 5-point central difference of ψ along q̇ equals ψ̇ to 1e-8 relative to |twist| +
    |ψ̇|, where the factors exceed 0.05: (ψ(q - 2h q̇) - 8 ψ(q - h q̇) + 8 ψ(q + h q̇) -
    ψ(q + 2h q̇))/(12 h), h = 2e-4/|q̇| (a step of 2e-4 rad: truncation ~(2e-4)⁴ ψ⁽⁵⁾/30,
    rounding ~1e-16/2e-4)."""
    name, _, g = arm
    Q, TW, P = sample
    c = srs_constants(g.constants, P0, EXACT)
    out = np.empty(7)
    worst, n = 0.0, 0
    for q, tw, p in zip(Q[:4000], TW, P, strict=False):
        if np.min(np.abs(K.factors(g, q))) < 0.05:
            continue
        n += 1
        assert srs_rates(q, tw, p, c, out) == 0
        h = 2e-4 / np.linalg.norm(out)
        f = np.array([K.arm_angle(g, q + m * h * out) for m in (-2, -1, 1, 2)])
        f = (f - K.arm_angle(g, q) + math.pi) % (2 * math.pi) - math.pi
        rate = (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h)
        worst = max(worst, abs(rate - p) / (np.linalg.norm(tw) + abs(p)))
    assert n > 2000 and worst < 1e-8, (name, n, worst)


def test_determinant_is_the_factor_product(arm, sample):
    """|det [J; Jψ]| = d_se d_ew |k_s k_e k_w| |W - S| (eq. 15) to 1e-10 relative, where every
    factor exceeds 1e-3 (numpy's LU determinant is itself accurate to ~cond·1e-16 only; Jψ
    grows like 1/k_ref, the determinant does not)."""
    name, model, g = arm
    Q = sample[0][:10_000]
    data = model.createData()
    worst = 0.0
    for q in Q:
        k = K.factors(g, q)
        if np.min(np.abs(k)) < 1e-3:
            continue
        J = pin.computeFrameJacobian(model, data, q, g.frame_id, pin.LOCAL_WORLD_ALIGNED)
        det = abs(np.linalg.det(np.vstack([J, K.arm_angle_jacobian(g, q)])))
        P = K.points(g, q)
        want = g.d_se * g.d_ew * abs(k[0] * k[1] * k[2]) * np.linalg.norm(P[2] - P[0])
        worst = max(worst, abs(det - want) / want)
    assert worst < 1e-10, (name, worst)


@pytest.mark.parametrize("kind, p, rule", [(EXACT, P0, 0.0), (EDR, P1, 0.0), (DR, P1, 0.0),
                                           (EDR, P1, 1.5)])
def test_single_call_equals_batch_bit_for_bit(arm, sample, kind, p, rule):
    name, _, g = arm
    Q, TW, P = (x[:3000] for x in sample)
    Q = Q.copy()
    Q[::7, 1] = 0.0  # some rows on the shoulder surface (EXACT: status 2 there)
    c = srs_constants(g.constants, p, kind, rule, 0.3)
    _, out, diag = _batch(c, Q, TW, P)
    one = np.empty(7)
    for i in range(len(Q)):
        srs_rates(Q[i], TW[i], P[i], c, one)
        assert np.array_equal(one, out[i], equal_nan=True), (name, i)
        assert np.array_equal(c[DIAG:C_SIZE], diag[i], equal_nan=True), (name, i)


@pytest.mark.parametrize("kind", [DR, EDR])
def test_damped_equals_exact_outside_every_region(arm, sample, kind):
    name, _, g = arm
    Q, TW, P = sample
    keep = np.array([np.min(np.abs(K.factors(g, q))) > 0.1 for q in Q])
    ce = srs_constants(g.constants, P0, EXACT)
    cd = srs_constants(g.constants, P1, kind)
    _, a, da = _batch(ce, Q[keep], TW[keep], P[keep])
    _, b, db = _batch(cd, Q[keep], TW[keep], P[keep])
    assert keep.sum() > 5000
    assert np.array_equal(a, b) and np.array_equal(da, db)


def test_factors_in_the_diagnostics(arm, sample):
    """diag[:4] are the factors of :func:`kinematics.factors` bit for bit; λ is 0 outside each
    region and λ0 (1 - (k/ε)²) inside; diag[8] the ψ̇ used (the command without the rule)."""
    _, _, g = arm
    Q, TW, P = (x[:2000] for x in sample)
    _, _, diag = _batch(srs_constants(g.constants, P1, EDR), Q, TW, P)
    for q, d in zip(Q, diag, strict=True):
        k = K.factors(g, q)
        assert np.array_equal(d[:4], k)
        lam = np.where(np.abs(k) <= 0.1, 0.05 * (1 - (k / 0.1) ** 2), 0.0)
        np.testing.assert_allclose(d[4:8], lam, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(diag[:, 8], P)


def test_statuses(arm):
    name, _, g = arm
    c = srs_constants(g.constants, P0, EXACT)
    out = np.empty(7)
    q, tw = np.full(7, 0.4), np.ones(6)
    assert srs_rates(q, tw, 0.1, c, out) == 0
    for bad_q, bad_tw, psi in ((np.r_[np.nan, q[1:]], tw, 0.1), (np.r_[2e6, q[1:]], tw, 0.1),
                               (q, np.r_[np.inf, tw[1:]], 0.1), (q, np.r_[1e151, tw[1:]], 0.1),
                               (q, tw, math.nan), (q, tw, 1e151)):
        assert srs_rates(bad_q, bad_tw, psi, c, out) == 1
        assert np.all(np.isnan(out))
    for k in ((0.0, None, None), (None, 0.0, None), (None, None, 0.0)):
        qs = K.configuration_with_factors(g, q, *k)
        assert srs_rates(qs, tw, 0.1, c, out) == 2, (name, k)  # exact reciprocal at k = 0
        cd = srs_constants(g.constants, P1, EDR)
        assert srs_rates(qs, tw, 0.1, cd, out) == 0 and np.all(np.isfinite(out))
    candle = K.configuration_with_factors(g, q, 0.0, 0.0, None)  # W on axis 1: k_ref = 0
    assert srs_rates(candle, tw, 0.1, c, out) == 2 and c[DIAG + 3] == 0.0
    assert srs_rates(np.zeros(6), tw, 0.1, c, out) == 3
    assert srs_rates(q, np.zeros(7), 0.1, c, out) == 3
    assert srs_rates(q, tw, 0.1, c, np.empty(6)) == 3
    assert srs_rates(q[None, :], tw, 0.1, c, out) == 3


def test_batch_reports_the_first_failing_row_and_computes_the_others(arm):
    _, _, g = arm
    c = srs_constants(g.constants, P0, EXACT)
    rng = np.random.default_rng(3)
    Q, TW, P = rng.uniform(-1, 1, (10, 7)), rng.normal(size=(10, 6)), rng.normal(size=10)
    Q[4, 0] = np.nan
    Q[7] = K.configuration_with_factors(g, Q[7], k_wrist=0.0)
    st, out, _ = _batch(c, Q, TW, P)
    assert st == 1
    assert np.all(np.isnan(out[4])) and not np.all(np.isfinite(out[7]))
    ok = [i for i in range(10) if i not in (4, 7)]
    assert np.all(np.isfinite(out[ok]))
    st, _, _ = _batch(c, Q[5:], TW[5:], P[5:])
    assert st == 2
    st, _, _ = _batch(c, Q[:0], TW[:0], P[:0])
    assert st == 0
    out, diag = np.empty((10, 7)), np.empty((10, 9))
    for args in ((Q, TW[:9], P, c, out, diag), (Q, TW, P[:9], c, out, diag),
                 (Q, TW, P, c, out[:9], diag), (Q, TW, P, c, out, diag[:5]),
                 (Q[:, :6], TW, P, c, out, diag), (Q, TW, P, c[:-1], out, diag)):
        assert srs_rates_batch(*args) == 3


def test_constants_are_validated(arm):
    _, _, g = arm
    with pytest.raises(ValueError, match="geometry_constants"):
        srs_constants(np.zeros(3), P0, EXACT)
    with pytest.raises(ValueError, match="8 finite values"):
        srs_constants(g.constants, np.r_[P1[:7], -1.0], EDR)
    with pytest.raises(ValueError, match="kind"):
        srs_constants(g.constants, P1, 7)
    with pytest.raises(ValueError, match="rule_gain"):
        srs_constants(g.constants, P1, EDR, -1.0, 0.2)
