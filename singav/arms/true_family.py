"""The family form of a *true* arm: one off its pattern within the tolerance (singav's own).

A URDF arm whose deviation from its family's pattern exceeds
:data:`singav.arms.tolerance.EXACT` but lies within the tolerance is served by a subclass of
:class:`TrueArmFamily` (``PumaTrue``, ``URTrue``): the compiled kernels of
:mod:`singav.arms.correction` on the arm's own (true) chain, never the nominal arm's formulas.
At load (:meth:`TrueArmFamily.attach`) the family

* folds the chain and checks it against Pinocchio (1e-10);
* builds its *nominal* arm (the nearest arm of the family: exact perpendicular, parallel and
  meeting axes; a DH table for PUMA, the planar form's geometry for UR), for listings and to
  measure how far the true arm is from it;
* measures, on a few seeded configurations with cond(J) < 1e6, the accuracy of its exact mode
  against ``np.linalg.solve`` on Pinocchio's Jacobian, the error the nominal arm alone would
  make, and the factor deviation Δ_i = max ||κ_i| - |k_i nominal|| (m, m, 1): how far apart
  the true and the nominal factors are;
* warns when a named damping preset's region is narrower than that deviation (ε_i < Δ_i).

:meth:`TrueArmFamily.describe` reports all of it. The elbow has the "direction" form only.
"""

from __future__ import annotations

import math
import warnings
from abc import abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.chain import (
    ChainCheck,
    ChainData,
    chain_fk,
    chain_from_model,
    chain_jacobian,
    verify_chain,
)
from singav.arms.correction import ul_rate_bound
from singav.arms.family import ArmFamily, SeparatedForm
from singav.arms.tolerance import Deviation, Tolerance
from singav.reciprocals import EXACT

if TYPE_CHECKING:
    from singav.arms.arm import Arm
    from singav.params import DampingParams

Array = NDArray[np.float64]

#: Configurations (seeded, cond(J) < :data:`COND_MAX`) on which the accuracy is measured.
N_MEASURE = 24
COND_MAX = 1e6


class TrueArmReport(NamedTuple):
    """What :meth:`TrueArmFamily.attach` measured (module docstring).

    Attributes:
        exact_error: max |q̇ - solve(J, twist)| / |solve(J, twist)| of the exact mode.
        nominal_error: the same for the nominal arm's exact rates (the error it would make).
        factor_deviation: Δ (3,): max ||κ_i| - |k_i nominal|| (m, m, 1).
        n_configurations: how many configurations were measured. max_cond: their largest
            cond(J).
    """

    exact_error: float
    nominal_error: float
    factor_deviation: Array
    n_configurations: int
    max_cond: float


class TrueArmFamily(ArmFamily):
    """A true arm served through its nominal arm's separation (module docstring).

    Subclasses give the kernels (:attr:`kernels`, :attr:`params_at`), their constants, the
    row matrix W(q), the bound tables and the nominal arm.

    Args:
        deviations: the arm's deviations from the pattern.
        tolerance: the tolerance it was accepted with.
    """

    variants = ("direction",)
    #: (single, batch) kernels; offset of the damping in their constants; factor of each
    #: singular row and joint of each unknown (:mod:`singav.arms.correction`).
    kernels: tuple[Callable[..., int], Callable[..., int]]
    params_at: int
    fac: tuple[int, int, int]
    perm: tuple[int, ...]

    def __init__(self, deviations: tuple[Deviation, ...], tolerance: Tolerance) -> None:
        self.deviations = tuple(deviations)
        self.tolerance = tolerance
        self.chain: ChainData | None = None
        self.check: ChainCheck | None = None
        self.report: TrueArmReport | None = None
        #: the warnings of :meth:`attach` (named presets narrower than the deviation)
        self.load_warnings: list[str] = []
        self._fc: Array | None = None

    # ------------------------------------------------------------------ subclass hooks
    @abstractmethod
    def _prepare(self, arm: Arm, chain: ChainData) -> None:
        """Compute the constants of the true chain and build the nominal arm."""

    @abstractmethod
    def _constants(self, p: Array, code: int) -> Array:
        """The kernels' constant array for the damping p and reciprocal code."""

    @abstractmethod
    def _row_matrix(self, q: Array) -> Array:
        """W(q) (6, 6): the normalised rows applied to tool twists (docs, section 8)."""

    @abstractmethod
    def _bound_tables(self, v: float, w: float) -> tuple[Array, Array]:
        """(mbar, rbar) of :func:`singav.arms.correction.ul_rate_bound` for |v|, |w|."""

    @abstractmethod
    def nominal_factors(self, q: Array) -> Array:
        """The nominal arm's factors at q (their magnitudes are compared)."""

    @abstractmethod
    def nominal_rates(self, q: Array, twist: Array) -> Array:
        """The nominal arm's exact separated rates (rad/s), NaN where it is singular."""

    @abstractmethod
    def nominal_parameters(self) -> dict[str, float]:
        """The nominal arm's named parameters (m, rad), for listings."""

    # ------------------------------------------------------------------ load
    def attach(self, arm: Arm) -> None:
        """Fold and verify the true chain, build the nominal arm, measure and warn."""
        if self.chain is not None:
            raise ValueError(f"{arm.name}: this {type(self).__name__} already serves an arm; "
                             "detect one per arm")
        chain = chain_from_model(arm.model, arm.joint_ids, arm.tool_frame_id, np.zeros(3))
        self.check = verify_chain(chain, arm.model)
        self.chain = chain
        self._prepare(arm, chain)
        self._fc = self._constants(np.zeros(6), EXACT)
        self.report = self._measure(arm)
        from singav.params import preset

        for name in ("paper", "default"):
            try:
                params = preset(name, arm)
            except ValueError:  # "default" without velocity limits
                continue
            for msg in self.damping_warnings(arm, params):
                self.load_warnings.append(msg)
                warnings.warn(msg, stacklevel=4)

    def _measure(self, arm: Arm) -> TrueArmReport:
        rng = np.random.default_rng(0)
        err = nom = cmax = 0.0
        delta = np.zeros(3)
        n = 0
        for q in arm.random_configurations(4 * N_MEASURE, rng):
            J = arm.pin_jacobian(q)
            cond = float(np.linalg.cond(J))
            if not cond < COND_MAX:
                continue
            tw = rng.normal(size=6)
            ref = np.linalg.solve(J, tw)
            scale = float(np.linalg.norm(ref))
            err = max(err, float(np.linalg.norm(self._exact(q, tw) - ref)) / scale)
            nominal = self.nominal_rates(q, tw)
            if np.all(np.isfinite(nominal)):
                nom = max(nom, float(np.linalg.norm(nominal - ref)) / scale)
            delta = np.maximum(delta, np.abs(np.abs(self.factors(arm, q))
                                             - np.abs(self.nominal_factors(q))))
            cmax, n = max(cmax, cond), n + 1
            if n == N_MEASURE:
                break
        return TrueArmReport(err, nom, delta, n, cmax)

    def _exact(self, q: Array, twist: Array) -> Array:
        out = np.empty(6)
        c = self._fc
        assert c is not None
        self.kernels[0](np.ascontiguousarray(q, dtype=float),
                        np.ascontiguousarray(twist, dtype=float), c, out)
        return out

    def _data(self, arm: Arm) -> ChainData:
        if self.chain is None:
            raise ValueError(f"{arm.name}: the family was not attached to the arm (Arm does it)")
        return self.chain

    # ------------------------------------------------------------------ the interface
    @property
    def description(self) -> str:
        """One line for listings."""
        return (f"{self.name} pattern, true arm off the pattern (largest deviation "
                f"{max(self.deviations, key=lambda d: d.value / d.limit(self.tolerance))}), "
                "the nominal separation on the true Jacobian (derivations section 8)")

    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame of the true arm (compiled chain, equal to Pinocchio's to 1e-10)."""
        R, p = chain_fk(_validate.angles(q, "q"), self._data(arm).data)
        return pin.SE3(R, p)

    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Geometric Jacobian of the true arm's tool point (compiled chain), rows [v; w]."""
        return chain_jacobian(_validate.angles(q, "q"), self._data(arm).data)

    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """κ = [k1, k2, k3]: the nominal factors measured on the true arm (the diagonal of K,
        :mod:`singav.arms.correction`), in the units of :attr:`factor_units`.
        """
        q = np.ascontiguousarray(_validate.angles(q, "q"))
        self._data(arm)
        c = self._fc
        assert c is not None
        self.kernels[0](q, np.zeros(6), c, np.empty(6))
        return c[-6:-3].copy()

    def singular_at(self, arm: Arm, q: ArrayLike) -> bool:
        """Whether the true Jacobian is singular at q (a pivot below SINGULAR_TOL)."""
        q = np.ascontiguousarray(_validate.angles(q, "q"))
        c = self._fc
        assert c is not None
        return bool(self.kernels[0](q, np.zeros(6), c, np.empty(6)) == 2)

    def separated(self, arm: Arm, code: int, variant: str, p: Array) -> SeparatedForm:
        """The true-arm kernels (:mod:`singav.arms.correction`) with their constants."""
        if variant not in self.variants:
            raise ValueError(f"variant must be one of {list(self.variants)} for a true arm "
                             f"(its elbow has the direction form only), got {variant!r}")
        self._data(arm)
        single, batch = self.kernels
        return SeparatedForm(single, batch, self._constants(p, code), self.params_at)

    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        """:func:`singav.arms.correction.ul_rate_bound` with the true arm's constants."""
        v, w = math.hypot(*twist[:3]), math.hypot(*twist[3:])
        mbar, rbar = self._bound_tables(v, w)
        return ul_rate_bound(mbar, rbar, np.asarray(B, dtype=float), self.fac, self.perm)

    def error_directions(self, arm: Arm, q: ArrayLike) -> Array:
        """The twists (rows: k1, k2, k3; [v; w] at the tool point, base frame) along which the
        damped modes lose accuracy: the columns of W(q)⁻¹ of the singular rows. J q̇ - twist
        lies in their span.
        """
        q = _validate.angles(q, "q")
        self._data(arm)
        Winv = np.linalg.inv(self._row_matrix(q))
        rows = {f: r for f, r in zip(self.fac, (0, 1, 3), strict=True)}
        return np.array([Winv[:, rows[i]] for i in range(3)])

    def damping_warnings(self, arm: Arm, params: DampingParams) -> list[str]:
        """One line per region narrower than the factor deviation Δ (ε_i < Δ_i)."""
        if self.report is None:
            return []
        out = []
        units = self.factor_units
        for i, (eps, d) in enumerate(zip(params.eps, self.report.factor_deviation,
                                         strict=True)):
            if eps < d:
                out.append(f"{arm.name}: the {params.name} damping region of k{i + 1} "
                           f"(ε = {eps:.3g} {units[i]}) is narrower than the true arm's "
                           f"deviation from its nominal arm in that factor (Δ = {d:.3g} "
                           f"{units[i]}): near the k{i + 1} surface the region may miss the "
                           "true singularity; widen it (DampingParams) or use 'default'")
        return out

    def describe(self, arm: Arm) -> dict[str, Any]:
        """Nominal vs true: the nominal arm, the deviations, the accuracy measured at load."""
        r = self.report
        out: dict[str, Any] = {
            "family": self.name, "form": "true arm (nominal separation on the true Jacobian)",
            "kernel": self.kernels[0].__name__,
            "nominal": self.nominal_parameters(),
            "deviation": [{"condition": d.condition, "value": d.value, "unit": d.unit,
                           "tolerance": d.limit(self.tolerance)} for d in self.deviations],
        }
        if r is not None:
            out["factor_deviation"] = dict(zip(("k1", "k2", "k3"), r.factor_deviation.tolist(),
                                               strict=True))
            out["accuracy"] = {"exact_vs_solve": r.exact_error, "nominal_vs_solve":
                               r.nominal_error, "configurations": r.n_configurations,
                               "max_cond": r.max_cond}
        out["warnings"] = list(self.load_warnings)
        return out
