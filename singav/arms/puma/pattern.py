"""The PUMA pattern read from a model: z1 ⊥ z2, z2 ∥ z3 (either sense) and a spherical wrist
whose axes 4, 5, 6 meet in one point with z4 ⊥ z5 ⊥ z6 (docs/derivations.md, section 7).

:func:`check_pattern` tests it at the neutral and at seeded random configurations, with the
tolerances :data:`~singav.arms.geometry.ANGLE_TOL` (rad) and
:data:`~singav.arms.geometry.DIST_TOL` (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from singav.arms.geometry import (
    ANGLE_TOL,
    DIST_TOL,
    axes_and_points,
    line_distance,
    pinocchio_configuration,
)
from singav.exceptions import PatternError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PumaPattern:
    """Geometry of a PUMA-pattern arm read from its model.

    joint_ids: Pinocchio joint ids of joints 1..6. wrist_local: the wrist centre in joint 5's
    frame (m). a2: distance between axes 2 and 3 (m).
    """

    joint_ids: tuple[int, ...]
    wrist_local: Array
    a2: float


def check_at(Z: Array, P: Array) -> tuple[Array, float]:
    """Check the pattern at one configuration; return the wrist centre and a2."""

    def angle_from(c: float, target: str) -> float:
        return float(np.arcsin(min(1.0, abs(c)))) if target == "perp" else float(
            np.arcsin(min(1.0, c)))

    checks = [
        ("z1 ⊥ z2", abs(float(Z[0] @ Z[1]))),
        ("z2 ∥ z3", float(np.linalg.norm(np.cross(Z[1], Z[2])))),
        ("z4 ⊥ z5", abs(float(Z[3] @ Z[4]))),
        ("z5 ⊥ z6", abs(float(Z[4] @ Z[5]))),
    ]
    for label, err in checks:
        if err > ANGLE_TOL:
            raise PatternError(
                f"not a PUMA-pattern arm: {label} fails by {angle_from(err, 'perp'):.3g} rad "
                f"(tolerance {ANGLE_TOL:g} rad)")
    # wrist centre: least-squares point of axes 4, 5, 6
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for k in (3, 4, 5):
        M = np.eye(3) - np.outer(Z[k], Z[k])
        A += M
        b += M @ P[k]
    pw = np.asarray(np.linalg.lstsq(A, b, rcond=None)[0], dtype=np.float64)
    dist = [line_distance(P[k], Z[k], pw) for k in (3, 4, 5)]
    worst = int(np.argmax(dist))
    if dist[worst] > DIST_TOL:
        raise PatternError(
            f"not a spherical wrist: axes 4-6 do not meet in one point; axis {worst + 4} passes "
            f"{dist[worst]:.4g} m from the nearest common point (tolerance {DIST_TOL:g} m)")
    u = P[2] - P[1]
    a2 = float(np.linalg.norm(u - np.dot(u, Z[1]) * Z[1]))
    if a2 <= DIST_TOL:
        raise PatternError(f"axes 2 and 3 coincide (a2 = {a2:.3g} m)")
    return pw, a2


def check_pattern(model: pin.Model, joint_ids: tuple[int, ...], n_random: int = 5,
                  seed: int = 0) -> PumaPattern:
    """Check the PUMA pattern at the neutral and ``n_random`` random configurations.

    Raises:
        PatternError: naming the failing condition and by how much.
    """
    data = model.createData()
    rng = np.random.default_rng(seed)
    configs = [pin.neutral(model)]
    for _ in range(n_random):
        q = np.empty(6)
        for k, j in enumerate(joint_ids):
            iq = model.joints[j].idx_q
            lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
            lo = max(lo, -math.pi) if math.isfinite(lo) else -math.pi
            hi = min(hi, math.pi) if math.isfinite(hi) else math.pi
            q[k] = rng.uniform(lo, hi) if lo < hi else lo
        configs.append(pinocchio_configuration(model, joint_ids, q))
    wrist_local: Array | None = None
    a2 = 0.0
    for q_pin in configs:
        Z, P = axes_and_points(model, data, q_pin, joint_ids)
        pw, a2_q = check_at(Z, P)
        local = data.oMi[joint_ids[4]].actInv(pw)
        if wrist_local is None:
            wrist_local, a2 = local, a2_q
        elif (np.linalg.norm(local - wrist_local) > DIST_TOL or abs(a2_q - a2) > DIST_TOL):
            raise PatternError("the wrist centre or a2 changes with the configuration")
    return PumaPattern(tuple(joint_ids), np.asarray(wrist_local), float(a2))
