"""Seeded random straight lines through singular configurations (``singav stats``)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from singav import kinematics
from singav.arms.arm import Arm
from singav.experiments.scenarios import (
    Scenario,
    branch_start,
    t_of_s,
)
from singav.experiments.trajectory import (
    DT,
    StraightLine,
    pose_coordinates,
)

Array = NDArray[np.float64]


def _singular_q(arm: Arm, kind: str, rng: np.random.Generator) -> Array:
    """A random configuration within the limits, exactly singular in k3, k1 or k2."""
    if kind not in ("wrist", "elbow", "shoulder"):
        raise ValueError(f"unknown singularity kind {kind!r}")
    factor = {"shoulder": "k1", "elbow": "k2", "wrist": "k3"}[kind]
    for _ in range(1000):
        q = kinematics.with_factors(arm.dh, arm.random_configurations(1, rng)[0], **{factor: 0.0})
        if q is None:
            continue
        if kind == "shoulder":
            q[1] = float(kinematics.wrap(q[1]))
        if arm.within_limits(q) and (kind == "wrist" or abs(math.sin(q[4])) > 0.2):
            return q
    raise RuntimeError(f"{arm.name}: no {kind} singular configuration within the limits")


def random_lines(arm: Arm, n: int, seed: int = 0, *, tf: float = 10.0, ts: float = 1.0,
                 dt: float = DT, kinds: tuple[str, ...] = ("wrist", "shoulder", "elbow"),
                 max_tries: int = 200, check_dt: float = 0.05) -> list[Scenario]:
    """``n`` seeded random straight lines through singular configurations of ``arm``.

    Line i meets the singularity ``kinds[i % len(kinds)]`` exactly: "wrist" and "shoulder"
    lines pass a random configuration with th5 = 0 (k3 changes sign) or with the wrist centre on
    axis 1 (k1 changes sign; with d3 ≠ 0 the line is tangent to the cylinder r = |d3| and k1
    touches 0) at a random s* ∈ [0.3, 0.7]; "elbow" lines end at a stretched configuration
    (k2 = 0 at tf). Directions are random (position 5-25 cm, Euler angles 0.3-1.2 rad); a line
    is kept if it is reachable within the limits on one continuous branch through the singular
    configuration (checked every ``check_dt`` s). Deterministic for a given seed.
    """
    if arm.dh is None:
        raise ValueError(f"{arm.name}: random_lines needs a DH arm (closed-form IK)")
    rng = np.random.default_rng(seed)
    out: list[Scenario] = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        for _ in range(max_tries):
            qs = _singular_q(arm, kind, rng)
            xs = pose_coordinates(arm.fk(qs))
            dp = rng.normal(size=3)
            if kind == "shoulder" and arm.dh.d3 != 0.0:
                # k1 = 0 bounds the cylinder r = |d3| around axis 1: only a tangent line stays
                # outside it (k1 touches 0 instead of changing sign)
                rh = np.r_[xs[3:5], 0.0] / np.hypot(xs[3], xs[4])
                dp -= (dp @ rh) * rh
            dp *= rng.uniform(0.05, 0.25) / np.linalg.norm(dp)
            de = rng.normal(size=3)
            de *= rng.uniform(0.3, 1.2) / np.linalg.norm(de)
            D = np.r_[de, dp]
            s_star = 1.0 if kind == "elbow" else float(rng.uniform(0.3, 0.7))
            x0, xe = xs - s_star * D, xs + (1.0 - s_star) * D
            line = StraightLine(x0, xe, tf, ts)
            t_star = tf if kind == "elbow" else t_of_s(s_star, tf, ts)
            q0 = branch_start(arm, line, check_dt, t_star, qs)
            if q0 is None:
                continue
            name = f"random-{arm.name}-{seed}-{i}"
            out.append(Scenario(
                name, arm.name, x0, xe, float(tf), float(ts), float(dt), q0,
                f"random line through a {kind} singularity at t = {t_star:.6g} s",
                f"generated: singav.experiments.random_lines.random_lines(seed={seed}), line {i}",
                {"kind": kind, "t_singular": t_star}, {"q_singular": qs.tolist()}))
            break
        else:
            raise RuntimeError(f"{arm.name}: no valid {kind} line in {max_tries} tries")
    return out


