"""A PUMA-pattern URDF arm off the exact pattern within the tolerance (singav's own).

:class:`PumaTrue` serves the true arm through the PUMA separation's rows
(:mod:`singav.arms.puma._true`, :mod:`singav.arms.correction`; docs/derivations.md,
section 8). Its nominal arm is the DH table of :mod:`singav.arms.puma.dh_identify` built with
the right angles of the table imposed (``check=False``: the table differs from the true arm
by the deviation), served by the identified-table kernel, or none when no table fits (axes 3
and 4 far from perpendicular).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from singav.arms.chain import ChainData, chain_geometry_py
from singav.arms.family import Sizing
from singav.arms.puma._kernels import MAPPED_C, PAPER, mapped_constants, separated_dh_mapped
from singav.arms.puma._true import (
    PUMA_TRUE,
    SPEC,
    puma_row_matrix,
    separated_true_puma,
    separated_true_puma_batch,
    true_constants,
)
from singav.arms.puma.bounds import PumaBoundGeometry, bound_geometry, normal_feet, true_tables
from singav.arms.puma.dh_identify import DHIdentification, IdentificationFailed, identify
from singav.arms.puma.pattern import PumaPattern
from singav.arms.tolerance import Tolerance
from singav.arms.true_family import TrueArmFamily
from singav.reciprocals import EXACT

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


class PumaTrue(TrueArmFamily):
    """A PUMA-pattern arm read from a URDF, off the exact pattern within the tolerance.

    Args:
        pattern: the checked geometry (:func:`singav.arms.puma.pattern.check_pattern`) with
            its deviations.
        tolerance: the tolerance it was accepted with.
    """

    name = "puma"
    kernels = (separated_true_puma, separated_true_puma_batch)
    params_at = PUMA_TRUE.params
    fac = SPEC[2]
    perm = SPEC[3]

    def __init__(self, pattern: PumaPattern, tolerance: Tolerance) -> None:
        super().__init__(pattern.deviations, tolerance)
        self.pattern = pattern
        self.nominal: DHIdentification | None = None
        #: why no nominal DH table was built (None when one was)
        self.nominal_failure: str | None = None
        self._geom: PumaBoundGeometry | None = None
        self._h = self._c3sq = 0.0
        self._nc: Array | None = None  # the nominal table's kernel constants (exact)

    def _prepare(self, arm: Arm, chain: ChainData) -> None:
        Z, P, _, pe = chain_geometry_py(np.zeros(6), chain.data)
        self._h = normal_feet(P[3], Z[3], P[4], Z[4])[0]  # p_ref: foot of the 4-5 normal
        pref = P[3] + self._h * Z[3]
        self._c3sq = float(np.linalg.norm(np.cross(Z[2], pref - P[2]))) ** 2
        self._geom = bound_geometry(Z, P, pref, pe)
        try:
            d = identify(chain, arm.model, ortho_tol=2.0 * math.sin(self.tolerance.angle),
                         wrist=self._wrist(Z, P), check=False)
        except IdentificationFailed as exc:
            self.nominal_failure = str(exc)
            return
        self.nominal = d
        t = d.dh
        self._nc = mapped_constants([t.a1, t.a2, t.a3, t.d3, t.d4, t.d6], np.zeros(6), EXACT,
                                    PAPER, d.base.rotation, d.signs, d.offsets, d.e6, d.general)

    @staticmethod
    def _wrist(Z: Array, P: Array) -> Array:
        """The least-squares point of axes 4-6 (the nominal wrist centre)."""
        A, b = np.zeros((3, 3)), np.zeros(3)
        for k in (3, 4, 5):
            M = np.eye(3) - np.outer(Z[k], Z[k])
            A += M
            b += M @ P[k]
        return np.asarray(np.linalg.lstsq(A, b, rcond=None)[0], dtype=float)

    def _constants(self, p: Array, code: int) -> Array:
        assert self.chain is not None
        return true_constants(self.chain, self._h, self.pattern.a2, self._c3sq, p, code)

    def _row_matrix(self, q: Array) -> Array:
        assert self._fc is not None
        return puma_row_matrix(np.ascontiguousarray(q, dtype=float), self._fc)

    def _bound_tables(self, v: float, w: float) -> tuple[Array, Array]:
        assert self._geom is not None
        return true_tables(self._geom, v, w)

    def nominal_factors(self, q: Array) -> Array:
        """The nominal DH table's factors (eq. 14; the true ones where no table was built)."""
        if self._nc is None:
            assert self.chain is not None and self._fc is not None
            separated_true_puma(np.ascontiguousarray(q), np.zeros(6), self._fc, np.empty(6))
            return self._fc[-6:-3].copy()
        separated_dh_mapped(np.ascontiguousarray(q), np.zeros(6), self._nc, np.empty(6))
        return self._nc[MAPPED_C.diag:MAPPED_C.diag + 3].copy()

    def nominal_rates(self, q: Array, twist: Array) -> Array:
        """The nominal DH table's exact rates (NaN where singular or without a table)."""
        out = np.full(6, np.nan)
        if self._nc is not None:
            separated_dh_mapped(np.ascontiguousarray(q), np.ascontiguousarray(twist), self._nc,
                                out)
        return out

    def nominal_parameters(self) -> dict[str, float]:
        """The nominal DH lengths (m), or none without a table."""
        if self.nominal is None:
            return {}
        t = self.nominal.dh
        return {"a1": t.a1, "a2": t.a2, "a3": t.a3, "d3": t.d3, "d4": t.d4, "d6": t.d6}

    def parameters(self, arm: Arm) -> dict[str, float]:
        """The nominal arm's DH lengths (m)."""
        return self.nominal_parameters()

    def sizing(self, arm: Arm) -> Sizing:
        """(a2, |r3⊥z3|): the upper arm and the reference point's distance from axis 3 (m)."""
        assert self._geom is not None
        return Sizing(self._geom.a2, self._geom.Lc)
