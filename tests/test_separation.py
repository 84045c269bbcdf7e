"""The separation method (eqs. 15-24): exactness, damping regions, bounds, error directions."""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
import pytest
from helpers import configuration_with_factors, singular_configuration
from hypothesis import given, settings
from hypothesis import strategies as st

import singav
from singav import SeparationSolver, kinematics
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.params import DampingParams, preset

PAPER = preset("paper")
#: "non-singular" for the exactness tests: |k1|, |k2| > 2 cm and |sin θ5| > 0.1
NONSINGULAR = DampingParams((0.02, 0.02, 0.1), (0.0, 0.0, 0.0))
KINDS = ("dr", "edr")
VARIANTS = ("paper", "direction")


def _outside(arm, q, params=PAPER, margin=1.0):
    return np.all(np.abs(arm.factors(q)) > margin * np.array(params.eps))


def test_exact_equals_linear_solve(arm):
    rng = np.random.default_rng(0)
    for variant in VARIANTS:
        s = SeparationSolver(arm, "exact", variant=variant)
        n = 0
        for q in arm.random_configurations(1500, rng):
            if not _outside(arm, q, NONSINGULAR):
                continue  # non-singular: outside the (wide) default regions
            tw = rng.normal(size=6)
            ref = np.linalg.solve(arm.jacobian(q), tw)
            assert np.linalg.norm(s.joint_velocity(q, tw) - ref) <= 1e-10 * np.linalg.norm(ref)
            n += 1
        assert n >= 1000


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_outside_regions_identical_to_exact(arm, kind, variant):
    rng = np.random.default_rng(1)
    exact = SeparationSolver(arm, "exact", variant=variant)
    damped = SeparationSolver(arm, kind, variant=variant, params="paper")
    for q in arm.random_configurations(500, rng):
        if _outside(arm, q):
            tw = rng.normal(size=6)
            assert np.array_equal(damped.joint_velocity(q, tw), exact.joint_velocity(q, tw))


WHICH = [c for r in (1, 2, 3) for c in itertools.combinations(("k1", "k2", "k3"), r)]


@pytest.mark.parametrize("which", ["".join(w) for w in WHICH])
def test_finite_at_exact_singularities(arm, which):
    rng = np.random.default_rng(2)
    solvers = [SeparationSolver(arm, k, params=p, variant=v)
               for k in KINDS for v in VARIANTS for p in ("paper", "default")]
    exact = SeparationSolver(arm, "exact")
    for _ in range(50):
        q = singular_configuration(arm, which, rng)
        tw = rng.normal(size=6)
        for s in solvers:
            qd = s.joint_velocity(q, tw)
            assert np.all(np.isfinite(qd))
            assert np.all(np.abs(qd) <= s.rate_bound(tw) * (1 + 1e-9))
        with pytest.raises(singav.SingularConfiguration):
            exact.joint_velocity(q, tw)


def _edge_configuration(arm, rng, i, eps, side):
    """Configuration with k_i = side·ε_i·(1 ± 1e-9) and the other factors far outside."""
    while True:
        kw = {f"k{i + 1}": eps * side}
        q = configuration_with_factors(arm, rng, **kw)
        k = arm.factors(q)
        if all(abs(k[j]) > 3 * PAPER.eps[j] for j in range(3) if j != i):
            return q


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("i", [0, 1, 2])
def test_continuous_across_region_edge(arm, kind, i):
    rng = np.random.default_rng(3)
    s = SeparationSolver(arm, kind, params="paper")
    eps = PAPER.eps[i]
    for _ in range(20):
        tw = rng.normal(size=6)
        q_at = _edge_configuration(arm, rng, i, eps, 1.0)
        qs = [q_at.copy(), q_at.copy()]
        for q, f in zip(qs, (1 - 1e-9, 1 + 1e-9), strict=True):
            fixed = {f"k{i + 1}": eps * f}
            d = arm.family.dh
            if i == 2:
                q[4] = np.arcsin(fixed["k3"])
            elif i == 1:
                q[2] = np.arctan2(d.a3, d.d4) - np.arccos(fixed["k2"] / np.hypot(d.a3, d.d4))
            else:
                P = d.a2 + d.a3 * np.cos(q[2]) - d.d4 * np.sin(q[2])
                Q = d.a3 * np.sin(q[2]) + d.d4 * np.cos(q[2])
                q[1] = np.arccos((fixed["k1"] - d.a1) / np.hypot(P, Q)) - np.arctan2(Q, P)
        inside, outside = (s.joint_velocity(q, tw) for q in qs)
        assert abs(arm.factors(qs[0])[i]) < eps < abs(arm.factors(qs[1])[i])
        # a jump of the damping would show as an O(|qd|) difference; C¹ gives O(1e-9 |qd| / ε)
        assert np.abs(inside - outside).max() <= 1e-6 * (1 + np.abs(outside).max())


@st.composite
def near_singular(draw):
    name = draw(st.sampled_from(["paper6r", "puma560"]))
    arm = _ARMS[name]
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    kw = {}
    for i, key in enumerate(("k1", "k2", "k3")):
        if draw(st.booleans()):
            kw[key] = draw(st.floats(-1.5, 1.5)) * PAPER.eps[i]
    q = configuration_with_factors(arm, rng, **kw)
    tw = np.array(draw(st.lists(st.floats(-1, 1, allow_subnormal=False), min_size=6,
                                max_size=6)))
    return arm, q, tw


_ARMS = {n: singav.load(n) for n in ("paper6r", "puma560")}


@settings(max_examples=400, deadline=None)
@given(case=near_singular(), kind=st.sampled_from(KINDS), variant=st.sampled_from(VARIANTS))
def test_rates_within_derived_bound(case, kind, variant):
    arm, q, tw = case
    s = SeparationSolver(arm, kind, variant=variant, params="paper")
    qd = s.joint_velocity(q, tw)
    assert np.all(np.abs(qd) <= s.rate_bound(tw) * (1 + 1e-12) + 1e-300)


def _frames(arm, q):
    return kinematics.dh_frames(arm.family.dh, q)


def _only_inside(arm, rng, i, params=PAPER):
    while True:
        kw = {f"k{i + 1}": rng.uniform(0.2, 0.9) * params.eps[i] * rng.choice([-1, 1])}
        q = configuration_with_factors(arm, rng, **kw)
        k = arm.factors(q)
        if all(abs(k[j]) > params.eps[j] for j in range(3) if j != i):
            return q


def _error(arm, s, q, tw):
    qd = s.joint_velocity(q, tw)
    e = arm.jacobian(q) @ qd - tw
    scale = np.linalg.norm(tw) + np.linalg.norm(arm.jacobian(q), 2) * np.linalg.norm(qd)
    return e, scale


def _off(e, *dirs):
    """e minus its projection on the orthonormalised span of ``dirs``."""
    if not dirs:
        return e
    Qm, _ = np.linalg.qr(np.array(dirs).T)
    return e - Qm @ (Qm.T @ e)


@pytest.mark.parametrize("kind", KINDS)
def test_wrist_error_only_along_x5(arm, kind):
    rng = np.random.default_rng(4)
    s = SeparationSolver(arm, kind, params="paper")
    for _ in range(200):
        q = _only_inside(arm, rng, 2)
        tw = rng.normal(size=6)
        e, scale = _error(arm, s, q, tw)
        x5 = _frames(arm, q)[4].rotation[:, 0]
        assert np.linalg.norm(e[:3]) <= 1e-12 * scale
        assert np.linalg.norm(_off(e[3:], x5)) <= 1e-12 * scale
        assert np.linalg.norm(e) > 1e-9 * np.linalg.norm(tw) or abs(tw[3:] @ x5) < 1e-6


@pytest.mark.parametrize("kind", KINDS)
def test_shoulder_error_only_along_z3(arm, kind):
    rng = np.random.default_rng(5)
    s = SeparationSolver(arm, kind, params="paper")
    for _ in range(200):
        q = _only_inside(arm, rng, 0)
        tw = rng.normal(size=6)
        e, scale = _error(arm, s, q, tw)
        z3 = _frames(arm, q)[2].rotation[:, 2]
        assert np.linalg.norm(e[3:]) <= 1e-12 * scale
        assert np.linalg.norm(_off(e[:3], z3)) <= 1e-12 * scale


@pytest.mark.parametrize("kind", KINDS)
def test_elbow_error_in_plane_paper_and_along_forearm_direction(arm, kind):
    rng = np.random.default_rng(6)
    paper = SeparationSolver(arm, kind, variant="paper", params="paper")
    direction = SeparationSolver(arm, kind, variant="direction", params="paper")
    differs = 0
    for _ in range(200):
        q = _only_inside(arm, rng, 1)
        tw = rng.normal(size=6)
        F = _frames(arm, q)
        x3, y3 = F[2].rotation[:, 0], F[2].rotation[:, 1]
        r3 = F[3].translation - F[2].translation
        r3 /= np.linalg.norm(r3)
        e, scale = _error(arm, paper, q, tw)
        assert np.linalg.norm(e[3:]) <= 1e-12 * scale
        assert np.linalg.norm(_off(e[:3], x3, y3)) <= 1e-12 * scale
        off_r3 = np.linalg.norm(_off(e[:3], r3))
        differs += off_r3 > 1e-6 * np.linalg.norm(e[:3])  # paper's error leaves the r3 line
        e, scale = _error(arm, direction, q, tw)
        assert np.linalg.norm(e[3:]) <= 1e-12 * scale
        assert np.linalg.norm(_off(e[:3], r3)) <= 1e-12 * scale
    assert differs > 150


def test_direction_variant_loses_less_speed(arm):
    """Confining the elbow error to one direction never enlarges it (same damping)."""
    rng = np.random.default_rng(7)
    for kind in KINDS:
        paper = SeparationSolver(arm, kind, variant="paper", params="paper")
        direction = SeparationSolver(arm, kind, variant="direction", params="paper")
        for _ in range(200):
            q = _only_inside(arm, rng, 1)
            tw = rng.normal(size=6)
            ep, _ = _error(arm, paper, q, tw)
            ed, scale = _error(arm, direction, q, tw)
            assert np.linalg.norm(ed) <= np.linalg.norm(ep) + 1e-12 * scale


def test_solve_diagnostics(paper6r):
    rng = np.random.default_rng(8)
    s = SeparationSolver(paper6r, "edr", params="paper")
    q = _only_inside(paper6r, rng, 2)
    tw = rng.normal(size=6)
    r = s.solve(q, tw)
    assert np.array_equal(r.qd, s.joint_velocity(q, tw))
    assert np.allclose(r.factors, paper6r.factors(q), atol=1e-15)
    assert list(r.active) == [False, False, True]
    assert r.damping[0] == r.damping[1] == 0.0 and r.damping[2] > 0
    assert r.eta[2] == pytest.approx(np.exp(-(r.factors[2] / r.damping[2]) ** 2), abs=1e-15)


def test_batch_equals_single(arm):
    rng = np.random.default_rng(9)
    Q = np.vstack([arm.random_configurations(300, rng),
                   [singular_configuration(arm, "k1k2k3", rng) for _ in range(20)]])
    TW = rng.normal(size=Q.shape)
    for kind in KINDS:
        for variant in VARIANTS:
            s = SeparationSolver(arm, kind, variant=variant, params="paper")
            B = s.joint_velocity(Q, TW)
            assert B.shape == Q.shape
            for i in range(len(Q)):
                assert np.array_equal(B[i], s.joint_velocity(Q[i], TW[i]))
            res = s.solve(Q, TW)
            assert np.array_equal(res.qd, B) and res.factors.shape == (len(Q), 3)


def test_accepts_lists(paper6r):
    s = SeparationSolver(paper6r, "edr", params="paper")
    q = [0.3, -0.8, 0.6, 0.4, 0.7, -0.2]
    tw = [0.1, 0, 0, 0, 0, 0.1]
    assert np.array_equal(s.joint_velocity(q, tw), s.joint_velocity(np.array(q), np.array(tw)))


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((6, 2)), np.full(6, np.nan),
                                 np.array([0, 0, 0, np.inf, 0, 0]), np.zeros((3, 6))])
def test_bad_input(paper6r, bad):
    s = SeparationSolver(paper6r, "edr", params="paper")
    with pytest.raises(ValueError):
        s.joint_velocity(bad, np.zeros(6))
    with pytest.raises(ValueError):
        s.joint_velocity(np.zeros(6), bad)


def test_bad_constructor(paper6r):
    with pytest.raises(ValueError, match="reciprocal"):
        SeparationSolver(paper6r, "svd")
    with pytest.raises(ValueError, match="variant"):
        SeparationSolver(paper6r, "edr", variant="other")
    with pytest.raises(ValueError):
        SeparationSolver(paper6r, "edr", params="nope")
    with pytest.raises(ValueError):
        SeparationSolver("paper6r")


def test_satisfies_protocol(paper6r):
    assert isinstance(SeparationSolver(paper6r), singav.VelocitySolver)


@pytest.mark.parametrize("name", ["paper6r", "puma560"])
def test_default_damping_is_the_per_robot_preset(name):
    """Without ``params`` every entry point uses the robot-sized "default" preset, not the
    paper's numbers; ``params=`` still selects the paper's."""
    arm = singav.load(name)
    want = preset("default", arm)
    assert want != preset("paper")
    for s in (SeparationSolver(arm), SeparationSolver(arm, "edr"),
              singav.solvers(arm, ["sep-edr"])["sep-edr"],
              singav.solvers(arm, ["sep-dr-dir"])["sep-dr-dir"]):
        assert s.params == want
    assert singav.solvers(arm, ["sep-edr"], params="paper")["sep-edr"].params.name == "paper"


# ------------------------------------------------------------------------ coordinate-free form
@pytest.mark.parametrize("name", ["paper6r", "puma560"])
def test_coordinate_free_form_agrees_with_closed_form(name):
    dh_arm = singav.load(name)
    cf_arm = singav.from_urdf(dh_arm.urdf_path, "tool", name=f"{name}-cf")
    assert not cf_arm.family.closed_form
    assert cf_arm.family.pattern.a2 == pytest.approx(dh_arm.family.dh.a2, abs=1e-12)
    rng = np.random.default_rng(10)
    Q = np.vstack([dh_arm.random_configurations(300, rng),
                   [singular_configuration(dh_arm, w, rng) for w in ("k1", "k2", "k3")]])
    for q in Q:
        assert np.allclose(cf_arm.factors(q), dh_arm.factors(q), atol=1e-12)
    for kind in ("exact", "dr", "edr"):
        for variant in VARIANTS:
            a = SeparationSolver(dh_arm, kind, variant=variant, params="paper")
            b = SeparationSolver(cf_arm, kind, variant=variant, params="paper")
            for j, q in enumerate(Q[:300] if kind == "exact" else Q):
                tw = rng.normal(size=6)
                ra, rb = a.joint_velocity(q, tw), b.joint_velocity(q, tw)
                # at an exact singularity the two forms see k = 0 and k ~ 1e-17 (rounding);
                # dρ/dk = 1/λ² there (4e6 /m² for the paper preset), hence the 1e-8
                tol = 1e-10 if j < 300 else 1e-8
                assert np.linalg.norm(ra - rb) <= tol * (1 + np.linalg.norm(ra))


def test_jaco2_exact_matches_example_robot_data_model():
    import example_robot_data as erd

    arm = singav.load("jaco2")
    robot = erd.load("kinova")
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId("j2s6s200_end_effector")
    s = SeparationSolver(arm, "exact")
    rng = np.random.default_rng(11)
    n = 0
    for q in arm.random_configurations(1600, rng):
        if not _outside(arm, q, NONSINGULAR):
            continue
        tw = rng.normal(size=6)
        J = pin.computeFrameJacobian(model, data, arm.to_pinocchio(q), fid,
                                     pin.LOCAL_WORLD_ALIGNED)
        ref = np.linalg.solve(J, tw)
        assert np.linalg.norm(s.joint_velocity(q, tw) - ref) <= 1e-8 * np.linalg.norm(ref)
        n += 1
    assert n >= 1000


def test_jaco2_damped_finite_at_wrist_singularity():
    arm = singav.load("jaco2")
    rng = np.random.default_rng(12)
    q = arm.random_configurations(1, rng)[0]
    # bisection on th5 for k3 = 0 (the Jaco2's joint 5 zero differs from the DH table's)
    lo, hi = arm.q_min[4] + 1e-3, arm.q_max[4] - 1e-3
    f = lambda t: arm.factors(np.r_[q[:4], t, q[5]])[2]  # noqa: E731
    ts = np.linspace(lo, hi, 200)
    vals = np.array([f(t) for t in ts])
    j = int(np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0])
    a, b = ts[j], ts[j + 1]
    for _ in range(60):
        m = 0.5 * (a + b)
        a, b = (m, b) if np.sign(f(m)) == np.sign(f(a)) else (a, m)
    q[4] = 0.5 * (a + b)
    assert abs(arm.factors(q)[2]) < 1e-12
    for kind in KINDS:
        qd = SeparationSolver(arm, kind, params="paper").joint_velocity(q, rng.normal(size=6))
        assert np.all(np.isfinite(qd))


# ------------------------------------------------------------------- refused or finite numbers
REC = ("exact", "dr", "edr")


@pytest.mark.parametrize("reciprocal", REC)
def test_refuses_magnitudes_beyond_bounds_naming_the_entry(paper6r, reciprocal):
    s = SeparationSolver(paper6r, reciprocal)
    q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    for big in (1e308, 1.0001 * TWIST_MAX, np.inf):
        tw = np.zeros(6)
        tw[2] = -big
        for args in ((q, tw), (list(q), list(tw))):  # compiled fast path and validated path
            with pytest.raises(ValueError, match=r"twist\[2\] \(component 3\)"
                               if np.isfinite(big) else "twist must be finite"):
                s.joint_velocity(*args)
    qb = q.copy()
    qb[1] = 1.0001 * ANGLE_MAX
    for args in ((qb, np.ones(6)), (list(qb), list(np.ones(6)))):
        with pytest.raises(ValueError, match=r"q\[1\] \(joint 2\) = .* exceeds"):
            s.joint_velocity(*args)


@pytest.mark.parametrize("reciprocal", KINDS)
def test_twist_at_the_bound_is_finite_and_linear(paper6r, reciprocal):
    """At |twist_i| = TWIST_MAX the rates are TWIST_MAX times those of the unit twist (the
    separated inverse is linear in the twist), also at an exact singularity."""
    s = SeparationSolver(paper6r, reciprocal)
    rng = np.random.default_rng(3)
    for which in ("k1", "k2", "k3", "k1k2k3", None):
        q = (singular_configuration(paper6r, which, rng) if which
             else rng.uniform(-np.pi, np.pi, 6))
        u = rng.uniform(-1.0, 1.0, 6)
        big = s.joint_velocity(q, u * TWIST_MAX)
        assert np.all(np.isfinite(big))
        np.testing.assert_allclose(big / TWIST_MAX, s.joint_velocity(q, u), rtol=1e-12,
                                   atol=1e-300)


@pytest.mark.parametrize("reciprocal", REC)
def test_batch_names_the_bad_row(paper6r, reciprocal):
    s = SeparationSolver(paper6r, reciprocal)
    rng = np.random.default_rng(4)
    Q, TW = rng.uniform(-1, 1, (30, 6)), rng.uniform(-1, 1, (30, 6))
    cases = [("q", 2, np.nan, r"q\[17\] must be finite"),
             ("q", 4, -2 * ANGLE_MAX, r"q\[17\] \(joint 5\) = .* exceeds"),
             ("twist", 0, np.inf, r"twist\[17\] must be finite"),
             ("twist", 5, 1e200, r"twist\[17\] \(component 6\) = .* exceeds")]
    for arg, col, value, msg in cases:
        Qb, TWb = Q.copy(), TW.copy()
        (Qb if arg == "q" else TWb)[17, col] = value
        for call in (s.joint_velocity, s.solve):
            with pytest.raises(ValueError, match=msg):
                call(Qb, TWb)


@pytest.mark.parametrize("name", ["jaco2", "ur5"])
def test_urdf_arm_batch_names_the_bad_row(name):
    """A bad row in a batch is reported by its index, also after the rows around it (the
    blocked batch loops of the mapped DH and planar UR kernels: row 3 of 5, row 70 of 130)."""
    s = SeparationSolver(singav.load(name), "edr")
    for n, row in ((5, 3), (130, 70)):
        Q, TW = np.zeros((n, 6)), np.ones((n, 6))
        Q[row, 1] = 2 * ANGLE_MAX
        with pytest.raises(ValueError, match=rf"q\[{row}\] \(joint 2\)"):
            s.joint_velocity(Q, TW)
    Q, TW = np.zeros((5, 6)), np.ones((5, 6))
    Q[3, 1] = 2 * ANGLE_MAX
    with pytest.raises(ValueError, match=r"q\[3\] \(joint 2\)"):
        s.joint_velocity(Q, TW)
    TW[3, 0], Q[3, 1] = 1e200, 0.0
    with pytest.raises(ValueError, match=r"twist\[3\] \(component 1\)"):
        s.joint_velocity(Q, TW)


@pytest.mark.parametrize("bad", [np.full(6, 0.1 + 1j), [True] * 6, "abcdef", [None] * 6,
                                 np.zeros(6, dtype=object), {"a": 1}])
def test_refuses_non_real_input(paper6r, bad):
    s = SeparationSolver(paper6r, "edr")
    for args, name in (((bad, np.zeros(6)), "q"), ((np.zeros(6), bad), "twist")):
        if isinstance(bad, np.ndarray) and bad.dtype == object:
            continue  # an object array of real numbers is real input
        with pytest.raises(ValueError, match=name):
            s.joint_velocity(*args)
        with pytest.raises(ValueError, match=name):
            s.solve(*args)


def test_non_finite_output_is_singular_only_for_the_exact_reciprocal(paper6r):
    rng = np.random.default_rng(5)
    q_sing = singular_configuration(paper6r, "k3", rng)
    q_reg = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    with pytest.raises(singav.SingularConfiguration, match="singular configuration"):
        SeparationSolver(paper6r, "exact").joint_velocity(q_sing, np.ones(6))

    def broken(q, tw, c, out):  # a kernel that fails on valid input (status 2)
        out[:] = np.nan
        return 2

    for reciprocal, q in (("edr", q_sing), ("dr", q_reg), ("exact", q_reg)):
        s = SeparationSolver(paper6r, reciprocal)
        s._kernel = broken
        with pytest.raises(singav.SolverFailure, match="non-finite joint rates") as info:
            s.joint_velocity(q, np.ones(6))
        assert not isinstance(info.value, singav.SingularConfiguration)


def test_constructor_refuses_wrong_types(paper6r):
    for kw in ({"reciprocal": ["edr"]}, {"reciprocal": None}, {"variant": ["paper"]},
               {"params": ["paper"]}, {"params": None}, {"params": 3}):
        with pytest.raises(ValueError):
            SeparationSolver(paper6r, **kw)
    with pytest.raises(ValueError, match="arm must be"):
        SeparationSolver(None)


@pytest.mark.parametrize("reciprocal", KINDS)
def test_rate_bound_finite_or_refused(paper6r, reciprocal):
    s = SeparationSolver(paper6r, reciprocal)
    assert np.all(np.isfinite(s.rate_bound(np.full(6, TWIST_MAX))))
    assert np.all(s.rate_bound(np.zeros(6)) == 0.0)
    with pytest.raises(ValueError, match=r"twist\[0\] \(component 1\)"):
        s.rate_bound([1e308, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="twist must be finite"):
        s.rate_bound([np.nan, 0, 0, 0, 0, 0])
    undamped = DampingParams((0.1, 0.1, 0.1), (0.0, 0.1, 0.1))
    with pytest.raises(ValueError, match="λ0_i = 0"):
        SeparationSolver(paper6r, reciprocal, params=undamped).rate_bound(np.zeros(6))
    with pytest.raises(ValueError, match="exact reciprocal"):
        SeparationSolver(paper6r, "exact").rate_bound(np.zeros(6))


@pytest.mark.parametrize("name", ["jaco2", "ur5"])
def test_largest_accepted_twist_in_a_rotated_frame(name):
    """A twist at the accepted bound (every |twist_i| just below TWIST_MAX) is served: the
    kernels of URDF arms rotate it into their own frame, where one component can reach sqrt(3)
    times the bound, and must not refuse it there (single call and batch)."""
    from singav._validate import TWIST_MAX

    s = SeparationSolver(singav.load(name), "edr")
    q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    tw = np.full(6, 0.99 * TWIST_MAX)
    qd = s.joint_velocity(q, tw)
    assert np.all(np.isfinite(qd))
    assert np.array_equal(s.joint_velocity(np.tile(q, (3, 1)), np.tile(tw, (3, 1)))[1], qd)
    small = s.joint_velocity(q, tw / TWIST_MAX)  # the map is linear in the twist
    assert np.allclose(qd / TWIST_MAX, small, rtol=1e-12, atol=0)
