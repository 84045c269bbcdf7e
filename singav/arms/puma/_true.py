"""The PUMA family's kernel for a true arm off the exact pattern (singav's own).

The rows of the nominal PUMA separation (docs/derivations.md, sections 7 and 8), written from
the **true** chain's geometry at q and normalised so that each pivot is a factor or 1, with
the reference point p_ref on axis 4 (the foot of the common normal of axes 4 and 5; the wrist
centre on an exact arm):

    row 0 (k1)   z2 · v                     pivot z2·(z1 × r1) = k1            (m)
    row 1 (k2)   q · v / a2                 q = r3 - (r3·z2) z2, pivot k2      (m)
    row 2        (z3 × r3) · v / |z3 × r3|²  pivot 1 (thd3)
    row 3 (k3)   -(z5 × z6) · w             pivot -z4·(z5 × z6) = k3
    row 4        z5 · w                     pivot 1 (thd5)
    row 5        z6 · w                     pivot 1 (thd6)

(v the linear velocity at p_ref, w the angular velocity, r_i = p_ref - p_i); the elimination
is :func:`singav.arms.correction.corrected_rates`. On an exact arm these rows give the
coordinate-free rates of section 7, "direction" variant.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.chain import CHAIN, ChainData, check_chain_damping
from singav.arms.correction import (
    PREF,
    WORK,
    corrected_batch,
    corrected_single,
    lever,
    row_matrix,
    twist_at,
)
from singav.kernels_common import cross3

Array = NDArray[np.float64]


class PumaTrueLayout(NamedTuple):
    """Named offsets of the constants of :func:`separated_true_puma` (:func:`true_constants`).

    Entries ``[0, CHAIN.size)`` are the chain array (:data:`singav.arms.chain.CHAIN`).

    Attributes:
        h: p_ref = p4 + h z4 (m). inv_a2: 1/a2 (1/m). inv_c3: 1/|z3 × r3|² (1/m²).
        params: the damping (6 entries). code: the reciprocal code.
        work: the work vector of a single call (:data:`singav.arms.correction.WORK`).
        diag: the diagnostics of a single call (the last six entries). size: the length.
    """

    h: int
    inv_a2: int
    inv_c3: int
    params: int
    code: int
    work: int
    diag: int
    size: int


#: The layout of the PUMA true-arm constants.
PUMA_TRUE = PumaTrueLayout(h=CHAIN.size, inv_a2=CHAIN.size + 1, inv_c3=CHAIN.size + 2,
                           params=CHAIN.size + 3, code=CHAIN.size + 9, work=CHAIN.size + 10,
                           diag=CHAIN.size + 10 + WORK, size=CHAIN.size + 16 + WORK)
#: (params_at, code_at, the factor of singular rows 0, 1, 3, the joint of each unknown).
SPEC = (PUMA_TRUE.params, PUMA_TRUE.code, (0, 1, 2), (0, 1, 2, 3, 4, 5))


@njit(cache=True, inline="always")
def _lin_row(M, i, fx, fy, fz, lv):
    """Row i of M from a linear functional f and the six levers lv (18-tuple)."""
    for j in range(6):
        M[6 * i + j] = fx * lv[3 * j] + fy * lv[3 * j + 1] + fz * lv[3 * j + 2]


@njit(cache=True, inline="always")
def _ang_row(M, i, fx, fy, fz, g):
    """Row i of M from an angular functional f and the six axes g[0:18]."""
    for j in range(6):
        M[6 * i + j] = fx * g[3 * j] + fy * g[3 * j + 1] + fz * g[3 * j + 2]


@njit(cache=True, inline="always")
def puma_rows(g, c, tw, M, r):
    """p_ref, the normalised matrix M (flat 6x6) and r of the module docstring."""
    L = PUMA_TRUE
    h = c[L.h]
    g[PREF], g[PREF + 1], g[PREF + 2] = (g[27] + h * g[9], g[28] + h * g[10],
                                         g[29] + h * g[11])
    r3x, r3y, r3z = g[PREF] - g[24], g[PREF + 1] - g[25], g[PREF + 2] - g[26]
    z2x, z2y, z2z = g[3], g[4], g[5]
    t = r3x * z2x + r3y * z2y + r3z * z2z
    ia2, ic3 = c[L.inv_a2], c[L.inv_c3]
    qx, qy, qz = (r3x - t * z2x) * ia2, (r3y - t * z2y) * ia2, (r3z - t * z2z) * ia2
    cx, cy, cz = cross3(g[6], g[7], g[8], r3x, r3y, r3z)
    cx, cy, cz = cx * ic3, cy * ic3, cz * ic3
    fx, fy, fz = cross3(g[12], g[13], g[14], g[15], g[16], g[17])
    l0, l1, l2, l3, l4, l5 = lever(g, 0), lever(g, 1), lever(g, 2), lever(g, 3), lever(g, 4), \
        lever(g, 5)
    lv = l0 + l1 + l2 + l3 + l4 + l5
    _lin_row(M, 0, z2x, z2y, z2z, lv)
    _lin_row(M, 1, qx, qy, qz, lv)
    _lin_row(M, 2, cx, cy, cz, lv)
    _ang_row(M, 3, -fx, -fy, -fz, g)
    _ang_row(M, 4, g[12], g[13], g[14], g)
    _ang_row(M, 5, g[15], g[16], g[17], g)
    vx, vy, vz, wx, wy, wz = twist_at(tw, g)
    r[0] = z2x * vx + z2y * vy + z2z * vz
    r[1] = qx * vx + qy * vy + qz * vz
    r[2] = cx * vx + cy * vy + cz * vz
    r[3] = -(fx * wx + fy * wy + fz * wz)
    r[4] = g[12] * wx + g[13] * wy + g[14] * wz
    r[5] = g[15] * wx + g[16] * wy + g[17] * wz


@njit(cache=True, error_model="numpy")
def separated_true_puma(q, twist, c, out):
    """Joint rates of a true PUMA-pattern arm at one configuration (module docstring).

    q (6,) rad, twist (6,) [v; w] of the tool point in the base frame, c from
    :func:`true_constants` (its last six entries receive the diagnostics), out (6,) the rates
    (rad/s). Status 0 ok, 1 input beyond the accepted bounds, 2 non-finite rates or a singular
    true Jacobian, 3 an argument that is not a vector of 6 entries.
    """
    if q.ndim != 1 or twist.ndim != 1:
        return 3
    if q.shape[0] != 6 or twist.shape[0] != 6:
        return 3
    return corrected_single(q, twist, c, out, PUMA_TRUE.work, PUMA_TRUE.diag, puma_rows, SPEC)


@njit(cache=True, error_model="numpy")
def separated_true_puma_batch(Q, TWIST, c, OUT, DIAG):
    """Row-wise :func:`separated_true_puma`; returns the first failing row's status (or 0)."""
    return corrected_batch(Q, TWIST, c, OUT, DIAG, puma_rows, SPEC)


def true_constants(chain: ChainData, h: float, a2: float, c3sq: float, p: ArrayLike,
                   code: int) -> Array:
    """The constant array (layout :data:`PUMA_TRUE`) of :func:`separated_true_puma`.

    Args:
        chain: the arm's compiled chain.
        h: p_ref = p4 + h z4 (m).
        a2: the distance of axes 2 and 3 (m).
        c3sq: |z3 × r3|² (m²).
        p: the damping [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3], ≥ 0.
        code: EXACT, DR or EDR.

    Raises:
        ValueError: naming the bad argument.
    """
    L = PUMA_TRUE
    p = check_chain_damping(chain, p, code)
    c = np.zeros(L.size)
    c[:CHAIN.size] = chain.data
    c[L.h] = h
    c[L.inv_a2] = 1.0 / _validate.positive(a2, "a2")
    c[L.inv_c3] = 1.0 / _validate.positive(c3sq, "c3sq")
    c[L.params:L.params + 6] = p
    c[L.code] = code
    return c


@njit(cache=True, error_model="numpy")
def puma_row_matrix(q, c):
    """W(q) of the PUMA rows (:func:`singav.arms.correction.row_matrix`)."""
    return row_matrix(q, c, puma_rows)
