"""Compiled kinematics of a serial chain of six revolute joints, folded from a Pinocchio model.

An arm read from a URDF is stored as a chain of fixed placements (singav's own formulation,
not the paper's): with T_0 = I (the model's root frame),

    T_k = T_{k-1} C_k Rz(q_k)   (k = 1..6),   T_tool = T_6 C_t,

where each C_k = (R_k, t_k) is the placement of joint k's frame in joint (k-1)'s frame at
q_k = 0, rotated so that joint k turns about its local +z: the URDF axis a_k (any direction,
either sign) is folded into the placements as C_k = A_{k-1}^T X_k A_k, with X_k Pinocchio's
joint placement and A_k a rotation with A_k e_z = a_k. q is always the six joint angles (rad);
Pinocchio's continuous joints (nq = 2, (cos q, sin q)) become plain angles.

Everything is packed in one flat float64 array (the constant-array layout of every compiled
kernel: a compiled call from Python pays a type lookup per argument), described by
:data:`CHAIN` (:class:`ChainLayout`):

* joint k (k = 0..5) at ``k * CHAIN.stride``: R_k row-major (9 entries) then t_k (m, at
  offset ``CHAIN.trans`` within the placement);
* ``CHAIN.tool``: C_t, the tool frame in joint 6's frame (R row-major, t in m);
* ``CHAIN.wrist``: the wrist point in joint 6's frame (m) (a point of axis 6, so fixed in
  link 5).

Each family that runs its separated inverse on the chain appends its own constants to this
array (:mod:`singav.arms.puma`, :mod:`singav.arms.ur`). :func:`chain_from_model` folds a
model; :func:`verify_chain` checks the chain against Pinocchio at load.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.geometry import DIST_TOL
from singav.jit import interpreted
from singav.reciprocals import DR, EDR, EXACT

Array = NDArray[np.float64]



class ChainLayout(NamedTuple):
    """Named offsets of the chain array (module docstring); read by the compiled kernels as
    compile-time constants.

    Attributes:
        stride: entries per placement (a rotation, 9 entries row-major, then a translation, 3).
        trans: offset of the translation within a placement.
        tool: offset of the tool placement C_t (in joint 6's frame).
        wrist: offset of the wrist point (joint 6's frame, on axis 6, m).
        size: length of the chain array (:attr:`ChainData.data`).
    """

    stride: int
    trans: int
    tool: int
    wrist: int
    size: int


#: The chain array's layout: six joint placements, the tool placement, the wrist point.
CHAIN = ChainLayout(stride=12, trans=9, tool=72, wrist=84, size=87)

#: |a| of a joint axis may differ from 1, and a joint's own origin may move, by this much
#: before a joint is refused as not a revolute joint about an axis through its origin.
AXIS_TOL = 1e-12
#: Chain and Pinocchio must agree to this (rotation entries absolute; positions and Jacobian
#: entries relative to 1 m plus the chain's summed link lengths).
VERIFY_TOL = 1e-10


class ChainData(NamedTuple):
    """A six-joint serial chain packed for the compiled kernels (module docstring).

    Attributes:
        data: the chain array, float64 of length ``CHAIN.size`` (:data:`CHAIN`).
        joint_ids: Pinocchio joint ids of joints 1..6.
        tool_frame_id: Pinocchio frame id of the tool frame.
        idx_q: index of each joint's first coordinate in Pinocchio's configuration.
        nq: Pinocchio's coordinates per joint (1 revolute, 2 continuous: cos, sin).
        axes: each joint's axis in its own Pinocchio joint frame (unit, shape (6, 3)).
        length: sum of the placement translations |t_k| and |t_t| (m), the chain's scale.
    """

    data: Array
    joint_ids: tuple[int, ...]
    tool_frame_id: int
    idx_q: tuple[int, ...]
    nq: tuple[int, ...]
    axes: Array
    length: float


#: The reciprocal codes a family kernel takes (:mod:`singav.reciprocals`).
RECIPROCAL_CODES = (EXACT, DR, EDR)


def check_chain_damping(chain: ChainData, p: ArrayLike, code: int) -> Array:
    """Check what a family kernel's constant array is built from: ``chain`` a
    :class:`ChainData` from :func:`chain_from_model`, the damping
    ``p`` = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (finite, ≥ 0; m or 1 as the factors) and the
    reciprocal ``code`` (:data:`RECIPROCAL_CODES`); returns ``p`` as a float64 (6,) array.

    Raises:
        ValueError: naming the bad argument.
    """
    if not isinstance(chain, ChainData) or chain.data.shape != (CHAIN.size,):
        raise ValueError("chain must be a ChainData from chain_from_model")
    p = _validate.vector(p, 6, "p")
    if np.any(p < 0):
        raise ValueError(f"p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] must be ≥ 0, got {p}")
    if code not in RECIPROCAL_CODES:
        raise ValueError(f"code must be one of {RECIPROCAL_CODES} (EXACT, DR, EDR), "
                         f"got {code!r}")
    return p


def _frame_with_z(a: Array) -> Array:
    """A rotation A with A e_z = a (exact, entries 0 and ±1, for a coordinate axis)."""
    h = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = h - (h @ a) * a
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(a, x), a])


def _pack(R: Array, t: Array) -> Array:
    return np.concatenate([np.asarray(R, dtype=float).reshape(9), np.asarray(t, dtype=float)])


def to_pinocchio(chain: ChainData, model: pin.Model, q: ArrayLike) -> Array:
    """Pinocchio configuration of the six angles ``q`` (rad): continuous joints → (cos, sin)."""
    q = _validate.vector(q, 6, "q")
    q_pin = pin.neutral(model)
    for k, (i, n) in enumerate(zip(chain.idx_q, chain.nq, strict=True)):
        if n == 1:
            q_pin[i] = q[k]
        else:
            q_pin[i], q_pin[i + 1] = math.cos(q[k]), math.sin(q[k])
    return q_pin


def chain_from_model(model: pin.Model, joint_ids: tuple[int, ...] | list[int],
                     tool_frame_id: int, wrist_local_in_joint6: ArrayLike | None = None,
                     ) -> ChainData:
    """Fold a Pinocchio model's serial chain of six revolute joints into a :class:`ChainData`.

    Args:
        model: the Pinocchio model.
        joint_ids: the six joint ids, base to tool; each joint's parent must be the previous
            one (the first one's parent the root).
        tool_frame_id: the tool frame; its parent joint must be the sixth.
        wrist_local_in_joint6: the wrist centre in joint 6's Pinocchio frame (m); ``None``:
            the common point of axes 4, 5, 6 at q = 0 (least squares), refused if the axes
            pass farther than :data:`singav.arms.geometry.DIST_TOL` from it.

    Returns:
        The chain (module docstring for the layout).

    Raises:
        ValueError: naming the joint or frame and the condition (not six ids, not a chain,
            not a revolute joint about an axis through its origin, tool not carried by
            joint 6, wrist centre not on axis 6).
    """
    ids = tuple(int(j) for j in joint_ids)
    if len(ids) != 6:
        raise ValueError(f"joint_ids must hold 6 joint ids, got {len(ids)}")
    for k, j in enumerate(ids):
        if not 0 < j < model.njoints:
            raise ValueError(f"joint_ids[{k}] = {j} is not a joint of the model "
                             f"(ids 1..{model.njoints - 1})")
        parent = ids[k - 1] if k else 0
        if model.parents[j] != parent:
            raise ValueError(
                f"joint {k + 1} ({model.names[j]!r}) hangs from "
                f"{model.names[model.parents[j]]!r}, not from "
                f"{model.names[parent]!r}: not a serial chain")
        if model.joints[j].nv != 1:
            raise ValueError(f"joint {k + 1} ({model.names[j]!r}) has {model.joints[j].nv} "
                             "degrees of freedom, not 1")
    if not 0 <= tool_frame_id < model.nframes:
        raise ValueError(f"tool_frame_id = {tool_frame_id} is not a frame of the model")
    frame = model.frames[tool_frame_id]
    if frame.parentJoint != ids[5]:
        raise ValueError(
            f"tool frame {frame.name!r} is carried by {model.names[frame.parentJoint]!r}, "
            f"not by joint 6 ({model.names[ids[5]]!r})")
    data = model.createData()
    q_pin = pin.neutral(model)
    pin.computeJointJacobians(model, data, q_pin)
    axes = np.empty((6, 3))
    for k, j in enumerate(ids):
        S = pin.getJointJacobian(model, data, j, pin.LOCAL)[:, model.joints[j].idx_v]
        if np.linalg.norm(S[:3]) > AXIS_TOL or abs(np.linalg.norm(S[3:]) - 1.0) > AXIS_TOL:
            raise ValueError(
                f"joint {k + 1} ({model.names[j]!r}) is not a revolute joint about an axis "
                f"through its origin (local motion [v; w] = {S})")
        axes[k] = S[3:] / np.linalg.norm(S[3:])
    c = np.zeros(CHAIN.size)
    A_prev = np.eye(3)
    length = 0.0
    for k, j in enumerate(ids):
        X = model.jointPlacements[j]
        A = _frame_with_z(axes[k])
        c[k * CHAIN.stride:(k + 1) * CHAIN.stride] = _pack(A_prev.T @ X.rotation @ A,
                                                           A_prev.T @ X.translation)
        length += float(np.linalg.norm(X.translation))
        A_prev = A
    F = frame.placement
    c[CHAIN.tool:CHAIN.tool + CHAIN.stride] = _pack(A_prev.T @ F.rotation,
                                                    A_prev.T @ F.translation)
    length += float(np.linalg.norm(F.translation))
    if wrist_local_in_joint6 is None:
        w6 = _wrist_point(c)
    else:
        w6 = A_prev.T @ _validate.vector(wrist_local_in_joint6, 3, "wrist_local_in_joint6")
    off_axis = math.hypot(w6[0], w6[1])
    if off_axis > DIST_TOL:
        raise ValueError(f"the wrist centre lies {off_axis:.3g} m from joint 6's axis "
                         f"({model.names[ids[5]]!r}; tolerance {DIST_TOL:g} m)")
    c[CHAIN.wrist:CHAIN.wrist + 3] = (0.0, 0.0, w6[2])  # on axis 6 (within DIST_TOL, checked)
    idx_q = tuple(model.joints[j].idx_q for j in ids)
    nq = tuple(model.joints[j].nq for j in ids)
    return ChainData(c, ids, int(tool_frame_id), idx_q, nq, axes, length)


def _wrist_point(c: Array) -> Array:
    """Least-squares common point of axes 4-6 at q = 0, in chain frame 6 (m); checked."""
    Z, P, _, _ = chain_geometry_py(np.zeros(6), c)
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for k in (3, 4, 5):
        M = np.eye(3) - np.outer(Z[k], Z[k])
        A += M
        b += M @ P[k]
    pw = np.linalg.lstsq(A, b, rcond=None)[0]
    for k in (3, 4, 5):
        d = pw - P[k]
        dist = float(np.linalg.norm(d - (d @ Z[k]) * Z[k]))
        if dist > DIST_TOL:
            raise ValueError(f"axes 4-6 do not meet in one point: axis {k + 1} passes {dist:.4g} "
                             f"m from their common point (tolerance {DIST_TOL:g} m)")
    R6, p6 = chain_fk_joint6(np.zeros(6), c)
    return R6.T @ (pw - p6)


# ----------------------------------------------------------------------------- compiled
@njit(cache=True, inline="always")
def turn(c, o, q, r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """R <- R R_k Rz(q): the rotation of joint k's chain frame (R_k at c[o:o+9], q in rad).

    The third column of R R_k is the joint axis z_k (Rz(q) leaves it unchanged).
    :func:`turn_sc` with the sine and cosine of q.
    """
    return turn_sc(c, o, math.sin(q), math.cos(q), r00, r01, r02, r10, r11, r12, r20, r21,
                   r22)


@njit(cache=True, inline="always")
def turn_sc(c, o, s, co, r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """:func:`turn` from the sine ``s`` and cosine ``co`` of the joint angle (the one formula)."""
    m00, m01, m02 = c[o], c[o + 1], c[o + 2]
    m10, m11, m12 = c[o + 3], c[o + 4], c[o + 5]
    m20, m21, m22 = c[o + 6], c[o + 7], c[o + 8]
    b00 = r00 * m00 + r01 * m10 + r02 * m20
    b01 = r00 * m01 + r01 * m11 + r02 * m21
    b02 = r00 * m02 + r01 * m12 + r02 * m22
    b10 = r10 * m00 + r11 * m10 + r12 * m20
    b11 = r10 * m01 + r11 * m11 + r12 * m21
    b12 = r10 * m02 + r11 * m12 + r12 * m22
    b20 = r20 * m00 + r21 * m10 + r22 * m20
    b21 = r20 * m01 + r21 * m11 + r22 * m21
    b22 = r20 * m02 + r21 * m12 + r22 * m22
    return (co * b00 + s * b01, co * b01 - s * b00, b02,
            co * b10 + s * b11, co * b11 - s * b10, b12,
            co * b20 + s * b21, co * b21 - s * b20, b22)


@njit(cache=True, inline="always")
def move(c, o, r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz):
    """P + R t for the vector t at c[o:o+3] (m)."""
    tx, ty, tz = c[o], c[o + 1], c[o + 2]
    return (px + r00 * tx + r01 * ty + r02 * tz,
            py + r10 * tx + r11 * ty + r12 * tz,
            pz + r20 * tx + r21 * ty + r22 * tz)


@njit(cache=True)
def chain_geometry(q, c, Z, P, pw, pe):
    """Joint axes Z (6, 3), joint origins P (6, 3), wrist centre pw (3,), tool point pe (3,).

    All in the base frame (m) at the six angles q (rad), from the chain array c (module
    docstring): T_k = T_{k-1} C_k Rz(q_k). The tool rotation is not formed (points only).
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    for k in range(6):
        px, py, pz = move(c, k * CHAIN.stride + CHAIN.trans, r00, r01, r02, r10, r11, r12,
                          r20, r21, r22, px, py, pz)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turn(
            c, k * CHAIN.stride, q[k], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        Z[k, 0], Z[k, 1], Z[k, 2] = r02, r12, r22
        P[k, 0], P[k, 1], P[k, 2] = px, py, pz
    pw[0], pw[1], pw[2] = move(c, CHAIN.wrist, r00, r01, r02, r10, r11, r12, r20, r21, r22,
                                px, py, pz)
    pe[0], pe[1], pe[2] = move(c, CHAIN.tool + CHAIN.trans, r00, r01, r02, r10, r11, r12,
                               r20, r21, r22, px, py, pz)


@njit(cache=True)
def chain_pose(q, c, tool, R, p):
    """Frame of the tool (``tool`` true: T_6 C_t) or of joint 6 at the six angles q (rad) into
    R (3, 3) and p (3,) (m), base frame: the one implementation of the chain's FK.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    for k in range(6):
        px, py, pz = move(c, k * CHAIN.stride + CHAIN.trans, r00, r01, r02, r10, r11, r12,
                          r20, r21, r22, px, py, pz)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turn(
            c, k * CHAIN.stride, q[k], r00, r01, r02, r10, r11, r12, r20, r21, r22)
    if tool:  # T_tool = T_6 C_t (written out: numba's @ needs SciPy's BLAS)
        o, t = CHAIN.tool, CHAIN.tool + CHAIN.trans
        px, py, pz = (px + (r00 * c[t] + r01 * c[t + 1] + r02 * c[t + 2]),
                      py + (r10 * c[t] + r11 * c[t + 1] + r12 * c[t + 2]),
                      pz + (r20 * c[t] + r21 * c[t + 1] + r22 * c[t + 2]))
        for j in range(3):
            m0, m1, m2 = c[o + j], c[o + 3 + j], c[o + 6 + j]
            R[0, j] = r00 * m0 + r01 * m1 + r02 * m2
            R[1, j] = r10 * m0 + r11 * m1 + r12 * m2
            R[2, j] = r20 * m0 + r21 * m1 + r22 * m2
    else:
        R[0, 0], R[0, 1], R[0, 2] = r00, r01, r02
        R[1, 0], R[1, 1], R[1, 2] = r10, r11, r12
        R[2, 0], R[2, 1], R[2, 2] = r20, r21, r22
    p[0], p[1], p[2] = px, py, pz


@njit(cache=True)
def _fk(q, c, tool):
    R = np.empty((3, 3))
    p = np.empty(3)
    chain_pose(q, c, tool, R, p)
    return R, p


@njit(cache=True)
def chain_fk_kernel(q, c, R, p):
    """The tool frame's FK as a compiled call (:data:`singav.jit.FK_SIGNATURE`): R (3, 3), p (3,)
    (m) at q (rad) from the chain array c; returns 0.
    """
    chain_pose(q, c, True, R, p)
    return 0


def _checked(q: ArrayLike, c: Array) -> Array:
    """Q as a contiguous float64 (6,) vector; c must hold a chain array."""
    q = np.ascontiguousarray(_validate.vector(q, 6, "q"))
    if not (isinstance(c, np.ndarray) and c.dtype == np.float64 and c.ndim == 1
            and c.shape[0] >= CHAIN.size):
        raise ValueError(f"c must be a float64 chain array of at least CHAIN.size = "
                         f"{CHAIN.size} entries (ChainData.data or a family's constants)")
    return q


def chain_fk(q: ArrayLike, c: Array) -> tuple[Array, Array]:
    """Tool frame (R (3, 3), p (3,) m) in the base frame at the six angles q (rad), compiled."""
    return _fk(_checked(q, c), c, True)


def chain_fk_joint6(q: ArrayLike, c: Array) -> tuple[Array, Array]:
    """Joint 6's chain frame (R (3, 3), p (3,) m) in the base frame at q (rad): the compiled
    chain's formula run by the interpreter (:func:`singav.jit.interpreted`; a one-off of the
    load, which compiles nothing), the compiled kernel's numbers bit for bit.
    """
    return interpreted(_fk)(_checked(q, c), c, False)


def chain_tool_py(q: ArrayLike, c: Array) -> tuple[Array, Array]:
    """:func:`chain_fk` run by the interpreter (:func:`singav.jit.interpreted`), for one-off
    computations at load; the compiled kernel's numbers bit for bit.
    """
    return interpreted(_fk)(_checked(q, c), c, True)


def chain_jacobian(q: ArrayLike, c: Array) -> Array:
    """Geometric Jacobian (6, 6) of the tool point, rows [v; w] (m/s, rad/s per rad/s).

    In the base frame at q (rad); column k = [z_k × (p_e - p_k); z_k] (Pinocchio's
    ``LOCAL_WORLD_ALIGNED`` at the tool frame). Compiled (:func:`_jacobian`).
    """
    return _jacobian(_checked(q, c), c)


@njit(cache=True)
def _jacobian(q, c):
    J = np.empty((6, 6))
    chain_jacobian_into(q, c, J)
    return J


@njit(cache=True)
def chain_jacobian_into(q, c, J):
    """J (6, 6) := the geometric Jacobian of the tool point at q (rad) from the chain array c
    (:func:`chain_jacobian`), with scratch of its own (:func:`chain_jacobian_with`).
    """
    chain_jacobian_with(q, c, J, np.empty((6, 3)), np.empty((6, 3)), np.empty(3), np.empty(3))


@njit(cache=True)
def chain_jacobian_with(q, c, J, Z, P, pw, pe):
    """J (6, 6) := the geometric Jacobian of the tool point at q (rad) from the chain array c,
    with Z, P (6, 3), pw, pe (3,) as scratch (they receive the chain's geometry): the one
    implementation, also called inside other kernels.
    """
    chain_geometry(q, c, Z, P, pw, pe)
    for k in range(6):
        dx, dy, dz = pe[0] - P[k, 0], pe[1] - P[k, 1], pe[2] - P[k, 2]
        J[0, k] = Z[k, 1] * dz - Z[k, 2] * dy
        J[1, k] = Z[k, 2] * dx - Z[k, 0] * dz
        J[2, k] = Z[k, 0] * dy - Z[k, 1] * dx
        J[3, k], J[4, k], J[5, k] = Z[k, 0], Z[k, 1], Z[k, 2]


@njit(cache=True)
def _geometry(q, c):
    Z = np.empty((6, 3))
    P = np.empty((6, 3))
    pw = np.empty(3)
    pe = np.empty(3)
    chain_geometry(q, c, Z, P, pw, pe)
    return Z, P, pw, pe


def chain_geometry_py(q: ArrayLike, c: Array) -> tuple[Array, Array, Array, Array]:
    """:func:`chain_geometry` from Python: (Z (6, 3), P (6, 3), p_w (3,), p_e (3,)) in m; run by
    the interpreter (:func:`singav.jit.interpreted`: the geometry of the checks at load and of
    diagnostics, compiling nothing), the compiled kernel's numbers bit for bit.
    """
    return interpreted(_geometry)(_checked(q, c), c)


# ----------------------------------------------------------------------------- check at load
class ChainCheck(NamedTuple):
    """Worst disagreement of :func:`verify_chain` over the configurations tried.

    fk_rotation: max |R_chain - R_pin| (entries, 1). fk_position: max |p_chain - p_pin| (m).
    jacobian: max |J_chain - J_pin| (entries, m/rad and 1). n_configurations: how many.
    """

    fk_rotation: float
    fk_position: float
    jacobian: float
    n_configurations: int


def verify_chain(chain: ChainData, model: pin.Model, n_random: int = 5, seed: int = 0,
                 tol: float = VERIFY_TOL) -> ChainCheck:
    """Compare chain FK and Jacobian with Pinocchio at q = 0 and ``n_random`` random q.

    The chain's formulas run by the interpreter (:func:`singav.jit.interpreted`, bit for bit
    the compiled kernels), so that loading an arm compiles nothing.

    Random angles are uniform in [-π, π]. Rotation entries must agree to ``tol``, positions
    and Jacobian entries to ``tol`` (1 m + :attr:`ChainData.length`).

    Raises:
        ValueError: naming the quantity, the configuration and the disagreement.
    """
    if n_random < 0:
        raise ValueError(f"n_random must be ≥ 0, got {n_random}")
    tol = _validate.positive(tol, "tol")
    data = model.createData()
    rng = np.random.default_rng(seed)
    configs = [np.zeros(6)] + [rng.uniform(-np.pi, np.pi, 6) for _ in range(n_random)]
    scale = 1.0 + chain.length
    worst = [0.0, 0.0, 0.0]
    for q in configs:
        q_pin = to_pinocchio(chain, model, q)
        pin.framesForwardKinematics(model, data, q_pin)
        ref = data.oMf[chain.tool_frame_id]
        qc = _checked(q, chain.data)  # the kernels' formulas, interpreted: nothing to compile
        R, p = interpreted(_fk)(qc, chain.data, True)
        J = interpreted(_jacobian)(qc, chain.data)
        J_ref = pin.computeFrameJacobian(model, data, q_pin, chain.tool_frame_id,
                                         pin.LOCAL_WORLD_ALIGNED)
        J_ref = J_ref[:, [model.joints[j].idx_v for j in chain.joint_ids]]
        errs = (float(np.max(np.abs(R - ref.rotation))),
                float(np.max(np.abs(p - ref.translation))),
                float(np.max(np.abs(J - J_ref))))
        bounds = (tol, tol * scale, tol * scale)
        for i, (label, e, b) in enumerate(zip(("tool rotation", "tool position", "Jacobian"),
                                              errs, bounds, strict=True)):
            worst[i] = max(worst[i], e)
            if not e <= b:
                raise ValueError(f"chain {label} disagrees with Pinocchio by {e:.3g} at "
                                 f"q = {q} (tolerance {b:.3g})")
    return ChainCheck(worst[0], worst[1], worst[2], len(configs))
