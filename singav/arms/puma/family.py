"""The PUMA family: arms with z1 ⊥ z2, z2 ∥ z3 and a spherical wrist (the paper's arms).

Two forms of the same method (docs/derivations.md):

* :class:`PumaDH` — an arm given by the modified-DH table of
  :class:`~singav.arms.puma.kinematics.DH`:
  the paper's closed forms (eqs. 2-5, 10-11, 14) and the separated inverse in frames {3} and
  {5} (eqs. 15-21, 24), compiled (:func:`singav.arms.puma._kernels.separated_dh`);
* :class:`PumaCoordinateFree` — any PUMA-pattern URDF: the same separation written with joint
  axes and points of the URDF's chain, compiled (docs/derivations.md, section 7;
  :func:`singav.arms.puma._chain.separated_chain_puma`).

The pattern itself (section 7) is checked by :func:`singav.arms.puma.pattern.check_pattern`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.chain import (
    ChainCheck,
    ChainData,
    chain_fk,
    chain_fk_kernel,
    chain_from_model,
    chain_geometry_py,
    chain_jacobian,
    verify_chain,
)
from singav.arms.family import ArmFamily, CompiledFK, SeparatedForm, Sizing
from singav.arms.puma import kinematics
from singav.arms.puma._chain import (
    PUMA_CHAIN,
    chain_constants,
    separated_chain_puma,
    separated_chain_puma_batch,
)
from singav.arms.puma._fk import dh_fk_kernel
from singav.arms.puma._kernels import (
    DH_C,
    DIRECTION,
    MAPPED_C,
    PAPER,
    _dh_rates,
    _mapped_rates,
    dh_constants,
    mapped_constants,
    separated_dh,
    separated_dh_batch,
    separated_dh_mapped,
    separated_dh_mapped_batch,
)
from singav.arms.puma.bounds import bound_geometry, cf_rate_bound
from singav.arms.puma.dh_identify import DHIdentification, IdentificationFailed, identify
from singav.arms.puma.kinematics import DH
from singav.arms.puma.pattern import PumaPattern, check_pattern
from singav.arms.puma.tracking import track_closed_form
from singav.arms.puma.true_arm import PumaTrue
from singav.arms.tolerance import DEFAULT_TOLERANCE, Deviation, Tolerance, exact
from singav.reciprocals import EDR

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]


def _dh_rate_bound(d: DH, twist: Array, B: Array, variant: str) -> Array:
    """The joint-rate bound of :mod:`singav.separation` (module docstring) for a DH arm."""
    if d.d6 != 0.0:
        raise ValueError("rate_bound assumes d6 = 0 (tool point at the wrist centre)")
    B1, B2, B3 = B
    v, w = math.hypot(*twist[:3]), math.hypot(*twist[3:])  # no underflow of squares
    t1 = B1 * v
    vp = v + abs(d.d3) * t1  # |(v3x', v3y')|
    L = math.hypot(d.a3, d.d4)
    t2 = B2 / d.a2 * L * vp  # row (a3, d4) of A
    if variant == "paper":
        t3 = B2 / d.a2 * math.hypot(d.a2 + abs(d.a3), d.a2 + d.d4) * vp
    else:  # thd3 = [(-d4, a3)·v' - (a2 (a3 c3 - d4 s3) + L²) thd2] / L²
        t3 = vp / L + (1.0 + d.a2 / L) * t2
    wr = w + t1 + t2 + t3
    return np.array([t1, t2, t3, B3 * wr, wr, (1.0 + B3) * wr])


_VARIANT_CODES = {"paper": PAPER, "direction": DIRECTION}


class PumaDH(ArmFamily):
    """A PUMA-pattern arm given by its modified-DH table: the paper's closed forms.

    Args:
        dh: the DH lengths (m), :class:`~singav.arms.puma.kinematics.DH`.
    """

    name = "puma-dh"
    closed_form = True
    parameters_label = "DH (m)"

    def __init__(self, dh: DH) -> None:
        if not isinstance(dh, DH):
            raise ValueError(f"dh must be a singav.DH, got {type(dh).__name__}")
        self.dh = dh

    def __repr__(self) -> str:
        return f"PumaDH({self.dh})"

    @property
    def description(self) -> str:
        """One line for listings."""
        return "PUMA pattern, modified-DH closed form (eqs. 2-21)"

    def parameters(self, arm: Arm) -> dict[str, float]:
        """The DH lengths a1, a2, a3, d3, d4, d6 (m)."""
        d = self.dh
        return {"a1": d.a1, "a2": d.a2, "a3": d.a3, "d3": d.d3, "d4": d.d4, "d6": d.d6}

    def shoulder_radius(self, arm: Arm) -> float:
        """|d3| (m): k1 = 0 holds the wrist centre on the cylinder r = |d3| about axis 1."""
        return abs(self.dh.d3)

    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame (eqs. 2-3)."""
        return kinematics.fk(self.dh, q)

    def compiled_fk(self, arm: Arm) -> CompiledFK:
        """Eqs. (2)-(3) compiled (:func:`singav.arms.puma._fk.dh_fk_kernel`), c the DH lengths."""
        d = self.dh
        return CompiledFK(dh_fk_kernel, np.array([d.a1, d.a2, d.a3, d.d3, d.d4, d.d6]))

    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Closed-form geometric Jacobian (eqs. 8-11)."""
        return kinematics.jacobian(self.dh, q)

    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """Eq. (14): k1, k2 (m), k3 = sin θ5."""
        return kinematics.factors(self.dh, q)

    def wrist_blocks(self, arm: Arm, q: ArrayLike) -> tuple[Array, Array, Array]:
        """Blocks (J11, J21, J22) of the wrist-point Jacobian (eqs. 10-11)."""
        return kinematics.wrist_blocks(self.dh, q)

    def ik(self, arm: Arm, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
        """All closed-form IK solutions (eq. 5), shape (n, 6)."""
        return kinematics.ik(self.dh, pose, q_ref)

    def track_ik(self, arm: Arm, rotations: Array, positions: Array, q0: Array) -> Array:
        """Closed-form branch following (:func:`singav.arms.puma.tracking.track_closed_form`)."""
        return track_closed_form(arm, self.dh, rotations, positions, q0)

    def configuration_with_factors(self, arm: Arm, q: ArrayLike, k1: float | None = None,
                                   k2: float | None = None, k3: float | None = None, *,
                                   rng: np.random.Generator | int | None = None,
                                   ) -> Array | None:
        """Eq. (14) inverted in closed form (:func:`singav.arms.puma.kinematics.with_factors`):
        exact values, the factors left ``None`` kept; ``rng`` is not used.
        """
        return kinematics.with_factors(self.dh, q, k1, k2, k3)

    def separated(self, arm: Arm, code: int, variant: str, p: Array) -> SeparatedForm:
        """The closed form in frames {3} and {5} (:func:`.separated_dh`)."""
        d = self.dh
        g = np.array([d.a1, d.a2, d.a3, d.d3, d.d4, d.d6])
        return SeparatedForm(separated_dh, separated_dh_batch,
                             dh_constants(g, p, code, _VARIANT_CODES[variant]), DH_C.params,
                             _dh_rates)

    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        """The bound of :mod:`singav.separation` (module docstring); d6 = 0 only."""
        return _dh_rate_bound(self.dh, twist, B, variant)

    def sizing(self, arm: Arm) -> Sizing:
        """(a2, hypot(a3, d4)) (m)."""
        return Sizing(self.dh.a2, math.hypot(self.dh.a3, self.dh.d4))


class PumaCoordinateFree(ArmFamily):
    """A PUMA-pattern arm from any URDF: the separation in joint axes and points, compiled.

    At load (:meth:`attach`, called by :class:`~singav.Arm`) the model's serial chain is folded
    into a compiled chain of fixed placements (:func:`singav.arms.chain.chain_from_model`) and
    checked against Pinocchio to :data:`~singav.arms.chain.VERIFY_TOL` at q = 0 and random q
    (:func:`~singav.arms.chain.verify_chain`). FK and Jacobian then run the compiled chain,
    with no Pinocchio call. The separated inverse and the factors run the DH closed form of an
    equivalent DH table when one is identified (:mod:`singav.arms.puma.dh_identify`, checked against
    Pinocchio to 1e-10; :func:`singav.arms.puma._kernels.separated_dh_mapped`), else the chain's
    coordinate-free form (:func:`~singav.arms.puma._chain.separated_chain_puma`; factors
    k1 = z2·(z1 × r1), k2 = z2·(u × r3)/a2, k3 = -z4·(z5 × z6), docs/derivations.md, section 7,
    equal to eq. (14) on a DH arm). Both are singav's own arrangements of the paper's
    separation.

    Args:
        pattern: the checked geometry (:func:`check_pattern`).
    """

    name = "puma"

    def __init__(self, pattern: PumaPattern) -> None:
        if not isinstance(pattern, PumaPattern):
            raise ValueError(f"pattern must be a PumaPattern, got {type(pattern).__name__}")
        self.pattern = pattern
        self.chain: ChainData | None = None
        self.check: ChainCheck | None = None
        #: the equivalent DH table serving the arm (:mod:`singav.arms.puma.dh_identify`), or None
        self.identified: DHIdentification | None = None
        #: why no DH table serves the arm (None when one does)
        self.identification_failure: str | None = None
        self._fc: Array | None = None  # constants of the factors-only call

    @property
    def description(self) -> str:
        """One line for listings."""
        return "PUMA pattern, coordinate-free form from the URDF, compiled (derivations section 7)"

    @property
    def deviations(self) -> tuple[Deviation, ...]:
        """The model's own deviations from the pattern (within
        :data:`~singav.arms.tolerance.EXACT`).
        """
        return self.pattern.deviations

    @classmethod
    def detect(cls, model: pin.Model, joint_ids: tuple[int, ...],
               tolerance: Tolerance | None = None) -> ArmFamily:
        """The family of a model with the PUMA pattern within the tolerance (default
        :data:`~singav.arms.tolerance.DEFAULT_TOLERANCE`): this form when its deviations are
        within :data:`~singav.arms.tolerance.EXACT`, else the true arm's
        (:class:`~singav.arms.puma.true_arm.PumaTrue`).

        Raises:
            PatternError: naming the condition furthest beyond the tolerance.
        """
        tol = DEFAULT_TOLERANCE if tolerance is None else tolerance
        pattern = check_pattern(model, joint_ids, tol=tol)
        if exact(list(pattern.deviations)):
            return cls(pattern)
        return PumaTrue(pattern, tol)

    def attach(self, arm: Arm) -> None:
        """Fold the arm's chain, verify it against Pinocchio (1e-10) and keep it.

        Raises:
            ValueError: naming the joint or frame and the condition
                (:func:`~singav.arms.chain.chain_from_model`), a disagreement with Pinocchio
                (:func:`~singav.arms.chain.verify_chain`) or a chain without the PUMA pattern
                (:func:`~singav.arms.puma._chain.chain_constants`).
        """
        if self.chain is not None:
            raise ValueError(f"{arm.name}: this PumaCoordinateFree already serves an arm; "
                             "detect one per arm")
        chain = chain_from_model(arm.model, arm.joint_ids, arm.tool_frame_id)
        self.check = verify_chain(chain, arm.model)
        try:
            self.identified = identify(chain, arm.model)
        except IdentificationFailed as exc:
            self.identification_failure = str(exc)
        self.chain = chain
        self._fc = self._constants(EDR, PAPER, np.zeros(6))

    def _constants(self, code: int, var: int, p: Array) -> Array:
        if self.identified is None:
            assert self.chain is not None  # attached
            return chain_constants(self.chain, self.pattern.a2, p, code, var)
        i, d = self.identified, self.identified.dh
        return mapped_constants([d.a1, d.a2, d.a3, d.d3, d.d4, d.d6], p, code, var,
                                i.base.rotation, i.signs, i.offsets, i.e6, i.general)

    @property
    def kernels(self) -> tuple[Callable[..., int], Callable[..., int]]:
        """The compiled (single, batch) kernels serving the arm: the DH closed form of the
        identified table, or the chain's coordinate-free form.
        """
        if self.identified is not None:
            return separated_dh_mapped, separated_dh_mapped_batch
        return separated_chain_puma, separated_chain_puma_batch

    def _data(self, arm: Arm) -> ChainData:
        if self.chain is None:
            raise ValueError(f"{arm.name}: the family was not attached to the arm (Arm does it)")
        return self.chain

    def geometry(self, arm: Arm, q: ArrayLike) -> tuple[Array, Array, Array, Array]:
        """(Z, P, p_w, p_e): joint axes (6, 3) and points on them (6, 3), wrist centre and tool
        point (m), in the base frame, from the compiled chain.
        """
        q = _validate.angles(q, "q")
        return chain_geometry_py(q, self._data(arm).data)

    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame from the compiled chain (equal to Pinocchio's to 1e-10, checked at load)."""
        R, p = chain_fk(_validate.angles(q, "q"), self._data(arm).data)
        return pin.SE3(R, p)

    def compiled_fk(self, arm: Arm) -> CompiledFK:
        """The compiled chain's FK (:func:`singav.arms.chain.chain_fk_kernel`), c the chain."""
        return CompiledFK(chain_fk_kernel, self._data(arm).data.copy())

    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Geometric Jacobian of the tool point from the compiled chain, rows [v; w]."""
        return chain_jacobian(_validate.angles(q, "q"), self._data(arm).data)

    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """[k1, k2, k3] of the serving kernel: eq. (14) of the identified DH table (signs as
        its θ), else the coordinate-free factors (section 7); equal in magnitude.
        """
        q = np.ascontiguousarray(_validate.angles(q, "q"))
        self._data(arm)
        c = self._fc
        assert c is not None  # set with the chain
        self.kernels[0](q, np.zeros(6), c, np.empty(6))
        return c[-6:-3].copy()

    def separated(self, arm: Arm, code: int, variant: str, p: Array) -> SeparatedForm:
        """The kernels of :attr:`kernels` with their constants."""
        self._data(arm)
        c = self._constants(code, _VARIANT_CODES[variant], p)
        single, batch = self.kernels
        if self.identified is not None:
            return SeparatedForm(single, batch, c, MAPPED_C.params, _mapped_rates)
        return SeparatedForm(single, batch, c, PUMA_CHAIN.params)

    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        """The coordinate-free bound (:func:`singav.arms.puma.bounds.cf_rate_bound`; any tool
        point), valid for the chain's and the identified table's kernels alike.
        """
        chain = self._data(arm)
        Z, P, pw, pe = chain_geometry_py(np.zeros(6), chain.data)
        return cf_rate_bound(bound_geometry(Z, P, pw, pe), twist, B, variant)

    def sizing(self, arm: Arm) -> Sizing:
        """(a2, the wrist centre's distance from axis 3) (m), from the checked geometry."""
        Z, P, pw, _ = self.geometry(arm, np.zeros(6))
        r3 = pw - P[2]
        return Sizing(self.pattern.a2, float(np.linalg.norm(r3 - (r3 @ Z[2]) * Z[2])))
