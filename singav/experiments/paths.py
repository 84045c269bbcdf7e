"""Straight lines through (or near) a chosen singular configuration of any arm.

singav's own construction (not the paper's): the paper's lines are fixed poses; here a user picks
a singular configuration ``q*`` of any supported arm (DH or URDF) and gets a
:class:`~singav.experiments.trajectory.StraightLine` that passes the tool pose fk(q*) at t*, or
misses it by a given amount of the factor that vanishes at q*.

Miss distance, in the unit of that factor (eq. (14) for the PUMA pattern):

* k1 (shoulder, m): the wrist centre's distance term from axis 1;
* k2 (elbow, m): the elbow's distance from the stretched (or folded) configuration, along the
  lever hypot(a3, d4); the stretched elbow bounds the workspace, so by default such a line ends
  there (t* = tf), arriving along the singular direction from inside;
* k3 (wrist, 1): sin θ5 = |z4 × z6|, the sine of the angle between axes 4 and 6.

(URDF arms: the same factors of their family, in ``arm.family.factor_units``.) ``miss`` is
the minimum of |k| along the line. The line is moved off fk(q*) along the arm's
singular direction at q* (the tool twist direction the Jacobian loses there, its last left
singular vector), by the amount that makes min |k| equal ``miss`` to a relative 1e-8 (secant
steps on that amount; the minimum found by a grid and golden-section search near t*).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate, spatial
from singav.arms.arm import Arm
from singav.exceptions import UnreachablePose
from singav.experiments.trajectory import StraightLine, pose_coordinates, trapezoid

Array = NDArray[np.float64]

_FACTORS = ("k1", "k2", "k3")
#: |k| (in the factor's unit) under which a configuration counts as singular.
SINGULAR_TOL = 1e-9
_H = 1e-6  # finite-difference step (rad) of the factor gradient
#: Relative tolerance of min |k| = miss, and the secant steps allowed to reach it.
MISS_TOL = 1e-8
MISS_ITERATIONS = 40
#: Joint motion (rad) of q_star off q_singular above which :class:`SingularLine` says why.
MOVED_NOTE = 0.1


class SingularLine(NamedTuple):
    """A line through (or near) a singular configuration, ready for a simulation.

    Attributes:
        line: the straight line in eq. (4) pose coordinates.
        q0: joint angles (rad) at t = 0 on the branch that reaches q* at t* (start of a
            closed loop or of :func:`~singav.experiments.trajectory.track_ik`).
        t_star: time (s) where the line passes fk(q*) (or its nearest approach).
        factor: index (0, 1, 2 for k1, k2, k3) of the factor that vanishes at q*.
        miss: min |k| along the line, in the factor's unit (0: through q*).
        q_star: the configuration (rad) on the line at t*.
        moved: max over the joints of |q_star - q_singular| (rad, wrapped to (-π, π]): 0 for a
            line through q*; for a near miss, how far the configuration on the line moved off
            the one given (:data:`MOVED_NOTE` and ``note``).
        note: why q_star differs from q_singular by more than :data:`MOVED_NOTE` rad, naming
            the joints; "" otherwise.
    """

    line: StraightLine
    q0: Array
    t_star: float
    factor: int
    miss: float
    q_star: Array
    moved: float = 0.0
    note: str = ""


def _pose_jacobian(arm: Arm, q: Array) -> Array:
    """D x / d q of the eq. (4) coordinates x = (alpha, beta, gamma, P) (6 x 6)."""
    J = arm.jacobian(q)
    e = spatial.euler_zyx(arm.fk(q).rotation)
    E = spatial.euler_rate_matrix(e)
    if abs(np.linalg.det(E)) < 1e-9:
        raise ValueError("the tool orientation at q_singular is at the Euler-angle "
                         "singularity cos(beta) = 0; give the line's direction explicitly")
    return np.vstack([np.linalg.solve(E, J[3:]), J[:3]])


def _factor_gradient(arm: Arm, q: Array, j: int) -> Array:
    g = np.empty(6)
    for i in range(6):
        d = np.zeros(6)
        d[i] = _H
        g[i] = (arm.factors(q + d)[j] - arm.factors(q - d)[j]) / (2.0 * _H)
    return g


def _line(x_star: Array, D: Array, s_star: float, tf: float, ts: float) -> StraightLine:
    return StraightLine(x_star - s_star * D, x_star + (1.0 - s_star) * D, tf, ts)


def _walk(arm: Arm, line: StraightLine, s_from: float, s_to: float, q: Array,
          n: int) -> Array:
    """Configuration at ``s_to`` continuing ``q`` (at ``s_from``) in ``n`` IK steps."""
    for s in np.linspace(s_from, s_to, n + 1)[1:]:
        x = line.x_at_s(s)
        q = arm.ik_nearest(pin.SE3(spatial.rotation_zyx(x[:3]), x[3:]), q)
    return q


def _min_abs_factor(arm: Arm, line: StraightLine, s_star: float, q_star: Array, j: int,
                    half: float = 0.05, n: int = 10) -> float:
    """Min |k_j| along ``line`` for s within ``half`` of s* (grid, then golden section)."""
    def k_at(s: float, q_ref: Array) -> tuple[float, Array]:
        x = line.x_at_s(s)
        q = arm.ik_nearest(pin.SE3(spatial.rotation_zyx(x[:3]), x[3:]), q_ref)
        return abs(float(arm.factors(q)[j])), q

    grid = np.clip(np.linspace(-half, half, 2 * n + 1) + s_star, 0.0, 1.0)
    vals = np.empty(len(grid))
    qs: list[Array] = [q_star] * len(grid)
    vals[n], qs[n] = k_at(grid[n], q_star)
    for side in (1, -1):
        q = qs[n]
        for i in range(n + side, n + side * (n + 1), side):
            vals[i], q = k_at(grid[i], q)
            qs[i] = q
    i = int(np.argmin(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    qr = qs[i]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    best = vals[i]
    for _ in range(32):
        c, d = b - g * (b - a), a + g * (b - a)
        kc, _ = k_at(c, qr)
        kd, _ = k_at(d, qr)
        best = min(best, kc, kd)
        if kc < kd:
            b = d
        else:
            a = c
    return best


def line_through(arm: Arm, q_singular: ArrayLike, direction: ArrayLike | None = None,
                 miss: float = 0.0, tf: float = 10.0, ts: float = 1.0, *,
                 t_star: float | None = None, span: float = 0.5) -> SingularLine:
    """A straight line through (``miss`` = 0) or near a singular configuration of ``arm``.

    Args:
        arm: any supported arm (DH or URDF).
        q_singular: joint angles (rad) where one factor vanishes (|k| ≤ 1e-9 in its unit),
            e.g. from :meth:`singav.Arm.configuration_with_factors` or θ5 = 0.
        direction: the pose-coordinate displacement x_e - x_0 over the whole line (rad, m;
            eq. (4) order alpha, beta, gamma, Px, Py, Pz). Default: the tool motion of a
            joint motion of ``span`` rad along the gradient of the vanishing factor (to first
            order at q*), so the line crosses the singularity transversally; for k2 the
            singular direction times ``span`` times the lever (the family's sizing ``L``), the
            line ending at q*. A shoulder singularity of an arm with an offset d3 ≠ 0 is the
            cylinder r = |d3| about axis 1: give a direction tangent to it.
        miss: min |k| wanted along the line, in the factor's unit (module docstring); 0 for a
            line through fk(q*). Must be < 1 for k3.
        tf: duration (s) of the trapezoid.
        ts: acceleration time (s) of the trapezoid (0 < 2 ts ≤ tf).
        t_star: time (s) of the passage, in [0, tf]; default tf / 2 (tf for k2).
        span: size (rad) of the default direction's joint motion.

    Returns:
        The line, its start configuration q0 on the branch through q* (IK continued from q*
        back to t = 0), t*, the factor, the miss, the configuration on the line at t*, and
        how far (and why) it moved off ``q_singular`` (a near miss at a wrist singularity
        turns joints 4 and 6 by up to about π/2; ``moved``, ``note``).

    Raises:
        ValueError: if q_singular is not singular, or an argument is out of range (named).
        UnreachablePose: if the line leaves the workspace on the branch of q*.
    """
    q = _validate.angles(q_singular, "q_singular").copy()
    j, miss, span, t_star, s_star, boundary = _line_settings(arm, q, direction, miss, tf, ts,
                                                             t_star, span)
    D = _line_direction(arm, q, j, direction, boundary, span, s_star, tf, ts)
    T_star = arm.fk(q)
    x_star = pose_coordinates(T_star)
    line, q_line = _line(x_star, D, s_star, tf, ts), q
    if miss > 0.0:
        line, q_line = _missed_line(arm, q, j, D, miss, s_star, tf, ts)
    try:
        q0 = _walk(arm, line, s_star, 0.0, q_line, max(20, int(200 * s_star)))
        _walk(arm, line, s_star, 1.0, q_line, max(20, int(200 * (1.0 - s_star))))
    except UnreachablePose as exc:
        raise UnreachablePose(f"{arm.name}: the line leaves the workspace (or the joint "
                              f"limits) on the branch of q_singular: {exc}") from None
    moved, note = _moved(q, q_line, j)
    return SingularLine(line, q0, t_star, j, miss, q_line, moved, note)


def _moved(q: Array, q_line: Array, j: int) -> tuple[float, str]:
    """How far the configuration on a near-miss line moved off ``q_singular`` (the fields
    ``moved`` and ``note`` of :class:`SingularLine`).
    """
    dq = np.abs(spatial.wrap(q_line - q))
    moved = float(dq.max())
    if moved <= MOVED_NOTE:
        return moved, ""
    joints = ", ".join(str(i + 1) for i in np.flatnonzero(dq > MOVED_NOTE))
    i = int(np.argmax(dq))
    return moved, (
        f"q_star moved {moved:.3g} rad off q_singular (joint {i + 1}: {q[i]:.3g} -> "
        f"{q_line[i]:.3g} rad; joints moved by more than {MOVED_NOTE:g} rad: {joints}): a "
        f"line missing the {_FACTORS[j]} singularity is moved off fk(q_singular) along the "
        "tool twist the Jacobian loses there, a pose the arm reaches near q_singular only "
        "with those joints turned (at a wrist, its bend axis turns towards the lost "
        "rotation); miss = 0 gives a line through q_singular itself")


def _line_settings(arm: Arm, q: Array, direction: ArrayLike | None, miss: float, tf: float,
                   ts: float, t_star: float | None, span: float,
                   ) -> tuple[int, float, float, float, float, bool]:
    """The checked settings of :func:`line_through`.

    Returns (factor index j, miss, span, t*, s*, whether the line ends at the elbow's
    boundary).
    """
    k = np.asarray(arm.factors(q), dtype=float)
    j = int(np.argmin(np.abs(k)))
    if abs(k[j]) > SINGULAR_TOL:
        raise ValueError(f"q_singular is not singular: factors [k1, k2, k3] = "
                         f"{np.array2string(k, precision=4)}, none within {SINGULAR_TOL:g}")
    miss = float(miss)
    if not (math.isfinite(miss) and miss >= 0.0):
        raise ValueError(f"miss must be finite and >= 0, got {miss!r}")
    if j == 2 and miss >= 1.0:
        raise ValueError(f"miss must be < 1 for k3 = sin th5, got {miss!r}")
    span = _validate.positive(span, "span")
    trapezoid(0.0, tf, ts)  # validates tf, ts
    boundary = j == 1 and direction is None  # the elbow: a workspace boundary, the line ends
    if t_star is None:
        t_star = float(tf) if boundary else 0.5 * float(tf)
    t_star = float(t_star)
    if not (math.isfinite(t_star) and 0.0 <= t_star <= tf):
        raise ValueError(f"t_star must be within [0, tf] = [0, {tf}], got {t_star!r}")
    s_star = float(trapezoid(np.array([t_star]), tf, ts).s[0])
    return j, miss, span, t_star, s_star, boundary


def _line_direction(arm: Arm, q: Array, j: int, direction: ArrayLike | None, boundary: bool,
                    span: float, s_star: float, tf: float, ts: float) -> Array:
    """The displacement x_e - x_0 of :func:`line_through` (its ``direction`` argument)."""
    if boundary:  # arrive along the lost direction u (radial at a stretched elbow)
        u = np.linalg.svd(arm.jacobian(q))[0][:, 5]
        _pose_jacobian(arm, q)  # refuses the Euler-angle singularity
        E = spatial.euler_rate_matrix(spatial.euler_zyx(arm.fk(q).rotation))
        D = span * arm.family.sizing(arm).L * np.r_[np.linalg.solve(E, u[3:]), u[:3]]
        x_s = pose_coordinates(arm.fk(q))
        for sign in (1.0, -1.0):  # the side the workspace is on
            ln = _line(x_s, sign * D, s_star, tf, ts)
            try:
                _walk(arm, ln, s_star, 0.0, q, 20)
            except UnreachablePose:
                continue
            D = sign * D
            break
    elif direction is None:
        g = _factor_gradient(arm, q, j)
        ng = float(np.linalg.norm(g))
        if ng == 0.0:
            raise ValueError(f"factor {_FACTORS[j]} does not change with the joints at "
                             "q_singular; give the direction")
        D = span * (_pose_jacobian(arm, q) @ (g / ng))
    else:
        D = _validate.vector(direction, 6, "direction").copy()
    if not np.linalg.norm(D) > 0.0:
        raise ValueError("direction must be non-zero")
    return D


def _missed_line(arm: Arm, q: Array, j: int, D: Array, miss: float, s_star: float, tf: float,
                 ts: float) -> tuple[StraightLine, Array]:
    """The line of direction D moved off fk(q*) until its min |k_j| = ``miss``.

    It moves along the lost twist direction, by secant steps in a bracket; returns the line
    and the configuration at s* on it.
    """
    T_star = arm.fk(q)
    x_star = pose_coordinates(T_star)
    u = np.linalg.svd(arm.jacobian(q))[0][:, 5]  # the lost tool twist direction [v; w]
    try:  # its sign: the side the workspace is on (either side for a wrist or shoulder)
        arm.ik_nearest(pin.exp6(pin.Motion(miss * u)) * T_star, q)
    except UnreachablePose:
        u = -u

    def shifted(delta: float) -> tuple[StraightLine, Array]:
        X = pin.exp6(pin.Motion(delta * u)) * T_star
        x = pose_coordinates(X)
        x[:3] = x_star[:3] + spatial.wrap(x[:3] - x_star[:3])
        return _line(x, D, s_star, tf, ts), arm.ik_nearest(X, q)

    def miss_of(delta: float) -> float:
        ln, qd = shifted(delta)
        return _min_abs_factor(arm, ln, s_star, qd, j)

    # secant steps kept inside a bracket [lo, hi] of f(delta) = min |k| - miss
    lo, f_lo, hi = 0.0, -miss, miss
    f_hi = miss_of(hi) - miss
    while f_hi < 0.0:
        lo, f_lo, hi = hi, f_hi, 2.0 * hi
        if hi > 1.0:
            raise ValueError(f"miss = {miss!r} is not reached by moving the line off "
                             "q_singular along its singular direction")
        f_hi = miss_of(hi) - miss
    delta = hi
    for _ in range(MISS_ITERATIONS):
        delta = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        if not lo < delta < hi:
            delta = 0.5 * (lo + hi)
        f = miss_of(delta) - miss
        if abs(f) <= MISS_TOL * miss:
            break
        if f < 0.0:
            lo, f_lo = delta, f
        else:
            hi, f_hi = delta, f
    else:
        raise ValueError(f"miss = {miss!r}: no line found with min |k| within "
                         f"{MISS_TOL:g} of it")
    return shifted(delta)
