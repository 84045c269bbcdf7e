"""UR-pattern arms through the public API (singav's extension of the paper's method).

``singav.load("ur3" | "ur5" | "ur10" | "z1")``, :class:`singav.SeparationSolver` and
``singav.solvers`` on UR arms, checked against Pinocchio on example-robot-data's raw URDFs
(``arm.pin_jacobian``). The kernel-level tests are in ``tests/test_ur_kernels.py``; its
helpers place the singular factors (:func:`configurations_with_factors`).
"""

from __future__ import annotations

import zlib
from functools import cache

import numpy as np
import pytest
from helpers import SUBSETS, UR_DH, configurations_with_factors, place, rig
from hypothesis import given, settings
from hypothesis import strategies as st

import singav
from singav.arms.from_urdf import URDF_FAMILIES
from singav.arms.puma import PumaCoordinateFree
from singav.arms.ur import URCoordinateFree
from singav.exceptions import PatternError
from singav.params import DampingParams

ARMS = ("ur3", "ur5", "ur10", "z1")
N = 10_000
PAPER = DampingParams((0.0015, 0.0015, 0.05), (0.0005, 0.0005, 0.5), "paper")
WIDE = DampingParams((0.02, 0.02, 0.2), (0.01, 0.01, 0.1), "wide")


@cache
def arm(name: str) -> singav.Arm:
    return singav.load(name)


@cache
def sample(name: str):
    """N random configurations within the limits, twists, Pinocchio Jacobians and cond(J)."""
    a = arm(name)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    Q = a.random_configurations(N, rng)
    TW = rng.standard_normal((N, 6))
    J = np.array([a.pin_jacobian(q) for q in Q])
    return Q, TW, J, np.linalg.cond(J)


# ----------------------------------------------------------------------------- loading
def test_ur_arms_are_listed_and_loaded():
    for name in ARMS:
        assert name in singav.robots()
        a = arm(name)
        assert a.family.name == "ur" and isinstance(a.family, URCoordinateFree)
        assert not a.family.closed_form and a.family.variants == ("direction",)
    assert URDF_FAMILIES.index(PumaCoordinateFree) < URDF_FAMILIES.index(URCoordinateFree)
    # the real UR3 (example_robot_data.load("ur3") is the UR5): upper arm |a2| = 0.24365 m
    assert arm("z1").tool_frame == "tool"
    for name in ("ur3", "ur5", "ur10"):
        assert arm(name).tool_frame == "tool0"
        g = arm(name).family.constant_geometry(arm(name))
        d1, a2, a3, d4, d5, d6 = UR_DH[name]
        assert abs(g.u2 - abs(a2)) < 1e-12 and abs(g.u3 - abs(a3)) < 1e-12
        assert abs(g.tool_offset - d6) < 1e-12 and abs(g.e4 - d5) < 1e-12
        assert g.parallel_dev < 1e-12 and g.wrist_dev < 1e-12


def test_from_urdf_detects_ur_and_still_puma():
    path = singav.arms.catalogue.ur_urdf_path("ur5")
    a = singav.from_urdf(path, "tool0")
    assert a.family.name == "ur"
    assert singav.load("jaco2").family.name == "puma"


def test_from_urdf_refuses_with_each_familys_condition(tmp_path):
    """A UR5 with axis 4 tilted by 1e-3 rad: within a 1e-6 tolerance it fits neither pattern
    and both reasons are named; within the default (0.01) it is a true UR arm."""
    text = singav.arms.catalogue.ur_urdf_path("ur5").read_text()
    marker = '<joint name="wrist_1_joint" type="revolute">'
    assert marker in text
    head, tail = text.split(marker)
    tail = tail.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0.9999995 0.001"/>', 1)
    bad = tmp_path / "ur5_tilted.urdf"
    bad.write_text(head + marker + tail)
    with pytest.raises(PatternError, match=r"puma: .*; ur: .*axes 2 and 4 are not parallel.*"
                                           r"tolerance=\.\.\."):
        singav.from_urdf(bad, "tool0", tolerance=1e-6, require_family=True)
    arm = singav.from_urdf(bad, "tool0", tolerance=1e-6)  # baseline-only, saying why
    assert arm.family is None and "axes 2 and 4 are not parallel" in arm.no_family_reason
    arm = singav.from_urdf(bad, "tool0")
    assert arm.family.name == "ur" and arm.describe()["form"].startswith("true arm")
    assert arm.describe()["deviation"][0]["value"] == pytest.approx(1e-3, rel=1e-3)


def test_kinematics_equal_pinocchio():
    for name in ARMS:
        a = arm(name)
        for q in a.random_configurations(50, 1):
            T, Tp = a.fk(q), a.pin_fk(q)
            assert np.abs(T.homogeneous - Tp.homogeneous).max() < 1e-12
            assert np.abs(a.jacobian(q) - a.pin_jacobian(q)).max() < 1e-12


# ----------------------------------------------------------------------------- exact mode
@pytest.mark.parametrize("name", ARMS)
def test_exact_equals_solve_single_and_batch(name):
    Q, TW, J, cond = sample(name)
    keep = np.flatnonzero(cond < 1e6)
    assert len(keep) > 0.9 * N
    ref = np.linalg.solve(J[keep], TW[keep][:, :, None])[:, :, 0]
    s = singav.SeparationSolver(arm(name), "exact")
    assert s.name == "sep-exact" and s.variant == "direction"
    single = np.array([s.joint_velocity(Q[i], TW[i]) for i in keep])
    batch = s.joint_velocity(Q[keep], TW[keep])
    assert np.array_equal(single, batch)
    rel = np.linalg.norm(single - ref, axis=1) / np.linalg.norm(ref, axis=1)
    assert rel.max() < 1e-10, (rel.max(), Q[keep[np.argmax(rel)]])


@pytest.mark.parametrize("name", ARMS)
def test_determinant_is_a2_k1_k2_k3(name):
    """|det J| = |u2| |z5p| |k1 k2 k3| (= |a2 k1 k2 k3| on UR DH, |z5p| = 1); LU's relative
    error is ≈ eps cond(J), hence cond(J) < 1e3."""
    Q, TW, J, cond = sample(name)
    keep = np.flatnonzero(cond < 1e3)[:3000]
    a = arm(name)
    g = a.family.constant_geometry(a)
    assert abs(g.z5p - 1.0) < 1e-12
    k = np.array([a.factors(q) for q in Q[keep]])
    rel = np.abs(np.abs(np.linalg.det(J[keep])) / np.abs(g.u2 * np.prod(k, axis=1)) - 1.0)
    assert rel.max() < 1e-12
    res = singav.SeparationSolver(a, "edr").solve(Q[keep], TW[keep])
    assert np.array_equal(res.factors, k)


@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("params", [PAPER, WIDE], ids=["paper", "wide"])
def test_outside_regions_damped_equals_exact_bitwise(name, params):
    Q, TW, J, cond = sample(name)
    a = arm(name)
    exact = singav.SeparationSolver(a, "exact", params)
    res = exact.solve(Q[:3000], TW[:3000])
    out = ~np.any(np.abs(res.factors) <= np.array(params.eps), axis=1)
    assert out.sum() > 1500
    for r in ("dr", "edr"):
        s = singav.SeparationSolver(a, r, params, variant="direction")
        assert np.array_equal(s.joint_velocity(Q[:3000][out], TW[:3000][out]), res.qd[out])
        d = s.solve(Q[:3000][out], TW[:3000][out])
        assert not d.active.any() and np.all(d.damping == 0.0) and np.all(d.eta == 0.0)


# ----------------------------------------------------------------------------- singular surfaces
@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("which", SUBSETS, ids=lambda w: "+".join(f"k{i + 1}" for i in w))
def test_on_and_near_singular_surfaces_finite_and_bounded(name, which):
    a = arm(name)
    rng = np.random.default_rng(zlib.crc32(f"api{name}{which}".encode()))
    for params in (PAPER, WIDE):
        solvers = {r: singav.SeparationSolver(a, r, params) for r in ("dr", "edr")}
        for q, targets in configurations_with_factors(rig(name), rng, which,
                                                      np.array(params.eps), 6):
            k = a.factors(q)
            for i, t in targets.items():
                assert abs(k[i] - t) < 1e-15 + 1e-12 * abs(t)
            tw = rng.standard_normal(6)
            for s in solvers.values():
                res = s.solve(q, tw)
                assert np.all(np.isfinite(res.qd))
                assert np.all(np.abs(res.qd) <= s.rate_bound(tw) * (1 + 1e-12))
                for i, t in targets.items():  # |k| = ε itself is left out (rounding)
                    if abs(abs(t) - params.eps[i]) > 1e-3 * params.eps[i]:
                        assert res.active[i] == (abs(t) < params.eps[i])
            if any(abs(t) < 1e-12 for t in targets.values()):
                with pytest.raises(singav.SingularConfiguration):
                    singav.SeparationSolver(a, "exact", params).joint_velocity(q, tw)


@pytest.mark.parametrize("name", ARMS)
def test_each_damped_factor_errs_along_its_direction(name):
    """Only factor i damped (λ0 = 0 for the others): J_pin q̇ - twist ∥ error_directions[i]."""
    a = arm(name)
    rng = np.random.default_rng(11)
    eps = (0.01, 0.01, 0.1)
    for i in range(3):
        lam0 = [0.0, 0.0, 0.0]
        lam0[i] = 0.5 * eps[i]
        s = singav.SeparationSolver(a, "edr", DampingParams(eps, tuple(lam0)))
        n_checked = 0
        for q, _ in configurations_with_factors(rig(name), rng, (i,), np.array(eps), 6):
            q = place(rig(name), q, i, 0.3 * eps[i] * rng.choice([-1, 1]))
            if q is None:
                continue
            tw = rng.standard_normal(6)
            res = s.solve(q, tw)
            assert res.eta[i] > 0.05 and np.all(np.delete(res.eta, i) == 0.0)
            err = a.pin_jacobian(q) @ res.qd - tw
            d = a.family.error_directions(a, q)[i]
            off = err - (err @ d) / (d @ d) * d
            scale = np.linalg.norm(tw) + np.linalg.norm(a.pin_jacobian(q), 2) * np.linalg.norm(
                res.qd)
            assert np.linalg.norm(err) > 1e-6 * np.linalg.norm(tw)  # a real error to place
            assert np.linalg.norm(off) < 1e-10 * scale, (i, err, d)
            n_checked += 1
        assert n_checked >= 3


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(ARMS), st.lists(st.floats(-np.pi, np.pi), min_size=6, max_size=6),
       st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
       st.lists(st.tuples(st.sampled_from([0, 1, 2]), st.floats(-1.5, 1.5)), max_size=3,
                unique_by=lambda t: t[0]),
       st.sampled_from(["dr", "edr"]), st.sampled_from([PAPER, WIDE]))
def test_hypothesis_finite_and_bounded(name, q, tw, snap, reciprocal, params):
    q, tw = np.array(q), np.array(tw)
    for i, frac in sorted(snap, key=lambda t: -t[0]):
        moved = place(rig(name), q, i, frac * params.eps[i])
        q = q if moved is None else moved
    s = singav.SeparationSolver(arm(name), reciprocal, params)
    qd = s.joint_velocity(q, tw)
    assert np.all(np.isfinite(qd))
    assert np.all(np.abs(qd) <= s.rate_bound(tw) * (1 + 1e-12))


# ----------------------------------------------------------------------------- registry
def test_variants_and_registry():
    a = arm("ur5")
    with pytest.raises(ValueError, match=r"variant must be one of \['direction'\] for the ur "
                                         r"family, got 'paper'"):
        singav.SeparationSolver(a, "edr", variant="paper")
    built = singav.solvers(a)
    assert [n for n in built if n.startswith("sep-")] == ["sep-exact", "sep-dr-dir",
                                                          "sep-edr-dir"]
    assert all(s.name == n for n, s in built.items())
    # the family-neutral names build the family's own (direction) form
    neutral = singav.solvers(a, ["sep-edr", "sep-dr"])
    assert [(s.reciprocal, s.variant) for s in neutral.values()] == [("edr", "direction"),
                                                                     ("dr", "direction")]
    # PUMA arms keep every variant, and sep-exact its "paper" form
    p = singav.solvers(singav.load("paper6r"))
    assert [n for n in p if n.startswith("sep-")] == ["sep-exact", "sep-dr", "sep-edr",
                                                      "sep-dr-dir", "sep-edr-dir"]
    assert p["sep-exact"].variant == "paper"


@pytest.mark.parametrize("name", ("ur3", "ur5", "ur10", "z1"))
def test_every_solver_runs_on_ur_arms(name):
    """Every registered solver (baselines unchanged: they need only the Jacobian) gives finite
    rates at a regular and at an exactly shoulder-, elbow- and wrist-singular configuration;
    at the regular one the undamped ones equal np.linalg.solve."""
    a = arm(name)
    rng = np.random.default_rng(5)
    q_reg = np.array([0.3, -1.0, 1.2, 0.4, 0.6, 0.2])
    q_sing = None
    while q_sing is None:
        q_sing = rng.uniform(-np.pi, np.pi, 6)
        for i in (2, 1, 0):  # k3, k2, then k1 (k1 depends on q2, q3, q4)
            q_sing = None if q_sing is None else place(rig(name), q_sing, i, 0.0)
    assert np.all(np.abs(a.factors(q_sing)) < 1e-12)
    tw = np.array([0.05, -0.02, 0.03, 0.1, -0.2, 0.15])
    ref = np.linalg.solve(a.pin_jacobian(q_reg), tw)
    for n, s in singav.solvers(a).items():
        qd = s.joint_velocity(q_reg, tw)
        assert qd.shape == (6,) and np.all(np.isfinite(qd)), n
        if n in ("sep-exact", "direct"):
            assert np.allclose(qd, ref, rtol=1e-10, atol=1e-12)
        if n not in ("sep-exact", "direct"):
            assert np.all(np.isfinite(s.joint_velocity(q_sing, tw))), n


def test_sizing_and_default_preset():
    a = arm("ur5")
    L = a.family.sizing(a)
    assert L.a2 == pytest.approx(0.425, abs=1e-12) and L.L == pytest.approx(0.39225, abs=1e-12)
    p = singav.params.preset("default", a)
    assert all(0 < e < 1 for e in p.eps)


# ----------------------------------------------------------------------------- scenarios
UR5_SCENARIOS = ("ur5-shoulder", "ur5-elbow", "ur5-wrist-nearmiss")


@cache
def tracked(name: str):
    from singav.experiments import scenarios
    from singav.experiments.trajectory import events

    sc = scenarios.get(name)
    a = sc.arm()
    traj, Q = sc.track(a)
    return sc, a, traj, Q, events(a, traj, Q)


@pytest.mark.parametrize("name", UR5_SCENARIOS)
def test_ur5_scenarios_are_tracked_within_limits(name):
    sc, a, traj, Q, ev = tracked(name)
    assert sc.robot == "ur5" and "singav's own" in sc.provenance
    assert "not in the paper" in sc.provenance
    assert np.all(Q >= a.q_min) and np.all(Q <= a.q_max)
    assert np.abs(np.diff(Q, axis=0)).max() < 0.05  # one continuous branch at 1 kHz
    for i in range(0, len(Q), 97):
        T = a.pin_fk(Q[i])
        assert np.abs(T.translation - traj.position[i]).max() < 1e-10
        assert np.abs(T.rotation - traj.rotation[i]).max() < 1e-10
    assert np.array_equal(Q[0], sc.q0) or np.abs(Q[0] - sc.q0).max() < 1e-9


def test_ur5_shoulder_scenario_events():
    sc, a, traj, Q, ev = tracked("ur5-shoulder")
    assert len(ev.shoulder_crossings) == 1
    assert abs(ev.shoulder_crossings[0] - sc.expected["shoulder_crossings_t"][0]) < 1e-3
    assert len(ev.wrist_crossings) == 0 and len(ev.elbow_crossings) == 0
    assert ev.k1_min < sc.expected["k1_min_lt"]
    inside = np.abs(ev.factors[:, 0]) <= 0.0015  # the shoulder region of the paper preset
    assert 0.05 < inside.mean() * sc.tf < 2.0
    # wrist 1 (joint 4) carries the motion: the largest joint travel of the path
    travel = np.abs(np.diff(Q, axis=0)).sum(axis=0)
    assert np.argmax(travel) == 3


def test_ur5_elbow_scenario_events():
    sc, a, traj, Q, ev = tracked("ur5-elbow")
    assert abs(ev.factors[-1, 1]) == pytest.approx(sc.expected["k2_end"],
                                                   abs=sc.expected["k2_end_tol"])
    assert len(ev.elbow_crossings) == 0 and len(ev.wrist_crossings) == 0
    assert len(ev.shoulder_crossings) == 0
    assert (np.abs(ev.factors[:, 1]) <= 0.0015).any()


def test_ur5_wrist_nearmiss_scenario_events():
    sc, a, traj, Q, ev = tracked("ur5-wrist-nearmiss")
    k3 = ev.factors[:, 2]
    assert len(ev.wrist_crossings) == 0 and len(ev.shoulder_crossings) == 0
    assert sc.expected["k3_min_gt"] < np.abs(k3).min() < sc.expected["k3_min_lt"]
    assert traj.t[np.argmin(np.abs(k3))] == pytest.approx(sc.expected["k3_min_t"], abs=0.05)
    assert np.abs(k3[[0, -1]]).min() > 0.05  # starts and ends outside the wrist region


@pytest.mark.parametrize("name", UR5_SCENARIOS)
def test_ur5_reconstruct_reproduces_stored_poses(name):
    from singav.experiments import reconstruct, scenarios

    sc = scenarios.get(name)
    e = reconstruct.reconstruct(name)
    for key in ("x0", "xe", "q0"):
        assert np.allclose(e[key], getattr(sc, key), rtol=0, atol=1e-12), key
    assert e["expected"] == sc.expected and e["provenance"] == sc.provenance


@pytest.mark.parametrize("name", ARMS)
def test_chain_form_equals_kernel_on_chain_geometry(name):
    """separated_ur (shortened chain geometry) = ur_cf_rates on the full chain geometry, bit for
    bit; statuses 1 (non-finite) and 3 (shape) as the DH kernels."""
    from singav.arms import ur as U
    from singav.arms.chain import chain_geometry_py
    from singav.arms.ur._kernels import separated_ur_cf
    from singav.reciprocals import EDR

    a = arm(name)
    c = U.ur_constants(a.family._chain(a)[0], WIDE.as_array(), EDR)
    rng = np.random.default_rng(2)
    for q in a.random_configurations(300, rng):
        tw = rng.standard_normal(6)
        out, diag, ref = np.empty(6), np.empty(6), np.empty(6)
        Z, P, pw, pe = chain_geometry_py(q, c[:U.UR_CHAIN.params])
        assert separated_ur_cf(Z, P, pw, pe, tw, WIDE.as_array(), EDR, out, diag) == 0
        assert U.separated_ur(q, tw, c, ref) == 0
        d = U.UR_CHAIN.diag
        assert np.array_equal(ref, out) and np.array_equal(c[d:d + 3], diag[:3])
    out = np.empty(6)
    assert U.separated_ur(np.full(6, np.nan), np.ones(6), c, out) == 1
    assert U.separated_ur(np.ones(5), np.ones(6), c, out) == 3


@pytest.mark.parametrize("name", ARMS)
def test_planar_form_serves_and_equals_chain_form(name):
    """The solver runs the planar form (singav's own arrangement; docs/ur.md, "Planar form");
    with the same damping it equals the chain's coordinate-free form to 1e-10 relative and its
    factors to 1e-12, damped and exact, single and batch (batch = single bit for bit);
    statuses 1 (non-finite, beyond bounds) and 3 (shape)."""
    from singav._validate import ANGLE_MAX
    from singav.arms import ur as U
    from singav.arms.ur._kernels import separated_ur_planar, separated_ur_planar_batch
    from singav.reciprocals import EDR

    a = arm(name)
    s = singav.SeparationSolver(a, "edr", WIDE)
    assert s._kernel is separated_ur_planar and s._batch_kernel is separated_ur_planar_batch
    c = U.ur_constants(a.family._chain(a)[0], WIDE.as_array(), EDR)
    rng = np.random.default_rng(3)
    Q = a.random_configurations(400, rng)
    TW = rng.standard_normal((400, 6))
    res = s.solve(Q, TW)
    for i, (q, tw) in enumerate(zip(Q, TW, strict=True)):
        ref = np.empty(6)
        assert U.separated_ur(q, tw, c, ref) == 0
        assert np.max(np.abs(res.qd[i] - ref)) <= 1e-10 * np.max(np.abs(ref))
        assert np.max(np.abs(res.factors[i] - c[U.UR_CHAIN.diag:U.UR_CHAIN.diag + 3])) <= 1e-12
        assert np.array_equal(s.joint_velocity(q, tw), res.qd[i])
    out = np.empty(6)
    for bad in (np.full(6, np.nan), np.full(6, 2 * ANGLE_MAX)):
        assert separated_ur_planar(bad, np.ones(6), s._c, out) == 1
    assert separated_ur_planar(np.ones(5), np.ones(6), s._c, out) == 3
    with pytest.raises(ValueError, match=r"(q|twist).*(must be finite|exceeds)"):
        s.joint_velocity(np.ones(6), np.array([0, 0, np.inf, 0, 0, 0.0]))


def test_planar_check_fails_on_a_wrong_geometry_and_the_chain_form_serves(monkeypatch):
    """planar_agrees compares the planar form with the chain form: built from a geometry that
    is off by 1e-6 rad (axis 6 tilted), it disagrees; a family whose check fails warns, runs
    the chain form and takes its factors from that form."""
    from singav.arms import ur as U
    from singav.arms.chain import chain_geometry_py
    from singav.arms.ur import family

    a = singav.load("ur5")
    chain = a.family._chain(a)[0]
    Z, P, pw, pe = chain_geometry_py(np.zeros(6), chain.data)
    assert U.planar_agrees(chain, (Z, P, pw, pe))
    Zb = Z.copy()
    Zb[5] = Zb[5] + 1e-6 * np.cross(Zb[5], Zb[4])
    Zb[5] /= np.linalg.norm(Zb[5])
    assert not U.planar_agrees(chain, (Zb, P, pw, pe))

    monkeypatch.setattr(family, "planar_agrees", lambda *args, **kw: False)
    b = singav.from_urdf(a.urdf_path, a.model.frames[a.tool_frame_id].name)
    with pytest.warns(UserWarning, match="planar UR form disagrees"):
        s = singav.SeparationSolver(b, "edr")
    assert s._kernel is U.separated_ur and s._batch_kernel is U.separated_ur_batch
    q = np.array([0.3, -1.0, 1.2, 0.4, 0.7, 0.2])
    assert np.array_equal(b.factors(q), s.solve(q, np.ones(6)).factors)
