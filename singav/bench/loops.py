"""The closed loop's steps per second: the compiled loop against the Python loop, in one run.

Each solver runs the same closed loop (:func:`singav.experiments.simulate.closed_loop`, the
paper scenario's line and settings, 1 kHz) three ways:

* ``compiled``: the compiled loop (the solver's compiled step, the arm's compiled FK);
* ``python``: the Python loop with the same solver (its ``joint_velocity`` is the compiled
  step called from Python);
* ``before``: the Python loop as it ran before the compiled steps: the separation solvers as
  they are (their single call was already compiled), the baselines through Pinocchio's
  Jacobian and the compiled kernel on it (:class:`_PinocchioPath`, the previous
  ``joint_velocity``).

Steps per second are the run's samples over its wall time (the run's set-up included; the
compiled one the best of the repeats); the compiled and the Python runs are checked to give the
same loop bit for bit (the ``before`` path differs from them only by the Jacobian's
rounding). The cost per step is compared on the path and on its first tenth (the marginal
cost of the steps between is the whole path's: constant per step), and the memory is what
the run stores: the arrays of
:class:`~singav.experiments.simulate.LoopRun` (:data:`BYTES_PER_SAMPLE`).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

#: Solvers timed in closed loop: the paper's EDR and exact inverse, the compiled baselines.
LOOP_SOLVERS = ("sep-edr", "sep-exact", "dls", "selective", "sdls", "jparse", "direct")
#: Bytes a closed-loop run stores per sample: q, q̇ (6 float64 each), two errors, the step
#: time (float64), the limited flag (1 byte).
BYTES_PER_SAMPLE = (6 + 6 + 2 + 1) * 8 + 1


class _PinocchioPath:
    """A baseline as its ``joint_velocity`` ran before the compiled steps: validation,
    Pinocchio's Jacobian, the compiled kernel on it (the class's ``_solve``).
    """

    def __init__(self, solver: Any) -> None:
        self.solver, self.name, self.arm = solver, solver.name, solver.arm

    def joint_velocity(self, q: Any, twist: Any) -> np.ndarray:
        from singav import _validate
        from singav.baselines._base import check_rates, check_twist

        q, twist = _validate.angles(q, "q"), check_twist(twist)
        return check_rates(self.solver._solve(self.solver.jacobian(q), twist, q),
                           self.solver.name)


def _timed(f: Any, repeats: int) -> tuple[float, Any]:
    best, out = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return float(best), out


def bench_loops(quick: bool = False, names: tuple[str, ...] = LOOP_SOLVERS) -> dict[str, Any]:
    """Steps per second of each solver's closed loop: compiled, Python, before (module
    docstring), along the paper scenario's path (its first 2 s with ``quick``); the compiled
    loop's cost per step (µs) on the path, on its first tenth, and the marginal cost of the
    steps between (independent of the length: the same as on the whole path, up to the run's
    fixed set-up).
    """
    from singav.baselines.registry import solvers
    from singav.experiments import scenarios
    from singav.experiments.simulate import closed_loop
    from singav.experiments.trajectory import Trajectory

    sc = scenarios.get("paper")
    arm = sc.arm()
    full = sc.line().sample(sc.dt)
    n_long = 2001 if quick else len(full)
    path = Trajectory(*(np.asarray(x)[:n_long] for x in full))
    short = Trajectory(*(np.asarray(x)[:max(2, n_long // 10)] for x in full))
    sv = solvers(arm, list(names), params="paper", period=sc.dt)
    reps = 1 if quick else 3
    out: dict[str, Any] = {"scenario": sc.name, "tf_s": float(path.t[-1]), "dt_s": sc.dt,
                           "bytes_per_sample": BYTES_PER_SAMPLE}
    for name, s in sv.items():
        before_solver = s if name.startswith("sep-") else _PinocchioPath(s)
        closed_loop(s, short, sc.q0)  # compile or load the loop and the step
        before_solver.joint_velocity(sc.q0, np.zeros(6))  # and the kernel on Pinocchio's J
        tc, rc = _timed(lambda s=s: closed_loop(s, path, sc.q0), reps)
        tp, rp = _timed(lambda s=s: closed_loop(s, path, sc.q0, engine="python"), 1)
        tb, _ = _timed(lambda b=before_solver: closed_loop(b, path, sc.q0, engine="python"),
                       1)
        ts, rs = _timed(lambda s=s: closed_loop(s, short, sc.q0), reps)
        n = len(rc.t)
        same = all(np.array_equal(a, b, equal_nan=True) for a, b in
                   ((rc.Q, rp.Q), (rc.QD, rp.QD), (rc.pos_err, rp.pos_err)))
        out[name] = {"compiled_steps_per_s": n / tc, "python_steps_per_s": n / tp,
                     "before_steps_per_s": n / tb, "speedup_vs_python": tp / tc,
                     "speedup_vs_before": tb / tc, "compiled": bool(rc.compiled),
                     "same_as_python": bool(same), "outcome": rc.outcome,
                     "step_median_us": float(np.median(rc.step_ns)) / 1e3 if rc.step_ns.size
                     else None,
                     "us_per_step": tc / n * 1e6, "us_per_step_short": ts / len(rs.t) * 1e6,
                     "marginal_us_per_step": (tc - ts) / max(n - len(rs.t), 1) * 1e6}
    return out
