"""Error directions and a joint-rate bound of the SRS separated inverse (docs/srs.md, eqs. 18-19).

**singav's own extension, not the paper's.** The task is the tool twist with the arm-angle rate,
x = [v; w; ψ̇] (7,: m/s, rad/s, rad/s). With η_i = 1 - k_i ρ_i (eq. 25 of the paper) for each
damped factor, the residual [J q̇ - twist; Jψ q̇ - ψ̇] of :func:`singav.arms.srs.kernels.
srs_rates` lies in the span of the damped factors' rows of :func:`error_directions` (eq. 18):

* shoulder: d_s = [x1 × (W - S); 0; (ρ/n2) (x1·D)]  (coefficient -η_s ω_x): the shoulder's
  angular velocity about x1 = z2 × z1 is lost; the wrist keeps the tool's angular velocity, so
  the error is a linear velocity of the tool with an arm-angle rate;
* elbow: d_e = [u; 0; 0] (coefficient -η_e u·v_W): the wrist point's speed along S→W;
* wrist: d_w = [x5 × (p - W); x5; 0] (coefficient -η_w w5_x): the rotation about the line
  through W along x5 (as the paper's eq. 25, k3 = sin θ5);
* reference: d_r = [0; 0; 1]: the arm-angle rate only; the twist stays exact.

Here D = W - S, ρ = |D|, n2 = |D × z0|², x1 the x axis of frame 1 = R_b Rz(θ1) e_x, x5 that of
frame 5. The coefficients are components of the command corrected by upstream rates (ω of
eq. 12 contains θ̇4 and Ω_u), so an error can exceed the command, as on the PUMA and UR kernels.

Joint-rate bound (eq. 19, :func:`rate_bound`): with B = (B_s, B_e, B_w, B_r) ≥ |ρ| for every k
(:func:`singav.reciprocals.peak_reciprocal`), v = |v|, w = |w|, Ψ = |ψ̇|, r_t = |t| (the tool
point's distance from W, constant), ρ_min ≤ |W - S| and ρ_max = d_se + d_ew, each line of the
kernel is bounded by the triangle and Cauchy-Schwarz inequalities:

    |v_W| ≤ V = v + r_t w
    |θ̇4| ≤ t4 = B_e ρ_max V/(d_se d_ew)                      (eq. 10)
    |v'| ≤ V' = V + d_ew t4
    |Ω_u| ≤ O = Ψ + K V/ρ_min + B_r V/ρ_min                   (eq. 11, with the rule's K; |D_z| ≤ ρ,
                                                              |D_y v_x - D_x v_y| ≤ ρ k_ref V,
                                                              k_ref ρ_r² ≤ B_r)
    |ω| ≤ W_s = hypot(O, V'/ρ_min)                            (eq. 12: orthogonal parts)
    |θ̇3| ≤ t3 = B_s W_s,  |θ̇2| ≤ W_s,  |θ̇1| ≤ W_s + t3        (eq. 13)
    |w_r| ≤ W_r = w + W_s + t4                                (|(s2 θ̇3, θ̇2, θ̇1 + c2 θ̇3)| ≤ W_s)
    |θ̇7| ≤ t7 = B_w W_r,  |θ̇6| ≤ W_r,  |θ̇5| ≤ W_r + t7        (eq. 14)

|q̇_i| = |θ̇_i|. Every quantity is a constant of the arm, so the bound holds at every
configuration with |W - S| ≥ ρ_min (default |d_se - d_ew|, every configuration; a joint-4
range |θ4| ≤ θ4_max gives ρ_min = sqrt(d_se² + d_ew² + 2 d_se d_ew cos θ4_max),
:func:`rho_min_for`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.srs import kinematics as K

if TYPE_CHECKING:
    from singav.arms.srs.pattern import SRSGeometry

Array = NDArray[np.float64]


def error_directions(geom: SRSGeometry, q: ArrayLike) -> Array:
    """The rows d_s, d_e, d_w, d_r (4, 7) of the module docstring at q, task [v; w; ψ̇] at the
    tool point in the URDF root.

    Raises:
        ValueError: a bad q; where ψ is undefined (d_s's arm-angle part divides by n2).
    """
    q = K._q(q)
    c = K._c(geom)
    t = K.trig7(q, c)
    s1, c1 = t[0], t[1]
    z3, z4, x4, z5, x5, z6, z7, D, e = K.frame1(t, c)
    k, r2, n2 = K.reference_factor(D)
    if not k >= K.PSI_TOL:
        raise K._undefined(geom, q)
    rho = math.sqrt(r2)
    out = np.zeros((4, 7))
    out[0, 0:3] = K.to_root(c, s1, c1, (0.0, -D[2], D[1]))  # x1 × D, x1 = e_x (frame 1)
    out[0, 6] = rho / n2 * D[0]
    out[1, 0:3] = K.to_root(c, s1, c1, (D[0] / rho, D[1] / rho, D[2] / rho))
    out[2, 0:3] = K.to_root(c, s1, c1, K.cross(x5, e))
    out[2, 3:6] = K.to_root(c, s1, c1, x5)
    out[3, 6] = 1.0
    return out


def rho_min_for(geom: SRSGeometry, theta4_max: float) -> float:
    """The smallest |W - S| (m) over the configurations with |θ4| ≤ theta4_max (rad, ≤ π):
    sqrt(d_se² + d_ew² + 2 d_se d_ew cos θ4_max) (eq. 16: |W - S|² as a function of θ4).
    """
    th = _validate.real_number(theta4_max, "theta4_max")
    if not 0.0 <= th <= math.pi:
        raise ValueError(f"theta4_max must lie in [0, π], got {theta4_max!r}")
    a, b = geom.d_se, geom.d_ew
    return max(abs(a - b), math.sqrt(max(0.0, a * a + b * b + 2.0 * a * b * math.cos(th))))


def rate_bound(geom: SRSGeometry, twist: ArrayLike, psi_dot: float, B: ArrayLike,
               rho_min: float | None = None, rule_gain: float = 0.0) -> Array:
    """Per-joint bound (rad/s) on |q̇_i| of the separated inverse (module docstring, eq. 19).

    Args:
        geom: the arm's :class:`~singav.arms.srs.pattern.SRSGeometry`.
        twist: [v; w] (m/s, rad/s).
        psi_dot: ψ̇ (rad/s).
        B: (4,) bounds on |ρ| of (shoulder, elbow, wrist, reference), finite.
        rho_min: a lower bound on |W - S| over the configurations considered (m); default
            |d_se - d_ew| (every configuration).
        rule_gain: the ψ̇ rule's gain K (0 without the rule).

    Raises:
        ValueError: naming the bad argument.
    """
    tw = _validate.twist(twist)
    psi = _validate.real_number(psi_dot, "psi_dot")
    if not abs(psi) <= _validate.TWIST_MAX:
        raise ValueError(f"psi_dot must be finite and within {_validate.TWIST_MAX:g}, got "
                         f"{psi_dot!r}")
    B = _validate.vector(B, 4, "B")
    rmin = geom.rho_min if rho_min is None else _validate.positive(rho_min, "rho_min")
    Bs, Be, Bw, Br = (float(x) for x in B)
    # math.hypot: no underflow for tiny commands (1e-300) nor overflow for large ones
    v, w = math.hypot(*(float(x) for x in tw[:3])), math.hypot(*(float(x) for x in tw[3:]))
    V = v + math.hypot(*(float(x) for x in geom.tool_offset)) * w
    t4 = Be * geom.rho_max * V / (geom.d_se * geom.d_ew)
    Vp = V + geom.d_ew * t4
    O = abs(psi) + (float(rule_gain) + Br) * V / rmin
    Ws = math.hypot(O, Vp / rmin)
    t3 = Bs * Ws
    Wr = w + Ws + t4
    t7 = Bw * Wr
    return np.array([Ws + t3, Ws, t3, t4, Wr + t7, Wr, t7])
