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

Steps per second are the run's samples over its wall time (reference sampling included, best
of the repeats); the three runs are checked to give the same loop bit for bit (the ``before``
path differs from the others only by the Jacobian's rounding). The cost per step is checked
to be independent of the path's length (a line 5x as long costs 5x as much), and the memory
is what the run stores: the arrays of :class:`~singav.experiments.simulate.LoopRun`
(:data:`BYTES_PER_SAMPLE`).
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
    docstring), on the first ``tf`` seconds of the paper scenario's line (2 s quick, 4 s).
    """
    from singav.baselines.registry import solvers
    from singav.experiments import scenarios
    from singav.experiments.simulate import closed_loop
    from singav.experiments.trajectory import StraightLine

    sc = scenarios.get("paper")
    arm = sc.arm()
    tf = 2.0 if quick else 4.0
    line = StraightLine(sc.x0, sc.xe, tf, min(sc.ts, tf / 2))
    long = StraightLine(sc.x0, sc.xe, 5 * tf, min(sc.ts, 5 * tf / 2))
    sv = solvers(arm, list(names), params="paper", period=sc.dt)
    reps = 1 if quick else 3
    out: dict[str, Any] = {"scenario": sc.name, "tf_s": tf, "dt_s": sc.dt,
                           "bytes_per_sample": BYTES_PER_SAMPLE}
    for name, s in sv.items():
        before_solver = s if name.startswith("sep-") else _PinocchioPath(s)
        closed_loop(s, line, sc.q0, dt=sc.dt)  # compile or load the loop and the step
        before_solver.joint_velocity(sc.q0, np.zeros(6))  # and the kernel on Pinocchio's J
        tc, rc = _timed(lambda s=s: closed_loop(s, line, sc.q0, dt=sc.dt), reps)
        tp, rp = _timed(lambda s=s: closed_loop(s, line, sc.q0, dt=sc.dt, engine="python"),
                        1)
        tb, _ = _timed(lambda b=before_solver: closed_loop(b, line, sc.q0, dt=sc.dt,
                                                           engine="python"), 1)
        tl, _ = _timed(lambda s=s: closed_loop(s, long, sc.q0, dt=sc.dt), reps)
        n = len(rc.t)
        same = all(np.array_equal(a, b, equal_nan=True) for a, b in
                   ((rc.Q, rp.Q), (rc.QD, rp.QD), (rc.pos_err, rp.pos_err)))
        out[name] = {"compiled_steps_per_s": n / tc, "python_steps_per_s": n / tp,
                     "before_steps_per_s": n / tb, "speedup_vs_python": tp / tc,
                     "speedup_vs_before": tb / tc, "compiled": bool(rc.compiled),
                     "same_as_python": bool(same), "outcome": rc.outcome,
                     "step_median_us": float(np.median(rc.step_ns)) / 1e3 if rc.step_ns.size
                     else None,
                     "cost_ratio_5x_path": (tl / (5 * tf / sc.dt + 1)) / (tc / n)}
    return out
