"""Reconstruction of the stored scenarios of the redundant arms (panda, iiwa14; singav's own).

Their singular configurations are found on their Jacobians (the Panda is baseline-only; the
iiwa, an SRS arm, is built the same way): where σ_6, the smallest singular value of the 6 x 7
Jacobian, vanishes.
Moving one joint reaches only the elbow (stretched arm); the wrist and the shoulder of a
7-joint arm need two: the iiwa's wrist is θ6 = 0 with θ5 = ±π/2, its shoulder θ2 = 0 with
θ3 = ±π/2 (each alone leaves the redundancy to restore the lost direction); the Panda's
wrist, with its offsets, lies near (θ5, θ6) = (1.59, 3.35) rad. :func:`singular_point`
finds them by golden-section search on the named joints, in turn (σ_6 < 1e-6).

Per arm the constructions (:data:`SPECS`): a line through the wrist and one through the
shoulder singular configuration q* at t = 5 s (direction: the pose rate of a joint rate q̇*
that moves the singular joints through q*, :func:`_line_through`; q0 from the line tracked
back from q*), a line that ends with the elbow almost stretched, a near miss of the wrist (q*
with the wrist joint moved by a small angle and q̇* keeping it), a start at q* leaving along
q̇* (the *leaving* case of MoveIt Servo's scaling), and a teleoperation stream whose keyframe
twists are those of a joint motion through q* (:mod:`singav.experiments.teleop`). On the iiwa
also near misses of the shoulder (joint 2 moved off q*) and of the elbow (a line that ends
with the elbow bent, σ_6 = 0.05), and lines through and past the shoulder factor k_shoulder =
sin θ2 = 0 for a solver that holds the arm angle (:func:`reconstruct_shoulder_fixed_psi`: the
SRS separation with ψ̇ = 0; the σ_6-built shoulder line is crossed by the reference path, not by
a ψ-holding motion).
:data:`SCENARIOS` maps each scenario name to its construction.
"""

from __future__ import annotations

import math
from functools import partial
from typing import Any

import numpy as np
from numpy.typing import NDArray

from singav.arms.arm import Arm
from singav.arms.catalogue import load
from singav.experiments.measures import sigma_min
from singav.experiments.reconstruct.ur import _line_through, _track_from
from singav.experiments.trajectory import StraightLine, pose_coordinates, pose_from_coordinates

Array = NDArray[np.float64]

_PROVENANCE = ("reconstructed: not in the paper (it has no redundant arm); singav's own "
               "scenario for a redundant arm, built by "
               "singav.experiments.reconstruct.redundant.{}()")
_GOLD = (math.sqrt(5.0) - 1.0) / 2.0


def _golden(f, lo: float, hi: float, iters: int = 80) -> float:
    """The minimiser of ``f`` on [lo, hi] by golden-section search (f unimodal there)."""
    a, b = lo, hi
    c, d = b - _GOLD * (b - a), a + _GOLD * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iters):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - _GOLD * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + _GOLD * (b - a)
            fd = f(d)
    return 0.5 * (a + b)


def singular_point(arm: Arm, q: Array, joints: tuple[int, ...], half: float = 0.3,
                   rounds: int = 12, tol: float = 1e-6) -> Array:
    """``q`` with the ``joints`` (0-based) moved, one after the other, to the σ_6 minimum
    within ±``half`` rad (and the limits), until σ_6 < ``tol`` (units of J).

    Raises:
        ValueError: if ``rounds`` rounds do not reach ``tol``.
    """
    q = np.asarray(q, float).copy()
    for _ in range(rounds):
        for j in joints:
            def f(x: float, j: int = j) -> float:
                qq = q.copy()
                qq[j] = x
                return float(sigma_min(arm, qq[None, :])[0])
            lo, hi = max(q[j] - half, arm.q_min[j]), min(q[j] + half, arm.q_max[j])
            q[j] = _golden(f, lo, hi)
        s = float(sigma_min(arm, q[None, :])[0])
        if s < tol:
            return q
        half *= 0.5
    raise ValueError(f"{arm.name}: no singular configuration near the start (sigma6 {s:.2e})")


#: Per arm: the start guesses (rad), the joints that reach the wrist and the shoulder
#: singular configurations, and the joint rates q̇* (rad per unit of the path parameter) of
#: the lines through them.
SPECS: dict[str, dict[str, Any]] = {
    "panda": {
        "wrist_q": [0.3, -0.4, 0.2, -2.0, 1.6, 3.35, 0.5], "wrist_joints": (5, 4),
        "wrist_qd": [0.2, 0.15, -0.1, 0.2, 0.0, 0.5, 0.3],
        "shoulder_q": [0.3, 0.05, 1.55, -2.0, 0.3, 1.6, 0.5], "shoulder_joints": (1, 2),
        "shoulder_qd": [0.2, 0.5, 0.0, 0.2, 0.1, 0.1, 0.2],
        "elbow_start": [0.2, -0.3, 0.1, -2.2, 0.2, 1.9, 0.4],
        "elbow_end": [-0.2, 0.4, -0.1, -0.6, -0.1, 1.2, 0.6], "elbow_joint": 3,
    },
    "iiwa14": {
        "wrist_q": [0.3, 0.7, 0.2, -1.2, -1.5, 0.05, 0.3], "wrist_joints": (5, 4),
        "wrist_qd": [0.2, 0.15, -0.1, 0.2, 0.0, 0.6, 0.3],
        "shoulder_q": [0.3, 0.05, 1.5, -1.2, 0.4, 0.6, 0.3], "shoulder_joints": (1, 2),
        "shoulder_qd": [0.2, 0.5, 0.0, 0.2, 0.1, 0.1, 0.2],
        "elbow_start": [0.2, 0.6, 0.1, -1.4, 0.3, 0.8, 0.2],
        "elbow_end": [0.1, 0.5, 0.05, -0.3, 0.25, 0.7, 0.15], "elbow_joint": 3,
        # the arm plane through axis 1 (θ3 = 0): joint 2 alone turns it and holds ψ = 0
        "shoulder_psi_q": [0.3, 0.0, 0.0, -1.2, 0.4, 0.6, 0.3],
        "shoulder_psi_qd": [0.0, 0.5, 0.0, 0.0, 0.1, 0.1, 0.2],
    },
}
_TIMING = {"tf": 10.0, "ts": 1.0, "dt": 1e-3}


def _kind(robot: str) -> str:
    """How the arm is served, for the descriptions: "SRS arm" or "baseline-only"."""
    fam = load(robot).family
    return "baseline-only" if fam is None else f"{fam.name.upper()} arm"


def _entry(robot: str, method: str, description: str, x0: Array, xe: Array, q0: Array,
           expected: dict[str, Any], construction: dict[str, Any]) -> dict[str, Any]:
    return {"robot": robot, "description": description,
            "provenance": _PROVENANCE.format(method), **_TIMING,
            "x0": [float(v) for v in x0], "xe": [float(v) for v in xe],
            "q0": [float(v) for v in q0], "expected": expected,
            "construction": {"method": method, **construction}}


def _through(arm: Arm, q_star: Array, qd: Array, s_star: float = 0.5) -> tuple[Array, Array,
                                                                               Array]:
    """(x0, xe, q0) of the line through pose(q*) at s* along the pose rate of q̇*."""
    x0, xe = _line_through(arm, q_star, qd, s_star, 1.0)
    q0 = _track_from(arm, StraightLine(x0, xe, _TIMING["tf"], _TIMING["ts"]), q_star, s_star)
    return x0, xe, q0


def reconstruct_through(robot: str, kind: str) -> dict[str, Any]:
    """A line through the ``kind`` ("wrist" or "shoulder") singular configuration of
    ``robot`` at t = 5 s (module docstring).
    """
    arm, spec = load(robot), SPECS[robot]
    q_star = singular_point(arm, np.array(spec[f"{kind}_q"]), spec[f"{kind}_joints"])
    qd = np.array(spec[f"{kind}_qd"])
    x0, xe, q0 = _through(arm, q_star, qd)
    return _entry(robot, "reconstruct_through", (
        f"{robot} ({_kind(robot)}, singav's own): a line through its {kind} singular "
        f"configuration (sigma6 = 0 at q*, joints {[j + 1 for j in spec[kind + '_joints']]}) "
        "at t = 5 s, the pose rate of a joint motion through it"), x0, xe, q0,
        {"sigma6_min_lt": 0.02, "sigma6_min_t": 5.0, "sigma6_min_t_tol": 0.5},
        {"kind": kind, "q_star": [float(v) for v in q_star], "qd_star": qd.tolist(),
         "s_star": 0.5, "sigma6_q_star": float(sigma_min(arm, q_star[None, :])[0])})


def reconstruct_elbow(robot: str, sigma_end: float = 1e-3) -> dict[str, Any]:
    """A line from a bent elbow to the pose where the elbow joint, moved by bisection from the
    end guess towards the stretched arm, leaves σ_6 = ``sigma_end`` (units of J).
    """
    arm, spec = load(robot), SPECS[robot]
    q_start, q_end = np.array(spec["elbow_start"]), np.array(spec["elbow_end"])
    j = spec["elbow_joint"]

    def f(x: float) -> float:
        qq = q_end.copy()
        qq[j] = x
        return float(sigma_min(arm, qq[None, :])[0])

    # the most stretched angle of the elbow joint (σ_6 smallest; 0 on the iiwa, whose wrist
    # is spherical, ~2e-4 on the Panda, whose offsets put the boundary elsewhere)
    stretched = _golden(f, max(q_end[j] - 0.8, arm.q_min[j]), min(q_end[j] + 0.8,
                                                                  arm.q_max[j]))
    if not f(stretched) < sigma_end:
        raise ValueError(f"{robot}: the elbow joint does not reach sigma6 = {sigma_end:g}")
    lo, hi = q_end[j], stretched  # sigma6 falls from q_end[j] to its minimum
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if f(mid) > sigma_end:
            lo = mid
        else:
            hi = mid
    q_end[j] = 0.5 * (lo + hi)
    x0, xe = pose_coordinates(arm.fk(q_start)), pose_coordinates(arm.fk(q_end))
    xe[:3] = x0[:3] + (xe[:3] - x0[:3] + math.pi) % (2 * math.pi) - math.pi
    return _entry(robot, "reconstruct_elbow", (
        f"{robot} ({_kind(robot)}, singav's own): ends with the elbow almost stretched, "
        f"sigma6 = {sigma_end:g} at t = 10 s (the workspace boundary: every configuration "
        "reaching the end pose is near-singular)"), x0, xe, q_start,
        {"sigma6_end_lt": 5 * sigma_end}, {"q_start": q_start.tolist(),
                                           "q_end": [float(v) for v in q_end],
                                           "sigma_end": sigma_end})


def reconstruct_nearmiss(robot: str, miss: float = 0.03, kind: str = "wrist",
                         ) -> dict[str, Any]:
    """A near miss of the ``kind`` ("wrist" or "shoulder") singular configuration: q* with
    its first singular joint moved by ``miss`` rad, and a line through its pose at t = 5 s along
    the pose rate of q̇* without that joint's rate.
    """
    arm, spec = load(robot), SPECS[robot]
    joints = spec[f"{kind}_joints"]
    q_star = singular_point(arm, np.array(spec[f"{kind}_q"]), joints)
    q_m = q_star.copy()
    q_m[joints[0]] += miss
    qd = np.array(spec[f"{kind}_qd"])
    qd[joints[0]] = 0.0
    x0, xe, q0 = _through(arm, q_m, qd)
    construction = {"q_star": [float(v) for v in q_star], "miss_rad": miss,
                    "qd_star": qd.tolist()}
    if kind != "wrist":
        construction["kind"] = kind
    return _entry(robot, "reconstruct_nearmiss", (
        f"{robot} ({_kind(robot)}, singav's own): near miss of the {kind} singular "
        f"configuration (its joint {joints[0] + 1} {miss:g} rad off it at t = 5 s)"), x0, xe,
        q0, {"sigma6_min_gt": 1e-3, "sigma6_min_lt": 0.1}, construction)


def reconstruct_shoulder_fixed_psi(robot: str, miss: float = 0.0, turn: float = 0.0,
                                   ) -> dict[str, Any]:
    """A line through (``miss`` = ``turn`` = 0) or past the shoulder factor k_shoulder = 0 for
    a solver that holds the arm angle (an SRS arm; ψ̇ = 0): q* = the guess (the arm plane
    through axis 1, where joint 2 alone holds ψ = 0) with joint 3 at ``turn`` (rad) and joint 2
    placed at k_shoulder = ``miss`` (:meth:`~singav.Arm.configuration_with_factors`), a line
    through pose(q*) at t = 5 s along the pose rate of q̇*, and q0 the IK of its start pose with
    the arm angle and branches of the joint motion's start q* - q̇*/2
    (:meth:`~singav.arms.family.ArmFamily.ik` keeps them; the joint motion holds ψ = 0 exactly
    when turn = 0). Through: the ψ-holding motion reaches sin θ2 = 0 at t = 5 s; past (turn
    0.1 rad): its smallest |sin θ2| is 0.041 (``construction["k_shoulder_min"]``: IK at q0's ψ
    along the line, 201 poses).
    """
    arm, spec = load(robot), SPECS[robot]
    guess = np.array(spec["shoulder_psi_q"])
    guess[2] = turn
    q_star = arm.configuration_with_factors(guess, miss)
    if q_star is None:
        raise ValueError(f"{robot}: no configuration with k_shoulder = {miss:g}")
    qd = np.array(spec["shoulder_psi_qd"])
    x0, xe = _line_through(arm, q_star, qd, 0.5, 1.0)
    sol = arm.ik(pose_from_coordinates(x0), q_star - 0.5 * qd)  # its ψ and branches
    if len(sol) == 0:
        raise ValueError(f"{robot}: the start pose is out of reach")
    k_min = min(abs(float(arm.factors(arm.ik(pose_from_coordinates(x0 + u * (xe - x0)),
                                              sol[0])[0])[0])) for u in np.linspace(0, 1, 201))
    what = "through" if miss == 0.0 and turn == 0.0 else "past"
    return _entry(robot, "reconstruct_shoulder_fixed_psi", (
        f"{robot} ({_kind(robot)}, singav's own): a line {what} the shoulder factor "
        "k_shoulder = 0 at t = 5 s for a solver that holds the arm angle (q0 and q* share it)"),
        x0, xe, sol[0], {"k_shoulder_fixed_psi_min": k_min},
        {"q_star": [float(v) for v in q_star], "qd_star": qd.tolist(), "s_star": 0.5,
         "miss": miss, "turn_rad": turn, "k_shoulder_min": k_min})


def reconstruct_leaving(robot: str) -> dict[str, Any]:
    """A start at the wrist singular configuration q*, leaving along the pose rate of q̇*."""
    arm, spec = load(robot), SPECS[robot]
    q_star = singular_point(arm, np.array(spec["wrist_q"]), spec["wrist_joints"])
    qd = np.array(spec["wrist_qd"])
    x0, xe = _line_through(arm, q_star, qd, 0.0, 0.5)
    return _entry(robot, "reconstruct_leaving", (
        f"{robot} ({_kind(robot)}, singav's own): starts at its wrist singular configuration "
        "(sigma6 = 0) and leaves it"), x0, xe, q_star,
        {"sigma6_start_lt": 1e-5}, {"q_star": [float(v) for v in q_star],
                                     "qd_star": qd.tolist(), "scale": 0.5})


def reconstruct_teleop(robot: str, step: float = 0.5) -> dict[str, Any]:
    """A teleoperation stream: keyframes every ``step`` s whose twists are those of the joint
    motion ``q(t) = q* + (t - 5 s) q̇*/10 s`` through the wrist singular configuration (linear
    between keyframes, so the stream only nears q*), with a pause of the operator at the
    start and the end (zero twist).
    """
    arm, spec = load(robot), SPECS[robot]
    q_star = singular_point(arm, np.array(spec["wrist_q"]), spec["wrist_joints"])
    qd = np.array(spec["wrist_qd"]) / _TIMING["tf"]
    knots = np.arange(0.0, _TIMING["tf"] + 1e-9, step)
    twists = np.array([arm.jacobian(q_star + (t - 5.0) * qd) @ qd for t in knots])
    twists[0] = twists[-1] = 0.0
    q0 = q_star - 5.0 * qd
    entry = _entry(robot, "reconstruct_teleop", (
        f"{robot} ({_kind(robot)}, singav's own): a teleoperation stream (keyframes every "
        f"{step:g} s, linear between them) that drives the tool past the wrist singular "
        "configuration near t = 5 s"), pose_coordinates(arm.fk(q0)),
        pose_coordinates(arm.fk(q0)), q0, {"sigma6_min_lt": 0.05},
        {"q_star": [float(v) for v in q_star], "qd_star": (qd * _TIMING["tf"]).tolist(),
         "step_s": step})
    entry["stream"] = {"knots_s": knots.tolist(), "twists": twists.tolist()}
    return entry


def _with_end(entry: dict[str, Any]) -> dict[str, Any]:
    """A stream entry with xe the stream's last pose."""
    from singav.experiments.scenarios import _from_entry

    sc = _from_entry("stream", entry)
    entry["xe"] = [float(v) for v in sc.trajectory().x[-1]]
    return entry


#: The redundant-arm scenarios: name → construction.
SCENARIOS = {}
for _robot, _tag in (("panda", "panda"), ("iiwa14", "iiwa")):
    SCENARIOS.update({
        f"{_tag}-wrist": partial(reconstruct_through, _robot, "wrist"),
        f"{_tag}-shoulder": partial(reconstruct_through, _robot, "shoulder"),
        f"{_tag}-elbow": partial(reconstruct_elbow, _robot),
        f"{_tag}-wrist-nearmiss": partial(reconstruct_nearmiss, _robot),
        f"{_tag}-wrist-leaving": partial(reconstruct_leaving, _robot),
        f"{_tag}-teleop": lambda r=_robot: _with_end(reconstruct_teleop(r)),
    })
#: The SRS arm's near misses of the shoulder and the elbow (beside the wrist's).
SCENARIOS["iiwa-shoulder-nearmiss"] = partial(reconstruct_nearmiss, "iiwa14", kind="shoulder")
SCENARIOS["iiwa-elbow-nearmiss"] = partial(reconstruct_elbow, "iiwa14", sigma_end=0.05)
SCENARIOS["iiwa-shoulder-psi"] = partial(reconstruct_shoulder_fixed_psi, "iiwa14")
SCENARIOS["iiwa-shoulder-psi-nearmiss"] = partial(reconstruct_shoulder_fixed_psi, "iiwa14",
                                                  turn=0.1)
