"""The UR family: arms with axes 2, 3, 4 parallel and axes 5, 6 meeting (Universal Robots).

**singav's extension of the paper's method, not the paper's own** (docs/ur.md). The paper
separates PUMA-pattern arms (spherical wrist); a UR-pattern arm separates too: referred to the
wrist point p_w (where axes 5 and 6 meet) its Jacobian is block triangular, joints (1, 5, 6)
first and the planar 3R chain (2, 3, 4) second, and its only divisions are by three factors

    k1 (m, shoulder) = a2 c2 + a3 c23 + d5 s234,  k2 (m, elbow) = a3 s3,  k3 (1, wrist) = s5

on the UR DH convention (coordinate-free definitions in :mod:`singav.arms._ur_kernels`), with
|det J| = |u2| |z5p| |k1 k2 k3| (= |a2 k1 k2 k3| on UR arms). Each 1/k_i is replaced by the
paper's damped reciprocal (eqs. 22-23, reconstructed) exactly as the PUMA family does.

The elbow has one form only, the ``"direction"`` one: q̇2 carries the reciprocal and q̇3 is
solved exactly across the forearm, so a damped elbow loses only the forearm direction (the
PUMA ``"paper"`` form, both elbow rates scaled by ρ2, is not derived for this pattern).

Kinematics are the compiled serial chain of :mod:`singav.arms._chain` (checked against
Pinocchio when the arm's chain is first built, :func:`~singav.arms._chain.verify_chain`). The
separated inverse runs the planar form
(:func:`~singav.arms._ur_kernels.separated_ur_planar`: the geometry in closed form in the
arm-plane frame, then :func:`~singav.arms._ur_kernels.ur_core`), checked at first use per arm
against the chain form (:func:`separated_ur`, :func:`separated_ur_batch`: the chain's geometry,
:func:`_ur_geometry`, composed with :func:`~singav.arms._ur_kernels.ur_cf_rates` in one
compiled call), which serves where that check fails (:func:`planar_agrees`).
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numba import njit
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav._formulas import DR, EDR, EXACT
from singav._kernels import _within6
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.arms import _chain
from singav.arms._chain import CHAIN_SIZE, TOOL, WRIST, ChainData, _move, _turn
from singav.arms._ur_kernels import (
    planar_constants,
    separated_ur_planar,
    separated_ur_planar_batch,
    ur_cf_rates,
    ur_factors,
)
from singav.arms.family import ArmFamily, SeparatedForm, Sizing
from singav.arms.ur_geometry import (
    URGeometry,
    URModel,
    check_ur_joints,
    ur_damping_lengths,
    ur_error_directions,
    ur_rate_bound,
)

if TYPE_CHECKING:
    from singav.arms.arm import Arm

Array = NDArray[np.float64]

#: Layout of the constants ``c`` of :func:`separated_ur` (one array: each argument of a
#: compiled call costs its dispatcher a type lookup): ``c[0:87]`` the chain array
#: (:mod:`singav.arms._chain`; its wrist point is p_w, on axis 6), ``c[87:93]`` p = [ε1, λ0_1,
#: ε2, λ0_2, ε3, λ0_3] (m, m, m, m, 1, 1), ``c[93]`` the reciprocal kind (EXACT, DR, EDR),
#: ``c[94:136]`` scratch for Z (18), P (18), p_w (3), p_e (3) of a single call, ``c[136:142]``
#: the diagnostics [k1, k2, k3, λ1, λ2, λ3] of the last single call (the LAST six entries).
PARAMS = CHAIN_SIZE
KIND = PARAMS + 6
ON_AXIS = KIND + 1  #: 1.0 if the tool point lies on axis 6 (chain frame 6: x = y = 0 exactly)
SCRATCH = ON_AXIS + 1
DIAG = SCRATCH + 42
C_SIZE = DIAG + 6


@njit(cache=True, inline="always")
def _ur_geometry(q, c, Z, P, pw, pe):
    """What :func:`ur_cf_rates` reads, by the shortest route (singav's own arrangement).

    The same quantities as :func:`singav.arms._chain.chain_geometry` (Z all six axes, P rows
    0-4, p_w, p_e; base frame, m), with three savings: the base rotation is the identity
    (T_1 = C_1 Rz(q1)); p_w lies on axis 6 (chain frame 6: (0, 0, w)), so p_w = p6 + w z6 and
    z6 = R5 R_6 e_z need no angle of joint 6; with the tool point on axis 6 (flag c[ON_AXIS])
    p_e = p6 + e z6 likewise, so joint 6's sine and cosine are never formed.
    """
    s, co = math.sin(q[0]), math.cos(q[0])
    r02, r12, r22 = c[2], c[5], c[8]
    r00, r01 = co * c[0] + s * c[1], co * c[1] - s * c[0]
    r10, r11 = co * c[3] + s * c[4], co * c[4] - s * c[3]
    r20, r21 = co * c[6] + s * c[7], co * c[7] - s * c[6]
    px, py, pz = c[9], c[10], c[11]
    Z[0, 0], Z[0, 1], Z[0, 2] = r02, r12, r22
    P[0, 0], P[0, 1], P[0, 2] = px, py, pz
    for k in range(1, 5):
        px, py, pz = _move(c, 12 * k + 9, r00, r01, r02, r10, r11, r12, r20, r21, r22,
                           px, py, pz)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = _turn(
            c, 12 * k, q[k], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        Z[k, 0], Z[k, 1], Z[k, 2] = r02, r12, r22
        P[k, 0], P[k, 1], P[k, 2] = px, py, pz
    px, py, pz = _move(c, 69, r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz)
    z0 = r00 * c[62] + r01 * c[65] + r02 * c[68]  # z6 = R5 R_6 e_z
    z1 = r10 * c[62] + r11 * c[65] + r12 * c[68]
    z2 = r20 * c[62] + r21 * c[65] + r22 * c[68]
    Z[5, 0], Z[5, 1], Z[5, 2] = z0, z1, z2
    P[5, 0], P[5, 1], P[5, 2] = px, py, pz
    w = c[WRIST + 2]
    pw[0], pw[1], pw[2] = px + w * z0, py + w * z1, pz + w * z2
    if c[ON_AXIS] != 0.0:
        e = c[TOOL + 11]
        pe[0], pe[1], pe[2] = px + e * z0, py + e * z1, pz + e * z2
    else:
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = _turn(
            c, 60, q[5], r00, r01, r02, r10, r11, r12, r20, r21, r22)
        pe[0], pe[1], pe[2] = _move(c, TOOL + 9, r00, r01, r02, r10, r11, r12, r20, r21, r22,
                                    px, py, pz)


@njit(cache=True, inline="always", error_model="numpy")
def _ur_rates(q, tw, c, out, diag, Z, P, pw, pe):
    """UR geometry at q, then the coordinate-free UR rates (singav's extension)."""
    if not (_within6(q, ANGLE_MAX) and _within6(tw, TWIST_MAX)):
        return 1
    _ur_geometry(q, c, Z, P, pw, pe)
    return ur_cf_rates(Z, P, pw, pe, tw, c[PARAMS:PARAMS + 6], int(c[KIND]), out, diag)


@njit(cache=True, error_model="numpy")
def separated_ur(q, tw, c, out):
    """Separated joint rates of a UR-pattern chain at one configuration (singav's extension).

    q (6,) rad, tw (6,) = [v; w] (m/s, rad/s) of the tool point in the base frame, c from
    :func:`ur_constants` (its last six entries receive the diagnostics [k1, k2, k3, λ1, λ2,
    λ3]), out (6,) the joint rates (rad/s). Status 0 ok, 1 non-finite input, 2 non-finite
    output (exact reciprocal at |k| < SINGULAR_TOL), 3 q or tw not a vector of 6 entries.
    The same contract as :func:`singav._kernels.separated_dh`.
    """
    if q.ndim != 1 or tw.ndim != 1:
        return 3
    if q.shape[0] != 6 or tw.shape[0] != 6:
        return 3
    s = c[SCRATCH:DIAG]
    return _ur_rates(q, tw, c, out, c[DIAG:C_SIZE], s[0:18].reshape((6, 3)),
                     s[18:36].reshape((6, 3)), s[36:39], s[39:42])


@njit(cache=True, error_model="numpy")
def separated_ur_batch(Q, TW, c, OUT, DIAG_):
    """Row-wise :func:`separated_ur`; returns the first failing row's status (or 0).

    Q, TW, OUT (N, 6); DIAG_ (N, 6) receives the diagnostics per row, or (1, 6) as scratch when
    they are not wanted. The same contract as :func:`singav._kernels.separated_dh_batch`.
    """
    status = 0
    full = DIAG_.shape[0] == Q.shape[0]
    Z = np.empty((6, 3))
    P = np.empty((6, 3))
    pw = np.empty(3)
    pe = np.empty(3)
    for i in range(Q.shape[0]):
        s = _ur_rates(Q[i], TW[i], c, OUT[i], DIAG_[i] if full else DIAG_[0], Z, P, pw, pe)
        if s != 0 and status == 0:
            status = s
    return status


_KINDS = (EXACT, DR, EDR)


#: Largest relative difference (max |Δq̇| / max |q̇|) accepted between the planar and the chain
#: forms in exact mode at well-conditioned configurations.
PLANAR_TOL = 1e-10


def planar_agrees(chain: ChainData, q0_geometry: tuple[Array, Array, Array, Array],
                  n_random: int = 20, seed: int = 0) -> bool:
    """The planar form's exact rates and factors equal the chain form's (:data:`PLANAR_TOL`,
    1e-12) at q = 0 and ``n_random`` random q with cond of the rates' map modest (factors
    |k_i| > 1e-3 of their unit)."""
    cp = planar_constants(*q0_geometry, np.zeros(6), EXACT)
    cc = ur_constants(chain, np.zeros(6), EXACT)
    rng = np.random.default_rng(seed)
    out_p, out_c = np.empty(6), np.empty(6)
    tried = 0
    while tried < n_random + 1:
        q = np.zeros(6) if tried == 0 else rng.uniform(-np.pi, np.pi, 6)
        tw = rng.normal(size=6)
        sc = separated_ur(q, tw, cc, out_c)
        sp = separated_ur_planar(q, tw, cp, out_p)
        kc, kp = cc[DIAG:DIAG + 3], cp[-6:-3]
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


def ur_constants(chain: ChainData, p: ArrayLike, kind: int) -> Array:
    """The constant array of :func:`separated_ur` (layout: :data:`C_SIZE` and above).

    Args:
        chain: from :func:`singav.arms._chain.chain_from_model` with the wrist point p_w.
        p: [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] (m, m, m, m, 1, 1), finite and ≥ 0.
        kind: EXACT, DR or EDR (:mod:`singav._formulas`).

    Raises:
        ValueError: naming the bad argument.
    """
    if not isinstance(chain, ChainData) or chain.data.shape != (CHAIN_SIZE,):
        raise ValueError("chain must be a ChainData from chain_from_model")
    p = _validate.vector(p, 6, "p")
    if np.any(p < 0):
        raise ValueError(f"p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] must be ≥ 0, got {p}")
    if kind not in _KINDS:
        raise ValueError(f"kind must be one of {_KINDS} (EXACT, DR, EDR), got {kind!r}")
    c = np.zeros(C_SIZE)
    c[:CHAIN_SIZE] = chain.data
    c[PARAMS:PARAMS + 6] = p
    c[KIND] = kind
    t = chain.data[TOOL + 9:TOOL + 12]
    c[ON_AXIS] = 1.0 if t[0] == 0.0 and t[1] == 0.0 else 0.0
    return c


class URCoordinateFree(ArmFamily):
    """A UR-pattern arm from its URDF (singav's extension of the paper's method).

    Factors k1, k2 (m), k3 (1) as in the module docstring; kinematics from the compiled chain
    of the arm's Pinocchio model (verified against Pinocchio at first use, to 1e-10).

    Args:
        pattern: the checked geometry (:func:`singav.arms.ur_geometry.check_ur_joints`).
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
        return "UR pattern, coordinate-free form from the URDF (singav's extension, docs/ur.md)"

    @classmethod
    def detect(cls, model: pin.Model, joint_ids: tuple[int, ...]) -> URCoordinateFree:
        """The family of a model with the UR pattern (``PatternError`` naming what fails)."""
        return cls(check_ur_joints(model, tuple(joint_ids)))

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
        chain = _chain.chain_from_model(arm.model, ids, arm.tool_frame_id,
                                        data.oMi[ids[5]].actInv(pw))
        _chain.verify_chain(chain, arm.model)
        _, _, pw0, pe0 = _chain.chain_geometry_py(np.zeros(6), chain.data)
        g = self.pattern.geometry._replace(tool_offset=float(np.linalg.norm(pe0 - pw0)))
        self._chains[key] = (arm.model, chain, g)
        return chain, g

    def geometry(self, arm: Arm, q: ArrayLike) -> tuple[Array, Array, Array, Array]:
        """(Z, P, p_w, p_e): joint axes (6, 3), joint origins (6, 3), wrist point and tool
        point (m), base frame, at the six angles q (rad)."""
        q = _validate.angles(q, "q")
        return _chain.chain_geometry_py(q, self._chain(arm)[0].data)

    def constant_geometry(self, arm: Arm) -> URGeometry:
        """The arm's constant geometry (:class:`~singav.arms.ur_geometry.URGeometry`), with the
        tool offset |p_e - p_w| (m) and the model's own deviations from the pattern."""
        return self._chain(arm)[1]

    # ------------------------------------------------------------------ the interface
    def fk(self, arm: Arm, q: ArrayLike) -> pin.SE3:
        """Tool frame in the base frame (compiled chain)."""
        R, p = _chain.chain_fk(_validate.angles(q, "q"), self._chain(arm)[0].data)
        return pin.SE3(R, p)

    def jacobian(self, arm: Arm, q: ArrayLike) -> Array:
        """Geometric Jacobian (6x6) of the tool point, rows [v; w], base frame (compiled)."""
        return _chain.chain_jacobian(_validate.angles(q, "q"), self._chain(arm)[0].data)

    def factors(self, arm: Arm, q: ArrayLike) -> Array:
        """[k1 (m), k2 (m), k3 (1)] (module docstring), evaluated by the kernel that serves
        the arm's separated inverse (the planar form, or the chain's where it is refused), so
        they equal the diagnostics of ``SeparationSolver.solve`` bit for bit."""
        if self._planar_ok(arm):
            q = _validate.angles(q, "q")
            key = (id(arm.model), arm.tool_frame_id)
            c = self._exact.get(key)
            if c is None:
                c = self._exact[key] = planar_constants(*self._q0_geometry(arm), np.zeros(6),
                                                        EXACT)
            separated_ur_planar(q, np.zeros(6), c, np.empty(6))
            return c[-6:-3].copy()
        Z, P, pw, _ = self.geometry(arm, q)
        return ur_factors(Z, P, pw)

    def error_directions(self, arm: Arm, q: ArrayLike) -> Array:
        """The three twists (rows, [v; w] at the tool point, base frame) that the damped
        shoulder, elbow and wrist factors lose at q (docs/ur.md, "Where the error goes";
        :func:`~singav.arms.ur_geometry.ur_error_directions`): [a; 0], [û3; 0] and
        [n × (p_e - p_w); n]. With damped factors J q̇ - twist lies in their span."""
        Z, P, pw, pe = self.geometry(arm, q)
        return ur_error_directions(Z, P, pw, pe)

    def separated(self, arm: Arm, kind: int, variant: str, p: Array) -> SeparatedForm:
        """The planar form (:func:`~singav.arms._ur_kernels.separated_ur_planar`), checked at
        first use against the chain's coordinate-free form; that form where they disagree."""
        if variant not in self.variants:
            raise ValueError(f"variant must be one of {list(self.variants)} for the UR family "
                             f"(its elbow has the direction form only), got {variant!r}")
        chain = self._chain(arm)[0]
        if self._planar_ok(arm):
            return SeparatedForm(separated_ur_planar, separated_ur_planar_batch,
                                 planar_constants(*self._q0_geometry(arm), p, kind))
        return SeparatedForm(separated_ur, separated_ur_batch, ur_constants(chain, p, kind))

    def _q0_geometry(self, arm: Arm) -> tuple[Array, Array, Array, Array]:
        return _chain.chain_geometry_py(np.zeros(6), self._chain(arm)[0].data)

    def _planar_ok(self, arm: Arm) -> bool:
        """Whether the planar form equals the chain's coordinate-free form on this arm: exact
        rates within :data:`PLANAR_TOL` (relative) and factors within 1e-12 at q = 0 and 20
        random configurations (the chain itself is checked against Pinocchio to 1e-10)."""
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
        """:func:`~singav.arms.ur_geometry.ur_rate_bound` with the arm's constant geometry."""
        return ur_rate_bound(twist, B, self.constant_geometry(arm))

    def sizing(self, arm: Arm) -> Sizing:
        """(|u2|, |u3|): upper arm and forearm (m), the UR analogue of (a2, L) (docs/ur.md)."""
        L = ur_damping_lengths(self.pattern.geometry)
        return Sizing(L.a2, L.L)
