"""Named test paths: the paper's section 4.1 line (reconstructed) and scenarios it lacks.

Each scenario is a straight line in the eq. (4) pose coordinates x = (alpha, beta, gamma, Px,
Py, Pz) (rad, m) from ``x0`` to ``xe`` with the trapezoidal time scaling (tf, ts), sampled at
``dt``, and the initial joint configuration ``q0`` of the IK branch it is tracked on. The poses
are data (``singav/data/scenarios.json``), each with its provenance: the paper's x0, xe are
lost, so every pose here is *reconstructed* by the construction described in the entry's
``construction`` field (``docs/scenarios.md``) and reproduced by :func:`reconstruct`.

Reproduce the stored poses (prints JSON; ``--write`` updates the data file)::

    python -m singav.scenarios --reconstruct [NAME ...] [--write]
"""

from __future__ import annotations

import argparse
import json
import math
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from . import kinematics
from .arm import Arm
from .exceptions import UnreachablePose
from .kinematics import rot_x, rot_z
from .loading import load, robots
from .trajectory import (
    DT,
    StraightLine,
    Trajectory,
    events,
    pose_coordinates,
    track_ik,
    trapezoid,
)

Array = NDArray[np.float64]

_DATA = "scenarios.json"


class Scenario(NamedTuple):
    """A straight-line test path (see the module docstring). Units: rad, m, s.

    name, robot (a :func:`singav.load` name), x0, xe (6,), tf, ts, dt (s), q0 (6,) the start of
    the tracked IK branch, description, provenance ("reconstructed: ..." or "generated: ..."),
    expected (the properties the path was built to have), construction (how it was built).
    """

    name: str
    robot: str
    x0: Array
    xe: Array
    tf: float
    ts: float
    dt: float
    q0: Array
    description: str
    provenance: str
    expected: dict[str, Any]
    construction: dict[str, Any]

    def line(self) -> StraightLine:
        """The pose line (evaluate it at any time with ``.at(t)``)."""
        return StraightLine(self.x0, self.xe, self.tf, self.ts)

    def trajectory(self, dt: float | None = None) -> Trajectory:
        """The path sampled every ``dt`` (default: the scenario's own dt)."""
        return self.line().sample(self.dt if dt is None else dt)

    def available(self) -> bool:
        """Whether singav can load the scenario's robot."""
        return self.robot in robots()

    def arm(self) -> Arm:
        """The scenario's robot (:func:`singav.load`)."""
        return load(self.robot)

    def track(self, arm: Arm | None = None, dt: float | None = None) -> tuple[Trajectory, Array]:
        """(trajectory, joint path) on the scenario's IK branch (:func:`track_ik` from q0)."""
        arm = self.arm() if arm is None else arm
        traj = self.trajectory(dt)
        return traj, track_ik(arm, traj, self.q0)


@cache
def _table() -> dict[str, Any]:
    return json.loads(resources.files("singav.data").joinpath(_DATA).read_text())


def _from_entry(name: str, e: dict[str, Any]) -> Scenario:
    return Scenario(name, e["robot"], np.array(e["x0"], float), np.array(e["xe"], float),
                    float(e["tf"]), float(e["ts"]), float(e["dt"]), np.array(e["q0"], float),
                    e["description"], e["provenance"], dict(e.get("expected", {})),
                    dict(e.get("construction", {})))


def names() -> list[str]:
    """Names of the stored scenarios."""
    return [k for k in _table() if not k.startswith("_")]


def get(name: str) -> Scenario:
    """The stored scenario ``name``.

    Raises:
        ValueError: for an unknown name, listing the known ones.
    """
    tab = _table()
    if name.startswith("_") or name not in tab:
        raise ValueError(f"unknown scenario {name!r}; known scenarios: {', '.join(names())}")
    return _from_entry(name, tab[name])


# --------------------------------------------------------------------------- construction
def _r36(q4: float, q5: float, q6: float) -> Array:
    """3R6 of the spherical wrist (modified DH, docs/conventions.md)."""
    return (rot_x(-math.pi / 2) @ rot_z(q4) @ rot_x(math.pi / 2) @ rot_z(q5)
            @ rot_x(-math.pi / 2) @ rot_z(q6))


def _r03(q: ArrayLike) -> Array:
    return rot_z(q[0]) @ rot_x(-math.pi / 2) @ rot_z(q[1] + q[2])


def _s_at(t: float, tf: float, ts: float) -> float:
    return float(trapezoid(np.array([t]), tf, ts).s[0])


def _q0_through(arm: Arm, line: StraightLine, dt: float, t_star: float,
                q_star: ArrayLike) -> Array | None:
    """The IK solution at x0 whose tracked branch passes through ``q_star`` (joints 2, 3 and
    th1 mod π) at ``t_star``; ``None`` if none does. Prefers th5 > 0 at the start."""
    traj = line.sample(dt)
    i = int(np.argmin(np.abs(traj.t - t_star)))
    cands = arm.ik(traj.pose(0))
    cands = sorted(cands, key=lambda c: -c[4])
    for c in cands:
        try:
            c = arm.nearest_solution(c[None, :], np.zeros(6))
            Q = track_ik(arm, traj, c)
        except UnreachablePose:
            continue
        dq = kinematics.wrap(Q[i, :3] - np.asarray(q_star)[:3])
        dq[0] = min(abs(dq[0]), abs(kinematics.wrap(dq[0] + math.pi)))
        if np.max(np.abs(dq)) < 0.05:
            return c
    return None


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
    d = arm.dh
    tf, ts, dt = 20.0, 2.0, 1e-3
    t1, t2 = 3.3, 15.4
    s1, s2 = _s_at(t1, tf, ts), _s_at(t2, tf, ts)
    R = d.a2 + math.hypot(d.a3, d.d4)
    r0, length = 0.02, 0.085
    z0 = math.sqrt(R * R - (d.a1 - r0) ** 2)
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
        es = kinematics.euler_zyx(_r03(qa) @ _r36(0.0, 0.0, psi))
        x0 = np.r_[es - s2 * dirn, p0]
        xe = np.r_[es + (1.0 - s2) * dirn, pe]
        if max(abs(x0[1]), abs(xe[1])) > 1.2:  # keep beta away from gimbal lock
            continue
        line = StraightLine(x0, xe, tf, ts)
        q0 = _q0_through(arm, line, dt_search, t2, np.r_[qa, 0, 0, 0])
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
                       "singav.scenarios.reconstruct_paper_poses() so that the path has the "
                       "paper's event times (docs/scenarios.md)"),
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
    e0 = kinematics.euler_zyx(arm.fk(q0).rotation)
    x0 = np.r_[e0, p0]
    xe = np.r_[e0 + np.array([0.4, -0.3, 0.5]), pe]
    return {
        "robot": "paper6r",
        "description": ("Internal (shoulder) singularity: the wrist centre passes through "
                        "axis 1 at t = 5 s, so k1 changes sign; no boundary or wrist event."),
        "provenance": "reconstructed: not in the paper; built by "
                      "singav.scenarios.reconstruct_shoulder()",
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
    th5 = 0 and th4 + th6 = psi."""
    ps = p0 + s_star * (pe - p0)
    sols = arm.ik(pin.SE3(np.eye(3), ps))
    qa = min(sols, key=lambda s: float(np.linalg.norm(kinematics.wrap(s[:3] - q_branch[:3]))))
    es = kinematics.euler_zyx(_r03(qa) @ _r36(0.0, 0.0, psi))
    e_end = es + kinematics.wrap(e_end - es)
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
    d = arm.dh
    tf, ts, dt = 10.0, 1.0, 1e-3
    q3s = math.atan2(-d.d4, d.a3)
    q_start = np.array([1.1, -0.35, q3s + 1.4, 0.0, 0.0, 0.0])
    q_end = np.array([0.35, -0.45, q3s + 1e-4 / math.hypot(d.a3, d.d4), 0.5, 0.7, -0.3])
    p0 = arm.fk(q_start).translation
    pend = arm.fk(q_end)
    best = None
    for psi in np.linspace(-math.pi, math.pi, n_psi, endpoint=False):
        x0, xe, qa = _wrist_crossing_line(arm, p0, pend.translation,
                                          kinematics.euler_zyx(pend.rotation), 0.5, q_end, psi)
        line = StraightLine(x0, xe, tf, ts)
        q0 = _q0_through(arm, line, 0.02, 5.0, np.r_[qa, 0, 0, 0])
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
                      "singav.scenarios.reconstruct_puma()",
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q0],
        "expected": {"wrist_crossings_t": [5.0], "k2_end": 1e-4, "k2_end_tol": 2e-5},
        "construction": {"method": "reconstruct_puma", "q_start": q_start.tolist(),
                         "q_end": q_end.tolist(), "psi_rad": psi,
                         "wrist_singular_arm_q123": [float(v) for v in qa]},
    }


def _arm_q123(arm: Arm, positions: Array, q_ref: Array) -> Array:
    """Joints 1-3 (rad) reaching the wrist-centre ``positions`` (N, 3) (m) on the arm branch
    continuing ``q_ref`` (d6 = 0: the orientation does not move the wrist centre)."""
    out = np.empty((len(positions), 3))
    prev = np.asarray(q_ref, float)[:3]
    for i, p in enumerate(positions):
        sols = arm.ik(pin.SE3(np.eye(3), p))
        if len(sols) == 0:
            raise UnreachablePose(f"{arm.name}: wrist centre {p} out of reach")
        prev = min(sols, key=lambda s: float(np.linalg.norm(kinematics.wrap(s[:3] - prev))))[:3]
        out[i] = prev
    return out


def _wrist_miss_axis(arm: Arm, line: StraightLine, s_star: float, q123: Array,
                     h: float = 1e-4) -> Array:
    """Unit axis (base frame) about which tilting the pose at s* moves z6 off z4 at right
    angles to their relative motion (singav's construction of a near miss, not the paper's).

    At a wrist-singular pose z6 = ±z4; along the line z6 turns with the path's angular velocity
    w_l = E(e) de/ds and z4 with the arm's w_3 = dq1/ds z1 + (dq2 + dq3)/ds z2 (per unit s).
    Their relative motion at s* is m = (w_l - w_3) × z4 (⊥ z4); a rotation of δ about m/|m|
    moves z6 by δ along ±z4 × m, perpendicular to both, so |z4 × z6| ≈ δ at its minimum s*.
    """
    x = line.x_at_s(np.array([s_star - h, s_star + h]))
    qm, qp = _arm_q123(arm, x[:, 3:], q123)
    dq = (qp - qm) / (2.0 * h)
    Z = kinematics.joint_axes(np.r_[q123, 0.0, 0.0, 0.0])
    w3 = dq[0] * Z[:, 0] + (dq[1] + dq[2]) * Z[:, 1]
    e = line.x_at_s(s_star)[:3]
    wl = kinematics.euler_rate_matrix(e) @ (line.xe[:3] - line.x0[:3])
    m = np.cross(wl - w3, Z[:, 3])
    n = float(np.linalg.norm(m))
    if n == 0.0:
        raise ValueError("the line does not move z6 relative to z4 at s*: no miss direction")
    return m / n


def _tilted_line(line: StraightLine, s_star: float, axis: Array, delta: float) -> StraightLine:
    """``line`` with its Euler-angle part moved so that at s* it passes exp(δ axis) R(e(s*))
    (same Euler direction, same positions)."""
    d = line.xe[:3] - line.x0[:3]
    R = kinematics.rotation_zyx(line.x_at_s(s_star)[:3])
    e = kinematics.euler_zyx(pin.exp3(delta * np.asarray(axis, float)) @ R)
    e = line.x_at_s(s_star)[:3] + kinematics.wrap(e - line.x_at_s(s_star)[:3])
    return StraightLine(np.r_[e - s_star * d, line.x0[3:]],
                        np.r_[e + (1.0 - s_star) * d, line.xe[3:]], line.tf, line.ts)


def reconstruct_paper_nearmiss(k3_min: float = 1e-3, window_s: float = 0.5) -> dict[str, Any]:
    """The ``paper`` line moved to pass the wrist singularity at a small miss (reconstructed).

    Same positions (hence the boundary touch at 3.3 s), tf, ts, dt and Euler direction as the
    stored ``paper`` entry; only the orientation at s2 = s(15.4 s) is tilted off the
    wrist-singular pose R* by δ about the axis of :func:`_wrist_miss_axis`, so that z6 passes
    z4 at right angles to their relative motion. δ is found by bisection so that the smallest
    |k3| = |z4 × z6| = |sin th5| over the 1 ms samples within ``window_s`` of 15.4 s equals
    ``k3_min``. Of the two sides (±δ) the first whose tracked path stays within the joint limits
    without a jump is kept (θ4 swings by about +π; the other side would run θ4 into its limit).
    k3 keeps its sign: th5 stays on one continuous branch.
    """
    if not (math.isfinite(k3_min) and 0.0 < k3_min < 0.05):
        raise ValueError(f"k3_min must be in (0, 0.05), got {k3_min!r}")
    base = get("paper")
    arm = base.arm()
    line = base.line()
    t2 = 15.4
    s2 = _s_at(t2, base.tf, base.ts)
    q123 = np.array(base.construction["wrist_singular_arm_q123"])
    axis = _wrist_miss_axis(arm, line, s2, q123)
    t = t2 + np.arange(-round(window_s / base.dt), round(window_s / base.dt) + 1) * base.dt
    win = line.at(t)
    Q3 = _arm_q123(arm, win.position, q123)
    Z4 = np.array([kinematics.joint_axes(np.r_[q, 0.0, 0.0, 0.0])[:, 3] for q in Q3])

    def k3_of(delta: float) -> Array:
        R = _tilted_line(line, s2, axis, delta).at(t).rotation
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
        nl = _tilted_line(line, s2, axis, delta)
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
                       "singav.scenarios.reconstruct_paper_nearmiss() (docs/scenarios.md)"),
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


def _jaco2_arm() -> Arm:
    """The Jaco2 arm: ``singav.load("jaco2")`` when available, else built here from
    example-robot-data's URDF (same file and tool frame) for the reconstruction only."""
    if "jaco2" in robots():
        return load("jaco2")
    from example_robot_data.robots_loader import getModelPath

    rel = "kinova_description/robots/kinova.urdf"
    path = Path(getModelPath(rel)) / rel
    model = pin.buildModelFromUrdf(str(path))
    ids = tuple(j for j in range(1, model.njoints) if model.joints[j].nv == 1)
    return Arm("jaco2", model, "j2s6s200_end_effector", path, joint_ids=ids)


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
    arm = _jaco2_arm()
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
    xs[:3] = x0[:3] + kinematics.wrap(xs[:3] - x0[:3])
    xe = 2.0 * xs - x0
    return {
        "robot": "jaco2",
        "description": ("Kinova Jaco2 (example-robot-data j2s6s200): passes through the wrist "
                        "singular region |k3| <= eps3 = 0.05 around t = 5.3 s (min |k3| = "
                        "0.035, |k3| = 0.06 at t = 5 s); tool frame j2s6s200_end_effector in "
                        "the URDF base frame."),
        "provenance": "reconstructed: not in the paper; built by "
                      "singav.scenarios.reconstruct_jaco2()",
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q_a],
        "expected": {"k3_at_5s": k3_star, "k3_min_lt": 0.05, "k3_min_gt": 0.02},
        "construction": {"method": "reconstruct_jaco2", "q_a": [float(v) for v in q_a],
                         "q_star": [float(v) for v in q_s], "k3_start": abs(k_lo),
                         "tool_frame": "j2s6s200_end_effector"},
    }


RECONSTRUCT = {
    "paper": reconstruct_paper_poses,
    "shoulder": reconstruct_shoulder,
    "puma-wrist-elbow": reconstruct_puma,
    "jaco2": reconstruct_jaco2,
    "paper-nearmiss": reconstruct_paper_nearmiss,
}


def reconstruct(name: str) -> dict[str, Any]:
    """Rebuild the data entry of a stored scenario from its construction."""
    if name not in RECONSTRUCT:
        raise ValueError(f"no construction for {name!r}; known: {', '.join(RECONSTRUCT)}")
    return RECONSTRUCT[name]()


# --------------------------------------------------------------------------- random lines
def _singular_q(arm: Arm, kind: str, rng: np.random.Generator, k2: float = 0.0) -> Array:
    """A random configuration within the limits, exactly singular in k3, k1 or k2 (for
    "elbow": at k2 = ``k2`` (m) instead, th3 = atan2(-d4, a3) + asin(k2 / hypot(a3, d4)))."""
    d = arm.dh
    for _ in range(1000):
        q = arm.random_configurations(1, rng)[0]
        if kind == "wrist":
            q[4] = 0.0
        elif kind == "elbow":
            q[2] = math.atan2(-d.d4, d.a3) + math.asin(k2 / math.hypot(d.a3, d.d4))
        elif kind == "shoulder":
            P = d.a2 + d.a3 * math.cos(q[2]) - d.d4 * math.sin(q[2])
            Qv = d.a3 * math.sin(q[2]) + d.d4 * math.cos(q[2])
            if math.hypot(P, Qv) <= abs(d.a1):
                continue
            q[1] = math.acos(-d.a1 / math.hypot(P, Qv)) - math.atan2(Qv, P)
            q[1] = float(kinematics.wrap(q[1]))
        else:
            raise ValueError(f"unknown singularity kind {kind!r}")
        if arm.within_limits(q) and (kind == "wrist" or abs(math.sin(q[4])) > 0.2):
            return q
    raise RuntimeError(f"{arm.name}: no {kind} singular configuration within the limits")


def _check_miss(miss: ArrayLike | None) -> tuple[float, float, float] | None:
    if miss is None:
        return None
    m = np.asarray(miss, dtype=float)
    if m.shape != (3,) or not np.all(np.isfinite(m)) or np.any(m < 0.0):
        raise ValueError(f"miss must be three finite values >= 0 (k1 m, k2 m, k3), got {miss!r}")
    if m[2] >= 1.0:
        raise ValueError(f"miss[2] (k3 = sin th5) must be < 1, got {m[2]!r}")
    return float(m[0]), float(m[1]), float(m[2])


def _continuous(arm: Arm, line: StraightLine, q0: Array, dt: float, max_step: float) -> bool:
    """Whether the line tracks from ``q0`` at ``dt`` with no joint step above ``max_step``."""
    try:
        Q = track_ik(arm, line.sample(dt), q0)
    except UnreachablePose:
        return False
    return bool(np.abs(np.diff(Q, axis=0)).max() < max_step)


def random_lines(arm: Arm, n: int, seed: int = 0, *, tf: float = 10.0, ts: float = 1.0,
                 dt: float = DT, kinds: tuple[str, ...] = ("wrist", "shoulder", "elbow"),
                 max_tries: int = 200, check_dt: float = 0.05,
                 miss: ArrayLike | None = None) -> list[Scenario]:
    """``n`` seeded random straight lines through singular configurations of ``arm``.

    Line i meets the singularity ``kinds[i % len(kinds)]`` exactly: "wrist" and "shoulder"
    lines pass a random configuration with th5 = 0 (k3 changes sign) or with the wrist centre on
    axis 1 (k1 changes sign; with d3 ≠ 0 the line is tangent to the cylinder r = |d3| and k1
    touches 0) at a random s* ∈ [0.3, 0.7]; "elbow" lines end at a stretched configuration
    (k2 = 0 at tf). Directions are random (position 5-25 cm, Euler angles 0.3-1.2 rad); a line
    is kept if it is reachable within the limits on one continuous branch through the singular
    configuration (checked every ``check_dt`` s). Deterministic for a given seed.

    ``miss`` (singav's own extension; default ``None``: the exact lines above): three miss
    distances (k1 in m, k2 in m, k3 = sin th5) > 0 turn the lines into near misses. A
    "shoulder" line is moved off axis 1 so that min |k1| = miss[0] at s* (d3 = 0: shifted by
    miss[0] in the arm's plane and crossing it at right angles; d3 ≠ 0: tangent to the cylinder
    r = hypot(d3, miss[0]) instead of r = |d3|); an "elbow" line ends at k2 = miss[1]; a
    "wrist" line has its orientation tilted at s* by asin(miss[2]) off the wrist-singular pose
    (:func:`_wrist_miss_axis`), so |k3| ≈ miss[2] at its minimum and th5 keeps its sign. Near
    misses are also checked for continuity at ``dt`` (no joint step above 0.2 rad), since the
    wrist and shoulder swings are faster than ``check_dt`` resolves. A zero entry keeps that
    kind exact. The random draws are the same with and without ``miss``, until a line is
    rejected that the other would keep.
    """
    if arm.dh is None:
        raise ValueError(f"{arm.name}: random_lines needs a DH arm (closed-form IK)")
    m = _check_miss(miss)
    rng = np.random.default_rng(seed)
    out: list[Scenario] = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        mk = 0.0 if m is None else m[{"shoulder": 0, "elbow": 1, "wrist": 2}.get(kind, 0)]
        for _ in range(max_tries):
            qs = _singular_q(arm, kind, rng, k2=mk if kind == "elbow" else 0.0)
            xs = pose_coordinates(arm.fk(qs))
            dp = rng.normal(size=3)
            if kind == "shoulder" and arm.dh.d3 != 0.0:
                # k1 = 0 bounds the cylinder r = |d3| around axis 1: only a tangent line stays
                # outside it (k1 touches 0 instead of changing sign)
                rh = np.r_[xs[3:5], 0.0] / np.hypot(xs[3], xs[4])
                dp -= (dp @ rh) * rh
                if mk > 0.0:  # tangent to r = hypot(d3, miss) instead: min |k1| = miss
                    xs[3:5] += (math.hypot(arm.dh.d3, mk) - abs(arm.dh.d3)) * rh[:2]
            elif kind == "shoulder" and mk > 0.0:  # off axis 1 by mk in the arm's plane
                nh = np.array([math.cos(qs[0]), math.sin(qs[0]), 0.0])
                dp -= (dp @ nh) * nh
                xs[3:5] += mk * nh[:2]
            dp *= rng.uniform(0.05, 0.25) / np.linalg.norm(dp)
            de = rng.normal(size=3)
            de *= rng.uniform(0.3, 1.2) / np.linalg.norm(de)
            D = np.r_[de, dp]
            s_star = 1.0 if kind == "elbow" else float(rng.uniform(0.3, 0.7))
            x0, xe = xs - s_star * D, xs + (1.0 - s_star) * D
            line = StraightLine(x0, xe, tf, ts)
            t_star = tf if kind == "elbow" else _t_of_s(s_star, tf, ts)
            if kind == "wrist" and mk > 0.0:
                found = None
                try:
                    axis = _wrist_miss_axis(arm, line, s_star, qs[:3])
                except (ValueError, UnreachablePose):
                    continue
                for side in (1.0, -1.0):
                    cand = _tilted_line(line, s_star, axis, side * math.asin(mk))
                    q0 = _q0_through(arm, cand, check_dt, t_star, qs)
                    if q0 is not None and _continuous(arm, cand, q0, dt, 0.2):
                        found = cand, q0
                        break
                if found is None:
                    continue
                line, q0 = found
                x0, xe = line.x0, line.xe
            else:
                q0 = _q0_through(arm, line, check_dt, t_star, qs)
                if q0 is None or (mk > 0.0 and not _continuous(arm, line, q0, dt, 0.2)):
                    continue
            name = f"random-{arm.name}-{seed}-{i}"
            what = f"a {kind} singularity" if mk == 0.0 else f"near a {kind} singularity " \
                f"(miss {mk:g})"
            out.append(Scenario(
                name, arm.name, x0, xe, float(tf), float(ts), float(dt), q0,
                f"random line through {what} at t = {t_star:.6g} s",
                f"generated: singav.scenarios.random_lines(seed={seed}"
                + ("" if m is None else f", miss={list(m)}") + f"), line {i}",
                {"kind": kind, "t_singular": t_star, "miss": mk}, {"q_singular": qs.tolist()}))
            break
        else:
            raise RuntimeError(f"{arm.name}: no valid {kind} line in {max_tries} tries")
    return out


def _t_of_s(s: float, tf: float, ts: float) -> float:
    """Inverse of the trapezoid s(t)."""
    v = 1.0 / (tf - ts)
    a = v / ts
    if s < 0.5 * a * ts * ts:
        return math.sqrt(2.0 * s / a)
    if s > 1.0 - 0.5 * a * ts * ts:
        return tf - math.sqrt(2.0 * (1.0 - s) / a)
    return s / v + 0.5 * ts


# --------------------------------------------------------------------------- command line
def _data_path() -> Path:
    return Path(__file__).resolve().parent / "data" / _DATA


def main(argv: list[str] | None = None) -> int:
    """``python -m singav.scenarios --reconstruct [NAME ...] [--write]``."""
    ap = argparse.ArgumentParser(prog="python -m singav.scenarios", description=__doc__)
    ap.add_argument("--reconstruct", nargs="*", metavar="NAME",
                    help="rebuild the named scenarios (all when none named)")
    ap.add_argument("--write", action="store_true", help="update singav/data/scenarios.json")
    args = ap.parse_args(argv)
    if args.reconstruct is None:
        for n in names():
            s = get(n)
            print(f"{n:18s} {s.robot:8s} {s.description}")
        return 0
    todo = args.reconstruct or list(RECONSTRUCT)
    path = _data_path()
    tab = json.loads(path.read_text()) if path.exists() else {}
    for n in todo:
        tab[n] = reconstruct(n)
        print(json.dumps({n: tab[n]}, indent=1))
    if args.write:
        tab.setdefault("_doc", _DOC)
        ordered = {"_doc": tab.pop("_doc"), **tab}
        path.write_text(json.dumps(ordered, indent=1) + "\n")
        _table.cache_clear()
    return 0


_DOC = ("Straight-line test paths in eq. (4) pose coordinates x = (alpha, beta, gamma, Px, Py, "
        "Pz) (Z-Y-X Euler angles in rad, position in m, base frame), trapezoidal time scaling "
        "(tf, ts in s), sampling dt (s), q0 (rad) the start of the tracked IK branch. All poses "
        "are reconstructed (the paper's x0, xe are lost): 'construction' says how each was "
        "found; python -m singav.scenarios --reconstruct NAME rebuilds it. docs/scenarios.md.")


if __name__ == "__main__":
    raise SystemExit(main())
