"""The UR family: arms with axes 2, 3, 4 parallel and axes 5, 6 meeting (Universal Robots).

**singav's extension of the paper's method, not the paper's own** (docs/ur.md). The paper
separates PUMA-pattern arms (spherical wrist); a UR-pattern arm separates too: referred to the
wrist point p_w (where axes 5 and 6 meet) its Jacobian is block triangular, joints (1, 5, 6)
first and the planar 3R chain (2, 3, 4) second, and its only divisions are by three factors

    k1 (m, shoulder) = a2 c2 + a3 c23 + d5 s234,  k2 (m, elbow) = a3 s3,  k3 (1, wrist) = s5

on the UR DH convention (coordinate-free definitions in :mod:`singav.arms.ur._kernels`), with
|det J| = |u2| |z5p| |k1 k2 k3| (= |a2 k1 k2 k3| on UR arms). Each 1/k_i is replaced by the
paper's damped reciprocal (eqs. 22-23, reconstructed) exactly as the PUMA family does.

The elbow has one form only, the ``"direction"`` one: q̇2 carries the reciprocal and q̇3 is
solved exactly across the forearm, so a damped elbow loses only the forearm direction (the
PUMA ``"paper"`` form, both elbow rates scaled by ρ2, is not derived for this pattern).

Kinematics are the compiled serial chain of :mod:`singav.arms.chain` (checked against
Pinocchio when the arm's chain is first built, :func:`~singav.arms.chain.verify_chain`). The
separated inverse runs the planar form
(:func:`~singav.arms.ur._kernels.separated_ur_planar`: the geometry in closed form in the
arm-plane frame, then :func:`~singav.arms.ur._kernels.ur_core`), checked at first use per arm
against the chain form (:func:`~singav.arms.ur._kernels.separated_ur`: the chain's geometry
composed with :func:`~singav.arms.ur._kernels.ur_cf_rates` in one compiled call), which serves
where that check fails (:func:`planar_agrees`).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.chain import (
    ChainData,
    chain_fk,
    chain_fk_kernel,
    chain_from_model,
    chain_geometry_py,
    chain_jacobian,
    verify_chain,
)
from singav.arms.family import ArmFamily, CompiledFK, SeparatedForm, Sizing
from singav.arms.tolerance import DEFAULT_TOLERANCE, Deviation, Tolerance, exact
from singav.arms.ur._kernels import (
    PLANAR,
    UR_CHAIN,
    _planar_rates,
    planar_constants,
    separated_ur,
    separated_ur_batch,
    separated_ur_planar,
    separated_ur_planar_batch,
    ur_constants,
    ur_factors,
)
from singav.arms.ur.geometry import (
    URGeometry,
    URModel,
    check_ur_joints,
    ur_damping_lengths,
    ur_error_directions,
    ur_rate_bound,
)
from singav.arms.ur.true_arm import URTrue
from singav.jit import interpreted
from singav.reciprocals import EXACT

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]



#: Largest relative difference (max |Δq̇| / max |q̇|) accepted between the planar and the chain
#: forms in exact mode at well-conditioned configurations.
PLANAR_TOL = 1e-10


def planar_agrees(chain: ChainData, q0_geometry: tuple[Array, Array, Array, Array],
                  n_random: int = 20, seed: int = 0) -> bool:
    """The planar form's exact rates and factors equal the chain form's (:data:`PLANAR_TOL`,
    1e-12) at q = 0 and ``n_random`` random q with cond of the rates' map modest (factors
    |k_i| > 1e-3 of their unit).

    Both forms run by the interpreter (:func:`singav.jit.interpreted`: the kernels' formulas,
    their numbers bit for bit), so that the check compiles nothing; a configuration where one
    raises (an exact reciprocal's division by a zero factor, which a kernel reports as status
    2) counts as singular, as the kernel's status would.
    """
    cp = planar_constants(*q0_geometry, np.zeros(6), EXACT)
    cc = ur_constants(chain, np.zeros(6), EXACT)
    rng = np.random.default_rng(seed)
    out_p, out_c = np.empty(6), np.empty(6)
    chain_form, planar_form = interpreted(separated_ur), interpreted(separated_ur_planar)

    def run(form: Callable[..., int], q: Array, tw: Array, c: Array, out: Array) -> int:
        try:
            with np.errstate(all="ignore"):  # inf and NaN as in the kernel, silently
                return form(q, tw, c, out)
        except (ArithmeticError, ValueError):
            return 2

    tried = 0
    while tried < n_random + 1:
        q = np.zeros(6) if tried == 0 else rng.uniform(-np.pi, np.pi, 6)
        tw = rng.normal(size=6)
        sc = run(chain_form, q, tw, cc, out_c)
        sp = run(planar_form, q, tw, cp, out_p)
        kc, kp = cc[UR_CHAIN.diag:UR_CHAIN.diag + 3], cp[PLANAR.diag:PLANAR.diag + 3]
        if sc != 0 or np.min(np.abs(kc)) < 1e-3:
            if tried == 0:
                tried += 1
            continue
        tried += 1
        if sp != 0 or not np.all(np.abs(kp - kc) <= 1e-12):
            return False
        if not np.max(np.abs(out_p - out_c)) <= PLANAR_TOL * np.max(np.abs(out_c)):
            return False
    return True


class URCoordinateFree(ArmFamily):
    """A UR-pattern arm from its URDF (singav's extension of the paper's method).

    Factors k1, k2 (m), k3 (1) as in the module docstring; kinematics from the compiled chain
    of the arm's Pinocchio model (verified against Pinocchio at first use, to 1e-10).

    Args:
        pattern: the checked geometry (:func:`singav.arms.ur.geometry.check_ur_joints`).
    """

    name = "ur"
    variants = ("direction",)

    def __init__(self, pattern: URModel) -> None:
        if not isinstance(pattern, URModel):
            raise ValueError(f"pattern must be a URModel, got {type(pattern).__name__}")
        self.pattern = pattern
        self._chains: dict[tuple[int, int], tuple[pin.Model, ChainData, URGeometry]] = {}
        self._planar: dict[tuple[int, int], bool] = {}
        self._exact: dict[tuple[int, int], Array] = {}  # planar constants for factors()

    @property
    def description(self) -> str:
        """One line for listings."""
        return "UR pattern, coordinate-free form from the URDF (singav's extension, docs/ur.md)"

    @property
    def deviations(self) -> tuple[Deviation, ...]:
        """The model's own deviations from the pattern (within
        :data:`~singav.arms.tolerance.EXACT`).
        """
        return self.pattern.deviations

    @classmethod
    def detect(cls, model: pin.Model, joint_ids: tuple[int, ...],
               tolerance: Tolerance | None = None) -> ArmFamily:
        """The family of a model with the UR pattern within the tolerance (default
        :data:`~singav.arms.tolerance.DEFAULT_TOLERANCE`): this form when its deviations are
        within :data:`~singav.arms.tolerance.EXACT`, else the true arm's
        (:class:`~singav.arms.ur.true_arm.URTrue`).

        Raises:
            PatternError: naming the condition that fails and by how much.
        """
        tol = DEFAULT_TOLERANCE if tolerance is None else tolerance
        pattern = check_ur_joints(model, tuple(joint_ids), tol.angle, tol.distance)
        if exact(list(pattern.deviations)):
            return cls(pattern)
        return URTrue(pattern, tol)

    # ------------------------------------------------------------------ the arm's chain
    def _chain(self, arm: Arm) -> tuple[ChainData, URGeometry]:
        """The arm's compiled chain and its constant geometry with the tool offset."""
        key = (id(arm.model), arm.tool_frame_id)
        hit = self._chains.get(key)
        if hit is not None and hit[0] is arm.model:
            return hit[1], hit[2]
        ids = self.pattern.joint_ids
        data = arm.model.createData()
        pin.forwardKinematics(arm.model, data, pin.neutral(arm.model))
        pw = data.oMi[ids[4]].act(self.pattern.wrist_local)
        chain = chain_from_model(arm.model, ids, arm.tool_frame_id,
                                        data.oMi[ids[5]].actInv(pw))
        verify_chain(chain, arm.model)
        _, _, pw0, pe0 = chain_geometry_py(np.zeros(6), chain.data)
        g = self.pattern.geometry._replace(tool_offset=float(np.linalg.norm(pe0 - pw0)))
        self._chains[key] = (arm.model, chain, g)
        return chain, g

    def geometry(self, arm: Arm, q: ArrayLike) -> tuple[Array, Array, Array, Array]:
        """(Z, P, p_w, p_e): joint axes (6, 3), joint origins (6, 3), wrist point and tool
        point (m), base frame, at the six angles q (rad).
        """
        q = _validate.angles(q, "q")
        return chain_geometry_py(q, self._chain(arm)[0].data)

    def constant_geometry(self, arm: Arm) -> URGeometry:
        """The arm's constant geometry (:class:`~singav.arms.ur.geometry.URGeometry`), with the
        tool offset |p_e - p_w| (m) and the model's own deviations from the pattern.
        """
        return self._chain(arm)[1]

    # ------------------------------------------------------------------ the interface
    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame in the base frame (compiled chain)."""
        R, p = chain_fk(_validate.angles(q, "q"), self._chain(arm)[0].data)
        return pin.SE3(R, p)

    def compiled_fk(self, arm: Arm) -> CompiledFK:
        """The compiled chain's FK (:func:`singav.arms.chain.chain_fk_kernel`), c the chain."""
        return CompiledFK(chain_fk_kernel, self._chain(arm)[0].data.copy())

    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Geometric Jacobian (6x6) of the tool point, rows [v; w], base frame (compiled)."""
        return chain_jacobian(_validate.angles(q, "q"), self._chain(arm)[0].data)

    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """[k1 (m), k2 (m), k3 (1)] (module docstring), evaluated by the kernel that serves
        the arm's separated inverse (the planar form, or the chain's where it is refused), so
        they equal the diagnostics of ``SeparationSolver.solve`` bit for bit.
        """
        if self._planar_ok(arm):
            q = _validate.angles(q, "q")
            key = (id(arm.model), arm.tool_frame_id)
            c = self._exact.get(key)
            if c is None:
                c = self._exact[key] = planar_constants(*self._q0_geometry(arm), np.zeros(6),
                                                        EXACT)
            separated_ur_planar(q, np.zeros(6), c, np.empty(6))
            return c[PLANAR.diag:PLANAR.diag + 3].copy()
        Z, P, pw, _ = self.geometry(arm, q)
        return ur_factors(Z, P, pw)

    def error_directions(self, arm: Arm, q: ArrayLike) -> Array:
        """The three twists (rows, [v; w] at the tool point, base frame) that the damped
        shoulder, elbow and wrist factors lose at q (docs/ur.md, "Where the error goes";
        :func:`~singav.arms.ur.geometry.ur_error_directions`): [a; 0], [û3; 0] and
        [n × (p_e - p_w); n]. With damped factors J q̇ - twist lies in their span.
        """
        Z, P, pw, pe = self.geometry(arm, q)
        return ur_error_directions(Z, P, pw, pe)

    def separated(self, arm: Arm, code: int, variant: str, p: Array) -> SeparatedForm:
        """The planar form (:func:`~singav.arms.ur._kernels.separated_ur_planar`), checked at
        first use against the chain's coordinate-free form; that form where they disagree.
        """
        if variant not in self.variants:
            raise ValueError(f"variant must be one of {list(self.variants)} for the UR family "
                             f"(its elbow has the direction form only), got {variant!r}")
        chain = self._chain(arm)[0]
        if self._planar_ok(arm):
            return SeparatedForm(separated_ur_planar, separated_ur_planar_batch,
                                 planar_constants(*self._q0_geometry(arm), p, code),
                                 PLANAR.params, _planar_rates)
        return SeparatedForm(separated_ur, separated_ur_batch, ur_constants(chain, p, code),
                             UR_CHAIN.params)

    def _q0_geometry(self, arm: Arm) -> tuple[Array, Array, Array, Array]:
        return chain_geometry_py(np.zeros(6), self._chain(arm)[0].data)

    def _planar_ok(self, arm: Arm) -> bool:
        """Whether the planar form equals the chain's coordinate-free form on this arm: exact
        rates within :data:`PLANAR_TOL` (relative) and factors within 1e-12 at q = 0 and 20
        random configurations (the chain itself is checked against Pinocchio to 1e-10).
        """
        key = (id(arm.model), arm.tool_frame_id)
        ok = self._planar.get(key)
        if ok is None:
            ok = planar_agrees(self._chain(arm)[0], self._q0_geometry(arm))
            if not ok:
                warnings.warn(f"{arm.name}: the planar UR form disagrees with the chain form "
                              f"(axes 2-4 not parallel to 1e-10?); using the chain form",
                              stacklevel=3)
            self._planar[key] = ok
        return ok

    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        """:func:`~singav.arms.ur.geometry.ur_rate_bound` with the arm's constant geometry."""
        return ur_rate_bound(twist, B, self.constant_geometry(arm))

    def sizing(self, arm: Arm) -> Sizing:
        """(|u2|, |u3|): upper arm and forearm (m), the UR analogue of (a2, L) (docs/ur.md)."""
        L = ur_damping_lengths(self.pattern.geometry)
        return Sizing(L.a2, L.L)
