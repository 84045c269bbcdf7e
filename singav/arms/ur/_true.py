"""The UR family's kernel for a true arm off the exact pattern (singav's extension).

The rows of the nominal UR separation (docs/ur.md; docs/derivations.md, section 8) written
from the **true** chain's geometry at q, in the order of the separated inverse, unknowns
(q̇1, q̇6, q̇5, q̇2, q̇3, q̇4), normalised so that each pivot is a factor or 1. With a = z2, the
reference point p_ref on axis 5 (the foot of the common normal of axes 5 and 6; the wrist
point on an exact arm), e4 = p_ref - p4, u3 = (p4 - p3)⊥a and the constants of the nominal
arm |u2|, |u3|, |z5p| (at q = 0), s3, s4 = sign(z_j·a):

    row 0 (k1)   -a · v                                 pivot -a·(z1 × (p_ref - p1)) = k1 (m)
    row 1 (k3)   -(a × z5) · w / |z5p|                  pivot k3
    row 2        z5p · w / |z5p|²                       pivot 1 (q̇5), z5p = z5 - (z5·a) a
    row 3 (k2)   -(u3 · v - (u3·(a × e4)) a · w)/|u2|     pivot k2 (m)
    row 4        s3 ((a × u3) · v - ((a × u3)·(a × e4)) a · w)/|u3|²   pivot 1 (q̇3)
    row 5        s4 a · w                               pivot 1 (q̇4)

(v the linear velocity at p_ref, w the angular velocity). On an exact arm these are the steps
of :func:`singav.arms.ur._kernels.ur_core`; the elimination is
:func:`singav.arms.correction.corrected_rates`.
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


class URTrueLayout(NamedTuple):
    """Named offsets of the constants of :func:`separated_true_ur` (:func:`true_constants`).

    Entries ``[0, CHAIN.size)`` are the chain array. Attributes: h (p_ref = p5 + h z5, m);
    inv_z5p (1/|z5p|), inv_z5p2 (1/|z5p|²), inv_u2 (1/|u2|, 1/m), k4 (s3/|u3|², 1/m²), s4;
    params (6), code, work (:data:`singav.arms.correction.WORK`), diag (the last six), size.
    """

    h: int
    inv_z5p: int
    inv_z5p2: int
    inv_u2: int
    k4: int
    s4: int
    params: int
    code: int
    work: int
    diag: int
    size: int


_N = CHAIN.size
#: The layout of the UR true-arm constants.
UR_TRUE = URTrueLayout(h=_N, inv_z5p=_N + 1, inv_z5p2=_N + 2, inv_u2=_N + 3, k4=_N + 4,
                       s4=_N + 5, params=_N + 6, code=_N + 12, work=_N + 13,
                       diag=_N + 13 + WORK, size=_N + 19 + WORK)
#: (params_at, code_at, the factor of singular rows 0, 1, 3, the joint of each unknown).
SPEC = (UR_TRUE.params, UR_TRUE.code, (0, 2, 1), (0, 5, 4, 1, 2, 3))
_PERM = SPEC[3]


@njit(cache=True, inline="always")
def _row(M, i, lx, ly, lz, ax, ay, az, lv, g):
    """Row i of M: the functional (linear l, angular a) on the columns of joints _PERM."""
    for k in range(6):
        j = _PERM[k]
        M[6 * i + k] = (lx * lv[3 * j] + ly * lv[3 * j + 1] + lz * lv[3 * j + 2]
                        + ax * g[3 * j] + ay * g[3 * j + 1] + az * g[3 * j + 2])


@njit(cache=True, inline="always")
def ur_rows(g, c, tw, M, r):
    """p_ref, the normalised matrix M (flat 6x6) and r of the module docstring."""
    L = UR_TRUE
    h = c[L.h]
    g[PREF], g[PREF + 1], g[PREF + 2] = (g[30] + h * g[12], g[31] + h * g[13],
                                         g[32] + h * g[14])
    ax, ay, az = g[3], g[4], g[5]
    z5x, z5y, z5z = g[12], g[13], g[14]
    ux, uy, uz = g[27] - g[24], g[28] - g[25], g[29] - g[26]
    t = ux * ax + uy * ay + uz * az
    ux, uy, uz = ux - t * ax, uy - t * ay, uz - t * az  # u3
    ex, ey, ez = cross3(ax, ay, az, g[PREF] - g[27], g[PREF + 1] - g[28], g[PREF + 2] - g[29])
    nx, ny, nz = cross3(ax, ay, az, z5x, z5y, z5z)  # a × z5
    t = z5x * ax + z5y * ay + z5z * az
    px, py, pz = z5x - t * ax, z5y - t * ay, z5z - t * az  # z5p
    mx, my, mz = cross3(ax, ay, az, ux, uy, uz)  # a × u3
    g3 = ux * ex + uy * ey + uz * ez  # u3·(a × e4)
    g4 = mx * ex + my * ey + mz * ez
    i5, i52, iu2, k4, s4 = c[L.inv_z5p], c[L.inv_z5p2], c[L.inv_u2], c[L.k4], c[L.s4]
    lv = lever(g, 0) + lever(g, 1) + lever(g, 2) + lever(g, 3) + lever(g, 4) + lever(g, 5)
    rows = ((-ax, -ay, -az, 0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0, -nx * i5, -ny * i5, -nz * i5),
            (0.0, 0.0, 0.0, px * i52, py * i52, pz * i52),
            (-ux * iu2, -uy * iu2, -uz * iu2, g3 * iu2 * ax, g3 * iu2 * ay, g3 * iu2 * az),
            (mx * k4, my * k4, mz * k4, -g4 * k4 * ax, -g4 * k4 * ay, -g4 * k4 * az),
            (0.0, 0.0, 0.0, s4 * ax, s4 * ay, s4 * az))
    vx, vy, vz, wx, wy, wz = twist_at(tw, g)
    for i in range(6):
        f = rows[i]
        _row(M, i, f[0], f[1], f[2], f[3], f[4], f[5], lv, g)
        r[i] = f[0] * vx + f[1] * vy + f[2] * vz + f[3] * wx + f[4] * wy + f[5] * wz


@njit(cache=True, error_model="numpy")
def separated_true_ur(q, twist, c, out):
    """Joint rates of a true UR-pattern arm at one configuration (module docstring).

    q (6,) rad, twist (6,) [v; w] of the tool point in the base frame, c from
    :func:`true_constants` (its last six entries receive the diagnostics), out (6,) the rates
    (rad/s). Status 0 ok, 1 input beyond the accepted bounds, 2 non-finite rates or a singular
    true Jacobian, 3 an argument that is not a vector of 6 entries.
    """
    if q.ndim != 1 or twist.ndim != 1:
        return 3
    if q.shape[0] != 6 or twist.shape[0] != 6:
        return 3
    return corrected_single(q, twist, c, out, UR_TRUE.work, UR_TRUE.diag, ur_rows, SPEC)


@njit(cache=True, error_model="numpy")
def separated_true_ur_batch(Q, TWIST, c, OUT, DIAG):
    """Row-wise :func:`separated_true_ur`; returns the first failing row's status (or 0)."""
    return corrected_batch(Q, TWIST, c, OUT, DIAG, ur_rows, SPEC)


def true_constants(chain: ChainData, h: float, z5p: float, u2: float, u3: float, s3: float,
                   s4: float, p: ArrayLike, code: int) -> Array:
    """The constant array (layout :data:`UR_TRUE`) of :func:`separated_true_ur`.

    Args:
        chain: the arm's compiled chain.
        h: p_ref = p5 + h z5 (m).
        z5p: |z5 - (z5·a) a| at q = 0.
        u2: |u2| (m).
        u3: |u3| at q = 0 (m).
        s3: sign(z3·a).
        s4: sign(z4·a).
        p: the damping [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3], ≥ 0.
        code: EXACT, DR or EDR.

    Raises:
        ValueError: naming the bad argument.
    """
    L = UR_TRUE
    p = check_chain_damping(chain, p, code)
    c = np.zeros(L.size)
    c[:CHAIN.size] = chain.data
    c[L.h] = h
    z5p = _validate.positive(z5p, "z5p")
    c[L.inv_z5p], c[L.inv_z5p2] = 1.0 / z5p, 1.0 / (z5p * z5p)
    c[L.inv_u2] = 1.0 / _validate.positive(u2, "u2")
    c[L.k4] = s3 / _validate.positive(u3, "u3") ** 2
    c[L.s4] = s4
    c[L.params:L.params + 6] = p
    c[L.code] = code
    return c


@njit(cache=True, error_model="numpy")
def ur_row_matrix(q, c):
    """W(q) of the UR rows (:func:`singav.arms.correction.row_matrix`)."""
    return row_matrix(q, c, ur_rows)
