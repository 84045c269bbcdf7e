"""Compiled scalar formulas shared by the kinematics and the separation kernels.

Each formula lives here once; :mod:`singav.kinematics` and :mod:`singav.separation`
call these functions (numba ``njit``, also callable from Python).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")
def singular_factors(a1: float, a2: float, a3: float, d4: float,
                     q2: float, q3: float, q5: float) -> tuple[float, float, float]:
    """Singular factors of eq. (14): (k1, k2, k3) in (m, m, 1).

    k1 = a1 + a2 c2 + a3 c23 - d4 s23 (internal / shoulder; = M of eq. 11),
    k2 = a3 s3 + d4 c3 (boundary / elbow), k3 = s5 (wrist).
    det J11 = a2 k1 k2, det J22 = -k3, det J = -a2 k1 k2 k3 (kinematics.md section 4).
    """
    s23 = math.sin(q2 + q3)
    c23 = math.cos(q2 + q3)
    k1 = a1 + a2 * math.cos(q2) + a3 * c23 - d4 * s23
    k2 = a3 * math.sin(q3) + d4 * math.cos(q3)
    k3 = math.sin(q5)
    return k1, k2, k3
