"""Time and check every CasADi QP plugin on the baseline QP: ``singav qp-plugins``.

For each arm and plugin, over ``n`` random configurations (default λ = 1e-3, no ``dt``):

- ``call µs``: median time of one :meth:`CasadiQP.joint_velocity` (Pinocchio Jacobian, H and g,
  DM conversion, solve, status check);
- ``solve µs``: median time of the bare ``conic`` call with prebuilt DM arguments;
- ``err``: largest relative deviation from constant-λ DLS for twists at 5 % of the velocity
  limits (inactive limits, where the two must agree), over configurations with σ_6 ≥ 0.08 and
  (``err all``) over all of them;
- ``viol``: largest violation (rad/s) of |q̇_i| ≤ qd_max for twists 20x beyond the limits;
- ``fail``: calls that reported failure (raised :class:`singav.SolverFailure`).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

import singav
from singav.arms.puma.robots import DH_ROBOTS
from singav.baselines.casadi_qp import PLUGINS, CasadiQP
from singav.baselines.dls import dls_rates


def bench(arm: singav.Arm, plugin: str, n: int, seed: int = 0) -> dict[str, float]:
    """Timing (µs, medians) and accuracy of one plugin on ``n`` random problems."""
    rng = np.random.default_rng(seed)
    qp = CasadiQP(arm, plugin=plugin, fallback=False)  # the plugin alone
    err_good = err_all = viol = 0.0
    t_call: list[float] = []
    t_solve: list[float] = []
    fails = 0
    for q in arm.random_configurations(n, rng):
        J = arm.pin_jacobian(q)
        smin = np.linalg.svd(J, compute_uv=False)[-1]
        twist = rng.normal(size=6)
        twist *= 0.05 / np.max(np.abs(np.linalg.solve(J, twist)) / arm.qd_max)
        ref = dls_rates(J, twist, qp.lambda_, np.inf)
        try:
            t0 = time.perf_counter()
            qd = qp.joint_velocity(q, twist)
            t_call.append(time.perf_counter() - t0)
            e = float(np.max(np.abs(qd - ref)) / np.max(np.abs(ref)))
            err_all = max(err_all, e)
            if smin >= 0.08:
                err_good = max(err_good, e)
            big = qp.joint_velocity(q, 400 * twist)  # 20x the limits
            viol = max(viol, float(np.max(np.abs(big) - arm.qd_max)))
        except singav.SolverFailure:
            fails += 1
        H = ca.DM(2 * (J.T @ J + qp.lambda_**2 * np.eye(6)))
        g = ca.DM(-2 * J.T @ twist)
        t0 = time.perf_counter()
        qp.conic(H, g)
        t_solve.append(time.perf_counter() - t0)
    return {"call_us": 1e6 * float(np.median(t_call)) if t_call else np.nan,
            "solve_us": 1e6 * float(np.median(t_solve)),
            "err": err_good, "err_all": err_all, "viol": viol, "fail": fails}


def print_table(n: int = 1000, plugins: list[str] | None = None) -> None:
    """Print the table for both shipped DH arms (``singav qp-plugins``)."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    plugins = list(PLUGINS) if plugins is None else plugins
    unknown = [p for p in plugins if p not in PLUGINS]
    if unknown:
        raise ValueError(f"unknown QP plugin(s) {unknown}; known: {', '.join(PLUGINS)}")
    print(f"{'arm':8} {'plugin':8} {'call µs':>8} {'solve µs':>8} {'err':>8} {'err all':>8} "
          f"{'viol':>8} {'fail':>5}", flush=True)
    for name in DH_ROBOTS:
        arm = singav.load(name)
        for plugin in plugins:
            r = bench(arm, plugin, n)
            print(f"{name:8} {plugin:8} {r['call_us']:8.1f} {r['solve_us']:8.1f} "
                  f"{r['err']:8.1e} {r['err_all']:8.1e} {r['viol']:8.1e} {r['fail']:5d}",
                  flush=True)
