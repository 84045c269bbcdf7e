"""The SRS family: 7-joint arms with a spherical shoulder, an elbow and a spherical wrist.

**singav's extension of the paper's method, not the paper's own** (docs/srs.md). KUKA LBR
iiwa 7/14, LBR Med (the Kinova Gen3 approximately). With the arm angle ψ (docs/srs.md, eq. 2)
as a seventh task coordinate the 7x7 inverse separates into the wrist point with the arm angle
(joints 1-4) and the spherical wrist (joints 5-7), with scalar reciprocals only:

    k_shoulder = s2 sin θ2,  k_elbow = s4 sin θ4,  k_wrist = s6 sin θ6   (unit 1)

in the arm's own sign convention (θ_i = s_i q_i + o_i, docs/srs.md eq. 1: sin q2, sin q4,
sin q6 on the iiwa), |det [J; Jψ]| = d_se d_ew |sin θ2 sin θ4 sin θ6| |W - S| (eq. 15), and the
reference factor k_ref = |u × z0| of the arm angle (eq. 11), a singularity of the
ψ-parametrisation only, damped with the shoulder's pair (:mod:`singav.arms.srs.damping`).

The separated inverse takes the arm-angle rate ψ̇ (rad/s) besides the twist
(:meth:`SRSFamily.separated_task`; :class:`~singav.SeparationSolver`'s ``psi_dot``) and, as an
option, the ψ̇ rule against the shoulder factor (eq. 17, :class:`~singav.arms.srs.separation.
ShoulderRule`). It has one elbow form, ``"direction"``: a damped elbow loses only the wrist
point's speed along S→W (eq. 18). Kinematics: the compiled closed forms of
:mod:`singav.arms.srs.kinematics` (checked against Pinocchio when the arm is attached).

Only arms within :data:`~singav.arms.tolerance.EXACT` of the pattern are served: a near-SRS arm
(a calibrated or rounded URDF) is refused with the condition that fails (the true-arm form of
the other families is not derived for this one).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav.arms.family import ArmFamily, CompiledFK, SeparatedForm, Sizing, newton_ik
from singav.arms.srs import bounds, damping
from singav.arms.srs import kinematics as K
from singav.arms.srs.kernels import DAMP, srs_constants
from singav.arms.srs.pattern import SRSGeometry, _axes_points, check_srs_axes, check_srs_model
from singav.arms.srs.separation import ShoulderRule, rule_parameters
from singav.arms.srs.step import PSI, srs_fk_step, srs_step, srs_step_batch, step_constants
from singav.arms.tolerance import DEFAULT_TOLERANCE, EXACT, Deviation, Tolerance
from singav.exceptions import PatternError, UnreachablePose
from singav.reciprocals import SINGULAR_TOL

if TYPE_CHECKING:
    from singav.arms.arm import Arm
    from singav.params import DampingParams

Array = NDArray[np.float64]


def _check_exact(Z: Array, P: Array, tol: Tolerance) -> tuple[float, float]:
    """The pattern's deviations (rad, m) if within :data:`EXACT`; else a
    :class:`~singav.PatternError` naming the failed condition (and, within ``tol``, that the
    near pattern is not served).
    """
    try:
        _, _, _, a, d = check_srs_axes(Z, P, min(tol.angle, EXACT.angle),
                                       min(tol.distance, EXACT.distance))
        return a, d
    except PatternError as exc:
        check_srs_axes(Z, P, tol.angle, tol.distance)  # beyond the tolerance: named there
        raise PatternError(f"{exc}; within the tolerance ({tol.angle:g} rad, {tol.distance:g} m),"
                           " but the SRS family serves only arms within 1e-10 of its pattern "
                           "(no true-arm form is derived for it)") from None


class SRSFamily(ArmFamily):
    """An SRS arm from its URDF (singav's extension of the paper's method; module docstring).

    Args:
        angle_dev: the model's own largest deviation from perpendicular adjacent axes (rad).
        dist_dev: its largest distance between axes that must meet (m).
    """

    name = "srs"
    n_joints = 7
    variants = ("direction",)
    factor_units = ("1", "1", "1")
    parameters_label = "SRS (m)"
    task_coordinate = "arm angle ψ (rad; docs/srs.md, eq. 2)"

    def __init__(self, angle_dev: float = 0.0, dist_dev: float = 0.0) -> None:
        self._devs = (Deviation("adjacent axes ⊥", float(angle_dev), "rad"),
                      Deviation("axes 1-2-3, 3-4-5, 5-6-7 meet", float(dist_dev), "m"))
        self._geoms: dict[tuple[int, int], tuple[pin.Model, SRSGeometry]] = {}

    @property
    def description(self) -> str:
        """One line for listings."""
        return ("SRS pattern (spherical shoulder, elbow, spherical wrist), separated with the "
                "arm angle (singav's extension, docs/srs.md)")

    @property
    def deviations(self) -> tuple[Deviation, ...]:
        """The model's own deviations from the pattern (within :data:`EXACT`)."""
        return self._devs

    @classmethod
    def detect(cls, model: pin.Model, joint_ids: tuple[int, ...],
               tolerance: Tolerance | None = None) -> ArmFamily:
        """The family of a model whose seven joints ``joint_ids`` have the SRS pattern within
        :data:`EXACT` (1e-10 rad and m).

        Raises:
            PatternError: naming the first failed condition and by how much (also for an arm
                within ``tolerance`` but beyond :data:`EXACT`: not served).
        """
        tol = DEFAULT_TOLERANCE if tolerance is None else tolerance
        ids = tuple(int(j) for j in joint_ids)
        if len(ids) != 7:
            raise PatternError(f"not an SRS arm: {len(ids)} joints, expected 7")
        Z, P = _axes_points(model, model.createData(), pin.neutral(model), ids)
        a, d = _check_exact(Z, P, tol)
        return cls(a, d)

    # ------------------------------------------------------------------ the arm's geometry
    def attach(self, arm: Arm) -> None:
        """Extract the arm's canonical geometry (with its tool frame) and check it against
        Pinocchio (:func:`~singav.arms.srs.pattern.check_srs_model`).
        """
        self.geometry(arm)

    def geometry(self, arm: Arm) -> SRSGeometry:
        """The arm's :class:`~singav.arms.srs.pattern.SRSGeometry` (extracted once per model
        and tool frame).

        Raises:
            ValueError: if the pattern's joints are not the arm's.
        """
        key = (id(arm.model), arm.tool_frame_id)
        hit = self._geoms.get(key)
        if hit is not None and hit[0] is arm.model:
            return hit[1]
        frame = arm.model.frames[arm.tool_frame_id].name
        geom = check_srs_model(arm.model, frame, EXACT.angle, EXACT.distance)
        if tuple(geom.joint_ids) != tuple(arm.joint_ids):
            raise ValueError(f"{arm.name}: the SRS joints {geom.joint_ids} are not the arm's "
                             f"{tuple(arm.joint_ids)}")
        self._geoms[key] = (arm.model, geom)
        return geom

    def parameters(self, arm: Arm) -> dict[str, float]:
        """Upper arm d_se, forearm d_ew and the tool point's distance from the wrist (m)."""
        g = self.geometry(arm)
        return {"d_se": g.d_se, "d_ew": g.d_ew,
                "tool": float(np.linalg.norm(g.tool_offset))}

    # ------------------------------------------------------------------ kinematics
    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame in the base frame (:func:`singav.arms.srs.kinematics.fk`)."""
        R, p = K.fk(self.geometry(arm), q)
        return pin.SE3(R, p)

    def compiled_fk(self, arm: Arm) -> CompiledFK:
        """:func:`~singav.arms.srs.step.srs_fk_step` with the arm's geometry array."""
        return CompiledFK(srs_fk_step, self.geometry(arm).constants.copy())

    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Geometric Jacobian (6x7) of the tool point, rows [v; w], base frame."""
        return K.jacobian(self.geometry(arm), q)

    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """[k_shoulder, k_elbow, k_wrist] (1), the arm's sign convention (module docstring)."""
        return K.factors(self.geometry(arm), q)[:3]

    def reference_factor(self, arm: Arm, q: ArrayLike) -> float:
        """k_ref = |u × z0| (1): 0 where the wrist point lies on axis 1 (ψ undefined)."""
        return float(K.factors(self.geometry(arm), q)[3])

    def arm_angle(self, arm: Arm, q: ArrayLike) -> float:
        """ψ (rad; :func:`singav.arms.srs.kinematics.arm_angle`)."""
        return K.arm_angle(self.geometry(arm), q)

    def singular_at(self, arm: Arm, q: ArrayLike) -> bool:
        """A factor, or the reference factor, below :data:`~singav.reciprocals.SINGULAR_TOL`
        (where the exact reciprocal's rates are not finite).
        """
        return bool(np.min(np.abs(K.factors(self.geometry(arm), q))) < SINGULAR_TOL)

    def error_directions(self, arm: Arm, q: ArrayLike) -> Array:
        """The twist parts (3, 6) of the shoulder, elbow and wrist rows of
        :func:`singav.arms.srs.bounds.error_directions` (docs/srs.md, eq. 18; the shoulder's
        also loses an arm-angle rate, the wrist's and the elbow's none).
        """
        return bounds.error_directions(self.geometry(arm), q)[:3, :6].copy()

    def ik(self, arm: Arm, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
        """The IK solution (1, 7) with the arm angle and the branches (signs of the factors)
        of ``q_ref`` (closed form, docs/srs.md eqs. 5-7; ψ = 0 and positive branches without
        ``q_ref``), or none (0, 7) out of reach; Newton's method
        (:func:`~singav.arms.family.newton_ik`) where ψ is undefined.
        """
        g = self.geometry(arm)
        if not isinstance(pose, pin.SE3):
            raise ValueError(f"pose must be a pinocchio.SE3, got {type(pose).__name__}")
        psi, flags = 0.0, (1, 1, 1)
        if q_ref is not None:
            try:
                psi, flags = K.arm_angle(g, q_ref), K.branch_flags(g, q_ref)
            except ValueError:
                return newton_ik(arm, pose, q_ref)
        try:
            return K.ik(g, pose.rotation, pose.translation, psi, flags)[None, :]
        except UnreachablePose:
            return np.zeros((0, 7))
        except ValueError:
            return newton_ik(arm, pose, q_ref)

    def configuration_with_factors(self, arm: Arm, q: ArrayLike, k1: float | None = None,
                                   k2: float | None = None, k3: float | None = None, *,
                                   rng: np.random.Generator | int | None = None,
                                   ) -> Array | None:
        """``q`` with joints 2, 4, 6 set so that (k_shoulder, k_elbow, k_wrist) take the given
        values (closed form, :func:`singav.arms.srs.kinematics.configuration_with_factors`;
        the others kept); None for a |k| > 1 or a joint beyond its limits.
        """
        ks = (k1, k2, k3)
        if any(k is not None and not abs(k) <= 1.0 for k in ks):
            return None
        out = K.configuration_with_factors(self.geometry(arm), q, k1, k2, k3)
        if np.any(out < arm.q_min) or np.any(out > arm.q_max):
            return None
        return out

    # ------------------------------------------------------------------ separated inverse
    def separated(self, arm: Arm, code: int, variant: str, p: Array) -> SeparatedForm:
        """The separated inverse with ψ̇ = 0 and no rule (:meth:`separated_task`)."""
        return self.separated_task(arm, code, variant, p, 0.0, None)

    def separated_task(self, arm: Arm, code: int, variant: str, p: Array, psi_dot: float,
                       rule: ShoulderRule | None) -> SeparatedForm:
        """The separated inverse (:func:`~singav.arms.srs.step.srs_step`) with reciprocal
        ``code``, damping p = [ε_s, λ0_s, ε_e, λ0_e, ε_w, λ0_w] (the reference factor with the
        shoulder's pair), the arm-angle rate ``psi_dot`` (rad/s, held in the constants at
        :data:`~singav.arms.srs.step.PSI`) and the ψ̇ rule ``rule`` (or None).
        """
        if variant not in self.variants:
            raise ValueError(f"variant must be one of {list(self.variants)} for the SRS family "
                             f"(its elbow has the direction form only), got {variant!r}")
        p = np.asarray(p, dtype=float)
        p8 = np.concatenate([p[:6], p[:2]])
        gain, region = rule_parameters(rule)
        c = srs_constants(self.geometry(arm).constants, p8, code, gain, region)
        return SeparatedForm(srs_step, srs_step_batch, step_constants(c, psi_dot), DAMP,
                             task_at=PSI)

    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        """:meth:`task_rate_bound` with ψ̇ = 0 and no rule."""
        return self.task_rate_bound(arm, twist, B, variant, 0.0, 0.0)

    def task_rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str, psi_dot: float,
                        rule_gain: float) -> Array:
        """Per-joint bound (rad/s) at every configuration for the twist, |ψ̇| = |psi_dot| and
        the rule's gain (docs/srs.md, eq. 19; :func:`singav.arms.srs.bounds.rate_bound`),
        given |ρ_i| ≤ B_i (shoulder, elbow, wrist; the reference factor's B is the
        shoulder's, same pair).
        """
        B = np.asarray(B, dtype=float)
        return bounds.rate_bound(self.geometry(arm), twist, psi_dot,
                                 np.array([B[0], B[1], B[2], B[0]]), None, rule_gain)

    def sizing(self, arm: Arm) -> Sizing:
        """(d_se, d_ew): upper arm and forearm (m), the SRS analogue of (a2, L)."""
        g = self.geometry(arm)
        return Sizing(g.d_se, g.d_ew)

    def damping_preset(self, arm: Arm, name: str) -> DampingParams | None:
        """The SRS presets "paper" and "default" (:mod:`singav.arms.srs.damping`)."""
        if name == "paper":
            return damping.paper_preset()
        if name == "default":
            return damping.default_preset(arm, self.geometry(arm))
        return None

    def task_rule(self) -> ShoulderRule:
        """The ψ̇ rule of the registry's ``-psi`` solvers (eq. 17): gain 1, region 0.2, the
        values of docs/srs.md, section 4.
        """
        return ShoulderRule(gain=1.0, region=0.2)

