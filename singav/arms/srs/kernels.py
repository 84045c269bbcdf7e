"""Compiled separated inverse of SRS 7-DOF arms: joint rates for a tool twist and an arm-angle rate.

**singav's own extension, not the paper's** (derivation: docs/srs.md, eqs. 9-14). With the arm
angle ψ as a seventh task coordinate the 7x7 velocity inverse splits into the wrist point and
the arm angle (joints 1-4) and the spherical wrist (joints 5-7), and its only divisions are by
scalar factors, each replaced by the paper's reciprocal ρ (eqs. 22-23, reconstructed;
:mod:`singav.reciprocals`, the one implementation):

* k_elbow = sin θ4 (eq. 10):  θ̇4 = -(D·v_W) ρ(sin θ4)/(d_se d_ew)
* k_ref = |u × z0| (eq. 11):  Ω_u = ψ̇ - D_z (D_y v_Wx - D_x v_Wy) ρ(k_ref)²/ρ³
* k_shoulder = sin θ2 (eq. 13): θ̇3 = ρ(sin θ2) ω_x, θ̇2 = ω_y, θ̇1 = ω_z - cos θ2 θ̇3
* k_wrist = sin θ6 (eq. 14):   θ̇7 = ρ(sin θ6) w5_x, θ̇6 = w5_y, θ̇5 = w5_z - cos θ6 θ̇7

(frame 1, D = W - S, ρ = |D|, ω the shoulder's angular velocity of eq. 12). Besides them the
formula divides by ρ = |W - S| ≥ |d_se - d_ew| > 0 only (a constant bound of the arm, checked
by the pattern). |det [J; Jψ]| = d_se d_ew |sin θ2 sin θ4 sin θ6| |W - S| (eq. 15); k_ref
does not enter the determinant: it is a singularity of the ψ-parametrisation, where Jψ itself
grows like 1/k_ref.

Optional ψ̇ rule (singav's own, docs/srs.md, eq. 17): with gain K > 0 (1) and region ε_ψ,
ψ̇ is replaced by ψ̇ + σ K (1 - (k_shoulder/ε_ψ)²) |v_W|/ρ inside |k_shoulder| ≤ ε_ψ, σ =
sign(cos θ2 sin θ2 sin θ3 sin θ4) (+1 at 0): the direction of ψ that increases |sin θ2|.

Constant array ``c`` (:func:`srs_constants`): the geometry (:mod:`singav.arms.srs.kinematics`,
c[0:42]); c[42:50] damping [ε_s, λ0_s, ε_e, λ0_e, ε_w, λ0_w, ε_r, λ0_r] (all factors are
sines: unit 1); c[50] the reciprocal kind (EXACT, DR, EDR); c[51] the rule's gain K (0: no
rule), c[52] its region ε_ψ; c[53:62] the diagnostics of a single call [k_shoulder, k_elbow,
k_wrist, k_ref, λ_s, λ_e, λ_w, λ_ref, ψ̇ used] (the last nine).

Statuses (as every separation kernel): 0 ok, 1 input not finite or beyond the accepted
magnitude (|q_i| ≤ ANGLE_MAX, |twist_i|, |ψ̇| ≤ TWIST_MAX), 2 non-finite rates (an undamped
factor, exact or λ0 = 0, at |k| < SINGULAR_TOL), 3 (single call) an argument of the wrong
shape. The single call
and the batch run the same row formula (:func:`_core`) on the same sines and cosines, so they
agree bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.arms.srs.kinematics import (
    DEW,
    GEOM_SIZE,
    INV_DD,
    OFFS,
    ON_AXIS,
    SIGNS,
    cross,
    dot,
    frame1,
    from_root,
    reference_factor,
    trig7,
)
from singav.kernels_common import BLOCK, block_sincos
from singav.reciprocals import DR, EDR, EXACT, SINGULAR_TOL, damping, reciprocal

DAMP = GEOM_SIZE
KIND = DAMP + 8
RULE_GAIN = KIND + 1
RULE_REGION = KIND + 2
DIAG = KIND + 3
#: Size of the constant array (module docstring); the diagnostics are the last nine entries.
C_SIZE = DIAG + 9
KINDS = (EXACT, DR, EDR)
_NAN7 = (math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan)


@njit(cache=True, inline="always", error_model="numpy")
def _rho(kind, k, eps, lam0, diag, i, sign):
    """The reciprocal of a factor (eqs. 22-23 of :mod:`singav.reciprocals`).

    diag[i] = sign k (the arm's own sign), diag[4 + i] = λ. inf (status 2) where the factor is
    undamped (the exact reciprocal, or λ0 = 0) at |k| < SINGULAR_TOL: the rates would exceed
    1e12 times the command and carry no correct digit. (A damped factor with
    |k| < SINGULAR_TOL ≤ ε always has λ > 0, so this changes nothing outside the regions.)
    """
    lam = 0.0 if kind == EXACT else damping(k, eps, lam0)
    diag[i] = sign * k
    diag[4 + i] = lam
    if lam == 0.0 and abs(k) < SINGULAR_TOL:
        return math.inf
    return reciprocal(kind, k, lam)


@njit(cache=True, inline="always")
def _within(x, n, bound):
    """Every |x_i| ≤ bound for i < n (False for NaN)."""
    for i in range(n):
        if not abs(x[i]) <= bound:
            return False
    return True


@njit(cache=True, inline="always")
def _finite7(r):
    return (math.isfinite(r[0]) and math.isfinite(r[1]) and math.isfinite(r[2])
            and math.isfinite(r[3]) and math.isfinite(r[4]) and math.isfinite(r[5])
            and math.isfinite(r[6]))


@njit(cache=True, inline="always", error_model="numpy")
def _core(t, tw, psid, c, diag):
    """The separated rates of one configuration (docs/srs.md, eqs. 9-14 and 17).

    t = (sin θ1, cos θ1, ..., sin θ7, cos θ7) (θ7 read only for a tool point off axis 7),
    tw = [v; w] of the tool point in the URDF root (m/s, rad/s), psid = ψ̇ (rad/s), c the
    constants (:data:`C_SIZE`), diag (9,) the diagnostics. Returns (status 0 or 2, q̇ (7-tuple,
    rad/s)).
    """
    kind = int(c[KIND])
    s1, c1, s2, c2, s3, c3, s4, c4, s5, c5, s6, c6, s7, c7 = t
    z3, z4, x4, z5, x5, z6, z7, D, e = frame1(t, c)
    v = from_root(c, s1, c1, tw[0], tw[1], tw[2])
    w = from_root(c, s1, c1, tw[3], tw[4], tw[5])
    # eq. (9): the wrist-point velocity v_W = v - w × (p - W)
    a = cross(w, e)
    vw = (v[0] - a[0], v[1] - a[1], v[2] - a[2])
    # eq. (10): elbow, from the distance rate ρ ρ̇ = D·v_W = -d_se d_ew sin θ4 θ̇4
    thd4 = -dot(D, vw) * c[INV_DD] * _rho(kind, s4, c[DAMP + 2], c[DAMP + 3], diag, 1,
                                          c[SIGNS + 3])
    g = thd4 * c[DEW]  # v' = v_W - θ̇4 d_ew x4: what the shoulder's rotation must give
    vp = (vw[0] - g * x4[0], vw[1] - g * x4[1], vw[2] - g * x4[2])
    # eq. (11): the rotation rate about u, Ω_u = ψ̇ - (the arm-angle rate of v_W)
    kref, r2, _ = reference_factor(D)
    ir = 1.0 / math.sqrt(r2)
    ir2 = ir * ir
    rr = _rho(kind, kref, c[DAMP + 6], c[DAMP + 7], diag, 3, 1.0)
    if c[RULE_GAIN] != 0.0:  # eq. (17): the ψ̇ rule
        sig = 1.0 if c2 * s2 * s3 * s4 >= 0.0 else -1.0
        psid = psid + sig * damping(c[SIGNS + 1] * s2, c[RULE_REGION], c[RULE_GAIN]) * \
            math.sqrt(dot(vw, vw)) * ir
    diag[8] = psid
    om = psid - D[2] * (D[1] * vw[0] - D[0] * vw[1]) * (rr * rr) * (ir2 * ir)
    # eq. (12): the shoulder's angular velocity ω = Ω_u u + D × v'/ρ²
    b = cross(D, vp)
    a0 = om * ir
    wx = a0 * D[0] + b[0] * ir2
    wy = a0 * D[1] + b[1] * ir2
    wz = a0 * D[2] + b[2] * ir2
    # eq. (13): shoulder ZYZ rates (z1 = e_z, z2 = e_y, z3 = (s2, 0, c2) in frame 1)
    thd3 = _rho(kind, s2, c[DAMP], c[DAMP + 1], diag, 0, c[SIGNS + 1]) * wx
    thd2 = wy
    thd1 = wz - c2 * thd3
    # eq. (14): wrist, w_r = w - (the shoulder's actual angular velocity) - θ̇4 z4, in frame 5
    rx = w[0] - s2 * thd3 - thd4 * z4[0]
    ry = w[1] - thd2 - thd4 * z4[1]
    rz = w[2] - (thd1 + c2 * thd3) - thd4 * z4[2]
    w5x = x5[0] * rx + x5[1] * ry + x5[2] * rz
    w5y = z6[0] * rx + z6[1] * ry + z6[2] * rz
    w5z = z5[0] * rx + z5[1] * ry + z5[2] * rz
    thd7 = _rho(kind, s6, c[DAMP + 4], c[DAMP + 5], diag, 2, c[SIGNS + 5]) * w5x
    thd6 = w5y
    thd5 = w5z - c6 * thd7
    S = SIGNS
    r = (c[S] * thd1, c[S + 1] * thd2, c[S + 2] * thd3, c[S + 3] * thd4, c[S + 4] * thd5,
         c[S + 5] * thd6, c[S + 6] * thd7)
    return (0 if _finite7(r) else 2), r


@njit(cache=True, inline="always")
def _put7(out, r):
    for i in range(7):
        out[i] = r[i]


@njit(cache=True, error_model="numpy")
def srs_rates(q, tw, psid, c, out):
    """Separated joint rates of an SRS arm at one configuration (singav's own extension).

    q (7,) the URDF's joint angles (rad), tw (6,) = [v; w] of the tool point in the URDF root
    (m/s, rad/s), psid the arm-angle rate ψ̇ (rad/s), c from :func:`srs_constants` (its last
    nine entries receive the diagnostics), out (7,) the joint rates (rad/s). Statuses: module
    docstring.
    """
    if q.ndim != 1 or tw.ndim != 1 or out.ndim != 1:
        return 3
    if q.shape[0] != 7 or tw.shape[0] != 6 or out.shape[0] != 7 or c.shape[0] != C_SIZE:
        return 3
    if not (_within(q, 7, ANGLE_MAX) and _within(tw, 6, TWIST_MAX) and abs(psid) <= TWIST_MAX):
        _put7(out, _NAN7)
        return 1
    st, r = _core(trig7(q, c), tw, psid, c, c[DIAG:C_SIZE])
    _put7(out, r)
    return st


@njit(cache=True, error_model="numpy")
def srs_rates_batch(Q, TW, PSI, c, OUT, DIAGS):
    """Row-wise :func:`srs_rates`; returns the first failing row's status (or 0).

    Q (N, 7), TW (N, 6), PSI (N,), OUT (N, 7); DIAGS (N, 9) receives the diagnostics per row,
    or (1, 9) as scratch when they are not wanted. Per block of
    :data:`~singav.kernels_common.BLOCK` rows the angles θ = s q + o and their sines and
    cosines come first (:func:`singav.kernels_common.block_sincos`; θ7 only for a tool point
    off axis 7). Status 3 (nothing computed) for arrays of other shapes.
    """
    status = 0
    n = Q.shape[0]
    if (Q.ndim != 2 or TW.ndim != 2 or PSI.ndim != 1 or OUT.ndim != 2 or DIAGS.ndim != 2
            or Q.shape[1] != 7 or TW.shape[0] != n or TW.shape[1] != 6 or PSI.shape[0] != n
            or OUT.shape[0] != n or OUT.shape[1] != 7 or DIAGS.shape[1] != 9
            or (DIAGS.shape[0] != n and DIAGS.shape[0] != 1) or c.shape[0] != C_SIZE):
        return 3
    full = DIAGS.shape[0] == n
    nang = 6 if c[ON_AXIS] != 0.0 else 7
    TH = np.zeros((BLOCK, 7))
    X, S, C = np.zeros(7 * BLOCK), np.zeros(7 * BLOCK), np.zeros(7 * BLOCK)
    B = BLOCK
    for i0 in range(0, n, BLOCK):
        m = min(BLOCK, n - i0)
        for j in range(m):
            for k in range(nang):
                TH[j, k] = c[SIGNS + k] * Q[i0 + j, k] + c[OFFS + k]
        block_sincos(TH, 0, m, nang, c, -1, X, S, C)
        for j in range(m):
            i = i0 + j
            if _within(Q[i], 7, ANGLE_MAX) and _within(TW[i], 6, TWIST_MAX) and \
                    abs(PSI[i]) <= TWIST_MAX:
                t = (S[j], C[j], S[B + j], C[B + j], S[2 * B + j], C[2 * B + j], S[3 * B + j],
                     C[3 * B + j], S[4 * B + j], C[4 * B + j], S[5 * B + j], C[5 * B + j],
                     S[6 * B + j], C[6 * B + j])
                tw = (TW[i, 0], TW[i, 1], TW[i, 2], TW[i, 3], TW[i, 4], TW[i, 5])
                s, r = _core(t, tw, PSI[i], c, DIAGS[i] if full else DIAGS[0])
            else:
                s, r = 1, _NAN7
            _put7(OUT[i], r)
            if s != 0 and status == 0:
                status = s
    return status


def srs_constants(geometry_constants: np.ndarray, p, kind: int, rule_gain: float = 0.0,
                  rule_region: float = 0.0) -> np.ndarray:
    """The constant array of :func:`srs_rates` (layout: module docstring).

    Args:
        geometry_constants: the arm's geometry array (``SRSGeometry.constants``).
        p: (8,) [ε_s, λ0_s, ε_e, λ0_e, ε_w, λ0_w, ε_r, λ0_r] (1), finite and ≥ 0.
        kind: EXACT, DR or EDR (:mod:`singav.reciprocals`).
        rule_gain: the ψ̇ rule's gain K ≥ 0 (1; 0: no rule).
        rule_region: its ε_ψ (1).

    Raises:
        ValueError: naming the bad argument.
    """
    g = np.asarray(geometry_constants, dtype=float)
    if g.shape != (GEOM_SIZE,):
        raise ValueError(f"geometry_constants must have shape ({GEOM_SIZE},), got {g.shape}")
    p = np.asarray(p, dtype=float)
    if p.shape != (8,) or not np.all(np.isfinite(p)) or np.any(p < 0):
        raise ValueError(f"p must be 8 finite values ≥ 0 [ε_s, λ0_s, ε_e, λ0_e, ε_w, λ0_w, "
                         f"ε_r, λ0_r], got {p}")
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS} (EXACT, DR, EDR), got {kind!r}")
    if not (math.isfinite(rule_gain) and rule_gain >= 0.0 and math.isfinite(rule_region)
            and rule_region >= 0.0):
        raise ValueError(f"rule_gain and rule_region must be finite and ≥ 0, got "
                         f"{rule_gain!r}, {rule_region!r}")
    c = np.zeros(C_SIZE)
    c[:GEOM_SIZE] = g
    c[DAMP:DAMP + 8] = p
    c[KIND] = kind
    c[RULE_GAIN] = rule_gain
    c[RULE_REGION] = rule_region
    return c
