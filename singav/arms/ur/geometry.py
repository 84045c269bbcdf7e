"""UR-pattern arms: detection, constant geometry, error directions and a joint-rate bound.

**singav's extension, not the paper's** (docs/ur.md). A UR-pattern arm has axes 2, 3, 4
parallel (either sense) and axes 5, 6 meeting at the wrist point p_w; the compiled separated
inverse is :func:`singav.arms.ur._kernels.ur_cf_rates`. Notation as there: a = z2,
x⊥ = x - (x·a) a, u2 = (p3 - p2)⊥, u3 = (p4 - p3)⊥, z5p = (z5)⊥, n = (a × z5)/|z5p|.

Joint-rate bound (:func:`ur_rate_bound`; derivation in docs/ur.md, section "Joint-rate
bound"). With B_i ≥ |ρ_i| for every k_i (:func:`singav.reciprocals.peak_reciprocal`), v = |v_e|
(m/s), w = |w| (rad/s) and the constants of :class:`URGeometry`, each step of the kernel is
bounded by the triangle and Cauchy-Schwarz inequalities:

    |v_w| ≤ V_w = v + r_e w                         r_e = |p_e - p_w|
    |q̇1| ≤ t1 = B1 V_w                              (q̇1 = (a·v_w) ρ(D1))
    |w_r| ≤ W_r = w + t1
    |q̇6| ≤ t6 = B3 W_r                              (q̇6 = (w_r·n) ρ(D3))
    |q̇5| ≤ t5 = (W_r + c56 t6)/|z5p|               c56 = max over q5 of |z6·z5p|/|z5p|
    |w_a| ≤ t_a = W_r + |z5·a| t5 + c6a t6          c6a = max over q5 of |z6·a|
    |v_o| ≤ V_o = V_w + R1 t1 + e4 t_a              R1 ≥ distance of p_w from axis 1,
                                                    e4 = |(p_w - p4)⊥|
    |q̇2| ≤ t2 = B2 (|u3|/|u2|) V_o
    |q̇3| ≤ t3 = V_o/|u3| + (1 + |u2|/|u3|) t2
    |q̇4| ≤ t4 = t_a + t2 + t3

with c56 = |z5·z6| |z5p| + sqrt(1 - (z5·z6)²) |z5·a|, c6a = |z5·z6| |z5·a| + sqrt(1 - (z5·z6)²)
|z5p| (z6 turns about z5 with q5 at a fixed angle) and R1 = |z1 × (p2 - p1)| +
hypot(h, |u2| + |u3| + e4), h = a·(p_w - p2). Every quantity is constant over the configuration
space (a, z5 are fixed in link 4, p_w in link 4, p_e in link 6), so the bound holds at every q.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.geometry import ANGLE_TOL, DIST_TOL, REVOLUTE_MODELS
from singav.arms.tolerance import Deviation
from singav.exceptions import PatternError

Array = NDArray[np.float64]



class URGeometry(NamedTuple):
    """The constant geometry of a UR-pattern arm (singav's extension), read at one configuration.

    Attributes:
        pw: wrist point (m, base frame) at the configuration it was read at.
        u2: |u2|, distance between axes 2 and 3 (m).
        u3: |u3|, distance between axes 3 and 4 (m).
        z5p: |z5p| = sin of the angle between z5 and a (1).
        z5a: z5·a (1).
        z56: z5·z6 (1).
        signs: (s2, s3, s4) = sign(z_j·a), +1 or -1.
        e4: |(p_w - p4)⊥|, distance of the wrist point from axis 4 (m).
        r1_max: R1, a bound on the distance of p_w from axis 1 at every configuration (m).
        tool_offset: r_e = |p_e - p_w| (m); NaN when no tool point was given.
        parallel_dev: the model's own deviation from parallel axes 2, 3, 4 (rad).
        wrist_dev: the model's own distance between axes 5 and 6 (m).
    """

    pw: Array
    u2: float
    u3: float
    z5p: float
    z5a: float
    z56: float
    signs: tuple[int, int, int]
    e4: float
    r1_max: float
    tool_offset: float
    parallel_dev: float
    wrist_dev: float


class URModel(NamedTuple):
    """Result of :func:`check_ur_model`.

    Attributes:
        joint_ids: Pinocchio ids of joints 1..6 (those supporting the tool frame).
        frame_id: Pinocchio id of the tool frame (-1 when checked without one).
        wrist_local: the wrist point in joint 5's frame (m).
        geometry: :class:`URGeometry` at the neutral configuration (with the tool point).
        deviations: the model's own deviations from the pattern, the worst over the
            configurations checked (:class:`~singav.arms.tolerance.Deviation`).
    """

    joint_ids: tuple[int, ...]
    frame_id: int
    wrist_local: Array
    geometry: URGeometry
    deviations: tuple[Deviation, ...] = ()


class URDampingLengths(NamedTuple):
    """The two lengths of the default damping rule, UR analogue of the PUMA a2 and L (m).

    Attributes:
        a2: |u2|, the upper arm (distance between axes 2 and 3), divides the elbow rate.
        L: |u3|, the forearm (distance between axes 3 and 4) = max |k2| (docs/ur.md).
    """

    a2: float
    L: float


_HINT = "; singav.from_urdf(..., tolerance=...) accepts a larger deviation"


def _perp(x: Array, a: Array) -> Array:
    return x - (x @ a) * a


def _axes(Z: ArrayLike, P: ArrayLike) -> tuple[Array, Array]:
    Z = _validate.matrix(Z, (6, 3), "Z")
    P = _validate.matrix(P, (6, 3), "P")
    norms = np.linalg.norm(Z, axis=1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > 1e-9)
    if len(bad):
        raise ValueError(f"Z: axis {bad[0] + 1} is not a unit vector (norm {norms[bad[0]]:.12g})")
    return Z, P


def _closest(p5: Array, z5: Array, p6: Array, z6: Array) -> tuple[Array, float, float]:
    """Midpoint of the common perpendicular of two lines, its length and |z5 × z6|."""
    sin56 = float(np.linalg.norm(np.cross(z5, z6)))
    b = float(z5 @ z6)
    w0 = p5 - p6
    d, e = float(z5 @ w0), float(z6 @ w0)
    den = 1.0 - b * b
    if sin56 == 0.0 or den <= 0.0:
        return p5.copy(), math.inf, sin56
    s, t = (b * e - d) / den, (e - b * d) / den
    x5, x6 = p5 + s * z5, p6 + t * z6
    return 0.5 * (x5 + x6), float(np.linalg.norm(x5 - x6)), sin56


def ur_wrist_point(Z: ArrayLike, P: ArrayLike) -> Array:
    """The wrist point p_w (m): midpoint of the common perpendicular of axes 5 and 6.

    Z (6, 3) unit joint axes, P (6, 3) points on them (m), base frame.

    Raises:
        ValueError: on bad shapes or non-unit axes; PatternError if axes 5 and 6 are parallel.
    """
    Z, P = _axes(Z, P)
    pw, _, sin56 = _closest(P[4], Z[4], P[5], Z[5])
    if sin56 <= ANGLE_TOL:
        raise PatternError(f"axes 5 and 6 are parallel (|z5 × z6| = {sin56:.3g}): no wrist point")
    return pw


def check_ur_pattern(Z: ArrayLike, P: ArrayLike, angle_tol: float = ANGLE_TOL,
                     dist_tol: float = DIST_TOL, *, pe: ArrayLike | None = None) -> URGeometry:
    """Check the UR pattern at one configuration and return its constant geometry.

    Conditions (docs/ur.md, "Detection"): axes 2, 3, 4 parallel (|z2 × z3|, |z2 × z4| ≤
    angle_tol, either sense); axes 5 and 6 not parallel (|z5 × z6| > angle_tol) and meeting
    (distance ≤ dist_tol); non-degenerate: |z1 × a| > angle_tol, |z5 × a| > angle_tol,
    |u2| > dist_tol, |u3| > dist_tol. A degenerate arm would be singular at every configuration.

    Args:
        Z: (6, 3) unit joint axes, base frame.
        P: (6, 3) a point on each axis (m).
        angle_tol: tolerance on sines of angles (1).
        dist_tol: tolerance on distances (m).
        pe: the tool point (m), for :attr:`URGeometry.tool_offset` (NaN without it).

    Raises:
        PatternError (a ValueError): naming the failed condition and by how much.
        ValueError: on bad shapes, non-finite entries or non-unit axes.
    """
    Z, P = _axes(Z, P)
    angle_tol = _validate.positive(angle_tol, "angle_tol")
    dist_tol = _validate.positive(dist_tol, "dist_tol")
    a = Z[1]
    devs = []
    for j in (2, 3):
        s = float(np.linalg.norm(np.cross(a, Z[j])))
        ang = math.asin(min(1.0, s))
        if s > angle_tol:
            raise PatternError(
                f"not a UR-pattern arm: axes 2 and {j + 1} are not parallel, off by {ang:.3g} rad"
                f" (tolerance {angle_tol:g}{_HINT})")
        devs.append(ang)
    pw, dist, sin56 = _closest(P[4], Z[4], P[5], Z[5])
    if sin56 <= angle_tol:
        raise PatternError(f"not a UR-pattern arm: axes 5 and 6 are parallel (|z5 × z6| = "
                           f"{sin56:.3g}, tolerance {angle_tol:g})")
    if dist > dist_tol:
        raise PatternError(f"not a UR-pattern arm: axes 5 and 6 do not meet, they pass {dist:.4g}"
                           f" m apart (tolerance {dist_tol:g} m{_HINT})")
    for label, sin_a in (("z1 × a", np.linalg.norm(np.cross(Z[0], a))),
                         ("z5 × a", np.linalg.norm(np.cross(Z[4], a)))):
        if sin_a <= angle_tol:
            raise PatternError(f"degenerate UR-pattern arm: |{label}| = {sin_a:.3g} (≤ "
                               f"{angle_tol:g}):"
                               f" singular at every configuration")
    u2 = _perp(P[2] - P[1], a)
    u3 = _perp(P[3] - P[2], a)
    for label, u in (("u2 (axes 2 and 3)", u2), ("u3 (axes 3 and 4)", u3)):
        nu = float(np.linalg.norm(u))
        if nu <= dist_tol:
            raise PatternError(f"degenerate UR-pattern arm: |{label}| = {nu:.3g} m (≤ {dist_tol:g}"
                               f" m): singular at every configuration")
    z5a, z56 = float(Z[4] @ a), float(Z[4] @ Z[5])
    z5p = float(np.linalg.norm(_perp(Z[4], a)))
    s2, s3, s4 = (1 if float(Z[j] @ a) > 0 else -1 for j in (1, 2, 3))
    signs = (s2, s3, s4)
    e4 = float(np.linalg.norm(_perp(pw - P[3], a)))
    nu2, nu3 = float(np.linalg.norm(u2)), float(np.linalg.norm(u3))
    h = float(a @ (pw - P[1]))
    r1 = float(np.linalg.norm(np.cross(Z[0], P[1] - P[0]))) + math.hypot(h, nu2 + nu3 + e4)
    r_e = math.nan
    if pe is not None:
        r_e = float(np.linalg.norm(_validate.vector(pe, 3, "pe") - pw))
    return URGeometry(pw, nu2, nu3, z5p, z5a, z56, signs, e4, r1, r_e, max(devs), dist)


def check_ur_model(model, tool_frame: str, angle_tol: float = ANGLE_TOL,
                   dist_tol: float = DIST_TOL, n_random: int = 5, seed: int = 0) -> URModel:
    """Check the UR pattern of a Pinocchio model at its neutral and ``n_random`` random q.

    The tool frame must be supported by exactly six one-DOF revolute joints (other joints, such
    as a gripper's, are ignored); :func:`check_ur_joints` must pass on them.

    Raises:
        PatternError: naming the failed condition. ValueError: unknown or ambiguous frame.
    """
    fids = [i for i, f in enumerate(model.frames) if f.name == tool_frame]
    if not fids:
        raise ValueError(f"tool_frame: no frame {tool_frame!r} in the model")
    fid = fids[0]
    if any(model.frames[i].parentJoint != model.frames[fid].parentJoint
           or not model.frames[i].placement.isApprox(model.frames[fid].placement) for i in fids):
        raise ValueError(f"tool_frame: several different frames are named {tool_frame!r}")
    support = [j for j in model.supports[model.frames[fid].parentJoint] if j != 0]
    for j in support:
        _check_revolute(model, j)
    if len(support) != 6:
        raise PatternError(f"not a UR-pattern arm: {len(support)} joints support "
                           f"{tool_frame!r}, expected 6")
    return check_ur_joints(model, tuple(support), angle_tol, dist_tol, n_random, seed,
                           frame_id=fid)


def _check_revolute(model, j: int) -> None:
    jm = model.joints[j]
    if jm.nv != 1 or jm.shortname() not in REVOLUTE_MODELS:
        raise PatternError(f"not a UR-pattern arm: joint {model.names[j]!r} "
                           f"({jm.shortname()}) is not a one-DOF revolute joint")


def check_ur_joints(model, joint_ids: tuple[int, ...], angle_tol: float = ANGLE_TOL,
                    dist_tol: float = DIST_TOL, n_random: int = 5, seed: int = 0, *,
                    frame_id: int | None = None) -> URModel:
    """Check the UR pattern on six given joints at the neutral and ``n_random`` random q.

    Random angles are uniform within each joint's limits clipped to [-π, π]; the other joints
    of the model stay at the neutral. :func:`check_ur_pattern` must pass at every
    configuration checked and the geometry (|u2|, |u3|, |z5p|, z5·a, z5·z6, signs, e4, the
    wrist point in joint 5's frame, and the tool offset if ``frame_id`` is given) must not
    change between them (within the tolerances).

    Args:
        model: the Pinocchio model.
        joint_ids: the ids of joints 1..6, base to tool.
        angle_tol: as :func:`check_ur_pattern` (1).
        dist_tol: as :func:`check_ur_pattern` (m).
        n_random: how many random configurations besides the neutral.
        seed: the seed of the random configurations.
        frame_id: the tool frame, or None (then :attr:`URGeometry.tool_offset` is NaN and
            :attr:`URModel.frame_id` is -1).

    Raises:
        PatternError: naming the failed condition.
    """
    import pinocchio as pin

    from singav.arms.geometry import axes_and_points, pinocchio_configuration

    ids = tuple(int(j) for j in joint_ids)
    if len(ids) != 6:
        raise PatternError(f"not a UR-pattern arm: {len(ids)} joints given, expected 6")
    for j in ids:
        _check_revolute(model, j)
    data = model.createData()
    rng = np.random.default_rng(seed)
    configs = [pin.neutral(model)]
    for _ in range(n_random):
        q = np.empty(6)
        for k, j in enumerate(ids):
            jm = model.joints[j]
            lo, hi = -np.pi, np.pi
            if jm.nq == 1:  # continuous joints (cos, sin) have no limits
                lo = max(float(model.lowerPositionLimit[jm.idx_q]), -np.pi)
                hi = min(float(model.upperPositionLimit[jm.idx_q]), np.pi)
            q[k] = rng.uniform(lo, hi) if lo < hi else lo
        configs.append(pinocchio_configuration(model, ids, q))
    ref = ref_local = None
    worst = [0.0, 0.0]  # parallel axes 2-4 (rad), axes 5 and 6 meeting (m)
    reach = 0.0
    for q_pin in configs:
        Z, P = axes_and_points(model, data, q_pin, ids)
        pe = None
        if frame_id is not None:
            pin.updateFramePlacements(model, data)
            pe = data.oMf[frame_id].translation
        g = check_ur_pattern(Z, P, angle_tol, dist_tol, pe=pe)
        worst = [max(worst[0], g.parallel_dev), max(worst[1], g.wrist_dev)]
        local = data.oMi[ids[4]].actInv(g.pw)
        if ref is None:
            ref, ref_local = g, local
            # lengths vary with the configuration by up to the angle deviation times the reach
            reach = float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)))
            continue
        _check_constant(g, ref, frame_id is not None, dist_tol + angle_tol * reach, angle_tol)
        if np.linalg.norm(local - ref_local) > dist_tol:
            raise PatternError("not a UR-pattern arm: the wrist point moves in joint 5's frame")
    if ref is None:  # pragma: no cover - the neutral configuration is always checked
        raise PatternError("not a UR-pattern arm: no configuration checked")
    devs = (Deviation("axes 2, 3, 4 parallel", worst[0], "rad"),
            Deviation("axes 5 and 6 meeting", worst[1], "m"))
    return URModel(ids, -1 if frame_id is None else int(frame_id), np.asarray(ref_local), ref,
                   devs)


def _check_constant(g: URGeometry, ref: URGeometry, with_tool: bool, len_tol: float,
                    angle_tol: float) -> None:
    """The constants of the pattern equal at two configurations (lengths to ``len_tol`` m,
    cosines to ``angle_tol``) and the senses of axes 2-4 too.
    """
    lengths = ("u2", "u3", "e4") + (("tool_offset",) if with_tool else ())
    for name in lengths + ("z5p", "z5a", "z56"):
        tol = len_tol if name in lengths else angle_tol
        if abs(getattr(g, name) - getattr(ref, name)) > tol:
            raise PatternError(f"not a UR-pattern arm: {name} changes with the configuration"
                               f" ({getattr(ref, name):.6g} then {getattr(g, name):.6g})")
    if g.signs != ref.signs:
        raise PatternError("not a UR-pattern arm: the senses of axes 2-4 change")


def ur_error_directions(Z: ArrayLike, P: ArrayLike, pw: ArrayLike,
                        pe: ArrayLike | None = None) -> Array:
    """The three twist directions that the damped factors lose (docs/ur.md; singav's extension).

    Rows (each a twist [v; w] at the tool point pe, base frame; at pw when pe is None):
    shoulder [a; 0] (linear, along axes 2-4), elbow [û3; 0] (linear, along the forearm
    u3 = (p4 - p3)⊥), wrist [n × (pe - pw); n] (the rotation about the line through p_w along
    n = a × z5/|z5p|). The first two are unit; the third has unit angular part. With damped
    factors the twist error J q̇ - twist = -Σ η_i c_i d_i with c1 = a·v_w, c2 = v_o·û3,
    c3 = w_r·n (the kernel's intermediate quantities; η_i = 1 - k_i ρ_i).

    Raises:
        ValueError: on bad shapes, non-finite entries or non-unit axes.
    """
    Z, P = _axes(Z, P)
    pw = _validate.vector(pw, 3, "pw")
    pe = pw if pe is None else _validate.vector(pe, 3, "pe")
    a = Z[1]
    u3 = _perp(P[3] - P[2], a)
    z5p = _perp(Z[4], a)
    n = np.cross(a, Z[4]) / np.linalg.norm(z5p)
    d = np.zeros((3, 6))
    d[0, :3] = a
    d[1, :3] = u3 / np.linalg.norm(u3)
    d[2, :3] = np.cross(n, pe - pw)
    d[2, 3:] = n
    return d


def ur_rate_bound(twist: ArrayLike, B: ArrayLike, geometry: URGeometry) -> Array:
    """Per-joint bound (rad/s) on |q̇_i| at every configuration (module docstring; docs/ur.md).

    Args:
        twist: (6,) the tool twist [v; w] (m/s, rad/s); only |v| and |w| enter.
        B: (3,) reciprocal bounds B_i ≥ |ρ_i(k)| for every k (1/m, 1/m, 1), e.g.
            :func:`singav.reciprocals.peak_reciprocal` of each (ε_i, λ0_i).
        geometry: from :func:`check_ur_pattern` with the tool point, or :func:`check_ur_model`.

    Raises:
        ValueError: if B is not finite and ≥ 0 (the exact reciprocal has no bound), or the
            geometry has no tool offset.
    """
    twist = _validate.vector(twist, 6, "twist")
    B = _validate.vector(B, 3, "B")
    if np.any(B < 0):
        raise ValueError(f"B must be ≥ 0, got {B}")
    g = geometry
    if not math.isfinite(g.tool_offset):
        raise ValueError("geometry has no tool offset: pass pe to check_ur_pattern")
    B1, B2, B3 = (float(b) for b in B)
    v, w = math.hypot(*twist[:3]), math.hypot(*twist[3:])
    s56 = math.sqrt(max(0.0, 1.0 - g.z56 * g.z56))
    c56 = abs(g.z56) * g.z5p + s56 * abs(g.z5a)
    c6a = abs(g.z56) * abs(g.z5a) + s56 * g.z5p
    vw = v + g.tool_offset * w
    t1 = B1 * vw
    wr = w + t1
    t6 = B3 * wr
    t5 = (wr + c56 * t6) / g.z5p
    ta = wr + abs(g.z5a) * t5 + c6a * t6
    vo = vw + g.r1_max * t1 + g.e4 * ta
    t2 = B2 * (g.u3 / g.u2) * vo
    t3 = vo / g.u3 + (1.0 + g.u2 / g.u3) * t2
    t4 = ta + t2 + t3
    return np.array([t1, t2, t3, t4, t5, t6])


def ur_damping_lengths(geometry: URGeometry) -> URDampingLengths:
    """The UR analogue (a2, L) = (|u2|, |u3|) of the PUMA lengths of the default damping rule.

    The elbow rate is |q̇2| ≤ B2 (|u3|/|u2|) |v_o| (:func:`ur_rate_bound`), as the PUMA
    |thd2| ≤ B2 (L/a2) |v'|; see docs/ur.md, "Default damping" (singav's extension).
    """
    return URDampingLengths(geometry.u2, geometry.u3)
