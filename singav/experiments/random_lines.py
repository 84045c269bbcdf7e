"""Seeded random straight lines through singular configurations (``singav stats``)."""

from __future__ import annotations

import math
import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import spatial
from singav.arms.arm import Arm
from singav.arms.singular import bisect_factor, factor_dependence
from singav.exceptions import UnreachablePose
from singav.experiments.paths import _factor_gradient, _pose_jacobian, line_through
from singav.experiments.scenarios import (
    Scenario,
    branch_start,
    t_of_s,
    tilted_line,
    wrist_miss_axis,
)
from singav.experiments.trajectory import DT, StraightLine, pose_coordinates, track_ik

Array = NDArray[np.float64]

_KINDS = ("shoulder", "elbow", "wrist")  # the singularity of factor k1, k2, k3
#: |k| a configuration found by bisection must reach to count as singular (the factor's unit;
#: :data:`singav.experiments.paths.SINGULAR_TOL` is 1e-9).
_BISECT_TOL = 1e-12
#: |k3| (= |sin θ5| on DH arms) kept off the wrist singularity at shoulder and elbow lines.
_WRIST_CLEAR = 0.2


def _singular_q(arm: Arm, kind: str, rng: np.random.Generator, k2: float = 0.0) -> Array:
    """A random configuration within the limits, exactly singular in k3, k1 or k2 (for
    "elbow": at k2 = ``k2`` (m) instead).
    """
    if kind not in _KINDS:
        raise ValueError(f"unknown singularity kind {kind!r}")
    factor = {"shoulder": "k1", "elbow": "k2", "wrist": "k3"}[kind]
    value = k2 if kind == "elbow" else 0.0
    for _ in range(1000):
        q = arm.configuration_with_factors(arm.random_configurations(1, rng)[0],
                                           **{factor: value})
        if q is None:
            continue
        if kind == "shoulder":
            q[1] = float(spatial.wrap(q[1]))
        if arm.within_limits(q) and (kind == "wrist" or abs(math.sin(q[4])) > 0.2):
            return q
    raise RuntimeError(f"{arm.name}: no {kind} singular configuration within the limits")


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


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

    Line i meets the singularity ``kinds[i % len(kinds)]`` exactly: "wrist" and "shoulder" lines
    pass a random configuration with th5 = 0 (k3 changes sign) or with the wrist centre on axis 1
    (k1 changes sign; with a shoulder offset d3 ≠ 0 the line is tangent to the cylinder r = |d3| of
    :meth:`~singav.arms.family.ArmFamily.shoulder_radius` and k1 touches 0) at a random s* ∈ [0.3,
    0.7]; "elbow" lines end at a stretched configuration (k2 = 0 at tf). Directions are random
    (position 5-25 cm, Euler angles 0.3-1.2 rad); a line is kept if it is reachable within the
    limits on one continuous branch through the singular configuration (checked every ``check_dt``
    s). Deterministic for a given seed.

    ``miss`` (singav's own extension; default ``None``: the exact lines above): three miss
    distances (k1 in m, k2 in m, k3 = sin th5) > 0 turn the lines into near misses. A
    "shoulder" line is moved off axis 1 so that min |k1| = miss[0] at s* (d3 = 0: shifted by
    miss[0] in the arm's plane and crossing it at right angles; d3 ≠ 0: tangent to the cylinder
    r = hypot(d3, miss[0]) instead of r = |d3|); an "elbow" line ends at k2 = miss[1]; a
    "wrist" line has its orientation tilted at s* by asin(miss[2]) off the wrist-singular pose
    (:func:`~singav.experiments.scenarios.wrist_miss_axis`), so |k3| ≈ miss[2] at its minimum
    and th5 keeps its sign. Near misses are also checked for continuity at ``dt`` (no joint
    step above 0.2 rad), since the wrist and shoulder swings are faster than ``check_dt``
    resolves. A zero entry keeps that kind exact. The random draws are the same with and
    without ``miss``, until a line is rejected that the other would keep.

    Arms whose family lacks the paper's closed forms (``arm.family.closed_form`` False: URDF
    arms, the UR family): lines built with
    :func:`~singav.experiments.paths.line_through` instead (:func:`_random_lines_any`; their
    directions lie in the range of the Jacobian at the singular configuration, so the exact
    inverse stays finite along exact lines, unlike on the DH arms' lines).

    Raises:
        ValueError: for a baseline-only arm (no factors to place the lines on), saying so.
    """
    if arm.family is None:
        raise ValueError(f"{arm.name} is a baseline-only arm ({arm.no_family_reason}): random "
                         "lines are placed on a family's singular factors; its stored "
                         "scenarios pass its singularities (singav compare --list)")
    m = _check_miss(miss)
    if not arm.family.closed_form:
        return _random_lines_any(arm, n, seed, tf, ts, dt, kinds, max_tries, m)
    r_shoulder = arm.family.shoulder_radius(arm)
    rng = np.random.default_rng(seed)
    out: list[Scenario] = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        mk = 0.0 if m is None else m[{"shoulder": 0, "elbow": 1, "wrist": 2}.get(kind, 0)]
        for _ in range(max_tries):
            qs = _singular_q(arm, kind, rng, k2=mk if kind == "elbow" else 0.0)
            xs = pose_coordinates(arm.fk(qs))
            dp = rng.normal(size=3)
            if kind == "shoulder" and r_shoulder != 0.0:
                # k1 = 0 bounds the cylinder r = |d3| around axis 1: only a tangent line stays
                # outside it (k1 touches 0 instead of changing sign)
                rh = np.r_[xs[3:5], 0.0] / np.hypot(xs[3], xs[4])
                dp -= (dp @ rh) * rh
                if mk > 0.0:  # tangent to r = hypot(d3, miss) instead: min |k1| = miss
                    xs[3:5] += (math.hypot(r_shoulder, mk) - r_shoulder) * rh[:2]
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
            t_star = tf if kind == "elbow" else t_of_s(s_star, tf, ts)
            if kind == "wrist" and mk > 0.0:
                found = None
                try:
                    axis = wrist_miss_axis(arm, line, s_star, qs[:3])
                except (ValueError, UnreachablePose):
                    continue
                for side in (1.0, -1.0):
                    cand = tilted_line(line, s_star, axis, side * math.asin(mk))
                    q0 = branch_start(arm, cand, check_dt, t_star, qs)
                    if q0 is not None and _continuous(arm, cand, q0, dt, 0.2):
                        found = cand, q0
                        break
                if found is None:
                    continue
                line, q0 = found
                x0, xe = line.x0, line.xe
            else:
                q0 = branch_start(arm, line, check_dt, t_star, qs)
                if q0 is None or (mk > 0.0 and not _continuous(arm, line, q0, dt, 0.2)):
                    continue
            name = f"random-{arm.name}-{seed}-{i}"
            what = (f"{_article(kind)} {kind} singularity" if mk == 0.0
                    else f"near {_article(kind)} {kind} singularity (miss {mk:g})")
            out.append(Scenario(
                name, arm.name, x0, xe, float(tf), float(ts), float(dt), q0,
                f"random line through {what} at t = {t_star:.6g} s",
                f"generated: singav.experiments.random_lines.random_lines(seed={seed}"
                + ("" if m is None else f", miss={list(m)}") + f"), line {i}",
                {"kind": kind, "t_singular": t_star, "miss": mk}, {"q_singular": qs.tolist()}))
            break
        else:
            raise RuntimeError(f"{arm.name}: no valid {kind} line in {max_tries} tries")
    return out




def _singular_q_any(arm: Arm, j: int, joints: Array, rng: np.random.Generator,
                    tries: int = 1000) -> Array:
    """A random configuration within the limits with k_j = 0 (to :data:`_BISECT_TOL`), by
    bisection on one of the ``joints`` that k_j depends on; k3 kept ≥ :data:`_WRIST_CLEAR`
    unless j is the wrist.

    Raises:
        ValueError: if ``tries`` random starts find none (e.g. the factor does not vanish
            within the joint limits).
    """
    for _ in range(tries):
        q = bisect_factor(arm, arm.random_configurations(1, rng)[0], j,
                          int(rng.choice(joints)), 0.0, rng)
        if q is None or not arm.within_limits(q):
            continue
        k = arm.factors(q)
        if abs(k[j]) <= _BISECT_TOL and (j == 2 or abs(k[2]) >= _WRIST_CLEAR):
            return q
    raise ValueError(f"{arm.name}: no {_KINDS[j]} singular configuration (k{j + 1} = 0) found "
                     f"within the joint limits in {tries} random starts")


def _random_lines_any(arm: Arm, n: int, seed: int, tf: float, ts: float, dt: float,
                      kinds: tuple[str, ...], max_tries: int,
                      m: tuple[float, float, float] | None) -> list[Scenario]:
    """:func:`random_lines` for an arm without a DH table (singav's own construction).

    The singular configuration comes from a bisection on a joint its factor depends on
    (:func:`singav.arms.singular.bisect_factor`), the line from
    :func:`singav.experiments.paths.line_through`: wrist and shoulder lines through it at a
    random s* ∈ [0.3, 0.7], along the tool motion of a random joint motion of 0.3-0.8 rad that
    crosses the surface (at cos ≈ 0.82 to the factor's gradient in joint space: with
    Newton IK a line must be in the range of J at q*, where the DH arms' closed-form IK
    follows any direction), elbow lines along the lost direction ending there (t* = tf); with
    ``miss`` the line is moved off along the singular direction until min |k| = miss. A line
    is kept if its Newton IK tracks it within the limits at ``dt`` (the step it is run at; an
    exact crossing may switch branch there, as on DH arms), a near miss only on one continuous
    branch (no joint step above 0.2 rad). A kind whose factor vanishes nowhere within the joint
    limits (200 random starts find no zero; e.g. the Z1's wrist, |q5| ≤ 1.34 rad) is left out
    with a warning; ``ValueError`` if none is left.
    """
    for kind in kinds:
        if kind not in _KINDS:
            raise ValueError(f"unknown singularity kind {kind!r}")
    rng = np.random.default_rng(seed)
    dep = factor_dependence(arm, rng)
    probe = np.random.default_rng([seed, 1])  # its own draws: the lines' do not depend on it
    kept = []
    for kind in kinds:
        j = _KINDS.index(kind)
        try:
            _singular_q_any(arm, j, np.flatnonzero(dep[j]), probe, tries=200)
            kept.append(kind)
        except ValueError as exc:
            warnings.warn(f"{exc}: its lines are left out", stacklevel=3)
    if not kept:
        raise ValueError(f"{arm.name}: none of the singularities {list(kinds)} is reachable "
                         "within the joint limits")
    kinds = tuple(kept)
    out: list[Scenario] = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        j = _KINDS.index(kind)
        mk = 0.0 if m is None else m[j]
        joints = np.flatnonzero(dep[j])
        for _ in range(max_tries):
            qs = _singular_q_any(arm, j, joints, rng)
            try:
                if kind == "elbow":
                    sl = line_through(arm, qs, miss=mk, tf=tf, ts=ts,
                                      span=float(rng.uniform(0.3, 0.8)))
                else:  # the tool motion of a joint motion that crosses k_j = 0
                    g = _factor_gradient(arm, qs, j)
                    g /= np.linalg.norm(g)
                    r = rng.normal(size=6)
                    r -= (r @ g) * g
                    dq = g + 0.7 * r / np.linalg.norm(r)
                    dq *= rng.uniform(0.3, 0.8) / np.linalg.norm(dq)
                    t_star = t_of_s(float(rng.uniform(0.3, 0.7)), tf, ts)
                    sl = line_through(arm, qs, _pose_jacobian(arm, qs) @ dq, miss=mk, tf=tf,
                                      ts=ts, t_star=t_star)
            except (ValueError, UnreachablePose):
                continue
            step = math.inf if mk == 0.0 else 0.2
            if not _continuous(arm, sl.line, sl.q0, dt, step):
                continue
            what = (f"{_article(kind)} {kind} singularity" if mk == 0.0
                    else f"near {_article(kind)} {kind} singularity (miss {mk:g})")
            out.append(Scenario(
                f"random-{arm.name}-{seed}-{i}", arm.name, sl.line.x0, sl.line.xe, float(tf),
                float(ts), float(dt), sl.q0,
                f"random line through {what} at t = {sl.t_star:.6g} s",
                f"generated: singav.experiments.random_lines.random_lines(seed={seed}"
                + ("" if m is None else f", miss={list(m)}") + f"), line {i}",
                {"kind": kind, "t_singular": sl.t_star, "miss": mk},
                {"q_singular": qs.tolist()}))
            break
        else:
            raise RuntimeError(f"{arm.name}: no valid {kind} line in {max_tries} tries")
    return out
