"""The SRS solver object: its calls, diagnostics, errors and bounds; and the ψ̇ rule (eq. 17)
along a path that passes sin θ2 = 0 with ψ fixed, beside damping the shoulder factor."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from singav.arms.srs import iiwa_urdf
from singav.arms.srs import kinematics as K
from singav.arms.srs.pattern import check_srs_model
from singav.arms.srs.separation import (
    DEFAULT_DAMPING,
    ShoulderRule,
    SRSDamping,
    SRSSeparation,
)
from singav.exceptions import SingularConfiguration
from singav.reciprocals import edr, peak_reciprocal

#: The rule of the tests: gain K = 1, region |sin θ2| ≤ 0.2.
RULE = ShoulderRule(1.0, 0.2)
#: Only the shoulder damped (EDR, ε = 0.2, λ0 = 0.1); the other factors exact.
SHOULDER_ONLY = SRSDamping((0.2, 1e-12, 1e-12, 1e-12), (0.1, 0.0, 0.0, 0.0))


@pytest.fixture(scope="module")
def iiwa():
    model = pin.buildModelFromUrdf(str(iiwa_urdf.urdf_path()))
    return model, check_srs_model(model, "tool0")


def test_calls_agree_single_batch_and_any_input(iiwa):
    _, g = iiwa
    s = SRSSeparation(g, "edr")
    rng = np.random.default_rng(1)
    Q, TW, P = rng.uniform(-3, 3, (50, 7)), rng.normal(size=(50, 6)), rng.normal(size=50)
    batch = s.joint_velocity(Q, TW, P)
    for i in range(50):
        one = s.joint_velocity(Q[i], TW[i], float(P[i]))
        assert np.array_equal(one, batch[i])
        assert np.array_equal(s.joint_velocity(list(Q[i]), list(TW[i]), np.float64(P[i])), one)
    same = s.joint_velocity(Q, TW, 0.5)
    assert np.array_equal(same, s.joint_velocity(Q, TW, np.full(50, 0.5)))
    assert np.array_equal(s.joint_velocity(Q[0], TW[0]), s.joint_velocity(Q[0], TW[0], 0))


def test_bad_input_names_the_argument(iiwa):
    _, g = iiwa
    s = SRSSeparation(g, "edr")
    q, tw = np.zeros(7), np.zeros(6)
    for args, msg in (((np.zeros(6), tw), r"q must have shape \(7,\)"),
                      ((q, np.zeros(7)), r"twist must have shape \(6,\)"),
                      ((q, tw, math.nan), "psi_dot"), ((q, tw, "1"), "psi_dot"),
                      ((np.zeros((3, 7)), np.zeros((2, 6))), "same number of rows"),
                      ((np.zeros((3, 7)), np.zeros((3, 6)), np.zeros(2)), r"psi_dot must be"),
                      ((np.zeros((3, 7)), np.zeros((3, 6)), np.array([0, 0, np.inf])),
                       r"psi_dot\[2\]"),
                      ((np.full((2, 7), np.nan), np.zeros((2, 6))), r"q\[0\]")):
        with pytest.raises(ValueError, match=msg):
            s.joint_velocity(*args)
    for kw, msg in (({"reciprocal": "svd"}, "reciprocal"), ({"damping": (0.1, 0.1)}, "damping"),
                    ({"rule": (1.0, 0.2)}, "ShoulderRule"),
                    ({"rule": ShoulderRule(1.0, 1.5)}, "region"),
                    ({"damping": SRSDamping((0.1,) * 4, (-1.0,) * 4)}, "lam0")):
        with pytest.raises(ValueError, match=msg):
            SRSSeparation(g, **kw)


def test_exact_at_a_singular_configuration_raises(iiwa):
    _, g = iiwa
    s = SRSSeparation(g, "exact")
    q = K.configuration_with_factors(g, np.full(7, 0.4), k_wrist=0.0)
    with pytest.raises(SingularConfiguration, match="factors"):
        s.joint_velocity(q, np.ones(6), 0.0)
    Q = np.vstack([np.full(7, 0.4), q])
    with pytest.raises(SingularConfiguration, match=r"\(row 1\)"):
        s.joint_velocity(Q, np.ones((2, 6)))
    assert np.all(np.isfinite(SRSSeparation(g, "edr").joint_velocity(q, np.ones(6), 0.0)))
    # DR/EDR with λ0 = 0 on a factor leave it undamped: the same refusal, naming it
    undamped_wrist = SRSDamping((0.1,) * 4, (0.05, 0.05, 0.0, 0.05))
    for kind in ("dr", "edr"):
        for k in (0.0, 1e-300, -1e-13):
            qk = K.configuration_with_factors(g, np.full(7, 0.4), k_wrist=k)
            with pytest.raises(SingularConfiguration, match="undamped wrist factor"):
                SRSSeparation(g, kind, undamped_wrist).joint_velocity(qk, np.ones(6), 0.0)


def test_solve_reports_factors_damping_eta(iiwa):
    _, g = iiwa
    s = SRSSeparation(g, "edr")
    rng = np.random.default_rng(2)
    Q = np.array([K.configuration_with_factors(g, rng.uniform(-1, 1, 7), *rng.uniform(-.2, .2, 3))
                  for _ in range(40)])
    TW, P = rng.normal(size=(40, 6)), rng.normal(size=40)
    r = s.solve(Q, TW, P)
    assert np.array_equal(r.qd, s.joint_velocity(Q, TW, P))
    for i in range(40):
        assert np.array_equal(r.factors[i], s.factors(Q[i]))
        assert np.array_equal(r.factors[i], K.factors(g, Q[i]))
    np.testing.assert_array_equal(r.active, np.abs(r.factors) <= 0.1)
    lam = np.where(r.active, 0.05 * (1 - (r.factors / 0.1) ** 2), 0.0)
    np.testing.assert_allclose(r.damping, lam, rtol=1e-15, atol=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = np.where(lam > 0, 1 - r.factors * edr(r.factors, lam), 0.0)
    np.testing.assert_array_equal(r.eta, eta)
    np.testing.assert_array_equal(r.psi_dot, P)
    one = s.solve(Q[0], TW[0], float(P[0]))
    assert one.qd.shape == (7,) and np.array_equal(one.qd, r.qd[0])


def test_bounds_of_the_object(iiwa):
    _, g = iiwa
    s = SRSSeparation(g, "dr")
    want = [peak_reciprocal("dr", e, v) for e, v in zip(DEFAULT_DAMPING.eps, DEFAULT_DAMPING.lam0,
                                                         strict=True)]
    np.testing.assert_array_equal(s.reciprocal_bounds(), want)
    b = s.rate_bound(np.ones(6), 0.3)
    assert b.shape == (7,) and np.all(np.isfinite(b)) and np.all(b > 0)
    tight = s.rate_bound(np.ones(6), 0.3, rho_min=0.41)
    assert np.all(tight <= b) and np.all(tight[[0, 1, 2, 4, 5, 6]] < b[[0, 1, 2, 4, 5, 6]])
    ruled = SRSSeparation(g, "dr", rule=RULE).rate_bound(np.ones(6), 0.3)
    assert np.all(ruled >= b) and ruled[0] > b[0]  # the rule's term enters Ω_u (not θ̇4)
    with pytest.raises(ValueError, match="no finite value"):
        SRSSeparation(g, "exact").rate_bound(np.ones(6))
    assert s.error_directions(np.full(7, 0.4)).shape == (4, 7)


# ----------------------------------------------------------------------------- the ψ̇ rule
class Path:
    """The wrist point's straight path through the shoulder singularity of q*: θ2 = 0 (the upper
    arm along axis 1), θ4 = 1.2 rad, so ψ* = 0; the tool keeps its orientation and moves with
    the speed v along r̂ = (z0 - u (z0·u))/|...| (across the arm plane's S→W line, in the plane
    of z0: with ψ fixed at 0 the upper arm passes through axis 1). From t = -T to T."""

    def __init__(self, g) -> None:
        self.g = g
        self.qs = K.configuration_with_factors(g, np.array([0.3, 0.0, 0.4, 1.2, 0.5, 0.8, -0.3]),
                                               k_shoulder=0.0)
        P = K.points(g, self.qs)
        u = (P[2] - P[0]) / np.linalg.norm(P[2] - P[0])
        z0 = g.base_rotation[:, 2]
        r = z0 - u * (z0 @ u)
        self.r = r / np.linalg.norm(r)
        self.R0, self.p0 = K.fk(g, self.qs)
        self.flags = K.branch_flags(g, self.qs)

    def start(self, speed: float, T: float, psi: float) -> np.ndarray:
        return K.ik(self.g, self.R0, self.p0 - speed * T * self.r, psi, self.flags)

    def run(self, model, solver, speed: float, T: float, psi0: float = 0.0, dt: float = 2e-3):
        """RK4 with the solver's rates for the constant twist [v r̂; 0] and ψ̇ = 0: the smallest
        |sin θ2|, the largest |q̇_i| (rad/s), the largest |J q̇ - twist|/|twist| (Pinocchio's J),
        the end point's distance from the commanded one (m), and the end arm angle (rad)."""
        data = model.createData()
        tw = np.concatenate([speed * self.r, np.zeros(3)])
        q = self.start(speed, T, psi0)
        lo, top, err = 1.0, 0.0, 0.0
        for _ in range(int(round(2 * T / dt))):
            k1 = solver.joint_velocity(q, tw, 0.0)
            J = pin.computeFrameJacobian(model, data, q, self.g.frame_id, pin.LOCAL_WORLD_ALIGNED)
            err = max(err, np.linalg.norm(J @ k1 - tw) / np.linalg.norm(tw))
            top = max(top, np.abs(k1).max())
            k2 = solver.joint_velocity(q + dt / 2 * k1, tw, 0.0)
            k3 = solver.joint_velocity(q + dt / 2 * k2, tw, 0.0)
            k4 = solver.joint_velocity(q + dt * k3, tw, 0.0)
            q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            lo = min(lo, abs(K.factors(self.g, q)[0]))
        end = np.linalg.norm(K.fk(self.g, q)[1] - (self.p0 + speed * T * self.r))
        return lo, top, err, end, K.arm_angle(self.g, q)


def stated_minimum(g, q, rule: ShoulderRule) -> float:
    """The rule's small-angle estimate of the smallest |sin θ2| (docs/srs.md, eq. 17):
    (ε_ψ/√3) k/sqrt(1 + k²) with k = (2/3) K sin β, β the angle between the upper arm and S→W
    (constant along a path with |W - S| constant); min(k, 1) in the numerator."""
    P = K.points(g, q)
    rho = np.linalg.norm(P[2] - P[0])
    cb = (g.d_se ** 2 + rho ** 2 - g.d_ew ** 2) / (2 * g.d_se * rho)
    k = 2 / 3 * rule.gain * math.sqrt(1 - cb * cb)
    return rule.region / math.sqrt(3) * min(k, 1.0) / math.sqrt(1 + k * k)


@pytest.fixture(scope="module")
def path(iiwa):
    return Path(iiwa[1])


def test_the_path_passes_the_shoulder_singularity_with_psi_fixed(iiwa, path):
    """Without the rule (ψ = 0 held), the configurations of the path by IK reach sin θ2 = 0."""
    _, g = iiwa
    assert K.factors(g, path.qs)[0] == 0.0 and K.arm_angle(g, path.qs) == 0.0
    lo = min(abs(K.factors(g, K.ik(g, path.R0, path.p0 + t * path.r, 0.0, path.flags))[0])
             for t in np.linspace(-0.1, 0.1, 2001))
    assert lo < 1e-12


@pytest.mark.parametrize("speed, T", [(0.1, 1.0), (0.3, 0.5), (1.0, 0.15)])
def test_the_rule_keeps_sin_theta2_above_the_stated_value_and_tracks_exactly(iiwa, path, speed,
                                                                            T):
    """Exact reciprocals + the rule: |sin θ2| stays above the stated value (0.0398 here) at
    every speed (the rule's rate scales with |v_W|), J q̇ = twist to 1e-10 at every step, the
    end point reached to 1e-9 m (RK4), and ψ moved away from 0."""
    model, g = iiwa
    bound = stated_minimum(g, path.qs, RULE)
    assert 0.039 < bound < 0.041
    lo, top, err, end, psi = path.run(model, SRSSeparation(g, "exact", rule=RULE), speed, T,
                                      dt=2e-3 * 0.1 / speed)
    assert lo > bound and err < 1e-10 and end < 1e-9, (lo, err, end)
    assert abs(psi) > 0.05


def test_near_miss_exact_damped_and_the_rule(iiwa, path):
    """ψ held at 0.01 rad: the exact inverse swings joint 1 at 27 rad/s past |sin θ2| = 0.0055;
    damping the shoulder bounds the rates but loses the twist (a few % error, mm off the end);
    the rule tracks exactly with rates below 4 rad/s. At 0.1 m/s."""
    model, g = iiwa
    ex = path.run(model, SRSSeparation(g, "exact"), 0.1, 1.0, psi0=0.01, dt=1e-3)
    dm = path.run(model, SRSSeparation(g, "edr", SHOULDER_ONLY), 0.1, 1.0, psi0=0.01, dt=1e-3)
    ru = path.run(model, SRSSeparation(g, "exact", rule=RULE), 0.1, 1.0, psi0=0.01, dt=1e-3)
    assert ex[0] < 0.006 and ex[1] > 20 and ex[2] < 1e-10
    assert dm[1] < 1.0 and dm[2] > 1e-2 and dm[3] > 1e-3
    assert ru[0] > stated_minimum(g, path.qs, RULE) and ru[1] < 4.0 and ru[2] < 1e-10 \
        and ru[3] < 1e-9


def test_the_rule_changes_nothing_outside_its_region(iiwa):
    _, g = iiwa
    rng = np.random.default_rng(6)
    a, b = SRSSeparation(g, "edr"), SRSSeparation(g, "edr", rule=RULE)
    n = 0
    for _ in range(300):
        q, tw, p = rng.uniform(-3, 3, 7), rng.normal(size=6), float(rng.normal())
        if abs(K.factors(g, q)[0]) <= 0.2:
            r = b.solve(q, tw, p)
            assert r.psi_dot != p or np.linalg.norm(tw[:3]) == 0
            continue
        n += 1
        assert np.array_equal(a.joint_velocity(q, tw, p), b.joint_velocity(q, tw, p))
        assert b.solve(q, tw, p).psi_dot == p
    assert n > 200
