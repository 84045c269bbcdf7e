"""``SeparationSolver`` on the iiwa (the SRS family): the exact mode against Pinocchio on the
raw URDF (the twist and the arm-angle rate), the damped modes (equal to the exact one outside
the regions, finite and within ``rate_bound`` on and near every surface, the twist error along
the damped factor's direction only), ψ̇ given as a function, the compiled step, the refusals."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import singav
from singav.arms.srs import iiwa_urdf, kinematics
from singav.arms.srs.separation import ShoulderRule
from singav.exceptions import SingularConfiguration


@pytest.fixture(scope="module")
def iiwa() -> singav.Arm:
    return singav.load("iiwa14")


@pytest.fixture(scope="module")
def raw():
    """Pinocchio on the raw URDF (not the arm's extracted model): model, data, tool frame."""
    model = pin.buildModelFromUrdf(str(iiwa_urdf.urdf_path()))
    return model, model.createData(), model.getFrameId("tool0")


def _pin_jacobian(raw, q):
    model, data, fid = raw
    return pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)


def _pin_psi(raw, q) -> float:
    """The arm angle (docs/srs.md, eq. 2) from Pinocchio's joint placements: S, E, W are the
    origins of joints 2, 4, 6 on the iiwa URDF, z0 the axis of joint 1.
    """
    model, data, _ = raw
    pin.forwardKinematics(model, data, q)
    S, E, W = (data.oMi[j].translation for j in (2, 4, 6))
    z0 = data.oMi[1].rotation[:, 2]
    u = (W - S) / np.linalg.norm(W - S)
    e = (E - S) - u * ((E - S) @ u)
    r = z0 - u * (z0 @ u)
    return math.atan2(u @ np.cross(r, e), r @ e)


def _psi_rate(raw, q, qd, h=1e-3) -> float:
    """dψ/dt along q̇ by 5-point differences of ψ(q) (step h rad along q̇/|q̇|)."""
    n = float(np.linalg.norm(qd))
    d = qd / n
    p = [_pin_psi(raw, q + k * h * d) for k in (-2, -1, 1, 2)]
    p = [p[0], *(p[0] + (x - p[0] + math.pi) % (2 * math.pi) - math.pi for x in p[1:])]
    return n * (p[0] - 8 * p[1] + 8 * p[2] - p[3]) / (12 * h)


def _limits(iiwa, n, rng):
    return rng.uniform(iiwa.q_min, iiwa.q_max, (n, 7))


def _all_factors(iiwa, q):
    return np.r_[np.abs(iiwa.factors(q)), iiwa.family.reference_factor(iiwa, q)]


def test_exact_mode_tracks_twist_and_arm_angle_rate_against_pinocchio(iiwa, raw):
    rng = np.random.default_rng(10)
    Q = _limits(iiwa, 13000, rng)
    K = np.array([_all_factors(iiwa, q) for q in Q])
    Q = Q[np.all(K > 1e-3, axis=1)]
    assert len(Q) >= 10_000
    TW = rng.normal(size=(len(Q), 6)) * [0.2, 0.2, 0.2, 0.5, 0.5, 0.5]

    def psi_dot(q):  # a rate that changes with the configuration (rad/s)
        return 0.4 * math.sin(q[0] + 2.0 * q[3])

    sol = singav.SeparationSolver(iiwa, "exact", psi_dot=psi_dot)
    QD = sol.joint_velocity(Q, TW)
    worst_tw = worst_psi = 0.0
    n_fd = 0
    for q, tw, qd, k in zip(Q, TW, QD, K[np.all(K > 1e-3, axis=1)], strict=True):
        scale = np.linalg.norm(tw) + abs(psi_dot(q))
        worst_tw = max(worst_tw, np.linalg.norm(_pin_jacobian(raw, q) @ qd - tw) / scale)
        if np.all(k > 0.05):
            n_fd += 1
            worst_psi = max(worst_psi, abs(_psi_rate(raw, q, qd) - psi_dot(q))
                            / max(1.0, np.linalg.norm(qd)))
    assert worst_tw < 1e-10
    assert n_fd >= 5000 and worst_psi < 1e-8


def test_constant_psi_dot_batch_equals_the_single_call_and_the_function(iiwa):
    rng = np.random.default_rng(11)
    Q, TW = _limits(iiwa, 300, rng), rng.normal(size=(300, 6))
    a = singav.SeparationSolver(iiwa, "edr", psi_dot=0.3)
    b = singav.SeparationSolver(iiwa, "edr", psi_dot=lambda q: 0.3)
    batch = a.joint_velocity(Q, TW)
    assert np.array_equal(batch, np.array([a.joint_velocity(q, t) for q, t in zip(Q, TW,
                                                                                strict=True)]))
    assert np.array_equal(batch, b.joint_velocity(Q, TW))
    step = a.compiled_step()
    out = np.empty(7)
    assert step.step(Q[0], TW[0], step.constants, out) == 0
    assert np.array_equal(out, batch[0])
    res = a.solve(Q, TW)
    assert np.array_equal(res.qd, batch)
    assert np.array_equal(res.factors, np.array([iiwa.factors(q) for q in Q]))
    assert np.array_equal(b.solve(Q, TW).factors, res.factors)


def _outside(iiwa, sol, q):
    k = _all_factors(iiwa, q)
    e = sol.params.eps
    return k[0] > e[0] and k[1] > e[1] and k[2] > e[2] and k[3] > e[0]


@pytest.mark.parametrize("preset", ["default", "paper"])
def test_damped_equal_exact_outside_every_region(iiwa, preset):
    rng = np.random.default_rng(12)
    exact = singav.SeparationSolver(iiwa, "exact", psi_dot=0.2)
    for kind in ("dr", "edr"):
        sol = singav.SeparationSolver(iiwa, kind, preset, psi_dot=0.2)
        Q = _limits(iiwa, 400, rng)
        Q = Q[[_outside(iiwa, sol, q) for q in Q]]
        TW = rng.normal(size=(len(Q), 6))
        assert len(Q) > 50
        assert np.array_equal(sol.joint_velocity(Q, TW), exact.joint_velocity(Q, TW))


def _reference_axis_configurations(iiwa) -> list[np.ndarray]:
    """Configurations with the wrist point on and near axis 1 (k_ref from 0 to 1e-2): the
    candle, and q2 solved (bisection) for a bent elbow, then moved off by small angles.
    """
    out = [np.zeros(7)]
    g = iiwa.family.geometry(iiwa)
    base = np.array([0.3, 0.0, 0.0, 1.0, 0.4, 0.7, -0.2])

    def dx(x):
        q = base.copy()
        q[1] = x
        P = kinematics.points(g, q)
        return (P[2] - P[0])[0] * math.cos(q[0]) + (P[2] - P[0])[1] * math.sin(q[0])

    # W on axis 1 at |θ2| = β, the angle at S of the triangle S, E, W (0.49 rad here)
    lo, hi = (0.2, 0.8) if dx(0.2) * dx(0.8) < 0 else (-0.8, -0.2)
    assert dx(lo) * dx(hi) < 0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if dx(lo) * dx(mid) > 0 else (lo, mid)
    for off in (0.0, 1e-17, 1e-12, 1e-8, 1e-4, 1e-2):
        q = base.copy()
        q[1] = lo + off
        out.append(q)
    return out


def _surface_configurations(iiwa, eps, rng) -> list[np.ndarray]:
    out = _reference_axis_configurations(iiwa)
    for i in range(3):
        e = eps[i]
        for v in (0.0, 1e-300, 1e-12, 1e-8, e / 2, e * (1 - 1e-12), e * (1 + 1e-12)):
            for _ in range(4):
                ks = [None, None, None]
                ks[i] = v * rng.choice([-1.0, 1.0])
                q = iiwa.configuration_with_factors(rng.uniform(-1.5, 1.5, 7), *ks)
                if q is not None:
                    out.append(q)
    # pairs and the triple at 0
    for ks in ((0.0, 0.0, None), (0.0, None, 0.0), (None, 0.0, 0.0), (0.0, 0.0, 0.0)):
        out.append(iiwa.configuration_with_factors(rng.uniform(-1.5, 1.5, 7), *ks))
    return out


@pytest.mark.parametrize("preset", ["default", "paper"])
def test_damped_finite_and_within_rate_bound_on_every_surface(iiwa, preset):
    rng = np.random.default_rng(13)
    worst = 0.0
    for kind in ("dr", "edr"):
        for psi, rule in ((0.0, None), (0.7, None), (0.3, ShoulderRule(1.0, 0.2))):
            sol = singav.SeparationSolver(iiwa, kind, preset, psi_dot=psi, rule=rule)
            Q = _surface_configurations(iiwa, sol.params.eps, rng)
            for q in Q:
                for mag in (1e-3, 1.0, 1e3):
                    tw = rng.normal(size=6)
                    tw *= mag / np.linalg.norm(tw)
                    qd = sol.joint_velocity(q, tw)
                    assert np.all(np.isfinite(qd))
                    bound = sol.rate_bound(tw)
                    worst = max(worst, float(np.max(np.abs(qd) / bound)))
    assert worst <= 1.0


def test_twist_error_only_along_the_damped_direction(iiwa, raw):
    rng = np.random.default_rng(14)
    sol = singav.SeparationSolver(iiwa, "edr", "default", psi_dot=0.4)
    eps = sol.params.eps
    seen = [0, 0, 0, 0]
    worst = 0.0
    for _ in range(3000):
        q = _limits(iiwa, 1, rng)[0]
        i = int(rng.integers(0, 3))
        ks = [None, None, None]
        ks[i] = rng.uniform(-eps[i], eps[i])
        q = iiwa.configuration_with_factors(q, *ks)
        if q is None:
            continue
        k = _all_factors(iiwa, q)
        inside = [k[j] <= eps[j] for j in range(3)] + [k[3] <= eps[0]]
        if sum(inside) != 1 or k[3] < 1e-3:
            continue
        j = inside.index(True)
        seen[j] += 1
        tw = rng.normal(size=6)
        qd = sol.joint_velocity(q, tw)
        r = _pin_jacobian(raw, q) @ qd - tw
        if j < 3:
            d = iiwa.family.error_directions(iiwa, q)[j]
            r = r - d * (d @ r) / (d @ d)
        worst = max(worst, np.linalg.norm(r) / (1.0 + np.linalg.norm(qd)))
    # the reference factor alone (the wrist point on and near axis 1): the twist stays exact
    for q in _reference_axis_configurations(iiwa)[1:]:
        k = _all_factors(iiwa, q)
        assert np.all(k[:3] > eps) and k[3] <= eps[0]
        tw = rng.normal(size=6)
        qd = sol.joint_velocity(q, tw)
        r = _pin_jacobian(raw, q) @ qd - tw
        worst = max(worst, np.linalg.norm(r) / (1.0 + np.linalg.norm(qd)))
    assert min(seen[:3]) >= 100
    assert worst < 1e-10


def test_refusals(iiwa):
    with pytest.raises(ValueError, match="psi_dot and rule apply to arms with an extra task"):
        singav.SeparationSolver(singav.load("puma560"), "edr", psi_dot=0.1)
    with pytest.raises(ValueError, match="psi_dot must be finite"):
        singav.SeparationSolver(iiwa, "edr", psi_dot=math.inf)
    with pytest.raises(ValueError, match="rule must be a ShoulderRule"):
        singav.SeparationSolver(iiwa, "edr", rule=(1.0, 0.2))
    with pytest.raises(ValueError, match="variant must be one of"):
        singav.SeparationSolver(iiwa, "edr", variant="paper")
    fn = singav.SeparationSolver(iiwa, "edr", psi_dot=lambda q: math.nan)
    with pytest.raises(ValueError, match=r"psi_dot\(q\)"):
        fn.joint_velocity(np.full(7, 0.3), np.ones(6))
    with pytest.raises(ValueError, match="needs a constant psi_dot"):
        fn.rate_bound(np.ones(6))
    with pytest.raises(ValueError, match="compiled step"):
        fn.compiled_step()
    exact = singav.SeparationSolver(iiwa, "exact")
    q = iiwa.configuration_with_factors(np.full(7, 0.4), None, None, 0.0)
    with pytest.raises(SingularConfiguration, match="exact reciprocal at a singular"):
        exact.joint_velocity(q, np.ones(6))
    with pytest.raises(SingularConfiguration):  # the candle: the wrist point on axis 1
        exact.joint_velocity(np.zeros(7), np.ones(6))


def test_rule_changes_psi_dot_only_near_the_shoulder(iiwa):
    rng = np.random.default_rng(15)
    plain = singav.SeparationSolver(iiwa, "exact")
    rule = singav.SeparationSolver(iiwa, "exact", rule=ShoulderRule(1.0, 0.2))
    assert rule.name == "sep-exact-psi" and rule.describe()["rule"] == {"gain": 1.0,
                                                                         "region": 0.2}
    inside = 0
    for q in _limits(iiwa, 200, rng):
        if rng.random() < 0.5:  # half of them inside the rule's region
            q = iiwa.configuration_with_factors(q, rng.uniform(-0.19, 0.19))
            if q is None:
                continue
        tw = rng.normal(size=6)
        same = np.array_equal(plain.joint_velocity(q, tw), rule.joint_velocity(q, tw))
        far = abs(iiwa.factors(q)[0]) > 0.2
        inside += not far
        assert same == far
    assert inside > 50
