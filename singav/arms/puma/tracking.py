"""Closed-form IK tracking of the PUMA DH family: one continuous branch of eq. (5).

:func:`track_closed_form` follows a sampled path of tool poses on one branch of the closed-form
IK (docs/scenarios.md): the arm branch (joints 1-3) by continuity with the previous sample
(a near tie, where the two elbow solutions merge at k2 = 0, broken by the remembered signs of
k1 and k2, so a path tangent to the boundary keeps its elbow branch), the wrist solution by
continuity of the signed th5 (so a th5 = 0 crossing keeps th4 continuous instead of jumping
families), free angles (th1 on axis 1, th4 at s5 = 0) continued from the previous samples; each
joint is moved to the 2π image nearest the previous sample that fits the limits
(:func:`singav.arms.tracking.limit_shift`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from singav.arms.puma import kinematics
from singav.arms.puma._kernels import singular_factors
from singav.arms.puma.kinematics import DH
from singav.arms.tracking import TrackingFailure, limit_shift
from singav.exceptions import UnreachablePose
from singav.spatial import rot_x, rot_y, rot_z

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]

_SIGN_TOL = 1e-7  # |k| (m) above which a factor's sign is remembered for branch tie-breaks
_WRIST_FREE = 1e-8  # |s5| under which th4 is taken from the prediction (only th4 + th6 defined)


def _wrist_given_th4(R3t_R: Array, th4: float) -> tuple[float, float]:
    """(th5, th6) that best realise 3R6 = ``R3t_R`` with th4 fixed (exact where s5 → 0).

    With A4 = Rx(-90°) Rz(th4): A4ᵀ 3R6 = Ry(-th5) Rz(th6).
    """
    M = (rot_x(-math.pi / 2) @ rot_z(th4)).T @ R3t_R
    th5 = math.atan2(-M[0, 2], M[2, 2])
    N = rot_y(th5) @ M
    return th5, math.atan2(N[1, 0], N[0, 0])


def _wrapf(x: float) -> float:
    return math.pi - (math.pi - x) % (2.0 * math.pi)


def _select(dh: DH, sols: Array, prev: Array, pred: Array, R: Array,
            signs: list[float]) -> Array:
    """One sample of :func:`track_ik`: the candidate continuing the previous ones."""
    # arm branch: nearest in joints 1-3; a near tie (the two elbow solutions merge at k2 = 0)
    # is broken by the remembered signs of k1, k2, so a tangent touch keeps its branch.
    p0, p1, p2 = float(prev[0]), float(prev[1]), float(prev[2])
    arms: list[tuple[float, int]] = []
    for i, s in enumerate(sols):
        arms.append((math.sqrt(_wrapf(s[0] - p0) ** 2 + _wrapf(s[1] - p1) ** 2
                               + _wrapf(s[2] - p2) ** 2), i))
    dmin = min(a[0] for a in arms)
    near = [a for a in arms if a[0] <= 1.5 * dmin + 1e-12]
    if len({(round(sols[i][0], 9), round(sols[i][1], 9), round(sols[i][2], 9))
            for _, i in near}) > 1:
        def mismatch(i: int) -> int:
            k = singular_factors(dh.a1, dh.a2, dh.a3, dh.d4, sols[i][1], sols[i][2], 0.0)
            return sum(1 for j in (0, 1) if signs[j] != 0.0 and k[j] * signs[j] < 0.0)
        best = min(near, key=lambda a: (mismatch(a[1]), a[0]))[1]
    else:
        best = min(near)[1]
    qa = sols[best][:3]
    wrists = [s[3:] for s in sols if abs(_wrapf(s[0] - qa[0])) + abs(_wrapf(s[1] - qa[1]))
              + abs(_wrapf(s[2] - qa[2])) <= 1e-9]
    # wrist: continuity of the signed th5 (predicted linearly), then of th4
    p3, p4 = float(pred[3]), float(pred[4])
    qw = min(wrists, key=lambda w: (round(abs(_wrapf(w[1] - p4)), 12), abs(_wrapf(w[0] - p3))))
    if abs(math.sin(qw[1])) < _WRIST_FREE:  # th4 ill-defined: continue it, re-solve th5, th6
        th5, th6 = _wrist_given_th4(kinematics.r03(qa).T @ R, p3)
        qw = np.array([p3, th5, th6])
    return np.concatenate([qa, qw])


def track_closed_form(arm: Arm, dh: DH, rotations: Array, positions: Array,
                      q0: Array) -> Array:
    """Joint path (N, 6) following the poses (R (N, 3, 3), p (N, 3) m) from ``q0`` (rad) on
    one closed-form IK branch of the DH table ``dh`` (module docstring).

    Raises:
        TrackingFailure: at the first sample that is out of reach or off the limits on the
            branch.
    """
    n = len(positions)
    Q = np.empty((n, 6))
    prev, prev2 = q0, q0
    C, free = kinematics.ik_candidates(dh, rotations, positions)
    k = singular_factors(dh.a1, dh.a2, dh.a3, dh.d4, q0[1], q0[2], q0[4])
    signs = [math.copysign(1.0, k[j]) if abs(k[j]) > _SIGN_TOL else 0.0 for j in (0, 1)]
    for i in range(n):
        pred = prev + (prev - prev2)
        try:
            if free[i]:
                sols = arm.ik(pin.SE3(rotations[i], positions[i]), prev)
            else:
                sols = C[i][~np.isnan(C[i, :, 0])]
            if len(sols) == 0:
                raise UnreachablePose("pose out of reach")
            q = limit_shift(arm, _select(dh, sols, prev, pred, rotations[i], signs), prev)
            k = singular_factors(dh.a1, dh.a2, dh.a3, dh.d4, q[1], q[2], q[4])
            for j in (0, 1):
                if abs(k[j]) > _SIGN_TOL:
                    signs[j] = math.copysign(1.0, k[j])
        except UnreachablePose as exc:
            raise TrackingFailure(i, str(exc)) from None
        Q[i] = q
        prev2, prev = prev, q
    return Q
