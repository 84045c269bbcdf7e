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

import argparse
import datetime as _dt
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from typing import Any

import numpy as np

ARMS = ("paper6r", "puma560")
SEP = "sep-edr"
BATCH_N = (10**3, 10**4, 10**5, 10**6)
#: bytes per configuration of ``joint_velocity`` on (N, 6): q and twist in (2 x 48), rates out
#: (48); the per-row diagnostics go to a 48-byte scratch, not an N-row array.
BYTES_JOINT_VELOCITY = 3 * 6 * 8
#: ... and with the diagnostics array [k1, k2, k3, λ1, λ2, λ3] per row (``solve``'s kernel).
BYTES_WITH_DIAGNOSTICS = 4 * 6 * 8

#: Golub & Van Loan, Matrix Computations (4th ed., Fig. 8.6.1; 3rd ed. Table 5.4.1): the
#: Golub-Kahan-Reinsch SVD of an m x n matrix costs ≈ 4m²n + 8mn² + 9n³ flops for U, Σ and V.
SVD_FORMULA = "4 m^2 n + 8 m n^2 + 9 n^3 (Golub & Van Loan, Golub-Kahan-Reinsch, U, S, V)"
#: geometric Jacobian of a 6R arm from chained transforms: per joint a 3x3 rotation product
#: (27 mul + 18 add) and a position update R p + t (9 mul + 9 add), 6 joints; plus 6 columns
#: z_i x (p_e - p_i) (3 sub + 6 mul + 3 sub); one sin/cos pair per joint.
JACOBIAN_FLOPS = 6 * (45 + 18) + 6 * 12
JACOBIAN_TRIG = 12
#: DLS product q̇ = V diag(σ/(σ² + λ²)) Uᵀ ẋ: Uᵀ ẋ (36 mul + 30 add), gains (6 x mul, add,
#: div), scaling (6 mul), V (...) (36 mul + 30 add), schedule (≈ 4).
PRODUCT_FLOPS = 66 + 18 + 6 + 66 + 4

TARGETS = {
    "single_us": 2.0,  # EDR separation median per call from Python (paper6r), at most
    "vs_dls": 8.0,  # at least this many times faster than DLS-SVD
    "vs_qp": 10.0,  # ... and than the CasADi QP
    "batch_mps": 5.0,  # batch throughput for N ≥ 1e5, M configurations/s on one core
}
NOTE = ("These are times from one run on a shared machine (other work competes for the cores "
        "and caches), so the absolute figures vary between runs; the ratios, measured side by "
        "side over the same inputs in the same run, are the comparison.")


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
def _timer_overhead_ns(n: int = 20000) -> float:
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


def time_calls(solver: Any, Q: np.ndarray, TW: np.ndarray, calls: int, warmup: int,
               overhead_ns: float) -> dict[str, Any]:
    """Median and p95 (µs) of ``solver.joint_velocity`` over ``calls`` calls cycling the rows."""
    from .exceptions import SingavError

    rows = [(Q[i], TW[i]) for i in range(len(Q))]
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
        q, tw = rows[i % m]
        t0 = pc()
        try:
            f(q, tw)
        except SingavError:  # singular (exact reciprocal) or a failed QP: not timed
            ok[i] = False
        ts[i] = pc() - t0
    t = (ts[ok] - overhead_ns) * 1e-3
    return {"median_us": float(np.median(t)) if t.size else math.nan,
            "p95_us": float(np.percentile(t, 95)) if t.size else math.nan,
            "calls": int(calls), "failures": int(calls - ok.sum())}


def bench_single(arm: Any, Q: np.ndarray, TW: np.ndarray, calls: dict[str, int],
                 overhead_ns: float) -> dict[str, dict[str, Any]]:
    """Every solver of :func:`singav.solvers` on the same rows; ratios to ``"dls"``."""
    from .solver import solvers

    out = {}
    for name, s in solvers(arm).items():
        n = calls["sep"] if name.startswith("sep-") else calls.get(name, calls["other"])
        out[name] = time_calls(s, Q, TW, n, max(50, n // 20), overhead_ns)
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
    from .separation import SeparationSolver

    s = SeparationSolver(arm, "edr")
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


# ----------------------------------------------------------------------------- JIT
_JIT_SCRIPT = r"""
import json, time
t0 = time.perf_counter()
import numpy as np
import singav
t1 = time.perf_counter()
arm = singav.load("paper6r")
s = singav.SeparationSolver(arm, "edr")
q = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2]); tw = np.array([0.1, 0, 0, 0, 0, 0.1])
t2 = time.perf_counter()
s.joint_velocity(q, tw)
t3 = time.perf_counter()
s.joint_velocity(q, tw)
t4 = time.perf_counter()
s.joint_velocity(np.tile(q, (4, 1)), np.tile(tw, (4, 1)))
t5 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_single_s": t3 - t2, "second_single_s": t4 - t3,
                  "first_batch_s": t5 - t4}))
"""


def bench_jit() -> dict[str, Any]:
    """Cold (compile) and cached (load) cost of the kernels, in fresh subprocesses."""
    with tempfile.TemporaryDirectory(prefix="singav-jit-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out: dict[str, Any] = {}
        for label in ("cold", "cached"):
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-c", _JIT_SCRIPT], env=env, capture_output=True,
                               text=True, timeout=300, check=False)
            wall = time.perf_counter() - t0
            if r.returncode != 0:
                out[label] = {"error": r.stderr.strip().splitlines()[-1:]}
                continue
            out[label] = {**json.loads(r.stdout.strip().splitlines()[-1]), "process_s": wall}
    out["method"] = ("fresh interpreter with an empty NUMBA_CACHE_DIR (cold: everything "
                     "compiled) and then with the cache it wrote (cached); import_s includes "
                     "the eagerly compiled ufuncs of singav.reciprocals")
    return out


# ----------------------------------------------------------------------------- flop counts
class _Count:
    """Tally of the operations of one run."""

    def __init__(self) -> None:
        self.ops: dict[str, int] = {}

    def add(self, op: str) -> None:
        self.ops[op] = self.ops.get(op, 0) + 1


_TALLY = _Count()


class CountingFloat(float):
    """A float that tallies + - * / (and neg, abs, comparisons separately) into ``_TALLY``."""

    def _op(self, name: str, value: float) -> CountingFloat:
        _TALLY.add(name)
        return CountingFloat(value)

    def __add__(self, o): return self._op("add", float(self) + float(o))  # noqa: E704
    def __radd__(self, o): return self._op("add", float(o) + float(self))  # noqa: E704
    def __sub__(self, o): return self._op("sub", float(self) - float(o))  # noqa: E704
    def __rsub__(self, o): return self._op("sub", float(o) - float(self))  # noqa: E704
    def __mul__(self, o): return self._op("mul", float(self) * float(o))  # noqa: E704
    def __rmul__(self, o): return self._op("mul", float(o) * float(self))  # noqa: E704
    def __truediv__(self, o): return self._op("div", float(self) / float(o))  # noqa: E704
    def __rtruediv__(self, o): return self._op("div", float(o) / float(self))  # noqa: E704
    def __neg__(self): return self._op("neg", -float(self))  # noqa: E704
    def __pos__(self): return self  # noqa: E704
    def __abs__(self): return self._op("abs", abs(float(self)))  # noqa: E704

    def _cmp(self, o, f):
        _TALLY.add("cmp")
        return f(float(self), float(o))

    def __lt__(self, o): return self._cmp(o, float.__lt__)  # noqa: E704
    def __le__(self, o): return self._cmp(o, float.__le__)  # noqa: E704
    def __gt__(self, o): return self._cmp(o, float.__gt__)  # noqa: E704
    def __ge__(self, o): return self._cmp(o, float.__ge__)  # noqa: E704
    def __eq__(self, o): return self._cmp(o, float.__eq__)  # noqa: E704
    def __ne__(self, o): return self._cmp(o, float.__ne__)  # noqa: E704
    __hash__ = float.__hash__


class _CountingMath:
    """Stand-in for ``math``: sqrt counts as a flop, sin/cos/exp/expm1 as function calls."""

    def __getattr__(self, name: str) -> Any:
        real = getattr(math, name)
        if not callable(real):
            return real

        def f(*args):
            _TALLY.add("isfinite" if name == "isfinite" else name)
            r = real(*(float(a) for a in args))
            return CountingFloat(r) if isinstance(r, float) else r
        return f


def count_step(arm: Any, q: np.ndarray, twist: np.ndarray, kind: str = "edr",
               variant: str = "paper") -> dict[str, Any]:
    """Operations of one closed-form step (``_dh_rates``) at ``q``, counted in pure Python.

    The module globals of :mod:`singav._kernels` and :mod:`singav._formulas` are patched for
    the duration of the count: ``math`` by a counting stand-in and every compiled function by
    its ``py_func``, so the inner calls run (and count) in Python too. The rates are checked to
    equal the compiled kernel's bit for bit.
    """
    from numba.core.registry import CPUDispatcher

    from . import _formulas, _kernels
    from .separation import SeparationSolver

    s = SeparationSolver(arm, kind, variant=variant)
    saved: list[tuple[Any, str, Any]] = []
    for mod in (_kernels, _formulas):
        for name, obj in list(vars(mod).items()):
            if isinstance(obj, CPUDispatcher):
                saved.append((mod, name, obj))
                setattr(mod, name, obj.py_func)
        saved.append((mod, "math", mod.math))
        mod.math = _CountingMath()
    _TALLY.ops = {}
    try:
        c = [CountingFloat(x) for x in s._c]
        out, diag = [0.0] * 6, [0.0] * 6
        status = _kernels._dh_rates([CountingFloat(x) for x in q],
                                    [CountingFloat(x) for x in twist], c, out, diag)
        ops = dict(_TALLY.ops)
    finally:
        for mod, name, obj in saved:
            setattr(mod, name, obj)
    ref = s.joint_velocity(np.asarray(q, float), np.asarray(twist, float))
    flops = sum(ops.get(k, 0) for k in ("add", "sub", "mul", "div", "sqrt"))
    calls = {k: v for k, v in ops.items() if k in ("sin", "cos", "exp", "expm1", "log")}
    return {"status": int(status), "flops": flops, "ops": ops, "function_calls": calls,
            "function_calls_total": sum(calls.values()), "factors": [float(x) for x in diag[:3]],
            "active": [bool(x > 0) for x in diag[3:]],
            "equals_compiled": bool(np.array_equal(np.array(out, float), ref))}


def inside_configuration(arm: Any, frac: float = 0.5) -> np.ndarray:
    """A configuration with k_i = frac·ε_i for all three factors (inside every region)."""
    from .params import resolve

    eps = resolve("paper", arm).eps
    d = arm.dh
    q = np.array([0.3, 0.0, 0.0, 0.4, 0.0, -0.2])
    q[4] = math.asin(frac * eps[2])
    L = math.hypot(d.a3, d.d4)
    q[2] = math.atan2(d.a3, d.d4) - math.acos(frac * eps[1] / L)
    P = d.a2 + d.a3 * math.cos(q[2]) - d.d4 * math.sin(q[2])
    Q = d.a3 * math.sin(q[2]) + d.d4 * math.cos(q[2])
    q[1] = math.acos((frac * eps[0] - d.a1) / math.hypot(P, Q)) - math.atan2(Q, P)
    return q


def bench_flops(arm: Any) -> dict[str, Any]:
    """Counted closed-form step inside/outside the regions vs the textbook DLS-SVD count."""
    tw = np.array([0.1, -0.05, 0.08, 0.2, -0.1, 0.3])
    q_in = inside_configuration(arm)
    q_out = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    inside, outside = count_step(arm, q_in, tw), count_step(arm, q_out, tw)
    m = n = 6
    svd = 4 * m * m * n + 8 * m * n * n + 9 * n**3
    dls = JACOBIAN_FLOPS + svd + PRODUCT_FLOPS
    return {"kernel": "_dh_rates, EDR, paper variant", "inside": inside, "outside": outside,
            "q_inside": q_in.tolist(), "q_outside": q_out.tolist(),
            "svd_formula": SVD_FORMULA, "svd_flops": svd, "jacobian_flops": JACOBIAN_FLOPS,
            "jacobian_trig": JACOBIAN_TRIG, "product_flops": PRODUCT_FLOPS,
            "dls_flops": dls,
            "ratio_inside": dls / inside["flops"], "ratio_outside": dls / outside["flops"]}


# ----------------------------------------------------------------------------- targets
def _target(name: str, value: float, target: float, higher_is_better: bool) -> dict[str, Any]:
    ok = value >= target if higher_is_better else value <= target
    margin = value / target if higher_is_better else target / value
    return {"name": name, "value": value, "target": target, "pass": bool(ok),
            "margin": margin, "direction": ">=" if higher_is_better else "<="}


def evaluate_targets(single: dict[str, Any], batch: dict[str, Any]) -> list[dict[str, Any]]:
    s = single["paper6r"]
    sep = s[SEP]["median_us"]
    big = [r["configs_per_s"] for rs in batch.values() for r in rs if r["n"] >= 10**5]
    out = [_target(f"{SEP} median per call, paper6r (µs)", sep, TARGETS["single_us"], False)]
    for arm, rs in single.items():
        out.append(_target(f"DLS-SVD / {SEP}, {arm}", rs["dls"]["median_us"]
                           / rs[SEP]["median_us"], TARGETS["vs_dls"], True))
        out.append(_target(f"CasADi QP / {SEP}, {arm}", rs["qp"]["median_us"]
                           / rs[SEP]["median_us"], TARGETS["vs_qp"], True))
    if big:
        out.append(_target("batch N >= 1e5, slowest (M configurations/s)", min(big) / 1e6,
                           TARGETS["batch_mps"], True))
    return out


# ----------------------------------------------------------------------------- run
def run_all(quick: bool = False, seed: int = 0, jit: bool = True,
            calls: int | None = None) -> dict[str, Any]:
    """Everything ``singav bench`` reports, as one dict."""
    from .loading import load

    t_start = time.perf_counter()
    if quick:
        cfg = {"sep": 300, "other": 60, "qp": 30}
        sizes: tuple[int, ...] = (10**3, 10**4, 10**5)
    else:
        cfg = {"sep": 20000, "other": 3000, "qp": 2000}
        sizes = BATCH_N
    if calls is not None:
        cfg = {k: calls for k in cfg}
    result: dict[str, Any] = {"machine": machine_info(), "note": NOTE, "seed": seed,
                              "quick": quick, "calls": cfg}
    overhead = _timer_overhead_ns()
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


def format_report(r: dict[str, Any]) -> str:
    """The human-readable report of :func:`run_all`'s result."""
    m = r["machine"]
    lines = [f"singav bench — {m['date']}",
             f"machine: {m['cpu']}, {m['cores']} cores ({m['cores_available']} available), "
             f"{m['platform']}",
             f"python {m['python']}, numpy {m['numpy']}, numba {m['numba']}, "
             f"pinocchio {m['pinocchio']}, casadi {m['casadi']}",
             r["note"], "",
             f"single call joint_velocity(q, twist), µs per call (timer overhead "
             f"{r['timer_overhead_ns']:.0f} ns subtracted; calls: {r['calls']})"]
    names = list(next(iter(r["single"].values())))
    head = f"{'solver':12}" + "".join(f" | {a + ' med':>12} {'p95':>8} {'t/tdls':>6}"
                                     for a in r["single"])
    lines += [head, "-" * len(head)]
    for n in names:
        row = f"{n:12}"
        for a in r["single"]:
            x = r["single"][a][n]
            fail = f" ({x['failures']} failed)" if x["failures"] else ""
            row += f" | {x['median_us']:12.2f} {x['p95_us']:8.2f} {x['ratio_to_dls']:6.3f}{fail}"
        lines.append(row)
    lines += ["", f"batch {SEP}.joint_velocity(Q, TW), one core "
              f"({BYTES_JOINT_VELOCITY} B/configuration: q, twist in, rates out; "
              f"{BYTES_WITH_DIAGNOSTICS} B with the diagnostics array of solve()); best of the "
              "repeats (median in parentheses), memory of inputs + outputs"]
    for a, rs in r["batch"].items():
        lines.append(f"  {a:8} " + "   ".join(
            f"N=1e{round(math.log10(x['n']))}: {x['configs_per_s'] / 1e6:5.2f} "
            f"({x['configs_per_s_median'] / 1e6:.2f}) M/s, {x['bytes_total'] / 2**20:.3g} MiB"
            for x in rs))
    j = r["jit"]
    if j is not None:
        lines += ["", "JIT (fresh process, paper6r, EDR): " + j["method"]]
        for label in ("cold", "cached"):
            x = j.get(label, {})
            if "error" in x:
                lines.append(f"  {label}: failed {x['error']}")
                continue
            lines.append(f"  {label:6}: import {x['import_s']:.2f} s, first single call "
                         f"{x['first_single_s']:.3f} s, second {1e6 * x['second_single_s']:.1f} "
                         f"µs, first batch {x['first_batch_s']:.3f} s, process "
                         f"{x['process_s']:.2f} s")
    lines += ["", "arithmetic per step (counted in pure Python, _dh_rates EDR paper variant;"
              " flops = + - * / sqrt):"]
    for a, f in r["flops"].items():
        for where in ("inside", "outside"):
            x = f[where]
            lines.append(
                f"  {a:8} {where:7}: {x['flops']:3d} flops "
                f"(add {x['ops'].get('add', 0)}, sub {x['ops'].get('sub', 0)}, mul "
                f"{x['ops'].get('mul', 0)}, div {x['ops'].get('div', 0)}), function calls "
                f"{x['function_calls']}, plus {x['ops'].get('neg', 0)} neg, "
                f"{x['ops'].get('abs', 0)} abs, {x['ops'].get('cmp', 0)} compares, "
                f"{x['ops'].get('isfinite', 0)} isfinite; regions active {x['active']}; "
                f"equals compiled: {x['equals_compiled']}")
    f = next(iter(r["flops"].values()))
    lines += [f"  DLS-SVD (textbook): Jacobian ≈ {f['jacobian_flops']} flops + "
              f"{f['jacobian_trig']} trig, 6x6 SVD {SVD_FORMULA} = {f['svd_flops']}, product "
              f"≈ {f['product_flops']}: ≈ {f['dls_flops']} flops",
              "  ratio DLS-SVD / separation: " + ", ".join(
                  f"{a} {x['ratio_inside']:.0f}x inside, {x['ratio_outside']:.0f}x outside"
                  for a, x in r["flops"].items()),
              "", "targets:"]
    for t in r["targets"]:
        verdict = "PASS" if t["pass"] else "MISS"
        lines.append(f"  {verdict}  {t['name']}: {t['value']:.3g} (target {t['direction']} "
                     f"{t['target']:g}; {'margin' if t['pass'] else 'short by'} "
                     f"{t['margin']:.2f}x)")
    lines.append(f"\nwall time {r['wall_s']:.1f} s")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--quick", action="store_true",
                        help="tiny repetition counts (smoke test; numbers only indicative)")
    parser.add_argument("--calls", type=int, default=None,
                        help="timed calls per solver (overrides the defaults)")
    parser.add_argument("--seed", type=int, default=0, help="seed of configurations and twists")
    parser.add_argument("--no-jit", action="store_true",
                        help="skip the JIT measurement (two fresh subprocesses)")


def _clean(x: Any) -> Any:
    """JSON-safe: NaN/inf as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    return x


def run(args: argparse.Namespace) -> int:
    r = run_all(quick=args.quick, seed=args.seed, jit=not args.no_jit, calls=args.calls)
    if args.json:
        print(json.dumps(_clean(r), indent=1, allow_nan=False))
    else:
        print(format_report(r))
    return 0
