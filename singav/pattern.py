"""PUMA-pattern arms from any URDF: pattern check and the geometry the coordinate-free form needs.

The pattern (docs/derivations.md, section 7): z1 ⊥ z2, z2 ∥ z3 (either sense), a spherical
wrist whose axes 4, 5, 6 meet in one point with z4 ⊥ z5 ⊥ z6. It is checked at the neutral
configuration and at random ones, with tolerances :data:`ANGLE_TOL` (rad) and :data:`DIST_TOL` (m).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .exceptions import PatternError

ANGLE_TOL = 1e-6  # rad: |cos| of a right angle, |sin| of a parallel pair
DIST_TOL = 1e-6  # m: distance of each wrist axis from the wrist centre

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


def axes_and_points(model: pin.Model, data: pin.Data, qp: Array,
                    joint_ids: tuple[int, ...]) -> tuple[Array, Array]:
    """Joint axes Z (6, 3) and their origins P (6, 3) in the base frame at ``qp``."""
    pin.computeJointJacobians(model, data, qp)
    Z = np.empty((6, 3))
    P = np.empty((6, 3))
    for k, j in enumerate(joint_ids):
        Z[k] = data.J[3:, model.joints[j].idx_v]
        P[k] = data.oMi[j].translation
    return Z, P


def _line_distance(p: Array, z: Array, x: Array) -> float:
    d = x - p
    return float(np.linalg.norm(d - np.dot(d, z) * z))


def _check_at(Z: Array, P: Array) -> tuple[Array, float]:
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
    pw = np.linalg.lstsq(A, b, rcond=None)[0]
    dist = [_line_distance(P[k], Z[k], pw) for k in (3, 4, 5)]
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
        lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
        hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
        lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
        configs.append(pin.randomConfiguration(model, lo, hi))
    del rng
    wrist_local = None
    a2 = None
    for qp in configs:
        Z, P = axes_and_points(model, data, qp, joint_ids)
        pw, a2_q = _check_at(Z, P)
        local = data.oMi[joint_ids[4]].actInv(pw)
        if wrist_local is None:
            wrist_local, a2 = local, a2_q
        elif (np.linalg.norm(local - wrist_local) > DIST_TOL or abs(a2_q - a2) > DIST_TOL):
            raise PatternError("the wrist centre or a2 changes with the configuration")
    return PumaPattern(tuple(joint_ids), np.asarray(wrist_local), float(a2))


def actuated_joints(model: pin.Model) -> tuple[int, ...]:
    """Ids of the one-DOF joints of ``model`` in chain order (must be six)."""
    ids = tuple(j for j in range(1, model.njoints) if model.joints[j].nv == 1)
    if len(ids) != 6:
        raise PatternError(f"expected 6 one-DOF joints, found {len(ids)}")
    return ids


def from_urdf(path: str | Path, tool_frame: str, name: str | None = None,
              qd_max: NDArray[np.float64] | None = None):
    """Build an :class:`~singav.arm.Arm` from any PUMA-pattern URDF (coordinate-free form).

    Args:
        path: URDF file. tool_frame: name of the tool frame in it. name: robot name
            (default: the URDF's). qd_max: joint velocity limits (rad/s) if the URDF has none.

    Raises:
        PatternError (a ``ValueError``): if the arm does not have the PUMA pattern, saying which
            condition fails and by how much.
        ValueError: if the file or the frame does not exist.
    """
    from .arm import Arm

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no URDF file at {path}")
    model = pin.buildModelFromUrdf(str(path))
    joints = actuated_joints(model)
    pattern = check_pattern(model, joints)
    if qd_max is None and np.any(model.velocityLimit <= 0):
        raise ValueError(f"{path.name} has no velocity limits; pass qd_max")
    return Arm(name or model.name, model, tool_frame, path, qd_max=qd_max, joint_ids=joints,
               pattern=pattern)
