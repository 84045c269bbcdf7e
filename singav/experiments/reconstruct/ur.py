"""Reconstruction of the stored UR-family scenarios (ur5; singav's own, not the paper's).

:data:`SCENARIOS` maps each scenario name to its construction (docs/scenarios.md);
:mod:`singav.experiments.reconstruct` rebuilds the data file from them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from singav import spatial
from singav.arms.arm import Arm
from singav.arms.catalogue import load
from singav.experiments.trajectory import StraightLine, pose_coordinates, track_ik

Array = NDArray[np.float64]

#: Provenance shared by the UR5 scenarios: not the paper's (it has no UR arm).
_UR_PROVENANCE = ("reconstructed: not in the paper (it has no UR arm); singav's own scenario "
                  "for its UR-pattern extension of the paper's method, built by "
                  "singav.experiments.reconstruct.{}()")


def _ur_factor_root(arm: Arm, q: Array, joint: int, factor: int, target: float,
                    lo: float, hi: float) -> Array:
    """Q with joint ``joint`` moved within [lo, hi] (rad) by bisection until factor ``factor``
    of :meth:`Arm.factors` equals ``target`` (the bracket must change the sign of k - target).
    """
    def f(x: float) -> float:
        qq = q.copy()
        qq[joint] = x
        return float(arm.factors(qq)[factor]) - target

    flo = f(lo)
    if flo * f(hi) > 0.0:
        raise ValueError(f"joint {joint + 1} in [{lo}, {hi}] does not bracket k{factor + 1} = "
                         f"{target}")
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0.0) == (flo > 0.0):
            lo = mid
        else:
            hi = mid
    out = q.copy()
    out[joint] = 0.5 * (lo + hi)
    return out


def _line_through(arm: Arm, q_star: Array, qd_star: Array, s_star: float,
                  scale: float) -> tuple[Array, Array]:
    """(x0, xe): the pose line through pose(q*) at s* whose direction is the pose rate of the
    joint rate ``qd_star`` at q* (times ``scale``, per unit s): x' = (E⁻¹ w, v), [v; w] =
    J(q*) q̇*.
    """
    xs = pose_coordinates(arm.fk(q_star))
    tw = arm.jacobian(q_star) @ qd_star
    d = np.r_[np.linalg.solve(spatial.euler_rate_matrix(xs[:3]), tw[3:]), tw[:3]] * scale
    return xs - s_star * d, xs + (1.0 - s_star) * d


def reconstruct_ur5_shoulder() -> dict[str, Any]:
    """A UR5 line through the shoulder singularity k1 = 0 at t = 5 s, driven by wrist 1.

    k1 = a2 c2 + a3 c23 + d5 s234 depends on joint 4 (wrist 1): at q* the arm has k1 = 0 by
    moving q4 alone (bisection) from q_a; the pose line passes pose(q*) at s = 1/2 with the
    direction of a pure wrist-1 motion there (0.8 rad of q4 over the line,
    :func:`_line_through`). Tangent to the singular image, the tracked path crosses k1 = 0
    smoothly (k1 changes sign, joint rates finite) and enters |k1| <= eps1 = 1.5 mm around
    t = 5 s. singav's own scenario, not the paper's.
    """
    arm = load("ur5")
    tf, ts, dt = 10.0, 1.0, 1e-3
    q_a = np.array([0.4, -2.0, 0.9, 0.8, 1.1, 0.3])
    q_s = _ur_factor_root(arm, q_a, 3, 0, 0.0, 0.6, 1.6)
    x0, xe = _line_through(arm, q_s, np.eye(6)[3], 0.5, 0.8)
    q0 = _track_from(arm, StraightLine(x0, xe, tf, ts), q_s, 0.5)
    return {
        "robot": "ur5",
        "description": ("UR5 (singav's own, UR extension): a wrist-1 (joint 4) dominated "
                        "motion through the shoulder singularity k1 = 0 at t = 5 s (k1 = a2 c2 "
                        "+ a3 c23 + d5 s234 changes sign; shoulder region |k1| <= 1.5 mm "
                        "entered); tool frame tool0."),
        "provenance": _UR_PROVENANCE.format("reconstruct_ur5_shoulder"),
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q0],
        "expected": {"shoulder_crossings_t": [5.0], "wrist_crossings_t": [],
                     "k1_min_lt": 1e-4},
        "construction": {"method": "reconstruct_ur5_shoulder", "q_a": q_a.tolist(),
                         "q_star": [float(v) for v in q_s], "s_star": 0.5,
                         "qd_star": [0, 0, 0, 1, 0, 0], "q4_span_rad": 0.8},
    }


def _track_from(arm: Arm, line: StraightLine, q_star: Array, s_star: float,
                n: int = 1000) -> Array:
    """The configuration at s = 0 of the branch that passes q* at s*: the line from pose(s*)
    back to x0 tracked in ``n`` steps by :func:`track_ik` (Newton IK from q*).
    """
    back = StraightLine(line.x_at_s(s_star), line.x0, 1.0, 0.1)
    return track_ik(arm, back.sample(1.0 / n), q_star)[-1]


def reconstruct_ur5_elbow(k2_end: float = 1e-4) -> dict[str, Any]:
    """A UR5 line that ends with the elbow almost stretched, |k2| = |a3 s3| = ``k2_end`` (m).

    From q_start (elbow bent, q3 = 1.3 rad) to q_end, q3 moved by bisection until k2 = ±k2_end
    (same elbow branch), inside the elbow region |k2| <= eps2 = 1.5 mm during the deceleration;
    x0, xe are the tool poses of the two. singav's own scenario, not the paper's.
    """
    arm = load("ur5")
    tf, ts, dt = 10.0, 1.0, 1e-3
    q_start = np.array([0.2, -1.9, 1.3, -1.0, 1.2, 0.4])
    q_end = np.array([-0.3, -1.2, 0.05, -1.5, 0.9, -0.2])
    target = math.copysign(k2_end, float(arm.factors(q_end)[1]))
    q_end = _ur_factor_root(arm, q_end, 2, 1, target, 1e-9, 0.05)
    x0 = pose_coordinates(arm.fk(q_start))
    xe = pose_coordinates(arm.fk(q_end))
    xe[:3] = x0[:3] + spatial.wrap(xe[:3] - x0[:3])
    return {
        "robot": "ur5",
        "description": ("UR5 (singav's own, UR extension): ends with the elbow almost "
                        f"stretched, |k2| = |a3 s3| = {k2_end:g} m at t = 10 s (elbow region "
                        "|k2| <= 1.5 mm entered during the deceleration); tool frame tool0."),
        "provenance": _UR_PROVENANCE.format("reconstruct_ur5_elbow"),
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q_start],
        "expected": {"k2_end": k2_end, "k2_end_tol": 2e-5, "shoulder_crossings_t": [],
                     "wrist_crossings_t": [], "elbow_crossings_t": []},
        "construction": {"method": "reconstruct_ur5_elbow", "q_start": q_start.tolist(),
                         "q_end": [float(v) for v in q_end]},
    }


def reconstruct_ur5_wrist(k3_min: float = 0.01, turn: float = 0.6) -> dict[str, Any]:
    """A UR5 line that passes the wrist singularity (k3 = s5 = 0) at a small miss.

    At q* (q5 = asin(``k3_min``), by bisection on q5) the line's direction is the pose rate of
    a joint rate q̇* without a q5 part (k3 stationary at q*) plus ``turn`` rad (per unit s) of
    rotation about the wrist's lost direction n (the rotation no joint can produce at k3 = 0;
    :meth:`URCoordinateFree.error_directions`). The line passes pose(q*) at s = 1/2: |k3| has
    its minimum ≈ ``k3_min`` near t = 5 s without a sign change, inside eps3 = 0.05, while
    wrist 1 and wrist 3 swing by about pi. singav's own scenario, not the paper's.
    """
    arm = load("ur5")
    tf, ts, dt = 10.0, 1.0, 1e-3
    q_s = np.array([0.3, -1.4, 1.6, -1.2, 0.05, 0.5])
    q_s = _ur_factor_root(arm, q_s, 4, 2, k3_min, 0.0, 0.2)
    qd = np.array([0.25, 0.2, -0.3, 0.0, 0.0, 0.0])
    xs = pose_coordinates(arm.fk(q_s))
    tw = arm.jacobian(q_s) @ qd + turn * arm.family.error_directions(arm, q_s)[2]
    d = np.r_[np.linalg.solve(spatial.euler_rate_matrix(xs[:3]), tw[3:]), tw[:3]]
    x0, xe = xs - 0.5 * d, xs + 0.5 * d
    q0 = _track_from(arm, StraightLine(x0, xe, tf, ts), q_s, 0.5, n=4000)
    return {
        "robot": "ur5",
        "description": ("UR5 (singav's own, UR extension): near miss of the wrist singularity "
                        f"(k3 = s5 = 0): min |k3| about {k3_min:g} near t = 5 s, no sign change "
                        "(wrist region |k3| <= 0.05 entered), wrist 1 and 3 swing by about pi; "
                        "tool frame tool0."),
        "provenance": _UR_PROVENANCE.format("reconstruct_ur5_wrist"),
        "tf": tf, "ts": ts, "dt": dt,
        "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
        "q0": [float(v) for v in q0],
        "expected": {"wrist_crossings_t": [], "k3_min_lt": 0.05, "k3_min_gt": 0.5 * k3_min,
                     "k3_min_t": 5.0, "shoulder_crossings_t": []},
        "construction": {"method": "reconstruct_ur5_wrist", "q_star": [float(v) for v in q_s],
                         "s_star": 0.5, "qd_star": qd.tolist(), "turn_rad": turn,
                         "k3_min": k3_min},
    }


#: The UR-family scenarios (singav's own, UR extension, not the paper's): name → construction.
SCENARIOS = {
    "ur5-shoulder": reconstruct_ur5_shoulder,
    "ur5-elbow": reconstruct_ur5_elbow,
    "ur5-wrist-nearmiss": reconstruct_ur5_wrist,
}
