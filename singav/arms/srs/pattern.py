"""SRS-pattern detection on a Pinocchio model and the arm's geometry in the canonical convention.

**singav's own extension, not the paper's** (docs/srs.md, "Detection"). An SRS arm has seven
revolute joints on the path to the tool frame with

* a spherical shoulder: axes 1, 2, 3 meet at one point S;
* an elbow: axis 4 meets the upper arm (axis 3) at E, and the forearm (axis 5) passes through E;
* a spherical wrist: axes 5, 6, 7 meet at one point W;
* adjacent axes perpendicular (1⊥2, 2⊥3, 3⊥4, 4⊥5, 5⊥6, 6⊥7): axis 4 ⊥ the upper arm and the
  forearm;
* non-degenerate lengths: d_se = |E - S| and d_ew = |W - E| above the distance tolerance, and
  |d_se - d_ew| too (|W - S| ≥ |d_se - d_ew| divides the shoulder rates).

The geometry is rigid (each axis is fixed in the link before it), so the conditions are checked
at the neutral configuration; the extracted canonical model (:mod:`singav.arms.srs.kinematics`,
eq. 1) is then compared with Pinocchio's forward kinematics at random configurations.

Extraction (docs/srs.md, eq. 4), at q = 0 with a_i the URDF's joint axes (positive senses):
z3 = (E - S)/d_se and z5 = (W - E)/d_ew fix s3 = sign(a3·z3), s5 = sign(a5·z5); the base frame
R_b = [a2 × a1, a2, a1] (s1 = s2 = +1, o1 = 0); then o2, ..., o6 follow one joint at a time from
R_0,i-1ᵀ (the next axis), each remaining free sign s4, s6, s7 chosen so that |o_i| ≤ π/2
(o = 0 and s = (1, 1, 1, -1, 1, 1, 1) on the iiwa URDF); o7 = 0, offsets below
:data:`OFFSET_ROUNDING` are set to 0, and the tool frame (t, R_t) is read in the canonical
link-7 frame.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from singav import _validate
from singav.arms.geometry import REVOLUTE_MODELS, pinocchio_configuration
from singav.arms.srs import kinematics as K
from singav.exceptions import PatternError

Array = NDArray[np.float64]

#: Default tolerances of the SRS checks: |cos| of a right angle (rad) and the distance between
#: axes that must meet (m). Tight on purpose: the closed forms assume the pattern exactly, and a
#: deviation δ gives errors of order δ·cond(J) (the shipped URDF deviates by < 1e-15).
ANGLE_TOL = 1e-9
DIST_TOL = 1e-9
#: Random configurations at which the canonical model is compared with Pinocchio.
N_VERIFY = 20
#: Offsets |o_i| below this (rad) are taken as 0: they are the rounding of π/2 in a URDF's rpy
#: (6e-17 rad on the iiwa), not zero poses, and would keep factor values below ~1e-16 (such as
#: an exact sin θ2 = 0 at q2 = 0) from being reached through q.
OFFSET_ROUNDING = 1e-15


class SRSGeometry(NamedTuple):
    """An SRS arm in the canonical convention (docs/srs.md, eq. 1; singav's own extension).

    Attributes:
        base_rotation: (3, 3) R_b, the canonical base frame {0} in the URDF root (z0 = axis 1).
        shoulder: (3,) S in the root (m).
        d_se: upper arm |E - S| (m).
        d_ew: forearm |W - E| (m).
        signs: (7,) s_i = ±1, θ_i = s_i q_i + o_i.
        offsets: (7,) o_i (rad).
        tool_offset: (3,) t, the tool point from W in the canonical link-7 frame (m).
        tool_rotation: (3, 3) R_t, the tool frame in the canonical link-7 frame.
        joint_ids: Pinocchio ids of joints 1..7 (empty when built from numbers).
        frame_id: Pinocchio id of the tool frame (-1 when built from numbers).
        angle_dev: the model's own largest |cos| between adjacent axes (rad).
        dist_dev: the model's own largest distance between axes that must meet (m).
        constants: the geometry array of the compiled kinematics (:mod:`~singav.arms.srs.
            kinematics`, :data:`~singav.arms.srs.kinematics.GEOM_SIZE` entries).
    """

    base_rotation: Array
    shoulder: Array
    d_se: float
    d_ew: float
    signs: Array
    offsets: Array
    tool_offset: Array
    tool_rotation: Array
    joint_ids: tuple[int, ...]
    frame_id: int
    angle_dev: float
    dist_dev: float
    constants: Array

    @property
    def rho_min(self) -> float:
        """|d_se - d_ew| (m): the smallest |W - S| over all configurations (elbow folded)."""
        return abs(self.d_se - self.d_ew)

    @property
    def rho_max(self) -> float:
        """d_se + d_ew (m): the largest |W - S| (elbow stretched)."""
        return self.d_se + self.d_ew


def srs_geometry(d_se: float, d_ew: float, *, base_rotation=None, shoulder=None, signs=None,
                 offsets=None, tool_offset=None, tool_rotation=None) -> SRSGeometry:
    """An :class:`SRSGeometry` from numbers (no URDF): canonical by default.

    Args:
        d_se: upper arm (m), > 0.
        d_ew: forearm (m), > 0 and different from d_se.
        base_rotation: R_b (3, 3), default identity.
        shoulder: S (m), default 0.
        signs: (7,) ±1, default +1.
        offsets: (7,) rad, default 0.
        tool_offset: t (m) in link 7, default 0 (the tool point at W).
        tool_rotation: R_t (3, 3), default identity.

    Raises:
        ValueError: naming the bad argument.
    """
    d_se = _validate.positive(d_se, "d_se")
    d_ew = _validate.positive(d_ew, "d_ew")
    if d_se == d_ew:
        raise ValueError(f"d_se and d_ew must differ (|W - S| would vanish at the folded "
                         f"elbow), got {d_se} and {d_ew}")
    Rb = np.eye(3) if base_rotation is None else _validate.matrix(base_rotation, (3, 3),
                                                                     "base_rotation")
    Rt = np.eye(3) if tool_rotation is None else _validate.matrix(tool_rotation, (3, 3),
                                                                     "tool_rotation")
    for name, R in (("base_rotation", Rb), ("tool_rotation", Rt)):
        if not (np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.linalg.det(R) > 0):
            raise ValueError(f"{name} must be a rotation matrix")
    S = np.zeros(3) if shoulder is None else _validate.vector(shoulder, 3, "shoulder")
    s = np.ones(7) if signs is None else _validate.vector(signs, 7, "signs")
    if not np.all(np.abs(s) == 1.0):
        raise ValueError(f"signs must be ±1, got {s}")
    o = np.zeros(7) if offsets is None else _validate.vector(offsets, 7, "offsets")
    t = np.zeros(3) if tool_offset is None else _validate.vector(tool_offset, 3, "tool_offset")
    c = K.geometry_constants(Rb, S, d_se, d_ew, s, o, t, Rt)
    return SRSGeometry(Rb.copy(), S.copy(), d_se, d_ew, s.copy(), o.copy(), t.copy(), Rt.copy(),
                       (), -1, 0.0, 0.0, c)


# ----------------------------------------------------------------------------- detection
def _fail(what: str) -> PatternError:
    return PatternError(f"not an SRS arm: {what}")


def _axes_points(model: pin.Model, data: pin.Data, qp: Array,
                 ids: tuple[int, ...]) -> tuple[Array, Array]:
    """Joint axes (n, 3) (positive senses) and joint origins (n, 3) in the root at qp."""
    pin.computeJointJacobians(model, data, qp)
    Z = np.array([data.J[3:, model.joints[j].idx_v] for j in ids])
    P = np.array([data.oMi[j].translation for j in ids])
    return Z, P


def _meet(p1: Array, z1: Array, p2: Array, z2: Array) -> tuple[Array, float]:
    """Midpoint of the common perpendicular of two non-parallel lines, and its length (m)."""
    b = float(z1 @ z2)
    w0 = p1 - p2
    d, e = float(z1 @ w0), float(z2 @ w0)
    den = 1.0 - b * b
    s, t = (b * e - d) / den, (e - b * d) / den
    x1, x2 = p1 + s * z1, p2 + t * z2
    return 0.5 * (x1 + x2), float(np.linalg.norm(x1 - x2))


def _line_distance(p: Array, z: Array, x: Array) -> float:
    d = x - p
    return float(np.linalg.norm(d - (d @ z) * z))


def _centre(Z: Array, P: Array, i: int, j: int, k: int) -> tuple[Array, float]:
    """The point where axes i, j (perpendicular) meet, and the largest distance of axes i, j, k
    from it (m; 0-based indices).
    """
    x, dij = _meet(P[i], Z[i], P[j], Z[j])
    return x, max(dij, _line_distance(P[k], Z[k], x))


def _sign(x: float) -> float:
    return -1.0 if x < 0.0 else 1.0


def _ry(a: float) -> Array:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a: float) -> Array:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def check_srs_axes(Z: Array, P: Array, angle_tol: float = ANGLE_TOL,
                   dist_tol: float = DIST_TOL) -> tuple[Array, Array, Array, float, float]:
    """Check the SRS pattern on seven joint axes at one configuration.

    Args:
        Z: (7, 3) unit joint axes in the root.
        P: (7, 3) a point on each axis (m).
        angle_tol: largest accepted |cos| between adjacent axes (rad).
        dist_tol: largest accepted distance between axes that must meet (m).

    Returns:
        (S, E, W, angle_dev, dist_dev): the shoulder, elbow and wrist points (m) and the
        model's own largest deviations.

    Raises:
        PatternError: naming the first failed condition and by how much (module docstring).
        ValueError: on bad shapes, non-finite entries or non-unit axes.
    """
    Z = _validate.matrix(Z, (7, 3), "Z")
    P = _validate.matrix(P, (7, 3), "P")
    norms = np.linalg.norm(Z, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-9):
        i = int(np.argmax(np.abs(norms - 1.0)))
        raise ValueError(f"Z: axis {i + 1} is not a unit vector (norm {norms[i]:.12g})")
    angle_tol = _validate.positive(angle_tol, "angle_tol")
    dist_tol = _validate.positive(dist_tol, "dist_tol")
    angle_dev = 0.0
    for i in range(6):
        c = abs(float(Z[i] @ Z[i + 1]))
        off = math.asin(min(1.0, c))
        if c > angle_tol:
            raise _fail(f"axes {i + 1} and {i + 2} are not perpendicular: off by {off:.3g} rad "
                        f"(tolerance {angle_tol:g} rad)")
        angle_dev = max(angle_dev, off)
    S, ds = _centre(Z, P, 0, 1, 2)
    if ds > dist_tol:
        raise _fail(f"axes 1, 2, 3 do not meet (no spherical shoulder): {ds * 1e3:.3g} mm apart "
                    f"(tolerance {dist_tol:g} m)")
    E, de = _centre(Z, P, 2, 3, 4)
    if de > dist_tol:
        raise _fail(f"axes 3, 4, 5 do not meet (the elbow axis 4 misses the upper arm or the "
                    f"forearm): {de * 1e3:.3g} mm apart (tolerance {dist_tol:g} m)")
    W, dw = _centre(Z, P, 4, 5, 6)
    if dw > dist_tol:
        raise _fail(f"axes 5, 6, 7 do not meet (no spherical wrist): {dw * 1e3:.3g} mm apart "
                    f"(tolerance {dist_tol:g} m)")
    d_se, d_ew = float(np.linalg.norm(E - S)), float(np.linalg.norm(W - E))
    for name, d in (("upper arm d_se = |E - S|", d_se), ("forearm d_ew = |W - E|", d_ew),
                    ("|d_se - d_ew| (|W - S| at the folded elbow)", abs(d_se - d_ew))):
        if d <= dist_tol:
            raise _fail(f"degenerate: {name} = {d:.3g} m (≤ {dist_tol:g} m)")
    return S, E, W, angle_dev, max(ds, de, dw)


def _frame_id(model: pin.Model, tool_frame: str) -> int:
    if not isinstance(tool_frame, str):
        raise ValueError(f"tool_frame must be a frame name, got {tool_frame!r}")
    fids = [i for i, f in enumerate(model.frames) if f.name == tool_frame]
    if not fids:
        raise ValueError(f"tool_frame: no frame {tool_frame!r} in the model")
    f0 = model.frames[fids[0]]
    if any(model.frames[i].parentJoint != f0.parentJoint
           or not model.frames[i].placement.isApprox(f0.placement) for i in fids):
        raise ValueError(f"tool_frame: several different frames are named {tool_frame!r}")
    return fids[0]


def check_srs_model(model: pin.Model, tool_frame: str, angle_tol: float = ANGLE_TOL,
                    dist_tol: float = DIST_TOL, n_verify: int = N_VERIFY,
                    seed: int = 0) -> SRSGeometry:
    """Detect the SRS pattern on a Pinocchio model and extract its canonical geometry.

    Args:
        model: the Pinocchio model (any other joints, e.g. a gripper's, stay at the neutral).
        tool_frame: the name of the tool frame; exactly seven one-DOF revolute joints support it.
        angle_tol: as :func:`check_srs_axes` (rad).
        dist_tol: as :func:`check_srs_axes` (m).
        n_verify: random configurations (uniform in [-π, π]) at which the canonical model's
            tool pose must equal Pinocchio's within 10 (dist_tol + angle_tol·reach) + 1e-12
            (m, and rad for the rotation).
        seed: the random generator's seed.

    Returns:
        The :class:`SRSGeometry` (module docstring: extraction).

    Raises:
        PatternError: naming the first failed condition and by how much.
        ValueError: an unknown or ambiguous tool frame.
    """
    fid = _frame_id(model, tool_frame)
    support = [j for j in model.supports[model.frames[fid].parentJoint] if j != 0]
    for j in support:
        jm = model.joints[j]
        if jm.nv != 1 or jm.shortname() not in REVOLUTE_MODELS:
            raise _fail(f"joint {model.names[j]!r} ({jm.shortname()}) is not a one-DOF "
                        f"revolute joint")
    if len(support) != 7:
        raise _fail(f"{len(support)} joints support {tool_frame!r}, expected 7")
    ids = tuple(int(j) for j in support)
    data = model.createData()
    q0 = pin.neutral(model)
    Z, P = _axes_points(model, data, q0, ids)
    S, E, W, angle_dev, dist_dev = check_srs_axes(Z, P, angle_tol, dist_tol)
    pin.updateFramePlacements(model, data)
    tool = data.oMf[fid]
    geom = _extract(Z, S, E, W, tool.rotation, tool.translation)
    geom = geom._replace(joint_ids=ids, frame_id=fid, angle_dev=angle_dev, dist_dev=dist_dev)
    _verify(model, data, geom, n_verify, seed, 10.0 * (dist_tol + angle_tol * (
        geom.rho_max + float(np.linalg.norm(geom.tool_offset)))) + 1e-12)
    return geom


def _extract(Z: Array, S: Array, E: Array, W: Array, R_tool: Array, p_tool: Array) -> SRSGeometry:
    """Signs, offsets, base and tool frames at q = 0 (module docstring: extraction)."""
    a = [np.asarray(z, dtype=float) for z in Z]
    d_se, d_ew = float(np.linalg.norm(E - S)), float(np.linalg.norm(W - E))
    z3, z5 = (E - S) / d_se, (W - E) / d_ew
    s = np.ones(7)
    o = np.zeros(7)
    s[2], s[4] = _sign(float(a[2] @ z3)), _sign(float(a[4] @ z5))
    x = np.cross(a[1], a[0])
    Rb = np.column_stack([x / np.linalg.norm(x), a[1], a[0]])
    Rb = _orthonormal(Rb)
    v = Rb.T @ z3  # = (sin o2, 0, cos o2)
    o[1] = math.atan2(v[0], v[2])
    R = Rb @ _ry(o[1])
    v = R.T @ a[3]  # s4 a4 = R (-sin o3, cos o3, 0)
    s[3] = _sign(v[1])
    o[2] = math.atan2(-s[3] * v[0], s[3] * v[1])
    R = R @ _rz(o[2])
    v = R.T @ z5  # = (sin o4, 0, cos o4)
    o[3] = math.atan2(v[0], v[2])
    R = R @ _ry(o[3])
    v = R.T @ a[5]  # s6 a6 = R (-sin o5, cos o5, 0)
    s[5] = _sign(v[1])
    o[4] = math.atan2(-s[5] * v[0], s[5] * v[1])
    R = R @ _rz(o[4])
    v = R.T @ a[6]  # s7 a7 = R (sin o6, 0, cos o6)
    s[6] = _sign(v[2])
    o[5] = math.atan2(s[6] * v[0], s[6] * v[2])
    R07 = R @ _ry(o[5])
    o[np.abs(o) < OFFSET_ROUNDING] = 0.0
    Rt = _orthonormal(R07.T @ np.asarray(R_tool, dtype=float))
    t = R07.T @ (np.asarray(p_tool, dtype=float) - W)
    t[np.abs(t) < 1e-15] = 0.0  # an on-axis tool point: exactly, so that θ7 is not needed
    c = K.geometry_constants(Rb, S, d_se, d_ew, s, o, t, Rt)
    return SRSGeometry(Rb, np.asarray(S, dtype=float), d_se, d_ew, s, o, t, Rt, (), -1, 0.0,
                       0.0, c)


def _orthonormal(R: Array) -> Array:
    """The rotation nearest to R (polar factor), removing rounding of the order 1e-16."""
    U, _, Vt = np.linalg.svd(R)
    return U @ Vt


def _verify(model: pin.Model, data: pin.Data, geom: SRSGeometry, n: int, seed: int,
            tol: float) -> None:
    """The canonical tool pose equals Pinocchio's at n random q (PatternError otherwise)."""
    rng = np.random.default_rng(seed)
    R, p = np.empty((3, 3)), np.empty(3)
    for _ in range(int(n)):
        q = rng.uniform(-math.pi, math.pi, 7)
        pin.framesForwardKinematics(model, data, pinocchio_configuration(model, geom.joint_ids,
                                                                         q))
        ref = data.oMf[geom.frame_id]
        K.fk_into(q, geom.constants, R, p)
        dp = float(np.linalg.norm(p - ref.translation))
        dr = float(np.linalg.norm(pin.log3(R.T @ ref.rotation)))
        if dp > tol or dr > tol:
            raise _fail(f"the canonical SRS model does not reproduce the model's tool pose: "
                        f"{dp:.3g} m, {dr:.3g} rad apart at q = {np.round(q, 4).tolist()} "
                        f"(tolerance {tol:.3g})")


def srs_from_urdf(path, tool_frame: str, **kwargs) -> tuple[pin.Model, SRSGeometry]:
    """Build the Pinocchio model of a URDF and check its SRS pattern (:func:`check_srs_model`,
    keyword arguments passed on). Returns (model, geometry).
    """
    model = pin.buildModelFromUrdf(str(path))
    return model, check_srs_model(model, tool_frame, **kwargs)
