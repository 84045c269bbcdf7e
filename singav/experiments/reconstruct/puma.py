"""Reconstruction of the stored PUMA-family scenarios (paper6r, puma560, jaco2).

The paper's x0, xe are lost: each stored pose is **reconstructed** by the construction named in
its entry (docs/scenarios.md). :data:`SCENARIOS` maps each scenario name to its construction;
:mod:`singav.experiments.reconstruct` rebuilds the data file from them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from singav import spatial
from singav.arms.arm import Arm
from singav.arms.catalogue import load
from singav.arms.puma.kinematics import r03
from singav.exceptions import UnreachablePose
from singav.experiments.scenarios import (
    arm_q123,
    branch_start,
    get,
    s_at,
    tilted_line,
    wrist_miss_axis,
)
from singav.experiments.trajectory import (
    StraightLine,
    events,
    pose_coordinates,
    track_ik,
)
from singav.spatial import rot_x, rot_z

Array = NDArray[np.float64]


def _r36(q4: float, q5: float, q6: float) -> Array:
    """3R6 of the spherical wrist (modified DH, docs/conventions.md)."""
    return (rot_x(-math.pi / 2) @ rot_z(q4) @ rot_x(math.pi / 2) @ rot_z(q5)
            @ rot_x(-math.pi / 2) @ rot_z(q6))


def _rates(Q: Array, dt: float) -> Array:
    return np.abs(np.diff(Q, axis=0)) / dt


def reconstruct_paper_poses(n_trials: int = 48, seed: int = 5, dt_search: float = 0.05,
                            ) -> dict[str, Any]:
    """Reconstruct x0, xe of the paper's section 4.1 on ``paper6r`` (docs/scenarios.md).

    Position (exact construction): with d6 = 0 the wrist centre runs on the line itself. The
    outer boundary k2 = 0 is (a1 - r)² + z² = R² (R = a2 + hypot(a3, d4), r the distance from
    axis 1); a line touches it from inside only in the dimple above the shoulder. Take the
    touch point P1 at r0 = 2 cm from axis 1 in the x-z plane at height z0 = sqrt(R² - (a1 -
    r0)²), the line horizontal and tangential (along y), where F = (a1 - r)² + z² has a local
    maximum R²; the line has length 8.5 cm and passes P1 at s1 = s(3.3 s).

    Orientation (construction + search): at s2 = s(15.4 s) take the tracked arm configuration
    there with th5 = 0 and th4 + th6 = psi, read its Z-Y-X angles e*, and let the Euler-angle
    line pass e* at s2 with direction d: e0 = e* - s2 d, ee = e* + (1 - s2) d. A seeded random
    search over (psi, d) keeps the paths within the joint limits with one th5 sign change and
    picks the smallest peak wrist rate, preferring |th4(3.3 s)| small (so that joint 5 takes
    the boundary's kink, as in the paper's Fig. 4).
    """
    arm = load("paper6r")
    d = arm.family.parameters(arm)  # the DH lengths (m)
    tf, ts, dt = 20.0, 2.0, 1e-3
    t1, t2 = 3.3, 15.4
    s1, s2 = s_at(t1, tf, ts), s_at(t2, tf, ts)
    R = d["a2"] + math.hypot(d["a3"], d["d4"])
    r0, length = 0.02, 0.085
    z0 = math.sqrt(R * R - (d["a1"] - r0) ** 2)
    p1 = np.array([r0, 0.0, z0])
    tdir = np.array([0.0, 1.0, 0.0])
    p0 = p1 - s1 * length * tdir
    pe = p1 + (1.0 - s1) * length * tdir
    ps = p0 + s2 * (pe - p0)
    # arm branch: k2 > 0 (elbow solution with th3 > atan2(-d4, a3)), k1 > 0 (front)
    qa = next(s for s in arm.ik(pin.SE3(np.eye(3), ps))
              if arm.factors(s)[1] > 0 and arm.factors(s)[0] > 0)[:3]
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(n_trials):
        psi = float(rng.uniform(-math.pi, math.pi))
        dirn = rng.normal(size=3)
        dirn *= rng.uniform(0.6, 1.6) / np.linalg.norm(dirn)
        es = spatial.euler_zyx(r03(qa) @ _r36(0.0, 0.0, psi))
        x0 = np.r_[es - s2 * dirn, p0]
        xe = np.r_[es + (1.0 - s2) * dirn, pe]
        if max(abs(x0[1]), abs(xe[1])) > 1.2:  # keep beta away from gimbal lock
            continue
        line = StraightLine(x0, xe, tf, ts)
        q0 = branch_start(arm, line, dt_search, t2, np.r_[qa, 0, 0, 0])
        if q0 is None:
            continue
        traj = line.sample(dt_search)
        Q = track_ik(arm, traj, q0)
        ev = events(arm, traj, Q)
        if len(ev.wrist_crossings) != 1:
            continue
        i1 = int(round(t1 / dt_search))
        cost = float(_rates(Q, dt_search)[:, 3:].max()) + 0.1 * abs(float(Q[i1, 3]))
        if best is None or cost < best[0]:
            best = (cost, psi, dirn, x0, xe, q0)
    if best is None:
        raise RuntimeError("no orientation line found; widen the search")
    _, psi, dirn, x0, xe, q0 = best
    return {
        "robot": "paper6r",
        "description": ("Section 4.1 of the paper: straight line in pose space touching the "
                        "boundary singularity (k2 = 0) at t = 3.3 s and crossing the wrist "
                        "singularity (th5 = 0) at t = 15.4 s; tf = 20 s, ts = 2 s, 1 kHz."),
        "provenance": ("reconstructed: the paper's x0, xe are lost; found by "
                       "singav.experiments.reconstruct.reconstruct_paper_poses() so that the "
                       "path has the paper's event times (docs/scenarios.md)"),
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q0],
        "expected": {"boundary_touch_t": t1, "boundary_k2_max": 1e-5,
                     "wrist_crossings_t": [t2], "k1_min_gt": 0.015},
        "construction": {
            "method": "reconstruct_paper_poses", "seed": seed, "n_trials": n_trials,
            "r0_m": r0, "length_m": length, "touch_point_m": [float(v) for v in p1],
            "tangent": [0.0, 1.0, 0.0], "s_touch": s1, "s_wrist": s2,
            "psi_rad": psi, "euler_direction_rad": [float(v) for v in dirn],
            "wrist_singular_arm_q123": [float(v) for v in qa],
        },
    }


def reconstruct_shoulder() -> dict[str, Any]:
    """A paper6r line whose wrist centre passes through axis 1 at t = 5 s (k1 changes sign).

    The horizontal projection of the line runs through the origin along azimuth 20°, from 0.12 m
    in front of axis 1 to 0.12 m behind it, rising from 0.60 to 0.64 m, on the elbow branch
    k2 < 0 (the other one leaves the limits of joint 2); the arm leans over the axis (k1 < 0
    after the crossing, joint 1 continuous). The orientation starts at a
    configuration with th5 = 60° and turns by (0.4, -0.3, 0.5) rad (Euler angles).
    """
    arm = load("paper6r")
    tf, ts, dt = 10.0, 1.0, 1e-3
    az = math.radians(20.0)
    h = np.array([math.cos(az), math.sin(az), 0.0])
    p0 = 0.12 * h + np.array([0.0, 0.0, 0.60])
    pe = -0.12 * h + np.array([0.0, 0.0, 0.64])
    sols = arm.ik(pin.SE3(np.eye(3), p0))
    qa = next(s for s in sols if arm.factors(s)[0] > 0 and arm.factors(s)[1] < 0)[:3]
    q0 = np.r_[qa, 0.3, math.radians(60.0), -0.2]
    e0 = spatial.euler_zyx(arm.fk(q0).rotation)
    x0 = np.r_[e0, p0]
    xe = np.r_[e0 + np.array([0.4, -0.3, 0.5]), pe]
    return {
        "robot": "paper6r",
        "description": ("Internal (shoulder) singularity: the wrist centre passes through "
                        "axis 1 at t = 5 s, so k1 changes sign; no boundary or wrist event."),
        "provenance": "reconstructed: not in the paper; built by "
                      "singav.experiments.reconstruct.reconstruct_shoulder()",
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q0],
        "expected": {"shoulder_crossings_t": [5.0], "wrist_crossings_t": [],
                     "k2_min_gt": 0.01},
        "construction": {"method": "reconstruct_shoulder", "azimuth_deg": 20.0,
                         "p0_m": [float(v) for v in p0], "pe_m": [float(v) for v in pe]},
    }


def _wrist_crossing_line(arm: Arm, p0: Array, pe: Array, e_end: Array, s_star: float,
                         q_branch: Array, psi: float) -> tuple[Array, Array, Array]:
    """(x0, xe, q_arm*): a pose line from p0 to pe whose Euler angles end at ``e_end`` and pass
    at s* the Z-Y-X angles of the arm configuration there (branch nearest ``q_branch``) with
    th5 = 0 and th4 + th6 = psi.
    """
    ps = p0 + s_star * (pe - p0)
    sols = arm.ik(pin.SE3(np.eye(3), ps))
    qa = min(sols, key=lambda s: float(np.linalg.norm(spatial.wrap(s[:3] - q_branch[:3]))))
    es = spatial.euler_zyx(r03(qa) @ _r36(0.0, 0.0, psi))
    e_end = es + spatial.wrap(e_end - es)
    dirn = (e_end - es) / (1.0 - s_star)
    return np.r_[es - s_star * dirn, p0], np.r_[e_end, pe], qa[:3]


def reconstruct_puma(n_psi: int = 24) -> dict[str, Any]:
    """A puma560 line crossing th5 = 0 at t = 5 s and ending almost stretched (k2 = 1e-4 m).

    Positions from two configurations of one branch: q_start and q_end with th3 = atan2(-d4,
    a3) + 1e-4 / hypot(a3, d4), i.e. k2 = 1e-4 m, inside the elbow's singular region |k2| ≤
    1.5 mm. Orientation: ends at q_end's; passes at s = 1/2 the Z-Y-X angles of the arm
    configuration there with th5 = 0 and th4 + th6 = psi, psi from a grid of ``n_psi`` values
    (smallest peak wrist rate within the limits, one th5 sign change).
    """
    arm = load("puma560")
    d = arm.family.parameters(arm)  # the DH lengths (m)
    tf, ts, dt = 10.0, 1.0, 1e-3
    q3s = math.atan2(-d["d4"], d["a3"])
    q_start = np.array([1.1, -0.35, q3s + 1.4, 0.0, 0.0, 0.0])
    q_end = np.array([0.35, -0.45, q3s + 1e-4 / math.hypot(d["a3"], d["d4"]), 0.5, 0.7, -0.3])
    p0 = arm.fk(q_start).translation
    pend = arm.fk(q_end)
    best = None
    for psi in np.linspace(-math.pi, math.pi, n_psi, endpoint=False):
        x0, xe, qa = _wrist_crossing_line(arm, p0, pend.translation,
                                          spatial.euler_zyx(pend.rotation), 0.5, q_end, psi)
        line = StraightLine(x0, xe, tf, ts)
        q0 = branch_start(arm, line, 0.02, 5.0, np.r_[qa, 0, 0, 0])
        if q0 is None:
            continue
        traj = line.sample(0.02)
        Q = track_ik(arm, traj, q0)
        if len(events(arm, traj, Q).wrist_crossings) != 1:
            continue
        cost = float(_rates(Q, 0.02)[:, 3:].max())
        if best is None or cost < best[0]:
            best = (cost, float(psi), x0, xe, q0, qa)
    if best is None:
        raise RuntimeError("puma560 scenario: no orientation line found")
    _, psi, x0, xe, q0, qa = best
    return {
        "robot": "puma560",
        "description": ("PUMA 560: crosses the wrist singularity (th5 = 0) at t = 5 s and ends "
                        "nearly stretched, k2 = 1e-4 m at t = 10 s (elbow/boundary singular "
                        "region |k2| <= 1.5 mm entered during the deceleration)."),
        "provenance": "reconstructed: not in the paper; built by "
                      "singav.experiments.reconstruct.reconstruct_puma()",
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q0],
        "expected": {"wrist_crossings_t": [5.0], "k2_end": 1e-4, "k2_end_tol": 2e-5},
        "construction": {"method": "reconstruct_puma", "q_start": q_start.tolist(),
                         "q_end": q_end.tolist(), "psi_rad": psi,
                         "wrist_singular_arm_q123": [float(v) for v in qa]},
    }


def reconstruct_paper_nearmiss(k3_min: float = 1e-3, window_s: float = 0.5) -> dict[str, Any]:
    """The ``paper`` line moved to pass the wrist singularity at a small miss (reconstructed).

    Same positions (hence the boundary touch at 3.3 s), tf, ts, dt and Euler direction as the stored
    ``paper`` entry; only the orientation at s2 = s(15.4 s) is tilted off the wrist-singular pose R*
    by δ about the axis of :func:`~singav.experiments.scenarios.wrist_miss_axis`, so that z6 passes
    z4 at right angles to their relative motion. δ is found by bisection so that the smallest |k3| =
    |z4 × z6| = |sin th5| over the 1 ms samples within ``window_s`` of 15.4 s equals ``k3_min``. Of
    the two sides (±δ) the first whose tracked path stays within the joint limits without a jump is
    kept (θ4 swings by about +π; the other side would run θ4 into its limit). k3 keeps its sign: th5
    stays on one continuous branch.
    """
    if not (math.isfinite(k3_min) and 0.0 < k3_min < 0.05):
        raise ValueError(f"k3_min must be in (0, 0.05), got {k3_min!r}")
    base = get("paper")
    arm = base.arm()
    line = base.line()
    t2 = 15.4
    s2 = s_at(t2, base.tf, base.ts)
    q123 = np.array(base.construction["wrist_singular_arm_q123"])
    axis = wrist_miss_axis(arm, line, s2, q123)
    t = t2 + np.arange(-round(window_s / base.dt), round(window_s / base.dt) + 1) * base.dt
    win = line.at(t)
    Q3 = arm_q123(arm, win.position, q123)
    Z4 = np.array([arm.jacobian(np.r_[q, 0.0, 0.0, 0.0])[3:, 3] for q in Q3])  # axis 4

    def k3_of(delta: float) -> Array:
        R = tilted_line(line, s2, axis, delta).at(t).rotation
        return np.linalg.norm(np.cross(Z4, R[:, :, 2]), axis=1)

    for side in (1.0, -1.0):
        lo, hi = 0.0, 10.0 * k3_min
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if k3_of(side * mid).min() < k3_min:
                lo = mid
            else:
                hi = mid
        delta = side * hi
        nl = tilted_line(line, s2, axis, delta)
        traj = nl.sample(base.dt)
        q0 = arm.nearest_solution(arm.ik(traj.pose(0)), base.q0)
        try:
            Q = track_ik(arm, traj, q0)
        except UnreachablePose:
            continue
        if np.abs(np.diff(Q, axis=0)).max() < 0.1:  # continuous: no 2π shift at a limit
            break
    else:
        raise RuntimeError("paper-nearmiss: neither side stays within the joint limits")
    k = k3_of(delta)
    return {
        "robot": "paper6r",
        "description": ("The paper line of section 4.1 with a near miss at the wrist: touches "
                        "the boundary singularity (k2 = 0) at t = 3.3 s and passes the wrist "
                        f"singularity at t = 15.4 s with min |k3| = {k3_min:g} (th5 keeps its "
                        "sign; th4 and th6 swing by about pi); tf = 20 s, ts = 2 s, 1 kHz."),
        "provenance": ("reconstructed: not the paper's poses (lost); the stored 'paper' line "
                       "with its orientation tilted off the wrist-singular pose by "
                       "singav.experiments.reconstruct.reconstruct_paper_nearmiss() "
                       "(docs/scenarios.md)"),
        "tf": base.tf, "ts": base.ts, "dt": base.dt,
        "x0": [float(v) for v in nl.x0], "xe": [float(v) for v in nl.xe],
        "q0": [float(v) for v in q0],
        "expected": {"boundary_touch_t": 3.3, "boundary_k2_max": 1e-5,
                     "wrist_min_t": float(t[int(np.argmin(k))]), "k3_min": k3_min,
                     "wrist_crossings_t": [], "k1_min_gt": 0.015},
        "construction": {
            "method": "reconstruct_paper_nearmiss", "base": "paper", "s_wrist": s2,
            "tilt_axis": [float(v) for v in axis], "tilt_rad": float(delta),
            "k3_min": k3_min, "window_s": window_s,
            "why_k3_min": ("1e-3 reads as 0 on the paper's Fig. 3 scale (|k3| up to about 0.5) "
                           "and lies 50 times inside eps3 = 0.05, yet the miss is resolved at "
                           "1 kHz: th4 swings by about pi, half of it within +-31 ms (miss / "
                           "relative turn rate 0.033 rad/s), peak exact rate 33 rad/s, at most "
                           "0.033 rad per sample; a smaller miss shortens the swing in "
                           "proportion"),
        },
    }


def _wrist_factor(arm: Arm, q: Array) -> float:
    """k3' = z4 · (z5 × z6) from the Pinocchio joint placements (docs/derivations.md, section 7)."""
    pin.forwardKinematics(arm.model, arm.data, arm.to_pinocchio(q))
    z = [arm.data.oMi[j].rotation[:, 2] for j in arm.joint_ids[3:]]
    return float(z[0] @ np.cross(z[1], z[2]))


def reconstruct_jaco2(k3_star: float = 0.06) -> dict[str, Any]:
    """A Jaco2 line through the wrist singular region (min |k3| ≈ 0.035 < ε3 = 0.05).

    From q_a (start) and q* (the pose at s = 1/2, th5 moved towards the wrist singularity until
    |k3| = |z4 · (z5 × z6)| = ``k3_star``); xe = 2 x* - x0 in pose coordinates (tool frame
    j2s6s200_end_effector in the URDF's base frame). Along the line |k3| dips below k3_star
    shortly after t = 5 s.
    """
    arm = load("jaco2")
    tf, ts, dt = 10.0, 1.0, 1e-3
    q_a = np.array([0.3, 2.9, 1.3, -1.8, 2.2, 0.4])
    q_s = np.array([0.8, 3.3, 1.6, -2.2, 2.8, 0.9])
    # move th5 to |k3'| = 0.02 (bisection on th5 towards the singular value)
    lo, hi = q_s[4], math.pi
    k_lo = _wrist_factor(arm, q_s)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        qm = q_s.copy()
        qm[4] = mid
        if abs(_wrist_factor(arm, qm)) > k3_star:
            lo = mid
        else:
            hi = mid
    q_s[4] = 0.5 * (lo + hi)
    x0 = pose_coordinates(arm.fk(q_a))
    xs = pose_coordinates(arm.fk(q_s))
    xs[:3] = x0[:3] + spatial.wrap(xs[:3] - x0[:3])
    xe = 2.0 * xs - x0
    return {
        "robot": "jaco2",
        "description": ("Kinova Jaco2 (example-robot-data j2s6s200): passes through the wrist "
                        "singular region |k3| <= eps3 = 0.05 around t = 5.3 s (min |k3| = "
                        "0.035, |k3| = 0.06 at t = 5 s); tool frame j2s6s200_end_effector in "
                        "the URDF base frame."),
        "provenance": "reconstructed: not in the paper; built by "
                      "singav.experiments.reconstruct.reconstruct_jaco2()",
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q_a],
        "expected": {"k3_at_5s": k3_star, "k3_min_lt": 0.05, "k3_min_gt": 0.02},
        "construction": {"method": "reconstruct_jaco2", "q_a": [float(v) for v in q_a],
                         "q_star": [float(v) for v in q_s], "k3_start": abs(k_lo),
                         "tool_frame": "j2s6s200_end_effector"},
    }


#: The PUMA-family scenarios: name → construction.
SCENARIOS = {
    "paper": reconstruct_paper_poses,
    "shoulder": reconstruct_shoulder,
    "puma-wrist-elbow": reconstruct_puma,
    "jaco2": reconstruct_jaco2,
    "paper-nearmiss": reconstruct_paper_nearmiss,
}
