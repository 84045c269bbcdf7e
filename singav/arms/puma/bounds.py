"""Joint-rate bounds of URDF PUMA-pattern arms (coordinate-free; singav's own derivation).

Constants (:class:`PumaBoundGeometry`, read from the arm's chain at q = 0, each constant over
the configuration space because it relates two features fixed in one link, or in links joined
by one joint about an axis the features share): p_ref the reference point on axis 4 (the
wrist centre on an exact arm), r_i = p_ref - p_i, and

    a2 = |(p3 - p2)⊥z2|, Lr3 = |r3|, Lc = |r3⊥z3|, Lq = min(Lr3, Lc + σ23 Lr3) ≥ |r3⊥z2|,
    β ≥ |r1·z2| (the shoulder offset d3 of an exact arm), R1 ≥ |p_ref - p1|,
    r_e ≥ |p_e - p_ref|, and the deviations: σ23 = |z2 × z3|, c12 = |z1·z2|, c45 = |z4·z5|,
    c56 = |z5·z6|, d45 (distance of p_ref from axis 5), D6 ≥ its distance from axis 6.

**Exact arms** (:func:`cf_rate_bound`; the coordinate-free kernel of docs/derivations.md,
section 7, and the identified DH table's kernel, which computes the same rates): each line of
the kernel bounded by the triangle and Cauchy-Schwarz inequalities, with |ρ_i| ≤ B_i:

    |v_w| ≤ V = v + r_e w,   |q̇1| ≤ t1 = B1 V,   |v'⊥| ≤ V' = V + β t1
    |q̇2| ≤ t2 = B2 (L/a2) V'          (L = Lc, the wrist centre's distance from axis 3)
    |q̇3| ≤ t3 = V'/L + (1 + a2/L) t2   ("direction";  "paper": t3 = B2 (a2 + L)/a2 V')
    |w_r| ≤ W = w + t1 + t2 + t3,   |q̇4| ≤ B3 W,   |q̇5| ≤ W,   |q̇6| ≤ (1 + B3) W

the DH arm's bound of docs/derivations.md, section 4, with the tool point anywhere.

**True arms** (:func:`true_tables`): entrywise bounds of the normalised rows of
:mod:`singav.arms.puma._true` for :func:`singav.arms.correction.ul_rate_bound` (section 8).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav.arms.geometry import line_distance

Array = NDArray[np.float64]


class PumaBoundGeometry(NamedTuple):
    """The constants of the module docstring (m, and 1 for the cosines and sines)."""

    a2: float
    Lr3: float
    Lc: float
    Lq: float
    beta: float
    R1: float
    r_e: float
    s23: float
    c12: float
    c45: float
    c56: float
    s56: float
    d45: float
    D6: float


def normal_feet(p1: Array, z1: Array, p2: Array, z2: Array) -> tuple[float, float]:
    """Parameters t1, t2 of the feet p1 + t1 z1, p2 + t2 z2 of the common normal of two
    non-parallel lines (unit directions).
    """
    w = p1 - p2
    b = float(z1 @ z2)
    d, e = float(z1 @ w), float(z2 @ w)
    den = 1.0 - b * b
    return (b * e - d) / den, (e - b * d) / den


def bound_geometry(Z: Array, P: Array, pref: Array, pe: Array) -> PumaBoundGeometry:
    """The constants from the axes Z, joint origins P, p_ref and the tool point at q = 0."""
    z = Z
    r3 = pref - P[2]
    Lr3 = float(np.linalg.norm(r3))
    Lc = float(np.linalg.norm(np.cross(z[2], r3)))
    s23 = float(np.linalg.norm(np.cross(z[1], z[2])))
    u = P[2] - P[1]
    a2 = float(np.linalg.norm(u - (u @ z[1]) * z[1]))
    beta = abs(float((P[2] - P[0]) @ z[1] + (r3 @ z[2]) * (z[2] @ z[1]))) + Lc * s23
    R1 = float(np.linalg.norm(P[1] - P[0]) + np.linalg.norm(P[2] - P[1])) + Lr3
    d45 = line_distance(P[4], z[4], pref)
    t5, t6 = normal_feet(P[4], z[4], P[5], z[5])  # common normal of axes 5 and 6
    F, G = P[4] + t5 * z[4], P[5] + t6 * z[5]
    e5 = normal_feet(P[3], z[3], P[4], z[4])[1]  # foot on axis 5 of the 4-5 normal
    h5 = abs(t5 - e5)
    d56 = float(np.linalg.norm(F - G))
    return PumaBoundGeometry(
        a2=a2, Lr3=Lr3, Lc=Lc, Lq=min(Lr3, Lc + s23 * Lr3), beta=beta, R1=R1,
        r_e=d45 + h5 + d56 + float(np.linalg.norm(pe - G)), s23=s23,
        c12=abs(float(z[0] @ z[1])), c45=abs(float(z[3] @ z[4])), c56=abs(float(z[4] @ z[5])),
        s56=float(np.linalg.norm(np.cross(z[4], z[5]))), d45=d45, D6=d45 + h5 + d56)


def cf_rate_bound(g: PumaBoundGeometry, twist: Array, B: Array, variant: str) -> Array:
    """The exact arm's per-joint bound (rad/s) of the module docstring for the twist."""
    B1, B2, B3 = (float(b) for b in B)
    v, w = math.hypot(*twist[:3]), math.hypot(*twist[3:])
    V = v + g.r_e * w
    t1 = B1 * V
    Vp = V + g.beta * t1
    L = g.Lc
    t2 = B2 * L / g.a2 * Vp
    t3 = B2 * (g.a2 + L) / g.a2 * Vp if variant == "paper" else Vp / L + (1.0 + g.a2 / L) * t2
    W = w + t1 + t2 + t3
    return np.array([t1, t2, t3, B3 * W, W, (1.0 + B3) * W])


def true_tables(g: PumaBoundGeometry, v: float, w: float) -> tuple[Array, Array]:
    """(mbar, rbar) of the normalised PUMA rows for |v| = v, |w| = w (module docstring)."""
    lperp2 = g.beta + g.c12 * g.R1  # ≥ |(z1 × r1)⊥z2|
    lperp3 = lperp2 + g.s23 * g.R1  # ≥ |(z1 × r1)⊥z3|
    q, a2, Lc = g.Lq / g.a2, g.a2, g.Lc
    m = np.array([
        [0.0, 0.0, g.Lr3 * g.s23, 0.0, g.d45, g.D6],
        [q * lperp2, 0.0, q * g.s23 * g.Lr3, 0.0, q * g.d45, q * g.D6],
        [lperp3 / Lc, (a2 + g.Lq) / Lc, 0.0, 0.0, g.d45 / Lc, g.D6 / Lc],
        [g.s56, g.s56, g.s56, 0.0, 0.0, 0.0],
        [1.0, 1.0, 1.0, g.c45, 0.0, g.c56],
        [1.0, 1.0, 1.0, 1.0, g.c56, 0.0]])
    V = v + g.r_e * w
    rbar = np.array([V, q * V, V / Lc, g.s56 * w, w, w])
    return m, rbar
