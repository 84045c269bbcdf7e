"""Stored scenarios (singav.experiments.scenarios): the reconstructed paper path and the extra ones.

Everything is checked from the STORED poses (singav/data/scenarios.json), not recomputed.
"""

from __future__ import annotations

import numpy as np
import pytest

import singav
from singav.experiments import reconstruct, scenarios
from singav.experiments import trajectory as tr
from singav.experiments.random_lines import random_lines

EPS1 = 1.5e-3  # m, the internal singular region's threshold (singav/data/damping.json)


def _tracked(name):
    sc = scenarios.get(name)
    arm = sc.arm()
    traj = sc.trajectory()
    Q = tr.track_ik(arm, traj, sc.q0)
    return sc, arm, traj, Q


@pytest.fixture(scope="module")
def paper():
    sc, arm, traj, Q = _tracked("paper")
    return sc, arm, traj, Q, tr.events(arm, traj, Q)


def _fk_error(arm, traj, Q, stride=1):
    return max(np.max(np.abs(arm.fk(Q[i]).homogeneous - traj.pose(i).homogeneous))
               for i in range(0, len(Q), stride))


def _check_common(sc, arm, traj, Q, max_step):
    assert np.allclose(Q[0], sc.q0, atol=1e-9)
    assert np.all(Q >= arm.q_min) and np.all(Q <= arm.q_max)
    assert _fk_error(arm, traj, Q, stride=3) < 1e-10
    assert np.abs(np.diff(Q, axis=0)).max() < max_step


def test_registry():
    assert {"paper", "shoulder", "puma-wrist-elbow", "jaco2"} <= set(scenarios.names())
    with pytest.raises(ValueError, match="known scenarios: paper"):
        scenarios.get("nope")
    with pytest.raises(ValueError):
        scenarios.get("_doc")
    for n in scenarios.names():
        sc = scenarios.get(n)
        assert sc.name == n and sc.x0.shape == (6,) and sc.q0.shape == (sc.arm().n_joints,)
        assert sc.provenance.startswith("reconstructed")
        assert 0 < 2 * sc.ts <= sc.tf


def test_paper_scenario_settings(paper):
    sc, arm, traj, Q, ev = paper
    assert (sc.robot, sc.tf, sc.ts, sc.dt) == ("paper6r", 20.0, 2.0, 1e-3)
    assert len(traj) == 20001
    assert np.allclose(arm.fk(sc.q0).translation, sc.x0[3:], atol=1e-12)


def test_paper_boundary_touch(paper):
    *_, ev = paper
    assert abs(ev.boundary_time - 3.30) <= 0.05
    assert abs(ev.boundary_k2) <= 1e-5
    assert len(ev.elbow_crossings) == 0  # a touch: k2 keeps its sign (tangent from inside)


def test_paper_single_wrist_crossing(paper):
    *_, ev = paper
    assert len(ev.wrist_crossings) == 1
    assert abs(ev.wrist_crossings[0] - 15.40) <= 0.05


def test_paper_never_internal(paper):
    *_, ev = paper
    assert ev.k1_min > EPS1
    assert ev.k1_min > 0.015  # comfortably far: ~2 cm by construction
    assert len(ev.shoulder_crossings) == 0


def test_paper_limits_fk_continuity(paper):
    sc, arm, traj, Q, _ = paper
    # joint rates stay below 0.3 rad/s (a few tenths, by construction), so a 1 ms step is
    # below 3e-4 rad; 1e-3 leaves room and still catches any branch or family jump (≥ 0.1 rad)
    _check_common(sc, arm, traj, Q, max_step=1e-3)
    rates = np.abs(np.diff(Q, axis=0)) / sc.dt
    assert rates.max() < 0.3


def test_paper_rates_kink_at_the_boundary(paper):
    """Joints 2 and 3 reverse at the touch (the branch is kept): the direct inverse jumps."""
    sc, arm, traj, Q, ev = paper
    i = int(round(ev.boundary_time / sc.dt))
    qd = np.diff(Q, axis=0) / sc.dt
    for j in (1, 2):
        assert np.sign(qd[i - 20, j]) == -np.sign(qd[i + 20, j])


def test_shoulder_scenario():
    sc, arm, traj, Q = _tracked("shoulder")
    _check_common(sc, arm, traj, Q, max_step=1e-3)
    ev = tr.events(arm, traj, Q)
    assert len(ev.shoulder_crossings) == 1
    assert abs(ev.shoulder_crossings[0] - sc.expected["shoulder_crossings_t"][0]) < 1e-3
    assert ev.k1_min < 1e-9
    assert len(ev.wrist_crossings) == 0
    assert np.abs(ev.factors[:, 1]).min() > sc.expected["k2_min_gt"]


def test_puma_wrist_elbow_scenario():
    sc, arm, traj, Q = _tracked("puma-wrist-elbow")
    assert sc.robot == "puma560"
    _check_common(sc, arm, traj, Q, max_step=2e-3)
    ev = tr.events(arm, traj, Q)
    assert len(ev.wrist_crossings) == 1
    assert abs(ev.wrist_crossings[0] - 5.0) < 1e-3
    assert abs(ev.factors[-1, 1]) == pytest.approx(sc.expected["k2_end"],
                                                   abs=sc.expected["k2_end_tol"])
    assert abs(ev.factors[-1, 1]) < 1.5e-3  # ends inside the elbow's singular region
    assert ev.k1_min > 0.1


@pytest.mark.skipif("jaco2" not in singav.robots(), reason="singav.load('jaco2') not available")
def test_jaco2_scenario():
    sc = scenarios.get("jaco2")
    arm = sc.arm()
    traj = sc.trajectory(dt=5e-3)
    Q = tr.track_ik(arm, traj, sc.q0)
    assert np.all(Q >= arm.q_min) and np.all(Q <= arm.q_max)
    assert _fk_error(arm, traj, Q, stride=5) < 1e-10
    k3 = np.abs([reconstruct.puma._wrist_factor(arm, q) for q in Q])
    assert np.allclose(np.abs(tr.events(arm, traj, Q).factors[:, 2]), k3, atol=1e-12)
    assert sc.expected["k3_min_gt"] < k3.min() < sc.expected["k3_min_lt"]
    assert k3[int(round(5.0 / 5e-3))] == pytest.approx(sc.expected["k3_at_5s"], rel=1e-6)


@pytest.mark.parametrize("name", ["paper6r", "puma560"])
def test_random_lines(name):
    arm = singav.load(name)
    lines = random_lines(arm, 3, seed=1)
    again = random_lines(arm, 3, seed=1)
    for a, b in zip(lines, again, strict=True):  # seeded: reproducible
        assert np.array_equal(a.x0, b.x0) and np.array_equal(a.xe, b.xe)
    for sc in lines:
        traj = sc.trajectory(dt=1e-2)
        Q = tr.track_ik(arm, traj, sc.q0)
        assert _fk_error(arm, traj, Q, stride=10) < 1e-10
        ev = tr.events(arm, traj, Q)
        kind, ts = sc.expected["kind"], sc.expected["t_singular"]
        if kind == "wrist":
            assert np.min(np.abs(ev.wrist_crossings - ts)) < 1e-6
        elif kind == "shoulder" and arm.family.dh.d3 == 0.0:  # through axis 1: k1 changes sign
            assert np.min(np.abs(ev.shoulder_crossings - ts)) < 1e-6
        elif kind == "shoulder":  # tangent to the cylinder r = |d3|: k1 touches 0
            assert len(ev.shoulder_crossings) == 0 and ev.k1_min < 1e-3
            assert abs(ev.k1_min_time - ts) < 0.02
        else:
            assert abs(ev.factors[-1, 1]) < 1e-6


# --------------------------------------------------------------------------- paper-nearmiss
@pytest.fixture(scope="module")
def nearmiss():
    sc, arm, traj, Q = _tracked("paper-nearmiss")
    return sc, arm, traj, Q, tr.events(arm, traj, Q)


def test_nearmiss_settings_and_branch(nearmiss):
    sc, arm, traj, Q, _ = nearmiss
    base = scenarios.get("paper")
    assert sc.provenance.startswith("reconstructed")
    assert (sc.robot, sc.tf, sc.ts, sc.dt) == (base.robot, base.tf, base.ts, base.dt)
    assert np.array_equal(sc.x0[3:], base.x0[3:]) and np.array_equal(sc.xe[3:], base.xe[3:])
    # the exact wrist swing peaks near 33 rad/s (0.033 rad per 1 ms sample); a family or 2π
    # jump would be ≥ 0.1 rad
    _check_common(sc, arm, traj, Q, max_step=0.05)


def test_nearmiss_event_times(nearmiss):
    sc, arm, traj, Q, ev = nearmiss
    assert abs(ev.boundary_time - 3.30) <= 0.05 and abs(ev.boundary_k2) <= 1e-5
    assert len(ev.elbow_crossings) == 0
    i = int(np.argmin(np.abs(ev.factors[:, 2])))
    assert abs(traj.t[i] - 15.40) <= 0.05
    assert traj.t[i] == pytest.approx(sc.expected["wrist_min_t"], abs=1e-9)
    assert ev.k1_min > 0.015 and len(ev.shoulder_crossings) == 0


def test_nearmiss_min_k3_and_one_th5_branch(nearmiss):
    sc, arm, traj, Q, ev = nearmiss
    k3 = ev.factors[:, 2]
    # sin th5 from the tracked joints equals the construction's |z4 × z6| minimum (bisection
    # to rounding) on the same 1 ms samples
    assert np.abs(k3).min() == pytest.approx(sc.expected["k3_min"], rel=1e-9)
    assert np.allclose(k3, np.sin(Q[:, 4]), atol=1e-15)
    assert len(ev.wrist_crossings) == 0 and (np.all(k3 > 0) or np.all(k3 < 0))
    # far from the singular set |k3| is large on the Fig. 3 scale, at 15.4 s it reads as 0
    assert np.abs(k3).max() > 300 * np.abs(k3).min()
    # the wrist swing: th4 turns by about π within ±0.5 s of the miss (≈ π - 0.17 rad here,
    # the rest is the path's own slow turn) — not the smooth crossing of the "paper" path
    i = int(np.argmin(np.abs(k3)))
    assert 2.8 < abs(Q[i + 500, 3] - Q[i - 500, 3]) < np.pi + 0.2


def test_nearmiss_reconstruct_reproduces_stored_poses():
    sc = scenarios.get("paper-nearmiss")
    e = reconstruct.reconstruct("paper-nearmiss")
    for key in ("x0", "xe", "q0"):
        assert np.allclose(e[key], getattr(sc, key), rtol=0, atol=1e-12), key
    assert e["expected"] == sc.expected
    assert e["construction"]["method"] == sc.construction["method"]


@pytest.mark.parametrize("name", ["paper6r", "puma560"])
def test_random_near_miss_lines(name):
    """With ``miss`` each line passes its singularity at the given distance: min |k_i| = miss_i
    at the line's t_singular, no sign change of that factor, one continuous branch."""
    arm = singav.load(name)
    miss = (2e-3, 1e-3, 1e-3)
    for sc in random_lines(arm, 3, seed=1, dt=2e-3, miss=miss):
        traj = sc.trajectory()
        Q = tr.track_ik(arm, traj, sc.q0)
        assert _fk_error(arm, traj, Q, stride=10) < 1e-10
        assert np.abs(np.diff(Q, axis=0)).max() < 0.2
        ev = tr.events(arm, traj, Q)
        kind, ts = sc.expected["kind"], sc.expected["t_singular"]
        j = {"shoulder": 0, "elbow": 1, "wrist": 2}[kind]
        k = np.abs(ev.factors[:, j])
        i = int(np.argmin(k))
        if kind == "elbow":  # ends at k2 = miss (asin: exact)
            assert k[-1] == pytest.approx(miss[1], rel=1e-9)
        else:  # the minimum at t* (one sample); the wrist tilt is first order in the miss
            assert abs(traj.t[i] - ts) <= sc.dt
            assert k[i] == pytest.approx(miss[j], rel=1e-2 if kind == "wrist" else 1e-6)
        if kind == "wrist":  # th5 keeps its sign
            assert len(ev.wrist_crossings) == 0
        assert len(ev.shoulder_crossings) == 0


def test_random_lines_refuse_a_bad_miss():
    arm = singav.load("paper6r")
    for bad in ((1e-3, 1e-3), (1e-3, -1e-3, 1e-3), (0.0, 0.0, 1.0), (np.nan, 0.0, 0.0)):
        with pytest.raises(ValueError, match="miss"):
            random_lines(arm, 1, miss=bad)


@pytest.mark.parametrize("name", ["ur5", "jaco2"])
def test_random_lines_of_urdf_arms(name):
    """Arms without a DH table (Newton IK): each line passes its singular configuration exactly
    (|k_j| ≤ 1e-9 at q_singular, the tool pose fk(q*) at t_singular), the tracked joints
    reach it, the factor changes sign there (wrist, shoulder) or the line ends there (elbow);
    seeded: reproducible."""
    arm = singav.load(name)
    lines = random_lines(arm, 3, seed=2)
    again = random_lines(arm, 3, seed=2)
    for a, b in zip(lines, again, strict=True):
        assert np.array_equal(a.x0, b.x0) and np.array_equal(a.xe, b.xe)
    for sc in lines:
        kind, ts = sc.expected["kind"], sc.expected["t_singular"]
        j = {"shoulder": 0, "elbow": 1, "wrist": 2}[kind]
        qs = np.array(sc.construction["q_singular"])
        assert abs(arm.factors(qs)[j]) <= 1e-9 and arm.within_limits(qs)
        line = tr.StraightLine(sc.x0, sc.xe, sc.tf, sc.ts)
        at = line.at(np.array([ts]))
        T = arm.fk(qs)
        assert np.abs(at.position[0] - T.translation).max() < 1e-9
        assert np.abs(at.rotation[0] - T.rotation).max() < 1e-9
        traj = sc.trajectory(dt=1e-2)
        Q = tr.track_ik(arm, traj, sc.q0)
        assert _fk_error(arm, traj, Q, stride=10) < 1e-10
        k = np.array([arm.factors(q)[j] for q in Q])
        i = int(np.argmin(np.abs(traj.t - ts)))
        assert abs(k[i]) < 0.05 * np.abs(k).max()
        if kind != "elbow":  # crossed at t* (the elbow line ends there, t* = tf)
            assert k[i - 20] * k[i + 20] < 0.0


@pytest.mark.parametrize("name", ["ur5"])
def test_random_near_miss_lines_of_urdf_arms(name):
    """With ``miss``: min |k_j| = miss_j near t_singular on one continuous branch (steps below
    0.2 rad at dt), the factor keeps its sign."""
    arm = singav.load(name)
    miss = (2e-3, 1e-3, 1e-3)
    for sc in random_lines(arm, 3, seed=2, dt=2e-3, miss=miss):
        kind = sc.expected["kind"]
        j = {"shoulder": 0, "elbow": 1, "wrist": 2}[kind]
        traj = sc.trajectory()
        Q = tr.track_ik(arm, traj, sc.q0)
        assert np.abs(np.diff(Q, axis=0)).max() < 0.2
        k = np.array([arm.factors(q)[j] for q in Q])
        assert np.all(k > 0) or np.all(k < 0)
        assert np.abs(k).min() == pytest.approx(miss[j], rel=1e-2)


def test_random_lines_leave_out_singularities_outside_the_limits():
    """The Z1's wrist (|q5| ≤ 1.34 rad keeps |k3| ≥ 0.23) and elbow do not vanish within its
    joint limits: their lines are left out with a warning naming them; only shoulder lines."""
    z1 = singav.load("z1")
    with pytest.warns(UserWarning) as rec:
        lines = random_lines(z1, 2, seed=0)
    text = " ".join(str(w.message) for w in rec)
    assert "no wrist singular configuration" in text and "no elbow singular" in text
    assert [sc.expected["kind"] for sc in lines] == ["shoulder", "shoulder"]
    with pytest.warns(UserWarning, match="no wrist"), pytest.raises(
            ValueError, match="none of the singularities"):
        random_lines(z1, 1, kinds=("wrist",))
