"""Teleoperation streams: a commanded twist sampled from an operator's device, integrated.

A stream scenario is not a straight line: the operator commands a tool twist
``[v; w]`` (m/s, rad/s; tool point, base frame) that changes over time, and the pose the
stream asks for is the integral of that twist from the start pose. singav stores a stream as
its keyframes — times t_k (s) and twists ξ_k — and interpolates the twist linearly between
them (as a device's rate-limited output); :func:`stream_trajectory` samples it every dt and
integrates the pose exactly per step (``p += v dt``, ``R = exp3(w dt) R``), giving a
:class:`~singav.experiments.trajectory.Trajectory` that the closed loop follows with the same
pose feedback as a line, and whose poses the reference IK tracks. singav's own construction,
not the paper's.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.experiments.trajectory import Trajectory, pose_coordinates

Array = NDArray[np.float64]


def stream_twists(knots: ArrayLike, twists: ArrayLike, t: ArrayLike) -> Array:
    """The twist (N, 6) at the times ``t`` (s), linear between the keyframes (``knots`` (K,)
    increasing s, ``twists`` (K, 6)), held at the last one after it.
    """
    knots = np.asarray(knots, float)
    twists = _validate.batch(twists, 6, "twists")
    if knots.ndim != 1 or len(knots) != len(twists) or len(knots) < 2 or np.any(
            np.diff(knots) <= 0):
        raise ValueError("knots must be increasing times (s), one per twist, at least two")
    t = np.asarray(t, float)
    return np.column_stack([np.interp(t, knots, twists[:, i]) for i in range(6)])


def stream_trajectory(start: pin.SE3, knots: ArrayLike, twists: ArrayLike,
                      dt: float) -> Trajectory:
    """The pose path of the stream from the pose ``start`` over [knots[0], knots[-1]] (s),
    sampled every ``dt`` (s; the span / dt an integer to 1e-9).
    """
    knots = np.asarray(knots, float)
    span = float(knots[-1] - knots[0])
    n = span / dt
    if abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise ValueError(f"the stream's span {span!r} s must be a multiple of dt = {dt!r} s")
    t = knots[0] + np.arange(int(round(n)) + 1) * dt
    tw = stream_twists(knots, twists, t)
    N = len(t)
    R, P = np.empty((N, 3, 3)), np.empty((N, 3))
    R[0], P[0] = start.rotation, start.translation
    for i in range(1, N):  # the twist held over each step: exact for a constant twist
        P[i] = P[i - 1] + tw[i - 1, :3] * dt
        R[i] = pin.exp3(tw[i - 1, 3:] * dt) @ R[i - 1]
    x = np.array([pose_coordinates(pin.SE3(R[i], P[i])) for i in range(N)])
    s = (t - t[0]) / span
    xd = np.gradient(x, t, axis=0)
    return Trajectory(t - t[0], s, np.full(N, 1.0 / span), x, xd, R, P, tw)
