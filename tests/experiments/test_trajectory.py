"""Trapezoid, pose-space line, batch IK and branch tracking (singav.experiments.trajectory)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import singav
from singav import kinematics
from singav.experiments import trajectory as tr

X0 = np.array([0.3, -0.4, 0.2, 0.35, 0.10, 0.20])
XE = np.array([-0.5, 0.6, 1.1, 0.10, 0.35, 0.45])


# --------------------------------------------------------------------------- time scaling
def test_trapezoid_endpoints_peak_and_continuity():
    tf, ts = 20.0, 2.0
    t = np.linspace(0.0, tf, 20001)
    s, sd, sdd = tr.trapezoid(t, tf, ts)
    assert s[0] == 0.0 and s[-1] == 1.0 and sd[0] == 0.0 and sd[-1] == 0.0
    assert np.max(sd) == pytest.approx(1.0 / (tf - ts), rel=1e-12)
    assert np.all(np.diff(s) >= 0.0)
    # s and ṡ continuous: per-sample jumps bounded by the peak rates times dt
    dt = t[1] - t[0]
    assert np.max(np.abs(np.diff(s))) <= np.max(sd) * dt * (1 + 1e-9)
    assert np.max(np.abs(np.diff(sd))) <= np.max(np.abs(sdd)) * dt * (1 + 1e-9)
    # ṡ is the derivative of s, s̈ of ṡ (central differences away from the switches)
    h = 1e-6
    for tc in (0.7, 1.9, 5.0, 17.3, 19.5):
        a = tr.trapezoid(np.array([tc - h, tc, tc + h]), tf, ts)
        assert (a.s[2] - a.s[0]) / (2 * h) == pytest.approx(a.sd[1], rel=1e-7)
        assert (a.sd[2] - a.sd[0]) / (2 * h) == pytest.approx(a.sdd[1], rel=1e-6, abs=1e-9)
    # at the switch times the two pieces meet
    for tc in (ts, tf - ts):
        lo, hi = tr.trapezoid(np.array([tc - 1e-12, tc + 1e-12]), tf, ts).s
        assert abs(hi - lo) < 1e-12
    # symmetric: s(tf - t) = 1 - s(t)
    assert np.allclose(tr.trapezoid(tf - t, tf, ts).s, 1.0 - s, atol=1e-14)
    # held outside [0, tf]
    out = tr.trapezoid(np.array([-1.0, tf + 1.0]), tf, ts)
    assert list(out.s) == [0.0, 1.0] and list(out.sd) == [0.0, 0.0]


@pytest.mark.parametrize("tf, ts", [(1.0, 0.0), (1.0, 0.6), (0.0, 0.0), (1.0, -0.1),
                                    (math.inf, 1.0), (1.0, math.nan)])
def test_trapezoid_validation(tf, ts):
    with pytest.raises(ValueError):
        tr.trapezoid(np.zeros(3), tf, ts)
    with pytest.raises(ValueError):
        tr.StraightLine(X0, XE, tf, ts)


def test_trapezoid_triangle_allowed():
    s = tr.trapezoid(np.array([0.5, 1.0]), 1.0, 0.5)
    assert s.s[1] == pytest.approx(1.0) and s.sd[0] == pytest.approx(2.0)


# --------------------------------------------------------------------------- line
def test_batch_helpers_equal_scalar_ones():
    rng = np.random.default_rng(0)
    e = rng.uniform(-3, 3, size=(50, 3))
    E = tr.euler_rate_matrices(e)
    R = tr.rotations_zyx(e)
    for i in range(len(e)):
        assert np.array_equal(E[i], kinematics.euler_rate_matrix(e[i]))
        assert np.allclose(R[i], kinematics.rotation_zyx(e[i]), atol=1e-15)


def test_line_endpoints_exact_and_linear():
    line = tr.StraightLine(X0, XE, 4.0, 1.0)
    traj = line.sample(1e-3)
    assert len(traj) == 4001 and traj.t[-1] == 4.0
    assert np.array_equal(traj.x[0], X0) and np.array_equal(traj.x[-1], XE)
    assert np.allclose(traj.rotation[0], singav.rotation_zyx(X0[:3]), atol=1e-15)
    assert np.array_equal(traj.position[-1], XE[3:])
    assert np.allclose(traj.x, X0 + traj.s[:, None] * (XE - X0), atol=1e-15)
    assert np.all(traj.twist[[0, -1]] == 0.0)
    # evaluation at arbitrary times agrees with the samples
    at = line.at(traj.t[1234])
    assert np.allclose(at.twist[0], traj.twist[1234], atol=1e-15)
    assert np.allclose(line.at(2.5).x[0], X0 + tr.trapezoid(2.5, 4.0, 1.0).s * (XE - X0))


def test_twist_matches_finite_differences():
    line = tr.StraightLine(X0, XE, 4.0, 1.0)
    h = 1e-6
    for t in (0.3, 1.0, 1.7, 2.9, 3.6):
        a = line.at(np.array([t - h, t, t + h]))
        w_fd = pin.log3(a.rotation[2] @ a.rotation[0].T) / (2 * h)
        v_fd = (a.position[2] - a.position[0]) / (2 * h)
        assert np.allclose(a.twist[1, 3:], w_fd, atol=1e-8)
        assert np.allclose(a.twist[1, :3], v_fd, atol=1e-9)


def test_sampling_validation():
    line = tr.StraightLine(X0, XE, 1.0, 0.2)
    with pytest.raises(ValueError):
        line.sample(0.3)  # 1 / 0.3 not an integer
    with pytest.raises(ValueError):
        line.sample(0.0)
    with pytest.raises(ValueError):
        tr.StraightLine(X0[:5], XE, 1.0, 0.2)
    with pytest.raises(ValueError):
        tr.StraightLine(np.r_[X0[:5], np.nan], XE, 1.0, 0.2)


# --------------------------------------------------------------------------- batch IK
@pytest.mark.parametrize("name", ["paper6r", "puma560"])
def test_ik_candidates_equal_closed_form(name):
    arm = singav.load(name)
    Qr = arm.random_configurations(40, 3)
    poses = [arm.fk(q) for q in Qr]
    C, free = kinematics.ik_candidates(arm.family.dh, np.array([p.rotation for p in poses]),
                          np.array([p.translation for p in poses]))
    assert not free.any()
    for i, p in enumerate(poses):
        ref = arm.ik(p)
        got = C[i][~np.isnan(C[i, :, 0])]
        for s in ref:  # every closed-form solution is a batch candidate, and vice versa
            assert np.min(np.max(np.abs(kinematics.wrap(got - s)), axis=1)) < 1e-9
        for s in got:
            assert np.min(np.max(np.abs(kinematics.wrap(ref - s)), axis=1)) < 1e-9


# --------------------------------------------------------------------------- tracking
def _wrist_crossing_line(arm, t_cross=1.5, tf=3.0, ts=0.5):
    """A line crossing th5 = 0 exactly at t_cross (as the scenarios build them)."""
    q_star = np.array([0.4, -0.8, 0.3, 0.7, 0.0, -0.5])
    line0 = tr.StraightLine(np.zeros(6), np.ones(6), tf, ts)
    s_star = float(line0.at(t_cross).s[0])
    xs = tr.pose_coordinates(arm.fk(q_star))
    D = np.array([0.5, -0.4, 0.6, 0.05, -0.08, 0.06])
    return tr.StraightLine(xs - s_star * D, xs + (1 - s_star) * D, tf, ts), q_star


def test_track_ik_fk_and_continuity_through_wrist_crossing(paper6r):
    line, q_star = _wrist_crossing_line(paper6r)
    traj = line.sample(1e-3)
    cands = paper6r.ik(traj.pose(0))
    q0 = min(cands, key=lambda c: np.linalg.norm(kinematics.wrap(c[:3] - q_star[:3])))
    Q = tr.track_ik(paper6r, traj, q0)
    for i in range(0, len(traj), 7):
        T = paper6r.fk(Q[i])
        assert np.max(np.abs(T.homogeneous - traj.pose(i).homogeneous)) < 1e-10
    ev = tr.events(paper6r, traj, Q)
    assert len(ev.wrist_crossings) == 1 and abs(ev.wrist_crossings[0] - 1.5) < 1e-6
    # continuity: per-sample steps bounded by 2x the peak of a smooth joint path; the path's
    # joint rates are O(1 rad/s) here, so one 1 ms sample moves ≲ 3e-3 rad; a family jump at
    # th5 = 0 would move th4 and th6 by ~π
    steps = np.abs(np.diff(Q, axis=0))
    assert steps.max() < 5e-3
    i = int(np.argmin(np.abs(traj.t - 1.5)))
    assert steps[i - 3:i + 3, 3].max() < 2 * np.median(steps[:, 3]) + 1e-3
    assert np.sign(Q[i - 5, 4]) == -np.sign(Q[i + 5, 4])  # the signed th5 changes sign


def test_track_ik_all_six_nearest_would_jump(paper6r):
    """The reference: a nearest-in-all-six-joints rule leaves no trace of a problem only if it
    also keeps th4 continuous; check our path does (th4 within a few steps of its neighbours)."""
    line, _ = _wrist_crossing_line(paper6r)
    traj = line.sample(1e-3)
    q0 = paper6r.ik(traj.pose(0))[0]
    Q = tr.track_ik(paper6r, traj, q0)
    d4 = np.abs(np.diff(Q[:, 3]))
    assert d4.max() < 5e-3


def test_track_ik_unreachable(paper6r):
    q = np.array([0.2, -0.5, 0.4, 0.1, 0.6, 0.2])
    x0 = tr.pose_coordinates(paper6r.fk(q))
    xe = x0 + np.array([0, 0, 0, 1.0, 0, 0])  # a metre out: leaves the workspace
    traj = tr.straight_line(x0, xe, 1.0, 0.2, dt=1e-2)
    with pytest.raises(singav.UnreachablePose, match="leaves the workspace"):
        tr.track_ik(paper6r, traj, q)


def test_sign_changes_interpolation_and_zero_runs():
    t = np.arange(6.0)
    assert np.allclose(tr.sign_changes(t, [2, 1, -1, -2, -3, -4]), [1.5])
    assert np.allclose(tr.sign_changes(t, [2, 1, 0, -1, -2, -3]), [2.0])
    assert np.allclose(tr.sign_changes(t, [2, 0, 0, -1, 0, 3]), [1.5, 4.0])
    assert len(tr.sign_changes(t, [1, 0, 1, 2, 3, 4])) == 0


# --------------------------------------------------------------------------- line_through
from singav.experiments import line_through  # noqa: E402
from singav.experiments.paths import MISS_TOL  # noqa: E402

Q_WRIST_PUMA = np.array([0.3, -0.5, 0.4, 1.3, 0.0, -0.2])  # th5 = 0: k3 = 0
Q_WRIST_JACO = np.array([0.2, 3.6, 1.2, -1.0, math.pi, 0.5])  # Jaco2's wrist: k3 = 0 at q5 = π


def _tracked_factor(arm, sl, dt=1e-3):
    traj = sl.line.sample(dt)
    Q = tr.track_ik(arm, traj, sl.q0)
    return traj, Q, np.array([arm.factors(q)[sl.factor] for q in Q])


@pytest.mark.parametrize("name, q", [("puma560", Q_WRIST_PUMA), ("jaco2", Q_WRIST_JACO)])
def test_line_through_passes_the_singular_pose(name, q):
    arm = singav.load(name)
    assert abs(arm.factors(q)[2]) < 1e-12
    sl = line_through(arm, q, tf=10.0, ts=1.0)
    assert sl.factor == 2 and sl.t_star == 5.0 and sl.miss == 0.0
    T, ref = arm.fk(q), sl.line.at(sl.t_star)
    assert np.abs(ref.position[0] - T.translation).max() < 1e-12
    assert np.abs(ref.rotation[0] - T.rotation).max() < 1e-12
    # the tracked branch from q0 reaches q* at t* and k3 changes sign there (a real crossing)
    traj, Q, k = _tracked_factor(arm, sl, dt=1e-2)
    i = int(np.argmin(np.abs(traj.t - sl.t_star)))
    assert np.abs(arm.fk(Q[i]).translation - T.translation).max() < 1e-9
    assert abs(k[i]) < 1e-9 and k[i - 20] * k[i + 20] < 0.0


@pytest.mark.parametrize("name, q, miss", [("puma560", Q_WRIST_PUMA, 1e-3),
                                           ("puma560", Q_WRIST_PUMA, 0.05),
                                           ("jaco2", Q_WRIST_JACO, 0.01)])
def test_line_through_misses_by_the_given_factor(name, q, miss):
    arm = singav.load(name)
    sl = line_through(arm, q, miss=miss)
    ref = sl.line.at(sl.t_star)  # q_star is the line's configuration at t*
    assert np.abs(arm.fk(sl.q_star).translation - ref.position[0]).max() < 1e-9
    assert np.abs(arm.fk(sl.q_star).rotation - ref.rotation[0]).max() < 1e-9
    _, _, k = _tracked_factor(arm, sl)
    # the true minimum is miss (to MISS_TOL); 1 ms samples can only lie above it, by at most
    # the curvature of |k3| over half a sample (well under 1e-3 relative here)
    assert np.abs(k).min() >= miss * (1.0 - 10 * MISS_TOL)
    assert np.abs(k).min() <= miss * (1.0 + 1e-3)
    assert np.all(np.sign(k) == np.sign(k[0]))  # no crossing: th5 keeps its sign


Q_WRIST_UR5 = np.array([0.3, -1.0, 1.2, 0.4, 0.0, 0.2])  # UR5's wrist: k3 = s5 = 0


@pytest.mark.parametrize("miss", [0.0, 0.01])
def test_line_through_says_how_far_q_star_moved_and_why(miss):
    from singav.experiments.paths import MOVED_NOTE

    arm = singav.load("ur5")
    sl = line_through(arm, Q_WRIST_UR5, miss=miss, tf=4.0, ts=0.5)
    dq = np.abs(singav.spatial.wrap(sl.q_star - Q_WRIST_UR5))
    assert sl.moved == pytest.approx(dq.max(), abs=1e-15)
    if miss == 0.0:  # through q*: nothing moved, nothing to say
        assert sl.moved == 0.0 and sl.note == ""
        return
    # a near miss of the wrist turns its bend axis (joint 4 here, 0.4 -> about 2.05 rad)
    assert dq[3] > 1.0 and sl.moved > MOVED_NOTE
    i = int(np.argmax(dq))
    moved = ", ".join(str(j + 1) for j in np.flatnonzero(dq > MOVED_NOTE))
    assert f"joint {i + 1}: {Q_WRIST_UR5[i]:.3g} -> {sl.q_star[i]:.3g} rad" in sl.note
    assert f"more than {MOVED_NOTE:g} rad: {moved})" in sl.note and "k3 singularity" in sl.note


def test_line_through_direction_and_time_are_the_users():
    arm = singav.load("puma560")
    D = np.array([0.2, -0.1, 0.3, 0.05, 0.02, -0.03])
    sl = line_through(arm, Q_WRIST_PUMA, direction=D, tf=8.0, ts=2.0, t_star=3.0)
    assert np.allclose(sl.line.xe - sl.line.x0, D, atol=1e-15)
    T = arm.fk(Q_WRIST_PUMA)
    assert np.abs(sl.line.at(3.0).position[0] - T.translation).max() < 1e-12
    assert np.abs(arm.fk(sl.q0).translation - sl.line.at(0.0).position[0]).max() < 1e-9


@pytest.mark.parametrize("kwargs, match", [
    ({"q_singular": np.array([0.3, -0.5, 0.4, 1.3, 0.5, -0.2])}, "q_singular is not singular"),
    ({"miss": -1e-3}, "miss must be finite and >= 0"),
    ({"miss": float("nan")}, "miss must be finite"),
    ({"miss": 1.0}, "miss must be < 1 for k3"),
    ({"t_star": 11.0}, "t_star must be within"),
    ({"tf": 1.0, "ts": 1.0}, "need 0 < 2 ts <= tf"),
    ({"direction": np.zeros(6)}, "direction must be non-zero"),
    ({"direction": np.ones(5)}, "direction"),
    ({"span": 0.0}, "span"),
])
def test_line_through_refuses(kwargs, match):
    arm = singav.load("puma560")
    args = {"q_singular": Q_WRIST_PUMA, **kwargs}
    with pytest.raises(ValueError, match=match):
        line_through(arm, **args)


def test_line_through_a_stretched_elbow_ends_there():
    arm = singav.load("puma560")
    q = kinematics.with_factors(arm.family.dh, Q_WRIST_PUMA + np.r_[0, 0, 0, 0, 0.5, 0], k2=0.0)
    sl = line_through(arm, q)
    assert sl.factor == 1 and sl.t_star == 10.0  # the workspace boundary: the line ends at q*
    assert np.abs(sl.line.at(10.0).position[0] - arm.fk(q).translation).max() < 1e-12
    _, Q, k = _tracked_factor(arm, sl, dt=1e-2)
    assert abs(k[-1]) < 1e-9 and np.all(np.abs(k[:-1]) > 0.0)
    assert np.all(np.diff(np.abs(k)) < 0.0)  # arrives from inside, straight to the boundary
