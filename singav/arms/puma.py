"""The PUMA family: arms with z1 ⊥ z2, z2 ∥ z3 and a spherical wrist (the paper's arms).

Two forms of the same method (docs/derivations.md):

* :class:`PumaDH` — an arm given by the modified-DH table of :class:`~singav.kinematics.DH`:
  the paper's closed forms (eqs. 2-5, 10-11, 14) and the separated inverse in frames {3} and
  {5} (eqs. 15-21, 24), compiled (:func:`singav._kernels.separated_dh`);
* :class:`PumaCoordinateFree` — any PUMA-pattern URDF: the same separation written with joint
  axes and points read from the Pinocchio model (docs/derivations.md, section 7;
  :func:`singav._kernels.separated_cf`).

The pattern itself (section 7) is checked by :func:`singav.arms.puma_pattern.check_pattern`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import kinematics
from singav._formulas import EDR
from singav._kernels import (
    DIRECTION,
    PAPER,
    dh_constants,
    separated_cf,
    separated_dh,
    separated_dh_batch,
)
from singav.arms.family import ArmFamily, SeparatedForm, Sizing
from singav.arms.geometry import axes_and_points
from singav.arms.puma_pattern import PumaPattern, check_pattern
from singav.kinematics import DH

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
        dh: the DH lengths (m), :class:`~singav.kinematics.DH`.
    """

    name = "puma-dh"

    def __init__(self, dh: DH) -> None:
        if not isinstance(dh, DH):
            raise ValueError(f"dh must be a singav.DH, got {type(dh).__name__}")
        self.dh = dh

    @property
    def description(self) -> str:
        return "PUMA pattern, modified-DH closed form (eqs. 2-21)"

    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame (eqs. 2-3)."""
        return kinematics.fk(self.dh, q)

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

    def separated(self, arm: Arm, kind: int, variant: str, p: Array) -> SeparatedForm:
        d = self.dh
        g = np.array([d.a1, d.a2, d.a3, d.d3, d.d4, d.d6])
        return SeparatedForm(separated_dh, separated_dh_batch,
                             dh_constants(g, p, kind, _VARIANT_CODES[variant]))

    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        return _dh_rate_bound(self.dh, twist, B, variant)

    def sizing(self, arm: Arm) -> Sizing:
        return Sizing(self.dh.a2, math.hypot(self.dh.a3, self.dh.d4))


class PumaCoordinateFree(ArmFamily):
    """A PUMA-pattern arm from any URDF: the separation in joint axes and points.

    Kinematics come from the Pinocchio model; the factors k1 = z2·(z1 × r1),
    k2 = z2·(u × r3)/a2, k3 = -z4·(z5 × z6) (docs/derivations.md, section 7) equal eq. (14) on a
    DH arm.

    Args:
        pattern: the checked geometry (:func:`check_pattern`).
    """

    name = "puma"

    def __init__(self, pattern: PumaPattern) -> None:
        self.pattern = pattern

    @property
    def description(self) -> str:
        return "PUMA pattern, coordinate-free form from the URDF (derivations section 7)"

    @classmethod
    def detect(cls, model: pin.Model, joint_ids: tuple[int, ...]) -> PumaCoordinateFree:
        """The family of a model with the PUMA pattern (``PatternError`` naming what fails)."""
        return cls(check_pattern(model, joint_ids))

    def geometry(self, arm: Arm, q: ArrayLike) -> tuple[Array, Array, Array, Array]:
        """(Z, P, p_w, p_e): joint axes (6, 3) and points on them (6, 3), wrist centre and tool
        point (m), in the base frame, from Pinocchio's joint placements."""
        qp = arm.to_pinocchio(q)
        Z, P = axes_and_points(arm.model, arm.data, qp, self.pattern.joint_ids)
        pin.updateFramePlacement(arm.model, arm.data, arm.tool_frame_id)
        pw = arm.data.oMi[self.pattern.joint_ids[4]].act(self.pattern.wrist_local)
        pe = arm.data.oMf[arm.tool_frame_id].translation.copy()
        return Z, P, pw, pe

    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        return arm.pin_fk(q)

    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        return arm.pin_jacobian(q)

    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        Z, P, pw, pe = self.geometry(arm, q)
        diag = np.empty(6)
        separated_cf(Z, P, pw, pe, self.pattern.a2, np.zeros(6), np.ones(6), EDR, 0,
                     np.empty(6), diag)
        return diag[:3].copy()

    def separated(self, arm: Arm, kind: int, variant: str, p: Array) -> SeparatedForm:
        a2, var = self.pattern.a2, _VARIANT_CODES[variant]
        geometry = self.geometry

        def single(q, tw, c, out) -> int:
            if q.ndim != 1 or tw.ndim != 1 or q.shape[0] != 6 or tw.shape[0] != 6:
                return 3
            if not np.all(np.isfinite(q)):
                return 1
            Z, P, pw, pe = geometry(arm, q)
            return separated_cf(Z, P, pw, pe, a2, tw, p, kind, var, out, c[-6:])

        def batch(Q, TW, c, OUT, DIAG) -> int:
            status = 0
            full = DIAG.shape[0] == Q.shape[0]
            for i in range(Q.shape[0]):
                s = single(Q[i], TW[i], c, OUT[i])
                if full:
                    DIAG[i] = c[-6:]
                if s != 0 and status == 0:
                    status = s
            return status

        return SeparatedForm(single, batch, np.zeros(6))

    def rate_bound(self, arm: Arm, twist: Array, B: Array, variant: str) -> Array:
        raise ValueError(f"{arm.name}: the joint-rate bound is derived for DH arms with d6 = 0 "
                         "only (docs/derivations.md)")

    def sizing(self, arm: Arm) -> Sizing:
        Z, P, pw, _ = self.geometry(arm, np.zeros(6))
        r3 = pw - P[2]
        return Sizing(self.pattern.a2, float(np.linalg.norm(r3 - (r3 @ Z[2]) * Z[2])))
