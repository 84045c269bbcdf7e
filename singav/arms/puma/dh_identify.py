"""An equivalent modified-DH table of a PUMA-pattern URDF arm (singav's own, not the paper's).

A URDF arm of the PUMA pattern is the DH arm of :class:`~singav.arms.puma.kinematics.DH` up to fixed
transforms and joint conventions:

    T_tool(q) = T_b · T_06(θ) · T_t,   θ_i = s_i q_i + o_i,

with T_b the DH base frame {0} in the URDF root, s_i = ±1 the joint signs (URDF axis against
DH z_i), o_i the angle offsets (rad) and T_t the tool frame in DH frame {6} (d6 = 0: frame {6}
at the wrist centre). :func:`identify` builds the DH frames from the chain's axes at q = 0
(modified DH, Craig: x_i along the common normal of axes i and i+1; α = (0, -90°, 0, -90°,
90°, -90°) fixes z_i up to the sign, which is chosen +1 along the URDF axis except z3 = z2;
d2 = 0 picks the common normal of the parallel axes 2, 3 through axis 2's foot; x0 and x6 are
taken at q = 0, so o1 = o6 = 0) and then checks FK and Jacobian against Pinocchio to
:data:`~singav.arms.chain.VERIFY_TOL` at q = 0 and random q. When it succeeds the compiled DH
closed form serves the arm (:func:`singav.arms.puma._kernels.separated_dh_mapped`); when it
fails (e.g. axes 3 and 4 not perpendicular) the compiled chain does.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from singav.arms.chain import (
    VERIFY_TOL,
    ChainData,
    chain_fk_joint6,
    chain_geometry_py,
    chain_tool_py,
    to_pinocchio,
)
from singav.arms.puma import kinematics
from singav.arms.puma.kinematics import DH

Array = NDArray[np.float64]

#: |cos| of the right angles α = ±90° (and |sin| of α2 = 0) the table needs (rad).
ORTHO_TOL = 1e-9
#: The tool point counts as on axis 6 when |x|, |y| of T_t's translation are below this (m).
ON_AXIS_TOL = 1e-13


class DHIdentification(NamedTuple):
    """An arm's equivalent DH table (module docstring).

    Attributes:
        dh: the lengths (m); d6 the tool offset along z6 when ``general`` is False, else 0.
        signs: s_i = ±1. offsets: o_i (rad). base: T_b (SE3). tool: T_t (SE3, in frame {6}).
        general: whether the tool point lies off axis 6 (the general tool offset is used).
        e6: the tool point minus the wrist centre in frame {6} (m).
        error: worst FK/Jacobian disagreement with Pinocchio (rotation entries, m, m/rad).
    """

    dh: DH
    signs: Array
    offsets: Array
    base: pin.SE3
    tool: pin.SE3
    general: bool
    e6: Array
    error: float


class IdentificationFailed(ValueError):
    """The arm has no equivalent DH table of :class:`DH` (the reason in the message)."""


def _closest(p1: Array, z1: Array, p2: Array, z2: Array) -> tuple[Array, Array]:
    """Feet of the common normal of two non-parallel lines (points on line 1, line 2)."""
    w = p1 - p2
    b = float(z1 @ z2)
    d, e = float(z1 @ w), float(z2 @ w)
    den = 1.0 - b * b
    t1 = (b * e - d) / den
    t2 = (e - b * d) / den
    return p1 + t1 * z1, p2 + t2 * z2


def _unit(v: Array) -> Array:
    return v / np.linalg.norm(v)


def _angle(x_from: Array, x_to: Array, z: Array) -> float:
    return math.atan2(float(np.cross(x_from, x_to) @ z), float(x_from @ x_to))


def _frame(x: Array, z: Array, o: Array) -> pin.SE3:
    return pin.SE3(np.column_stack([x, np.cross(z, x), z]), o)


def identify(chain: ChainData, model: pin.Model, n_random: int = 5,
             seed: int = 0, *, ortho_tol: float = ORTHO_TOL, wrist: Array | None = None,
             check: bool = True) -> DHIdentification:
    """The equivalent DH table of a PUMA-pattern chain, checked against Pinocchio.

    Args:
        chain: the arm's compiled chain.
        model: its Pinocchio model.
        n_random: random configurations of the check besides q = 0.
        seed: their seed.
        ortho_tol: the largest |cos| of a right angle (and |sin| of the parallel axes 2, 3)
            accepted.
        wrist: the wrist centre at q = 0 (m, base frame); default the chain's wrist point.
        check: whether a disagreement with Pinocchio beyond VERIFY_TOL is refused; with
            ``check=False`` (the *nominal* table of an arm off the pattern) ``error`` holds
            the disagreement.

    Raises:
        IdentificationFailed: naming the condition that fails (a right angle of the table, an
            offset the table does not have, or a disagreement with Pinocchio).
    """
    Z, P, pw, _ = chain_geometry_py(np.zeros(6), chain.data)
    if wrist is not None:
        pw = np.asarray(wrist, dtype=float)
    sig = np.ones(6)
    sig[2] = 1.0 if Z[1] @ Z[2] > 0 else -1.0
    z = Z * sig[:, None]
    for label, err in (("z1 ⊥ z2", z[0] @ z[1]), ("z3 ⊥ z4", z[2] @ z[3]),
                       ("z4 ⊥ z5", z[3] @ z[4]), ("z5 ⊥ z6", z[4] @ z[5]),
                       ("z2 ∥ z3", np.linalg.norm(np.cross(z[1], z[2])))):
        if abs(err) > ortho_tol:
            raise IdentificationFailed(f"{label} fails by {abs(err):.3g} (tolerance "
                                       f"{ortho_tol:g}): no DH table of the PUMA pattern")
    x1 = _unit(np.cross(z[1], z[0]))
    o1, f2 = _closest(P[0], z[0], P[1], z[1])
    a1 = float((f2 - o1) @ x1)
    u = P[2] - f2
    u = u - (u @ z[1]) * z[1]
    a2 = float(np.linalg.norm(u))
    x2 = u / a2
    x3 = _unit(np.cross(z[3], z[2]))
    o3, f4 = _closest(P[2], z[2], P[3], z[3])
    d3 = float((o3 - (f2 + a2 * x2)) @ z[2])
    a3 = float((f4 - o3) @ x3)
    d4 = float((pw - f4) @ z[3])
    x4 = _unit(np.cross(z[3], z[4]))
    x5 = _unit(np.cross(z[5], z[4]))
    offsets = np.array([0.0, _angle(x1, x2, z[1]), _angle(x2, x3, z[2]), _angle(x3, x4, z[3]),
                        _angle(x4, x5, z[4]), 0.0])
    base = _frame(x1, z[0], o1)
    R6, p6 = chain_fk_joint6(np.zeros(6), chain.data)
    Rt, pt = chain_tool_py(np.zeros(6), chain.data)
    tool = _frame(x5, z[5], pw).actInv(pin.SE3(Rt, pt))
    e6 = tool.translation.copy()
    general = not (abs(e6[0]) <= ON_AXIS_TOL and abs(e6[1]) <= ON_AXIS_TOL)
    if not general:
        e6[0] = e6[1] = 0.0
    try:
        dh = DH(a1=a1, a2=a2, a3=a3, d3=d3, d4=d4, d6=0.0 if general else float(e6[2]))
    except ValueError as exc:
        raise IdentificationFailed(str(exc)) from None
    ident = DHIdentification(dh, sig, offsets, base, tool, general, e6, 0.0)
    err = _verify(ident, chain, model, n_random, seed, check)
    return ident._replace(error=err)


def _dh_tool(ident: DHIdentification, q: Array) -> tuple[pin.SE3, Array]:
    """Tool frame and Jacobian (rows [v; w], URDF root) of the identified table at URDF q."""
    th = ident.signs * q + ident.offsets
    d = ident.dh
    T06 = kinematics.fk(d, th)  # at d6 along z6 (0 for a general offset)
    rest = ident.tool if ident.general else pin.SE3(ident.tool.rotation, np.zeros(3))
    T = ident.base * T06 * rest
    J = kinematics.jacobian(d, th)
    r = T06.rotation @ rest.translation  # from the DH tool point to the tool point, in {0}
    Jv = J[:3] + np.cross(J[3:].T, r).T
    Rb = ident.base.rotation
    Jt = np.vstack([Rb @ Jv, Rb @ J[3:]]) * ident.signs
    return T, Jt


def _verify(ident: DHIdentification, chain: ChainData, model: pin.Model, n_random: int,
            seed: int, check: bool = True) -> float:
    data = model.createData()
    rng = np.random.default_rng(seed)
    scale = 1.0 + chain.length
    worst = 0.0
    for q in [np.zeros(6)] + [rng.uniform(-np.pi, np.pi, 6) for _ in range(n_random)]:
        q_pin = to_pinocchio(chain, model, q)
        pin.framesForwardKinematics(model, data, q_pin)
        ref = data.oMf[chain.tool_frame_id]
        J_ref = pin.computeFrameJacobian(model, data, q_pin, chain.tool_frame_id,
                                         pin.LOCAL_WORLD_ALIGNED)
        J_ref = J_ref[:, [model.joints[j].idx_v for j in chain.joint_ids]]
        T, J = _dh_tool(ident, q)
        errs = (float(np.max(np.abs(T.rotation - ref.rotation))),
                float(np.max(np.abs(T.translation - ref.translation))) / scale,
                float(np.max(np.abs(J - J_ref))) / scale)
        worst = max(worst, *errs)
        if check and not max(errs) <= VERIFY_TOL:
            raise IdentificationFailed(
                f"the identified DH table disagrees with Pinocchio by {max(errs):.3g} at "
                f"q = {q} (tolerance {VERIFY_TOL:g})")
    return worst
