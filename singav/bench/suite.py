"""``singav bench``: every solver side by side, the separation batch, JIT cost and flop counts.

In one process, on paper6r and puma560, over the same seeded configurations and twists:

* median and p95 time per ``joint_velocity(q, twist)`` call for every solver of
  :func:`singav.solvers` (warm-up excluded; the ``perf_counter_ns`` overhead of an empty timed
  pair is measured and subtracted), and each solver's ratio to DLS-SVD (``"dls"``);
* the JIT cost of the numba kernels, measured in fresh subprocesses with an empty
  ``NUMBA_CACHE_DIR`` (compile) and again with the cache they wrote (load);
* batch throughput (configurations/s, one core) of the EDR separation solver for
  N = 10³ … 10⁶, with the memory it needs per configuration;
* the arithmetic of one closed-form step, counted by running the pure-Python versions
  (``py_func``) of the compiled kernels with a counting float and a counting ``math``, beside a
  textbook count for the Jacobian + SVD + pseudo-inverse product of DLS-SVD;
* the targets of issue 7 with pass/miss and the margin.

``--json`` prints the same as one JSON object; ``--quick`` uses tiny repetition counts (for
tests: the numbers are then only indicative).
"""

from __future__ import annotations

import time
from typing import Any

from singav.bench.constants import ARMS, BATCH_N, QUICK_FRACTION
from singav.bench.flops import bench_flops
from singav.bench.report import NOTE, evaluate_targets
from singav.bench.timing import (
    bench_batch,
    bench_jit,
    bench_single,
    inputs,
    machine_info,
    timer_overhead_ns,
)


def run_all(quick: bool = False, seed: int = 0, jit: bool = True,
            calls: int | None = None) -> dict[str, Any]:
    """Everything ``singav bench`` reports, as one dict."""
    from singav.arms.catalogue import load

    t_start = time.perf_counter()
    # timed calls per solver: its own ``bench_calls`` (1/50 of it with ``quick``), or ``calls``
    if calls is not None and calls < 1:
        raise ValueError(f"calls must be >= 1, got {calls}")
    if quick:
        scale, sizes = QUICK_FRACTION, (10**3, 10**4, 10**5)
    else:
        scale, sizes = 1.0, BATCH_N
    cfg = {"calls": calls, "scale": scale}
    result: dict[str, Any] = {"machine": machine_info(), "note": NOTE, "seed": seed,
                              "quick": quick, "calls": cfg}
    overhead = timer_overhead_ns()
    result["timer_overhead_ns"] = overhead
    arms = {name: load(name) for name in ARMS}
    single, batch = {}, {}
    for name, arm in arms.items():
        Q, TW = inputs(arm, 1000, seed)
        single[name] = bench_single(arm, Q, TW, cfg, overhead)
    for name, arm in arms.items():
        batch[name] = bench_batch(arm, sizes, seed, 0.05 if quick else 0.3)
    result["single"] = single
    result["batch"] = batch
    result["flops"] = {name: bench_flops(arm) for name, arm in arms.items()}
    result["jit"] = bench_jit() if jit else None
    result["targets"] = evaluate_targets(single, batch)
    result["wall_s"] = time.perf_counter() - t_start
    return result
