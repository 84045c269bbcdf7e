"""The PUMA pattern read from a model: z1 ⊥ z2, z2 ∥ z3 (either sense) and a spherical wrist
whose axes 4, 5, 6 meet in one point with z4 ⊥ z5 ⊥ z6 (docs/derivations.md, section 7).

:func:`check_pattern` tests it at the neutral and at seeded random configurations, with a
:class:`~singav.arms.tolerance.Tolerance` (default :data:`LEGACY`, the tolerances
:data:`~singav.arms.geometry.ANGLE_TOL` (rad) and :data:`~singav.arms.geometry.DIST_TOL` (m)),
and records the model's own deviation from each condition (:func:`deviations_at`).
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
from singav.arms.tolerance import Deviation, Tolerance, largest
from singav.exceptions import PatternError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PumaPattern:
    """Geometry of a PUMA-pattern arm read from its model.

    joint_ids: Pinocchio joint ids of joints 1..6. wrist_local: the wrist centre (least-squares
    point of axes 4-6) in joint 5's frame (m). a2: distance between axes 2 and 3 (m).
    deviations: the model's own deviations from the pattern (:class:`Deviation`, the worst
    over the configurations checked).
    """

    joint_ids: tuple[int, ...]
    wrist_local: Array
    a2: float
    deviations: tuple[Deviation, ...] = ()


#: The tolerances of :func:`check_at` and :func:`check_pattern` when none is given.
LEGACY = Tolerance(ANGLE_TOL, DIST_TOL)


def _angle(value: float) -> float:
    return float(np.arcsin(min(1.0, abs(value))))


def deviations_at(Z: Array, P: Array) -> tuple[list[Deviation], Array, float]:
    """The pattern's conditions at one configuration: their deviations (rad, m), the wrist
    centre (least-squares point of axes 4-6, m) and a2 (m).
    """
    devs = [Deviation("z1 ⊥ z2", _angle(float(Z[0] @ Z[1])), "rad"),
            Deviation("z2 ∥ z3", _angle(float(np.linalg.norm(np.cross(Z[1], Z[2])))), "rad"),
            Deviation("z4 ⊥ z5", _angle(float(Z[3] @ Z[4])), "rad"),
            Deviation("z5 ⊥ z6", _angle(float(Z[4] @ Z[5])), "rad")]
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for k in (3, 4, 5):
        M = np.eye(3) - np.outer(Z[k], Z[k])
        A += M
        b += M @ P[k]
    pw = np.asarray(np.linalg.lstsq(A, b, rcond=None)[0], dtype=np.float64)
    dist = [line_distance(P[k], Z[k], pw) for k in (3, 4, 5)]
    worst = int(np.argmax(dist))
    devs.append(Deviation(f"wrist axes 4-6 meeting (axis {worst + 4})", dist[worst], "m"))
    u = P[2] - P[1]
    a2 = float(np.linalg.norm(u - np.dot(u, Z[1]) * Z[1]))
    return devs, pw, a2


def check_at(Z: Array, P: Array, tol: Tolerance | None = None) -> tuple[Array, float]:
    """Check the pattern at one configuration; return the wrist centre and a2.

    Raises:
        PatternError: naming the condition furthest beyond the tolerance (default
            :data:`LEGACY`: :data:`~singav.arms.geometry.ANGLE_TOL`, ``DIST_TOL``).
    """
    tol = LEGACY if tol is None else tol
    devs, pw, a2 = deviations_at(Z, P)
    worst = largest(devs, tol)
    if worst is not None and worst.value > worst.limit(tol):
        if worst.unit == "m":
            raise PatternError(
                f"not a spherical wrist: axes 4-6 do not meet in one point; "
                f"{worst.condition.split('(')[1].rstrip(')')} passes {worst.value:.4g} m "
                f"from the nearest common point (tolerance {tol.distance:g} m{_HINT})")
        raise PatternError(
            f"not a PUMA-pattern arm: {worst.condition} fails by {worst.value:.3g} rad "
            f"(tolerance {tol.angle:g} rad{_HINT})")
    if a2 <= tol.distance:
        raise PatternError(f"axes 2 and 3 coincide (a2 = {a2:.3g} m)")
    return pw, a2


_HINT = "; singav.from_urdf(..., tolerance=...) accepts a larger deviation"


def _configurations(model: pin.Model, joint_ids: tuple[int, ...], n_random: int,
                    seed: int) -> list[Array]:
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
    return configs


def check_pattern(model: pin.Model, joint_ids: tuple[int, ...], n_random: int = 5,
                  seed: int = 0, tol: Tolerance | None = None) -> PumaPattern:
    """Check the PUMA pattern at the neutral and ``n_random`` random configurations.

    Args:
        model: the Pinocchio model.
        joint_ids: its joints 1..6.
        n_random: random configurations besides the neutral.
        seed: their seed.
        tol: the accepted deviation (default :data:`LEGACY`).

    Raises:
        PatternError: naming the failing condition and by how much.
    """
    tol = LEGACY if tol is None else tol
    data = model.createData()
    wrist_local: Array | None = None
    a2 = 0.0
    worst: dict[str, Deviation] = {}
    for q_pin in _configurations(model, joint_ids, n_random, seed):
        Z, P = axes_and_points(model, data, q_pin, joint_ids)
        pw, a2_q = check_at(Z, P, tol)
        for d in deviations_at(Z, P)[0]:
            key = d.condition.split(" (")[0]
            if key not in worst or d.value > worst[key].value:
                worst[key] = d
        local = data.oMi[joint_ids[4]].actInv(pw)
        if wrist_local is None:
            wrist_local, a2 = local, a2_q
        elif (np.linalg.norm(local - wrist_local) > tol.distance
              or abs(a2_q - a2) > tol.distance):
            raise PatternError("the wrist centre or a2 changes with the configuration")
    return PumaPattern(tuple(joint_ids), np.asarray(wrist_local), float(a2),
                       tuple(worst.values()))
