"""The PUMA DH arm's forward kinematics (eqs. 2-3) as a compiled call, for the compiled loops.

:func:`dh_fk_kernel` is :func:`singav.arms.puma.kinematics.fk` inside a kernel: the same
sines and cosines (the C library's, as ``math.sin`` / ``math.cos`` in Python) and the same
formulas, compiled from their own source (:func:`~singav.arms.puma.kinematics.rotation_terms`,
:func:`~singav.arms.puma.kinematics.wrist_terms`), so the two give the tool frame bit for bit
(``tests/arms/test_compiled_kinematics.py``). Its constants are the DH lengths
g = [a1, a2, a3, d3, d4, d6] (m).
"""

from __future__ import annotations

import math

from numba import njit

from singav.arms.puma.kinematics import rotation_terms, wrist_terms

_rotation = njit(cache=True)(rotation_terms)
_wrist = njit(cache=True)(wrist_terms)


@njit(cache=True)
def dh_fk_kernel(q, g, R, p):
    """R (3, 3) and p (3,) (m) of the tool frame at q (rad) for the DH lengths g (m); returns 0
    (:data:`singav.jit.FK_SIGNATURE`).
    """
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s2, c2 = math.sin(q[1]), math.cos(q[1])
    s4, c4 = math.sin(q[3]), math.cos(q[3])
    s5, c5 = math.sin(q[4]), math.cos(q[4])
    s6, c6 = math.sin(q[5]), math.cos(q[5])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    r = _rotation(s1, c1, s4, c4, s5, c5, s6, c6, s23, c23)
    for i in range(3):
        for j in range(3):
            R[i, j] = r[3 * i + j]
    x, y, z = _wrist(g[0], g[1], g[2], g[3], g[4], s1, c1, s2, c2, s23, c23)
    d6 = g[5]
    p[0], p[1], p[2] = x + d6 * R[0, 2], y + d6 * R[1, 2], z + d6 * R[2, 2]
    return 0
