"""Kernel against kernel: each solver's compiled step timed from compiled code, single and batch.

The Python-call timings (:func:`singav.bench.timing.bench_single`) include the cost of a call
from Python (dispatch, validation), the same for every compiled solver and all of a Python
baseline. Here each solver's compiled step (:func:`singav.solver.compiled_step_of`: the
separated inverse; the compiled DLS-SVD, selective damping, SDLS, J-PARSE, direct inverse,
each the arm's compiled Jacobian, a 6 x 6 one-sided Jacobi SVD and the formula) runs in a
compiled loop, so the figures are the kernels' own:

* single: the step called through its address, row after row, from a compiled loop
  (:func:`_time_steps`): ns per call;
* batch: the separation solver's batch kernel on (N, 6) arrays (its rows vectorised in blocks,
  :func:`singav.kernels_common.batch_rows`); the baselines have no batch form of their own, so
  their batch is their step in the same loop (the Jacobian, the SVD and the formula per row).

Each figure is the best of a few repeats (the least disturbed by the machine's other load).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numba import njit, types

from singav.jit import STEP, compiled_for
from singav.solver import compiled_step_of

#: The compiled solvers timed kernel against kernel (registry names; the separation solver is
#: each arm's EDR one).
KERNEL_BASELINES = ("dls", "selective", "sdls", "jparse", "direct")

_TIME_SIGNATURE = types.int64(STEP, types.float64[::1], types.float64[:, ::1],
                              types.float64[:, ::1], types.float64[:, ::1], types.int64)


@njit(cache=True)
def _time_steps(step, c, Q, TW, OUT, reps):  # pragma: no cover - compiled
    """``reps`` passes of ``step`` over the rows of Q, TW (the sum of the statuses)."""
    total = 0
    for _ in range(reps):
        for i in range(Q.shape[0]):
            total += step(Q[i], TW[i], c, OUT[i])
    return total


def _best(f: Any, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return float(best)


def kernel_times(solver: Any, Q: np.ndarray, TW: np.ndarray, repeats: int = 5,
                 batch_n: int = 10**4) -> dict[str, float] | None:
    """Ns per call of the solver's compiled step (single, batch; module docstring), or None
    if it has none.
    """
    step = compiled_step_of(solver)
    if step is None:
        return None
    loop = compiled_for(_time_steps, _TIME_SIGNATURE, frozen=True)
    Q, TW = np.ascontiguousarray(Q), np.ascontiguousarray(TW)
    out = np.empty_like(Q)
    c = step.constants
    loop(step.step, c, Q[:2], TW[:2], out[:2], 1)
    reps = max(1, 20000 // len(Q))
    single = _best(lambda: loop(step.step, c, Q, TW, out, reps), repeats) / (reps * len(Q))
    form = getattr(solver, "form", None)
    n = batch_n
    Qb, TWb = np.resize(Q, (n, Q.shape[1])), np.resize(TW, (n, 6))
    outb = np.empty((n, Q.shape[1]))
    if form is not None:  # the separation solver's own batch kernel
        diag = np.empty((1, 6))
        form.batch(Qb, TWb, form.constants.copy(), outb, diag)
        batch = _best(lambda: form.batch(Qb, TWb, form.constants.copy(), outb, diag),
                      repeats) / n
    else:
        batch = _best(lambda: loop(step.step, c, Qb, TWb, outb, 1), repeats) / n
    return {"single_ns": single * 1e9, "batch_ns": batch * 1e9}


def bench_kernels(arm: Any, Q: np.ndarray, TW: np.ndarray, quick: bool = False,
                  ) -> dict[str, Any]:
    """Kernel times (ns per call, single and batch) of the arm's EDR solver and of each
    compiled baseline of :data:`KERNEL_BASELINES`, with each baseline's ratio to the EDR
    kernel (how many times its kernel costs the separation kernel's).
    """
    from singav.baselines.registry import paper_trio, solvers

    edr = paper_trio(arm)[2]
    sv = solvers(arm, [edr, *KERNEL_BASELINES], params="paper")
    n = 10**3 if quick else 10**4
    out: dict[str, Any] = {"separation": edr, "batch_n": n}
    for name, s in sv.items():
        t = kernel_times(s, Q, TW, repeats=2 if quick else 5, batch_n=n)
        if t is not None:
            out[name] = t
    ref = out[edr]
    for name in KERNEL_BASELINES:
        if name in out:
            out[name]["ratio_single"] = out[name]["single_ns"] / ref["single_ns"]
            out[name]["ratio_batch"] = out[name]["batch_ns"] / ref["batch_ns"]
    return out
