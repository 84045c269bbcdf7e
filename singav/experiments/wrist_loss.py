"""The orientation a separated solver loses on a wrist near miss: the estimate, the bound set by
the permitted wrist rate, and how close EDR comes to it (singav's own derivation,
docs/defaults.md).

On a near miss at distance δ (min |k3| = δ) with relative turn rate v of z6 about z4, the wrist
factor follows k3(t) ≈ √(δ² + v²t²) and the exact swing is θ̇4 = w5x / k3 with
w5x = v δ / k3. A separated solver delivers (1 − η) w5x along x5 (η = 1 − k3 ρ, eq. 25) and
loses η w5x, so the orientation lost over the passage is

    L = ∫ η |w5x| dt = 2 δ ∫_δ^∞ η(k) / √(k² − δ²) dk.

* A hard cut (η = 1 below λ, 0 above) gives 2 δ acosh(λ/δ) ≈ 2 δ ln(2λ/δ); EDR with a
  constant λ gives 2 δ [ln(2λ/δ) − γ_E/2] (a Bessel-K₀ integral). Both are *estimates* of one
  schedule, not bounds of the method.
* The bound: a solver whose wrist rate may not exceed Q (|θ̇4| = (1 − η) |w5x| / k ≤ Q) has
  η ≥ 1 − k²/λ*² below λ* = √(v δ / Q), so every such solver loses at least
  L*(Q) = 2 δ [acosh(λ*/δ) − ½ (√(1 − δ²/λ*²) + (δ/λ*)² acosh(λ*/δ))]
  ≈ 2 δ [ln(2λ*/δ) − ½] — a function of the permitted rate Q, not of the schedule. Only a
  solver that moves other joints than the wrist (DLS, at the price of position) does better.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from singav.experiments import scenarios
from singav.experiments.simulate import along_path
from singav.params import DampingParams, preset
from singav.separation import SeparationSolver

EULER_GAMMA = 0.5772156649015329


class NearMiss(NamedTuple):
    """The wrist passage of a path: its miss δ (1), turn rate v (rad/s) and time t* (s)."""

    delta: float
    v: float
    t_star: float


def hard_cut_estimate(delta: float, lam: float) -> float:
    """Loss (rad) of η = 1 below λ, 0 above: 2 δ acosh(λ/δ) (0 for λ ≤ δ)."""
    return 2.0 * delta * math.acosh(lam / delta) if lam > delta else 0.0


def edr_constant_estimate(delta: float, lam: float) -> float:
    """Loss (rad) of EDR with a constant λ ≫ δ: 2 δ [ln(2λ/δ) − γ_E/2]."""
    return 2.0 * delta * (math.log(2.0 * lam / delta) - EULER_GAMMA / 2.0)


def loss_bound(delta: float, v: float, q_max: float) -> float:
    """Least loss (rad) of any separated solver whose wrist rate stays ≤ ``q_max`` (rad/s)."""
    lam = math.sqrt(v * delta / q_max)
    r = lam / delta
    if r <= 1.0:
        return 0.0
    a = math.acosh(r)
    return 2.0 * delta * (a - 0.5 * (math.sqrt(1.0 - 1.0 / (r * r)) + a / (r * r)))


def near_miss(K3: np.ndarray, t: np.ndarray, fit: tuple[float, float] = (0.05, 0.3)) -> NearMiss:
    """δ, v and t* of a sampled wrist factor k3(t): v fitted as the median of
    √(k3² − δ²)/|t − t*| for fit[0] < |t − t*| < fit[1] s.
    """
    i = int(np.argmin(np.abs(K3)))
    delta = float(abs(K3[i]))
    dt = t - t[i]
    sel = (np.abs(dt) > fit[0]) & (np.abs(dt) < fit[1])
    v = float(np.median(np.sqrt(np.maximum(K3[sel] ** 2 - delta**2, 0.0)) / np.abs(dt[sel])))
    return NearMiss(delta, v, float(t[i]))


#: Wrist regions (ε3, λ0_3 = ε3/2 but for the paper's own 0.5) of the sweep.
SWEEP = ((0.05, 0.5), (0.05, 0.025), (0.02, 0.01), (0.01, 0.005), (0.005, 0.0025),
         (0.004, 0.002), (0.003, 0.0015))


def sweep(scenario: str = "paper-nearmiss", window: float = 2.0) -> dict:
    """EDR's orientation loss on the scenario's wrist passage for the wrist regions of
    :data:`SWEEP` (shoulder and elbow as the paper preset), against the bound at its own peak
    wrist rate.

    Returns:
        ``{"delta", "v", "t_star", "q4_max", "rows": [{eps3, lam0, loss_deg, peak_qd4,
        bound_deg, loss_over_bound, peak_over_limit}]}``; the loss is ∫ |J q̇ − ẋ|_ω dt over
        |t − t*| < ``window`` s along the path.
    """
    sc = scenarios.get(scenario)
    arm = sc.arm()
    traj, Q = sc.track(arm)
    J = np.array([arm.jacobian(q) for q in Q])
    K3 = np.array([arm.factors(q)[2] for q in Q])
    nm = near_miss(K3, traj.t)
    dt = float(traj.t[1] - traj.t[0])
    win = np.abs(traj.t - nm.t_star) < window
    p = preset("paper")
    rows = []
    for eps3, lam0 in SWEEP:
        params = DampingParams((p.eps[0], p.eps[1], eps3), (p.lam0[0], p.lam0[1], lam0),
                               name=f"paper, wrist {eps3:g}/{lam0:g}")
        run = along_path(SeparationSolver(arm, "edr", params=params), traj, Q)
        e = np.einsum("nij,nj->ni", J, run.QD) - traj.twist
        loss = float(np.sum(np.linalg.norm(e[win, 3:], axis=1)) * dt)
        peak = float(np.nanmax(np.abs(run.QD[:, 3])))
        b = loss_bound(nm.delta, nm.v, peak)
        rows.append({"eps3": eps3, "lam0": lam0, "loss_deg": math.degrees(loss),
                     "peak_qd4": peak, "bound_deg": math.degrees(b),
                     "loss_over_bound": loss / b if b > 0 else math.inf,
                     "peak_over_limit": peak / float(arm.qd_max[3])})
    return {"scenario": scenario, "delta": nm.delta, "v": nm.v, "t_star": nm.t_star,
            "q4_max": float(arm.qd_max[3]), "rows": rows}


def markdown(res: dict) -> str:
    """The sweep as a Markdown table."""
    lines = [f"`{res['scenario']}`: δ = {res['delta']:.3g}, v = {res['v']:.4g} rad/s, "
             f"θ4's limit {res['q4_max']:.3g} rad/s", "",
             "| ε3 | λ0 | loss (deg) | peak q̇4 (rad/s) | peak / limit | bound L*(peak) (deg) "
             "| loss / bound |", "|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        lines.append(f"| {r['eps3']:g} | {r['lam0']:g} | {r['loss_deg']:.4f} | "
                     f"{r['peak_qd4']:.3g} | {r['peak_over_limit']:.3f} | {r['bound_deg']:.4f} "
                     f"| {r['loss_over_bound']:.3f} |")
    return "\n".join(lines)
