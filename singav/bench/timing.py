"""Timing of the solvers: machine facts, single calls from Python, the separation batch."""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
import time
from typing import Any

import numpy as np

from singav.bench.constants import BYTES_JOINT_VELOCITY, BYTES_WITH_DIAGNOSTICS


# ----------------------------------------------------------------------------- machine
def machine_info() -> dict[str, Any]:
    """CPU model (/proc/cpuinfo), cores, Python and library versions, date."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    versions: dict[str, str | None] = {}
    for mod, attr in (("numpy", "__version__"), ("numba", "__version__"),
                      ("pinocchio", "__version__"), ("casadi", "__version__")):
        try:
            versions[mod] = str(getattr(__import__(mod), attr))
        except ImportError:  # pragma: no cover
            versions[mod] = None
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {"date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
            "cpu": cpu, "cores": os.cpu_count(), "cores_available": affinity,
            "platform": platform.platform(), "python": platform.python_version(), **versions}


# ----------------------------------------------------------------------------- single calls
def timer_overhead_ns(n: int = 20000) -> float:
    """The median cost (ns) of one ``time.perf_counter_ns`` pair, over ``n`` pairs."""
    pc = time.perf_counter_ns
    ts = np.empty(n)
    for i in range(n):
        t0 = pc()
        ts[i] = pc() - t0
    return float(np.median(ts))


def inputs(arm: Any, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` seeded configurations (uniform in the limits) and twists (0.1 N(0, 1) m/s, rad/s)."""
    rng = np.random.default_rng(seed)
    return arm.random_configurations(n, rng), 0.1 * rng.normal(size=(n, 6))


def time_calls(solver: Any, Q: np.ndarray, TWIST: np.ndarray, calls: int, warmup: int,
               overhead_ns: float) -> dict[str, Any]:
    """Median and p95 (µs) of ``solver.joint_velocity`` over ``calls`` calls cycling the rows."""
    from singav.exceptions import SingavError

    rows = [(Q[i], TWIST[i]) for i in range(len(Q))]
    m = len(rows)
    f = solver.joint_velocity
    for i in range(warmup):
        try:
            f(*rows[i % m])
        except SingavError:
            pass
    pc = time.perf_counter_ns
    ts = np.empty(calls)
    ok = np.ones(calls, dtype=bool)
    for i in range(calls):
        q, twist = rows[i % m]
        t0 = pc()
        try:
            f(q, twist)
        except SingavError:  # singular (exact reciprocal) or a failed QP: not timed
            ok[i] = False
        ts[i] = pc() - t0
    t = (ts[ok] - overhead_ns) * 1e-3
    return {"median_us": float(np.median(t)) if t.size else math.nan,
            "p95_us": float(np.percentile(t, 95)) if t.size else math.nan,
            "calls": int(calls), "failures": int(calls - ok.sum())}


def bench_single(arm: Any, Q: np.ndarray, TWIST: np.ndarray, calls: dict[str, Any],
                 overhead_ns: float) -> dict[str, dict[str, Any]]:
    """Every solver of :func:`singav.solvers` on the same rows, a Python call each; ratios to
    ``"dls"``.

    Python call against Python call: the separation solvers' ``joint_velocity`` (a compiled
    kernel behind one dispatch), the baselines' with ``backend="reference"`` (Pinocchio's
    Jacobian and numpy, the code a Python user of these methods runs; ``median_us``), and
    with their compiled step (``compiled_median_us``: the same dispatch cost as the
    separation's, so the kernels' own ratio is in :mod:`singav.bench.kernels`). Each solver is
    timed over ``calls["calls"]`` calls if given, else over its own ``bench_calls`` times
    ``calls["scale"]`` (at least 30).
    """
    from singav.baselines.registry import solvers

    out = {}
    for name, s in solvers(arm, params="paper").items():
        n = calls["calls"] or max(30, round(s.bench_calls * calls["scale"]))
        backend = getattr(s, "backend", None)
        if backend == "compiled":
            compiled = time_calls(s, Q, TWIST, max(30, round(n * 10)), max(50, n // 2),
                                  overhead_ns)
            s.backend = "reference"
        out[name] = time_calls(s, Q, TWIST, n, max(50, n // 20), overhead_ns)
        if backend == "compiled":
            s.backend = "compiled"
            out[name]["compiled_median_us"] = compiled["median_us"]
            out[name]["backend"] = "reference"
    ref = out["dls"]["median_us"]
    for r in out.values():
        r["ratio_to_dls"] = r["median_us"] / ref
    return out


# ----------------------------------------------------------------------------- batch
def bench_batch(arm: Any, sizes: tuple[int, ...], seed: int, min_time: float = 0.3,
                ) -> list[dict[str, Any]]:
    """Throughput of the EDR separation solver on (N, 6) batches, one core.

    ``configs_per_s`` from the fastest of the repeats (as ``timeit`` advises: the others
    measure the other load of the machine too), ``configs_per_s_median`` from their median.
    """
    from singav.separation import SeparationSolver

    s = SeparationSolver(arm, "edr", params="paper")  # the arm family's first variant
    Qa, TWa = inputs(arm, max(sizes), seed + 1)
    s.joint_velocity(Qa[:8], TWa[:8])  # compiled before timing
    res = []
    for n in sizes:
        Q, TW = Qa[:n], TWa[:n]
        t0 = time.perf_counter()
        s.joint_velocity(Q, TW)
        first = time.perf_counter() - t0
        reps = int(min(50, max(3, min_time / max(first, 1e-9))))
        ts = []
        for _ in range(reps):
            t0 = time.perf_counter()
            s.joint_velocity(Q, TW)
            ts.append(time.perf_counter() - t0)
        t, best = float(np.median(ts)), float(np.min(ts))
        res.append({"n": n, "seconds": t, "configs_per_s": n / best,
                    "configs_per_s_median": n / t, "repeats": reps,
                    "bytes_per_config": BYTES_JOINT_VELOCITY,
                    "bytes_per_config_with_diagnostics": BYTES_WITH_DIAGNOSTICS,
                    "bytes_total": n * BYTES_JOINT_VELOCITY})
    return res
