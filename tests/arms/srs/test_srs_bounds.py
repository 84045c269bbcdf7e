"""Damped SRS rates on and near every singular surface (and their intersections) are finite and
within the derived per-joint bound (eq. 19); a damped factor's error lies along its own
direction (eq. 18), against Pinocchio's Jacobian on the raw iiwa URDF."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pinocchio as pin
import pytest

from singav.arms.srs import bounds, iiwa_urdf
from singav.arms.srs import kinematics as K
from singav.arms.srs.kernels import srs_constants, srs_rates_batch
from singav.arms.srs.pattern import check_srs_model
from singav.reciprocals import DR, EDR, peak_reciprocal

EPS = 0.1
#: (ε, λ0) per factor: the placeholder preset and a narrow one (the paper's wrist ε3 = 0.05
#: with λ0 = ε/2; tiny regions for the rest)
PRESETS = {"wide": [(EPS, EPS / 2)] * 4, "narrow": [(0.05, 0.025), (1e-3, 5e-4), (0.05, 0.025),
                                                    (1e-3, 5e-4)]}
TINY = [0.0, 1e-300, -1e-300, 1e-200, -1e-100, 1e-30, -1e-16, 1e-8, -1e-4, 1e-2]


def _edges(eps: float) -> list[float]:
    return [s * eps * f for s in (1, -1) for f in (0.5, 1 - 1e-12, 1.0, 1 + 1e-12)]


@pytest.fixture(scope="module")
def iiwa():
    model = pin.buildModelFromUrdf(str(iiwa_urdf.urdf_path()))
    return model, check_srs_model(model, "tool0")


def _near_reference(g, rng, n: int, deltas) -> np.ndarray:
    """Configurations with the wrist point on or near axis 1 (k_ref ≈ 0, shoulder and elbow away
    from 0): θ3 = 0 and θ4 with D_x = d_se sin θ2 + d_ew sin(θ2 + θ4) = 0, then moved by δ."""
    out = []
    for _ in range(n):
        th2 = rng.choice([-1, 1]) * rng.uniform(0.3, 1.1)
        th4 = math.asin(-g.d_se / g.d_ew * math.sin(th2)) - th2
        for d in deltas:
            q = rng.uniform(-math.pi, math.pi, 7)
            q[1], q[2], q[3] = th2, 0.0, -(th4 + d)  # the iiwa: θ = s q, s4 = -1, o = 0
            out.append(q)
    return np.array(out)


class _Base:
    """Random base configurations, alternately with θ2, θ4, θ6 on the branch through 0 (where
    the factors' exact values are reached) and through π (within 3.5e-16 of them)."""

    def __init__(self, rng) -> None:
        self.rng, self.i = rng, 0

    def __call__(self) -> np.ndarray:
        q = self.rng.uniform(-math.pi, math.pi, 7)
        q[[1, 3, 5]] = self.rng.uniform(-1.4, 1.4, 3) + (math.pi if self.i % 2 else 0.0)
        self.i += 1
        return q


def surface_configurations(g, rng) -> np.ndarray:
    """Each factor alone at 0, tiny values and its region edges; pairs and the triple of shoulder,
    elbow and wrist at tiny values and edges; the reference factor at 0 (the candle) and near it,
    also with the wrist factor at tiny values."""
    vals = TINY + _edges(EPS) + _edges(0.05) + _edges(1e-3)
    base = _Base(rng)
    qs = []
    for which in range(3):
        for v in vals:
            for _ in range(4):
                ks = [None, None, None]
                ks[which] = v
                qs.append(K.configuration_with_factors(g, base(), *ks))
    for a, b in itertools.combinations(range(3), 2):
        for va, vb in itertools.product(TINY[:6] + _edges(EPS)[:2], repeat=2):
            ks = [None, None, None]
            ks[a], ks[b] = va, vb
            qs.append(K.configuration_with_factors(g, base(), *ks))
    for v in TINY + _edges(EPS):
        qs.append(K.configuration_with_factors(g, base(), v, v, v))
    for v in TINY[:5]:
        candle = K.configuration_with_factors(g, base(), 0.0, 0.0, v)
        qs.append(candle)
    near = _near_reference(g, rng, 10, [0.0, 1e-16, 1e-12, 1e-8, 1e-4, 1e-2, 0.05, 0.2])
    qs += list(near)
    for q, v in zip(near[::3], itertools.cycle(TINY), strict=False):
        qs.append(K.configuration_with_factors(g, q, k_wrist=v))
    return np.array(qs)


@pytest.fixture(scope="module")
def surfaces(iiwa):
    return surface_configurations(iiwa[1], np.random.default_rng(31))


def _ratios(g, c, B, Q, rng, rule_gain=0.0, rho_min=None) -> float:
    """Largest |q̇_i|/bound_i over Q and 6 random commands per row (rates must be finite)."""
    worst = 0.0
    for _ in range(6):
        TW = rng.normal(size=(len(Q), 6)) * rng.choice([1e-3, 1.0, 1e3])
        P = rng.normal(size=len(Q))
        out = np.empty((len(Q), 7))
        assert srs_rates_batch(Q, TW, P, c, out, np.empty((1, 9))) == 0
        assert np.all(np.isfinite(out))
        for tw, p, qd in zip(TW, P, out, strict=True):
            b = bounds.rate_bound(g, tw, p, B, rho_min, rule_gain)
            worst = max(worst, float(np.max(np.abs(qd) / b)))
    return worst


@pytest.mark.parametrize("kind", ["dr", "edr"])
@pytest.mark.parametrize("preset", list(PRESETS))
def test_rates_on_and_near_every_surface_are_within_the_bound(iiwa, surfaces, kind, preset):
    _, g = iiwa
    k = np.array([K.factors(g, q) for q in surfaces])
    assert np.any(k[:, 0] == 0) and np.any(k[:, 1] == 0) and np.any(k[:, 2] == 0)
    assert np.any(k[:, 3] == 0) and np.any((k[:, 3] > 0) & (k[:, 3] < 1e-15))
    assert np.any(np.abs(k[:, 0]) == 1e-300) and np.any(np.all(k[:, :3] == 0, axis=1))
    pairs = PRESETS[preset]
    p = np.array(pairs).reshape(8)
    c = srs_constants(g.constants, p, DR if kind == "dr" else EDR)
    B = np.array([peak_reciprocal(kind, e, v) for e, v in pairs])
    worst = _ratios(g, c, B, surfaces, np.random.default_rng(7))
    assert worst <= 1.0, worst


def test_the_bound_with_the_rule_and_within_the_joint_4_range(iiwa, surfaces):
    """With the ψ̇ rule (its term enters Ω_u) and, for configurations with |θ4| ≤ 120° (the
    iiwa's range), with ρ_min from :func:`bounds.rho_min_for` (a tighter bound: 0.41 m)."""
    _, g = iiwa
    pairs = PRESETS["wide"]
    B = np.array([peak_reciprocal("edr", e, v) for e, v in pairs])
    c = srs_constants(g.constants, np.array(pairs).reshape(8), EDR, 2.0, 0.3)
    assert _ratios(g, c, B, surfaces, np.random.default_rng(8), rule_gain=2.0) <= 1.0
    lim = math.radians(120)
    inside = surfaces[np.abs((surfaces[:, 3] + math.pi) % (2 * math.pi) - math.pi) <= lim]
    rho_min = bounds.rho_min_for(g, lim)
    assert 0.41 < rho_min < 0.42
    c = srs_constants(g.constants, np.array(pairs).reshape(8), EDR)
    worst = _ratios(g, c, B, inside, np.random.default_rng(9), rho_min=rho_min)
    assert 0.05 < worst <= 1.0, worst  # within the bound, and the bound not vacuous


def test_rho_min_for_is_the_smallest_wrist_distance(iiwa):
    _, g = iiwa
    th = np.linspace(-2.0, 2.0, 4001)
    rho = np.sqrt(g.d_se ** 2 + g.d_ew ** 2 + 2 * g.d_se * g.d_ew * np.cos(th))  # eq. 16
    q = np.zeros(7)
    for t in th[::400]:
        q[3] = -t  # θ4 = -q4 on the iiwa
        P = K.points(g, q)
        assert abs(np.linalg.norm(P[2] - P[0]) - math.sqrt(
            g.d_se ** 2 + g.d_ew ** 2 + 2 * g.d_se * g.d_ew * math.cos(t))) < 1e-15
    assert abs(bounds.rho_min_for(g, 2.0) - rho.min()) < 1e-15
    assert bounds.rho_min_for(g, math.pi) == pytest.approx(g.rho_min, abs=1e-15)
    with pytest.raises(ValueError, match="theta4_max"):
        bounds.rho_min_for(g, 4.0)


def test_rate_bound_refuses_bad_input(iiwa):
    _, g = iiwa
    B = np.ones(4)
    with pytest.raises(ValueError, match="twist"):
        bounds.rate_bound(g, np.zeros(5), 0.0, B)
    with pytest.raises(ValueError, match="psi_dot"):
        bounds.rate_bound(g, np.zeros(6), math.inf, B)
    with pytest.raises(ValueError, match="B"):
        bounds.rate_bound(g, np.zeros(6), 0.0, np.r_[B[:3], math.inf])
    with pytest.raises(ValueError, match="rho_min"):
        bounds.rate_bound(g, np.zeros(6), 0.0, B, rho_min=0.0)


# ----------------------------------------------------------------------------- error directions
def _residual(model, data, g, q, qd, tw, p) -> np.ndarray:
    """[J q̇ - twist; Jψ q̇ - ψ̇] (Pinocchio's J, the analytic Jψ)."""
    J = pin.computeFrameJacobian(model, data, q, g.frame_id, pin.LOCAL_WORLD_ALIGNED)
    return np.concatenate([J @ qd - tw, [K.arm_angle_jacobian(g, q) @ qd - p]])


@pytest.mark.parametrize("which", [0, 1, 2, 3])
def test_a_damped_factor_errs_along_its_own_direction(iiwa, which):
    """One factor damped (EDR, ε = 0.2), the others exact and away from 0: the residual lies
    along that factor's row of error_directions to 1e-10 relative to |twist| + |ψ̇|, and is
    not zero (the factor loses accuracy there)."""
    model, g = iiwa
    data = model.createData()
    rng = np.random.default_rng(40 + which)
    p = np.zeros(8)
    p[0::2] = 1e-12
    p[2 * which], p[2 * which + 1] = 0.2, 0.1
    c = srs_constants(g.constants, p, EDR)
    if which < 3:
        qs = []
        for _ in range(600):
            ks = [None, None, None]
            ks[which] = rng.uniform(-0.2, 0.2)
            qs.append(K.configuration_with_factors(g, rng.uniform(-math.pi, math.pi, 7), *ks))
        Q = np.array(qs)
    else:
        Q = _near_reference(g, rng, 60, [1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.15])
    keep = [q for q in Q if np.min(np.abs(np.delete(K.factors(g, q), which))) > 0.25]
    assert len(keep) > 100
    worst, lost = 0.0, 0.0
    out = np.empty((1, 7))
    for q in keep:
        tw, ps = rng.normal(size=6), float(rng.normal())
        srs_rates_batch(q[None, :], tw[None, :], np.array([ps]), c, out, np.empty((1, 9)))
        r = _residual(model, data, g, q, out[0], tw, ps)
        d = bounds.error_directions(g, q)[which]
        off = r - (r @ d) / (d @ d) * d
        worst = max(worst, np.linalg.norm(off) / (np.linalg.norm(tw) + abs(ps)))
        lost = max(lost, np.linalg.norm(r) / (np.linalg.norm(tw) + abs(ps)))
    assert worst < 1e-10 and lost > 1e-3, (which, worst, lost)


def test_all_damped_err_within_the_span(iiwa):
    model, g = iiwa
    data = model.createData()
    rng = np.random.default_rng(50)
    c = srs_constants(g.constants, np.array([0.2, 0.1] * 4), EDR)
    Q = [K.configuration_with_factors(g, rng.uniform(-math.pi, math.pi, 7),
                                      *rng.uniform(-0.2, 0.2, 3)) for _ in range(500)]
    Q += list(_near_reference(g, rng, 30, [1e-3, 0.05, 0.15]))
    worst, n = 0.0, 0
    out = np.empty((1, 7))
    for q in Q:
        if K.factors(g, q)[3] < 1e-3:
            continue
        n += 1
        tw, ps = rng.normal(size=6), float(rng.normal())
        srs_rates_batch(q[None, :], tw[None, :], np.array([ps]), c, out, np.empty((1, 9)))
        r = _residual(model, data, g, q, out[0], tw, ps)
        D = bounds.error_directions(g, q).T
        coef = np.linalg.lstsq(D, r, rcond=None)[0]
        worst = max(worst, np.linalg.norm(r - D @ coef) / (np.linalg.norm(tw) + abs(ps)))
    assert n > 500 and worst < 1e-10, worst


def test_error_directions_shape_and_units(iiwa):
    """Rows: shoulder [x1 × (W - S); 0; ψ part], elbow [u; 0; 0] (unit), wrist [x5 × (p - W);
    x5; 0] (unit angular part), reference e_ψ; undefined (ValueError) on the reference axis."""
    _, g = iiwa
    q = np.array([0.3, 0.8, -0.5, 1.1, 0.4, -0.9, 0.2])
    d = bounds.error_directions(g, q)
    P = K.points(g, q)
    assert abs(np.linalg.norm(d[1, :3]) - 1.0) < 1e-15 and np.all(d[1, 3:] == 0)
    np.testing.assert_allclose(d[1, :3], (P[2] - P[0]) / np.linalg.norm(P[2] - P[0]), atol=1e-15)
    assert abs(np.linalg.norm(d[2, 3:6]) - 1.0) < 1e-15 and d[2, 6] == 0
    np.testing.assert_allclose(d[2, :3], np.cross(d[2, 3:6], P[3] - P[2]), atol=1e-15)
    assert np.all(d[0, 3:6] == 0) and abs(d[0, :3] @ (P[2] - P[0])) < 1e-15
    np.testing.assert_array_equal(d[3], [0, 0, 0, 0, 0, 0, 1])
    with pytest.raises(ValueError, match="reference axis"):
        bounds.error_directions(g, np.zeros(7))
