"""The closed loop's pose error inside a kernel, rounded as the numpy/Pinocchio code rounds it.

The closed loop (:func:`singav.experiments.simulate.closed_loop`) takes the orientation error
as ``pin.log3(R_d @ R.T)`` and the error sizes as ``np.linalg.norm``. Its compiled loop must
give the same numbers, bit for bit, so that a run is the same whichever loop ran it; these
kernels compute the same operations in the same order with the same roundings:

* :func:`matmul3`, :func:`matmul3_bt` — the 3x3 products ``A B`` and ``A Bᵀ`` as numpy's BLAS
  (OpenBLAS) computes them on FMA hardware: ``c_ij = fma(a_i2, b_2j, fma(a_i1, b_1j,
  a_i0 b_0j))``;
* :func:`norm3` — ``np.linalg.norm`` of a 3-vector, ``sqrt(x·x)`` with the BLAS dot
  ``fma(x2, x2, fma(x1, x1, x0 x0))``;
* :func:`log3` — Pinocchio's ``log3`` (``pinocchio/src/spatial/log.hxx``, Pinocchio 3-4): the
  matrix renormalised (columns 1, 2 divided by their norms, then the cross products), the
  angle from the trace (Eigen sums the strided diagonal as ``d0 + (d1 + d2)``), and
  ``θ/sin θ`` times the antisymmetric part, with its Taylor expansion below
  ε_mach^(1/3) and its own branch within ε_mach^(1/3) of θ = π.

``tests/test_pose_error.py`` checks each against numpy and Pinocchio bit for bit (where numpy's
BLAS rounds with FMA, as on every x86-64 CPU since 2013; elsewhere the two differ by rounding).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from singav.jit import fma

_EPS = float(np.finfo(np.float64).eps)
#: Pinocchio's ``TaylorSeriesExpansion<double>::precision<2>()`` = ε_mach^(1/3).
PREC2 = math.pow(_EPS, 1.0 / 3.0)


@njit(cache=True)
def matmul3(A, B, C):
    """C = A B for 3x3 arrays (rounding of the module docstring)."""
    for i in range(3):
        for j in range(3):
            C[i, j] = fma(A[i, 2], B[2, j], fma(A[i, 1], B[1, j], A[i, 0] * B[0, j]))


@njit(cache=True)
def matmul3_bt(A, B, C):
    """C = A Bᵀ for 3x3 arrays (rounding of the module docstring)."""
    for i in range(3):
        for j in range(3):
            C[i, j] = fma(A[i, 2], B[j, 2], fma(A[i, 1], B[j, 1], A[i, 0] * B[j, 0]))


@njit(cache=True)
def norm3(x0, x1, x2):
    """|x| of a 3-vector as ``np.linalg.norm`` (module docstring)."""
    return math.sqrt(fma(x2, x2, fma(x1, x1, x0 * x0)))


@njit(cache=True)
def _theta_axis(i0, val, m):
    """Pinocchio's ``compute_theta_axis<i0>``: the rotation vector near θ = π from column
    ``i0`` of the renormalised matrix m (9 entries, row-major).
    """
    i1, i2 = (i0 + 1) % 3, (i0 + 2) % 3
    s = math.sqrt(val + _EPS + _EPS * _EPS) * (1.0 if m[3 * i2 + i1] >= m[3 * i1 + i2] else -1.0)
    a = np.empty(3)
    a[i0] = s / 2.0
    a[i1] = 1.0 / (2.0 * s) * (m[3 * i1 + i0] + m[3 * i0 + i1])
    a[i2] = 1.0 / (2.0 * s) * (m[3 * i2 + i0] + m[3 * i0 + i2])
    w = 1.0 / (2.0 * s) * (m[3 * i2 + i1] - m[3 * i1 + i2])
    n = math.sqrt((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2])
    angle = 2.0 * math.atan2(n, w)
    return angle * (a[0] / n), angle * (a[1] / n), angle * (a[2] / n)


@njit(cache=True)
def _renormalized(R):
    """Pinocchio's ``renormalize_rotation_matrix``: columns 1 and 2 normalised, then
    c3 = c1 × c2 and c1 = c2 × c3; the result's 9 entries, row-major.
    """
    n0 = math.sqrt((R[0, 0] * R[0, 0] + R[1, 0] * R[1, 0]) + R[2, 0] * R[2, 0])
    n1 = math.sqrt((R[0, 1] * R[0, 1] + R[1, 1] * R[1, 1]) + R[2, 1] * R[2, 1])
    a0, a1, a2 = R[0, 0] / n0, R[1, 0] / n0, R[2, 0] / n0
    b0, b1, b2 = R[0, 1] / n1, R[1, 1] / n1, R[2, 1] / n1
    c0, c1, c2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    a0, a1, a2 = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
    return a0, b0, c0, a1, b1, c1, a2, b2, c2


@njit(cache=True)
def log3(R, w):
    """Set w (3,) to Pinocchio's ``log3(R)`` of a 3x3 rotation (rad; module docstring)."""
    m = _renormalized(R)
    tr = m[0] + (m[4] + m[8])
    cos_value = (tr - 1.0) / 2.0
    if cos_value < -1.0 + PREC2:  # within ε^(1/3) of θ = π: Pinocchio's singular branch
        v0 = (2.0 * m[0] - tr) + 1.0
        v1 = (2.0 * m[4] - tr) + 1.0
        v2 = (2.0 * m[8] - tr) + 1.0
        i0 = (0 if v0 >= v2 else 2) if v0 >= v1 else (1 if v1 >= v2 else 2)
        w[0], w[1], w[2] = _theta_axis(i0, (v0, v1, v2)[i0], m)
        return
    acos_expansion = math.sqrt(2.0 * (1.0 - cos_value) + _EPS * _EPS)
    if tr <= 3.0 - PREC2:
        theta = math.acos(cos_value) if tr >= -1.0 + PREC2 else math.pi - acos_expansion
    else:
        theta = acos_expansion
    u0, u1, u2 = 0.5 * (m[7] - m[5]), 0.5 * (m[2] - m[6]), 0.5 * (m[3] - m[1])
    n2 = (u0 * u0 + u1 * u1) + u2 * u2
    t = theta / math.sin(theta) if theta >= PREC2 else (1.0 + n2 / 6.0) + n2 * n2 * 3.0 / 40.0
    w[0], w[1], w[2] = t * u0, t * u1, t * u2
