"""A UR-pattern URDF arm off the exact pattern within the tolerance (singav's extension).

:class:`URTrue` serves the true arm through the UR separation's rows
(:mod:`singav.arms.ur._true`, :mod:`singav.arms.correction`; docs/ur.md, "True arms"). Its
nominal arm is the planar form's (:func:`singav.arms.ur._kernels.planar_constants` on the
geometry at q = 0, which takes axes 3 and 4 exactly parallel to axis 2).

Rate bound (:func:`true_tables`, for :func:`singav.arms.correction.ul_rate_bound`): with
a = z2, p_ref on axis 5, the constants (each relating features of one link or of links joined
about a shared axis, so constant over q) E4 = |p_ref - p4|, U3 = |p4 - p3|, u2 = |u2|,
R3 = U3 + E4 ≥ |p_ref - p3|, R1 ≥ |p_ref - p1|, d56 the distance of axes 5 and 6, r_e ≥
|p_e - p_ref|, σ23 = |a × z3|, σ24 ≤ sin(asin σ23 + asin |z3 × z4|) ≥ |a × z4|, and the range
of |z5p| = |z5 × a| and of |z5·a| over the angles between a and z5 that those allow, each
entry of the normalised rows is bounded by Cauchy-Schwarz (the deviations bound the entries
above the nominal arm's triangle).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav.arms.chain import ChainData, chain_geometry_py
from singav.arms.family import Sizing
from singav.arms.tolerance import Tolerance
from singav.arms.true_family import TrueArmFamily
from singav.arms.ur._kernels import PLANAR, planar_constants, separated_ur_planar
from singav.arms.ur._true import (
    SPEC,
    UR_TRUE,
    separated_true_ur,
    separated_true_ur_batch,
    true_constants,
    ur_row_matrix,
)
from singav.arms.ur.geometry import URModel
from singav.reciprocals import EXACT

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


class URBoundGeometry(NamedTuple):
    """The constants of the module docstring (m, and 1 for sines and cosines)."""

    u2: float
    u3_0: float
    u3min: float
    U3: float
    E4: float
    R1: float
    R3: float
    d56: float
    r_e: float
    s23: float
    s24: float
    c23: float
    c4a: float
    z5p0: float
    z5p_min: float
    z5p_max: float
    z5a_max: float


def _feet(p1: Array, z1: Array, p2: Array, z2: Array) -> tuple[float, float]:
    w = p1 - p2
    b = float(z1 @ z2)
    d, e = float(z1 @ w), float(z2 @ w)
    den = 1.0 - b * b
    return (b * e - d) / den, (e - b * d) / den


def _perp(x: Array, a: Array) -> Array:
    return x - (x @ a) * a


def bound_geometry(Z: Array, P: Array, pe: Array, h: float) -> URBoundGeometry:
    """The constants from the true axes Z, joint origins P and tool point at q = 0."""
    a = Z[1]
    pref = P[4] + h * Z[4]
    G = P[5] + _feet(P[4], Z[4], P[5], Z[5])[1] * Z[5]
    w = P[3] - P[2]
    U3 = float(np.linalg.norm(w))
    s23 = float(np.linalg.norm(np.cross(a, Z[2])))
    ax = abs(float(w @ Z[2])) + float(np.linalg.norm(_perp(w, Z[2]))) * s23
    ang_a4 = math.asin(min(1.0, s23)) + math.asin(min(1.0, float(np.linalg.norm(
        np.cross(Z[2], Z[3])))))
    th45 = math.acos(max(-1.0, min(1.0, float(Z[3] @ Z[4]))))
    angles = np.linspace(max(0.0, th45 - ang_a4), min(math.pi, th45 + ang_a4), 65)
    E4 = float(np.linalg.norm(pref - P[3]))
    return URBoundGeometry(
        u2=float(np.linalg.norm(_perp(P[2] - P[1], a))),
        u3_0=float(np.linalg.norm(_perp(w, a))),
        u3min=math.sqrt(max(0.0, U3 * U3 - ax * ax)), U3=U3, E4=E4,
        R1=float(np.linalg.norm(P[1] - P[0]) + np.linalg.norm(P[2] - P[1])) + U3 + E4,
        R3=U3 + E4, d56=float(np.linalg.norm(pref - G)),
        r_e=float(np.linalg.norm(pref - G) + np.linalg.norm(pe - G)),
        s23=s23, s24=math.sin(min(ang_a4, math.pi / 2)), c23=abs(float(a @ Z[2])),
        c4a=math.cos(min(ang_a4, math.pi / 2)),
        z5p0=float(np.linalg.norm(_perp(Z[4], a))),
        z5p_min=float(np.min(np.sin(angles))) if th45 - ang_a4 > 0 or th45 + ang_a4 < math.pi
        else 0.0,
        z5p_max=1.0 if th45 - ang_a4 <= math.pi / 2 <= th45 + ang_a4
        else float(np.max(np.sin(angles))),
        z5a_max=float(np.max(np.abs(np.cos(angles)))))


def true_tables(g: URBoundGeometry, v: float, w: float) -> tuple[Array, Array]:
    """(mbar, rbar) of the normalised UR rows (order q1, q6, q5, q2, q3, q4) for |v|, |w|."""
    U3, E4, u2, n2 = g.U3, g.E4, g.u2, g.u3_0 ** 2
    f1, f2 = g.z5p_max / g.z5p0, g.z5p_max / g.z5p0 ** 2
    dev5 = max(abs(g.z5p_max ** 2 - g.z5p0 ** 2), abs(g.z5p_min ** 2 - g.z5p0 ** 2)) / g.z5p0 ** 2
    lo = (g.c23 * g.u3min ** 2 - U3 * g.s23 * g.R3) / n2
    hi = (U3 * U3 + U3 * g.s23 * g.R3) / n2
    dev3 = max(abs(hi - 1.0), abs(lo - 1.0))
    el = np.array([U3 * g.R1 + U3 * E4, U3 * g.d56 + U3 * E4, U3 * E4 * g.z5a_max, 0.0,
                   U3 * g.s23 * g.R3, U3 * g.s24 * E4])
    m = np.array([
        [0.0, g.d56, 0.0, 0.0, g.R3 * g.s23, E4 * g.s24],
        [f1, 0.0, 0.0, 0.0, g.s23 / g.z5p0, g.s24 / g.z5p0],
        [f2, f2, dev5, 0.0, g.z5p_max * g.s23 / g.z5p0 ** 2, g.z5p_max * g.s24 / g.z5p0 ** 2],
        el / u2,
        np.concatenate([el[:3], [U3 * (u2 + U3)], [dev3 * n2], el[5:]]) / n2,
        [1.0, 1.0, g.z5a_max, 1.0, 1.0, 1.0 - g.c4a]])
    V = v + g.r_e * w
    rbar = np.array([V, f1 * w, f2 * w, (U3 * V + U3 * E4 * w) / u2,
                     (U3 * V + U3 * E4 * w) / n2, w])
    return m, rbar


class URTrue(TrueArmFamily):
    """A UR-pattern arm read from a URDF, off the exact pattern within the tolerance.

    Args:
        pattern: the checked geometry (:func:`singav.arms.ur.geometry.check_ur_joints`) with
            its deviations.
        tolerance: the tolerance it was accepted with.
    """

    name = "ur"
    kernels = (separated_true_ur, separated_true_ur_batch)
    params_at = UR_TRUE.params
    fac = SPEC[2]
    perm = SPEC[3]

    def __init__(self, pattern: URModel, tolerance: Tolerance) -> None:
        super().__init__(pattern.deviations, tolerance)
        self.pattern = pattern
        self._geom: URBoundGeometry | None = None
        self._args = (0.0, 1.0, 1.0, 1.0, 1.0, 1.0)  # h, |z5p|, |u2|, |u3|, s3, s4
        self._nc: Array | None = None

    def _prepare(self, arm: Arm, chain: ChainData) -> None:
        Z, P, pw, pe = chain_geometry_py(np.zeros(6), chain.data)
        h = _feet(P[4], Z[4], P[5], Z[5])[0]  # p_ref: foot of the 5-6 normal on axis 5
        a = Z[1]
        self._geom = g = bound_geometry(Z, P, pe, h)
        self._args = (h, g.z5p0, g.u2, g.u3_0, math.copysign(1.0, float(Z[2] @ a)),
                      math.copysign(1.0, float(Z[3] @ a)))
        pref = P[4] + h * Z[4]
        self._nc = planar_constants(Z, P, pref, pe, np.zeros(6), EXACT)

    def _constants(self, p: Array, code: int) -> Array:
        assert self.chain is not None
        h, z5p, u2, u3, s3, s4 = self._args
        return true_constants(self.chain, h, z5p, u2, u3, s3, s4, p, code)

    def _row_matrix(self, q: Array) -> Array:
        assert self._fc is not None
        return ur_row_matrix(np.ascontiguousarray(q, dtype=float), self._fc)

    def _bound_tables(self, v: float, w: float) -> tuple[Array, Array]:
        assert self._geom is not None
        return true_tables(self._geom, v, w)

    def nominal_factors(self, q: Array) -> Array:
        """The nominal (planar-form) arm's factors."""
        assert self._nc is not None
        separated_ur_planar(np.ascontiguousarray(q), np.zeros(6), self._nc, np.empty(6))
        return self._nc[PLANAR.diag:PLANAR.diag + 3].copy()

    def nominal_rates(self, q: Array, twist: Array) -> Array:
        """The nominal (planar-form) arm's exact rates (NaN where singular)."""
        assert self._nc is not None
        out = np.full(6, np.nan)
        separated_ur_planar(np.ascontiguousarray(q), np.ascontiguousarray(twist), self._nc, out)
        return out

    def nominal_parameters(self) -> dict[str, float]:
        """The nominal arm's lengths (m): |u2|, |u3|, |p_w - p4|⊥ (e4), tool offset."""
        g = self.pattern.geometry
        return {"u2": g.u2, "u3": g.u3, "e4": g.e4, "z5p": g.z5p}

    def sizing(self, arm: Arm) -> Sizing:
        """(|u2|, |u3|) (m), as the exact UR arm's."""
        g = self.pattern.geometry
        return Sizing(g.u2, g.u3)
