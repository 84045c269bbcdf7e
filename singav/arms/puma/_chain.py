"""The PUMA family's separated inverse on a compiled serial chain (coordinate-free form).

For a PUMA-pattern arm read from a URDF whose equivalent DH table is not identified
(:mod:`singav.arms.puma.dh_identify`), the separation runs on the arm's compiled chain
(:mod:`singav.arms.chain`): the chain geometry by the shortest route (:func:`_puma_geometry`),
then the coordinate-free form of docs/derivations.md, section 7. That form is the one
implementation, :func:`singav.arms.puma._kernels.separated_cf`, called by the chain kernels
with the compiled chain geometry instead of a Python call to Pinocchio. singav's own
arrangement of the paper's separation.

The constant array is the chain array followed by the family's constants, described by
:data:`PUMA_CHAIN` (:class:`PumaChainLayout`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.arms.chain import (
    CHAIN,
    ChainData,
    chain_geometry_py,
    check_chain_damping,
    move,
    turn,
)
from singav.arms.geometry import DIST_TOL
from singav.arms.puma._kernels import DIRECTION, PAPER, separated_cf
from singav.arms.puma.pattern import check_at
from singav.jit import inlined
from singav.kernels_common import within6

Array = NDArray[np.float64]


class PumaChainLayout(NamedTuple):
    """Named offsets of the constants of :func:`separated_chain_puma` (:func:`chain_constants`).

    Entries ``[0, CHAIN.size)`` are the chain array (:data:`singav.arms.chain.CHAIN`).

    Attributes:
        a2: a2 (m), the distance between axes 2 and 3.
        params: p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (6 entries).
        code: the reciprocal code (EXACT, DR, EDR of :mod:`singav.reciprocals`).
        variant: PAPER or DIRECTION (:mod:`singav.arms.puma._kernels`).
        w3: the wrist centre in chain frame 3 (m, 3 entries).
        e6: the tool point minus the wrist centre in chain frame 6 (m, 3 entries).
        on_axis: 1.0 if the tool point lies on axis 6 (e6 has x = y = 0 exactly), else 0.0.
        scratch: Z (18), P (18), p_w (3), p_e (3) of a single call (42 entries).
        diag: the diagnostics [k1, k2, k3, λ1, λ2, λ3] of a single call (the last six).
        size: the length of the array.
    """

    a2: int
    params: int
    code: int
    variant: int
    w3: int
    e6: int
    on_axis: int
    scratch: int
    diag: int
    size: int


#: The layout of the PUMA chain constants.
PUMA_CHAIN = PumaChainLayout(a2=87, params=88, code=94, variant=95, w3=96, e6=99, on_axis=102,
                             scratch=103, diag=145, size=151)
#: Offset of joint k's placement (k = 0..5) in the chain array: R_k row-major, then t_k.
_J = tuple(k * CHAIN.stride for k in range(6))


@njit(cache=True)
def _puma_geometry(q, c, Z, P, pw, pe):
    """What the coordinate-free form reads, by the shortest route (singav's own arrangement).

    Fills Z (all six axes), P[0:3] (origins of joints 1-3; rows 3-5 are not read), pw and pe
    (m, base frame). The wrist centre lies on axes 4, 5 and 6, so it is fixed in link 3
    (``PUMA_CHAIN.w3``, chain frame 3) and joints 4-6 need rotations only; with the tool point
    on axis 6 (flag ``PUMA_CHAIN.on_axis``) p_e = p_w + e_z z6 and joint 6's angle is not used.
    """
    L = PUMA_CHAIN
    # joint 1: the base rotation is the identity, T_1 = C_1 Rz(q1)
    o = _J[0]
    s, co = math.sin(q[0]), math.cos(q[0])
    r02, r12, r22 = c[o + 2], c[o + 5], c[o + 8]
    r00, r01 = co * c[o] + s * c[o + 1], co * c[o + 1] - s * c[o]
    r10, r11 = co * c[o + 3] + s * c[o + 4], co * c[o + 4] - s * c[o + 3]
    r20, r21 = co * c[o + 6] + s * c[o + 7], co * c[o + 7] - s * c[o + 6]
    t = o + CHAIN.trans
    px, py, pz = c[t], c[t + 1], c[t + 2]
    Z[0, 0], Z[0, 1], Z[0, 2] = r02, r12, r22
    P[0, 0], P[0, 1], P[0, 2] = px, py, pz
    for k in range(1, 3):
        px, py, pz = move(c, k * CHAIN.stride + CHAIN.trans, r00, r01, r02, r10, r11, r12,
                          r20, r21, r22, px, py, pz)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turn(
            c, k * CHAIN.stride, q[k], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        Z[k, 0], Z[k, 1], Z[k, 2] = r02, r12, r22
        P[k, 0], P[k, 1], P[k, 2] = px, py, pz
    wx, wy, wz = move(c, L.w3, r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz)
    pw[0], pw[1], pw[2] = wx, wy, wz
    for k in range(3, 5):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turn(
            c, k * CHAIN.stride, q[k], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        Z[k, 0], Z[k, 1], Z[k, 2] = r02, r12, r22
    o = _J[5]
    if c[L.on_axis] != 0.0:  # z6 = R5 R_6 e_z only (the third column of R_6)
        z0 = r00 * c[o + 2] + r01 * c[o + 5] + r02 * c[o + 8]
        z1 = r10 * c[o + 2] + r11 * c[o + 5] + r12 * c[o + 8]
        z2 = r20 * c[o + 2] + r21 * c[o + 5] + r22 * c[o + 8]
        e = c[L.e6 + 2]
        pe[0], pe[1], pe[2] = wx + e * z0, wy + e * z1, wz + e * z2
    else:
        r00, r01, z0, r10, r11, z1, r20, r21, z2 = turn(
            c, o, q[5], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        pe[0], pe[1], pe[2] = move(c, L.e6, r00, r01, z0, r10, r11, z1, r20, r21, z2,
                                   wx, wy, wz)
    Z[5, 0], Z[5, 1], Z[5, 2] = z0, z1, z2


@njit(cache=True, inline="always", error_model="numpy")
def _chain_rates(q, tw, c, out, diag, Z, P, pw, pe):
    """Separated rates of a PUMA-pattern chain: chain geometry, then the coordinate-free form."""
    L = PUMA_CHAIN
    if not (within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX)):
        return 1
    _puma_geometry(q, c, Z, P, pw, pe)
    return separated_cf(Z, P, pw, pe, c[L.a2], tw, c[L.params:L.params + 6], int(c[L.code]),
                         int(c[L.variant]), out, diag)


@njit(cache=True, error_model="numpy")
def separated_chain_puma(q, twist, c, out):
    """Separated joint rates of a PUMA-pattern chain at one configuration.

    q (6,) rad, twist (6,) = [v; w] (m/s, rad/s) of the tool point in the base frame, c from
    :func:`chain_constants` (its last six entries receive the diagnostics [k1, k2, k3, λ1, λ2,
    λ3]), out (6,) the joint rates (rad/s). Status 0 ok, 1 non-finite input, 2 non-finite
    output (exact reciprocal at |k| < SINGULAR_TOL), 3 q or twist not a vector of 6 entries.
    """
    L = PUMA_CHAIN
    if q.ndim != 1 or twist.ndim != 1:
        return 3
    if q.shape[0] != 6 or twist.shape[0] != 6:
        return 3
    s = c[L.scratch:L.diag]
    return _chain_rates(q, twist, c, out, c[L.diag:L.size], s[0:18].reshape((6, 3)),
                        s[18:36].reshape((6, 3)), s[36:39], s[39:42])


#: The batch loop's row, fully inlined (:func:`singav.jit.inlined`).
_chain_row = inlined(_chain_rates)


@njit(cache=True, error_model="numpy")
def separated_chain_puma_batch(Q, TWIST, c, OUT, DIAG):
    """Row-wise :func:`separated_chain_puma`; returns the first failing row's status (or 0).

    Q, TWIST, OUT (N, 6); DIAG (N, 6) receives the diagnostics per row, or (1, 6) as scratch
    when they are not wanted.
    """
    status = 0
    full = DIAG.shape[0] == Q.shape[0]
    Z = np.empty((6, 3))
    P = np.empty((6, 3))
    pw = np.empty(3)
    pe = np.empty(3)
    for i in range(Q.shape[0]):
        s = _chain_row(Q[i], TWIST[i], c, OUT[i], DIAG[i] if full else DIAG[0], Z, P, pw, pe)
        if s != 0 and status == 0:
            status = s
    return status


_VARIANTS = (PAPER, DIRECTION)


def chain_constants(chain: ChainData, a2: float, p: ArrayLike, code: int,
                    variant: int) -> Array:
    """The constant array of :func:`separated_chain_puma` (layout :data:`PUMA_CHAIN`).

    The PUMA pattern (z1 ⊥ z2, z2 ∥ z3, axes 4-6 meeting at right angles) is checked on the
    chain itself at q = 0 and three random q (:func:`singav.arms.puma.pattern.check_at`, the
    pattern's one check), and a2 against the chain's.

    Args:
        chain: from :func:`singav.arms.chain.chain_from_model`.
        a2: distance between axes 2 and 3 (m), > 0, equal to the chain's within
            :data:`singav.arms.geometry.DIST_TOL`.
        p: [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (m, m, m, m, 1, 1), finite and ≥ 0.
        code: the reciprocal code EXACT, DR or EDR (:mod:`singav.reciprocals`).
        variant: PAPER or DIRECTION.

    Raises:
        PatternError (a ValueError): the chain does not have the PUMA pattern.
        ValueError: a bad argument, named, or a wrist centre off axes 4-5.
    """
    L = PUMA_CHAIN
    p = check_chain_damping(chain, p, code)
    a2 = _validate.positive(a2, "a2")
    if variant not in _VARIANTS:
        raise ValueError(f"variant must be one of {_VARIANTS} (PAPER, DIRECTION), "
                         f"got {variant!r}")
    rng = np.random.default_rng(0)
    for q in [np.zeros(6)] + [rng.uniform(-np.pi, np.pi, 6) for _ in range(3)]:
        Z, P, _, _ = chain_geometry_py(q, chain.data)
        a2_chain = check_at(Z, P)[1]
        if abs(a2_chain - a2) > DIST_TOL:
            raise ValueError(f"a2 = {a2!r} m differs from the chain's distance between axes 2 "
                             f"and 3, {a2_chain:.12g} m (tolerance {DIST_TOL:g} m)")
    c = np.zeros(L.size)
    c[:CHAIN.size] = chain.data
    c[L.a2] = a2
    c[L.params:L.params + 6] = p
    c[L.code] = code
    c[L.variant] = variant
    c[L.w3:L.w3 + 3] = _wrist_in_frame3(chain.data)
    tool = CHAIN.tool + CHAIN.trans
    e6 = chain.data[tool:tool + 3] - chain.data[CHAIN.wrist:CHAIN.wrist + 3]
    c[L.e6:L.e6 + 3] = e6
    c[L.on_axis] = 1.0 if e6[0] == 0.0 and e6[1] == 0.0 else 0.0
    return c


def _wrist_in_frame3(d: Array) -> Array:
    """The wrist centre in chain frame 3 (m), exactly on axis 4; refused off axes 4 and 5.

    The wrist centre is stored on axis 6 (:func:`singav.arms.chain.chain_from_model`); being on
    axis 4 as well, it is fixed in link 3, which lets the kernel skip the translations of
    joints 4-6.
    """
    Z, P, pw, _ = chain_geometry_py(np.zeros(6), d)
    for k in (3, 4):
        r = pw - P[k]
        dist = float(np.linalg.norm(r - (r @ Z[k]) * Z[k]))
        if dist > DIST_TOL:
            raise ValueError(f"the wrist centre lies {dist:.3g} m from axis {k + 1} "
                             f"(tolerance {DIST_TOL:g} m): not a spherical wrist")
    # frame 3 at q = 0 is T_3 = C_1 C_2 C_3; the centre on axis 4 is t_4 + R_4 (0, 0, h)
    R = np.eye(3)
    p = np.zeros(3)
    for k in range(3):
        o = k * CHAIN.stride
        p = p + R @ d[o + CHAIN.trans:o + CHAIN.stride]
        R = R @ d[o:o + 9].reshape(3, 3)
    o = 3 * CHAIN.stride
    R4, t4 = d[o:o + 9].reshape(3, 3), d[o + CHAIN.trans:o + CHAIN.stride]
    h = float(R4[:, 2] @ (R.T @ (pw - p) - t4))
    return t4 + h * R4[:, 2]
