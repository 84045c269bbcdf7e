"""The report of ``singav bench``: targets with pass/miss and margin, the text table, JSON."""

from __future__ import annotations

import math
from typing import Any

from singav.bench.constants import BYTES_JOINT_VELOCITY, BYTES_WITH_DIAGNOSTICS, REFERENCE, SEP
from singav.bench.flops import SVD_FORMULA

TARGETS = {
    "single_us": 2.0,  # EDR separation median per call from Python (paper6r), at most
    "py_vs_dls": 8.0,  # Python call vs Python call: DLS-SVD (reference backend) / sep-edr, at least
    "py_vs_qp": 10.0,  # ... and the CasADi QP
    "kernel_vs_dls": 5.0,  # kernel vs kernel: compiled DLS-SVD step / separation kernel, at least
    "batch_mps": 5.0,  # batch throughput for N ≥ 1e5, M configurations/s on one core
    "urdf_vs_paper6r": 1.5,  # a URDF arm's EDR separation call, at most this x paper6r's
    "loop_svd": 20.0,  # closed loop: compiled / Python loop before, SVD-based baselines, at least
    "loop_sep": 5.0,  # ... the separation solvers
    "cold_s": 2.0,  # first joint_velocity from a new process, empty numba cache (wall s), at most
    "warm_s": 0.6,  # ... with the cache it wrote
}
#: The SVD-based baselines of the closed-loop target.
LOOP_SVD = ("dls", "selective", "sdls", "jparse", "direct")
NOTE = ("These are times from one run on a shared machine (other work competes for the cores "
        "and caches), so the absolute figures vary between runs; the ratios, measured side by "
        "side over the same inputs in the same run, are the comparison.")



# ----------------------------------------------------------------------------- targets
def _target(name: str, value: float, target: float, higher_is_better: bool) -> dict[str, Any]:
    ok = value >= target if higher_is_better else value <= target
    margin = value / target if higher_is_better else target / value
    return {"name": name, "value": value, "target": target, "pass": bool(ok),
            "margin": margin, "direction": ">=" if higher_is_better else "<="}


def evaluate_targets(single: dict[str, Any], batch: dict[str, Any],
                     urdf_arms: list[str] | tuple[str, ...] = (),
                     edr: dict[str, str] | None = None, kernels: dict[str, Any] | None = None,
                     loops: dict[str, Any] | None = None,
                     cold: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """The targets with pass/miss and margin (:data:`TARGETS`).

    Python call against Python call per arm (DLS-SVD and the QP with their reference
    backends against ``sep-edr``); kernel against kernel per arm (the compiled DLS-SVD step
    against the separation kernel, single and batch; ``kernels``); the DH arms' batch; for
    ``urdf_arms`` (arms read from a URDF) their own: single call ≤ 2 µs and ≤ 1.5x paper6r's,
    batch (N ≥ 1e5) ≥ 5 M/s; the closed loop's speed-up against the Python loop before
    (``loops``); the first call cold and warm (``cold``). ``edr``: the registry name of each
    arm's EDR solver (default ``sep-edr``; UR arms: ``sep-edr-dir``).
    """
    edr = edr or {}
    ref = single[REFERENCE][SEP]["median_us"]
    big = [r["configs_per_s"] for arm, rs in batch.items() if arm not in urdf_arms
           for r in rs if r["n"] >= 10**5]
    out = [_target(f"{SEP} median per call, {REFERENCE} (µs)", ref, TARGETS["single_us"],
                   False)]
    for arm, rs in single.items():
        e = edr.get(arm, SEP)
        out.append(_target(f"Python call: DLS-SVD (reference) / {e}, {arm}",
                           rs["dls"]["median_us"] / rs[e]["median_us"], TARGETS["py_vs_dls"],
                           True))
        out.append(_target(f"Python call: CasADi QP / {e}, {arm}", rs["qp"]["median_us"]
                           / rs[e]["median_us"], TARGETS["py_vs_qp"], True))
        k = (kernels or {}).get(arm, {}).get("dls")
        if k is not None:
            out.append(_target(f"kernel: compiled DLS-SVD / {e}, single call, {arm}",
                               k["ratio_single"], TARGETS["kernel_vs_dls"], True))
            out.append(_target(f"kernel: compiled DLS-SVD / {e}, batch, {arm}",
                               k["ratio_batch"], TARGETS["kernel_vs_dls"], True))
    if big:
        out.append(_target("batch N >= 1e5, slowest DH arm (M configurations/s)",
                           min(big) / 1e6, TARGETS["batch_mps"], True))
    for arm in urdf_arms:
        e = edr.get(arm, SEP)
        sep = single[arm][e]["median_us"]
        out.append(_target(f"{e} median per call, {arm} (URDF; µs)", sep,
                           TARGETS["single_us"], False))
        out.append(_target(f"{e} {arm} / {REFERENCE}, same run", sep / ref,
                           TARGETS["urdf_vs_paper6r"], False))
        rates = [r["configs_per_s"] for r in batch[arm] if r["n"] >= 10**5]
        if rates:
            out.append(_target(f"batch N >= 1e5, {arm} (URDF; M configurations/s)",
                               min(rates) / 1e6, TARGETS["batch_mps"], True))
    out += _loop_targets(loops) + _cold_targets(cold)
    return out


def _loop_targets(loops: dict[str, Any] | None) -> list[dict[str, Any]]:
    """Closed loop: compiled steps per second over the Python loop's before the compiled
    steps, per solver (the SVD-based baselines ≥ 20x, the separation solvers ≥ 5x).
    """
    out: list[dict[str, Any]] = []
    for name, x in (loops or {}).items():
        if not isinstance(x, dict) or "speedup_vs_before" not in x:
            continue
        key = "loop_sep" if name.startswith("sep-") else "loop_svd"
        out.append(_target(f"closed loop {name}: compiled / Python loop before (steps/s)",
                           x["speedup_vs_before"], TARGETS[key], True))
    return out


def _cold_targets(cold: dict[str, Any] | None) -> list[dict[str, Any]]:
    """First call per arm: cold ≤ 2 s, warm ≤ 0.6 s (wall, process start to result)."""
    out: list[dict[str, Any]] = []
    for arm, x in (cold or {}).items():
        if not isinstance(x, dict) or "cold" not in x:
            continue
        for label in ("cold", "warm"):
            if "wall_s" in x[label]:
                out.append(_target(f"first call {label}, {arm} (wall s)", x[label]["wall_s"],
                                   TARGETS[f"{label}_s"], False))
    return out


def format_report(r: dict[str, Any]) -> str:
    """The human-readable report of :func:`run_all`'s result."""
    m = r["machine"]
    lines = [f"singav bench — {m['date']}",
             f"machine: {m['cpu']}, {m['cores']} cores ({m['cores_available']} available), "
             f"{m['platform']}",
             f"python {m['python']}, numpy {m['numpy']}, numba {m['numba']}, "
             f"pinocchio {m['pinocchio']}, casadi {m['casadi']}",
             r["note"], "",
             "arms: " + ", ".join(f"{a} ({x['family']}, kernel {x['kernel']})"
                                  for a, x in r.get("arms", {}).items()), ""]
    lines += _single_lines(r) + [""] + _kernel_lines(r) + [""] + _batch_lines(r)
    if r.get("loops"):
        lines += [""] + _loop_lines(r["loops"])
    if r.get("cold"):
        lines += [""] + _cold_lines(r["cold"])
    lines += [""] + _flop_lines(r) + ["", "targets:"]
    for t in r["targets"]:
        verdict = "PASS" if t["pass"] else "MISS"
        lines.append(f"  {verdict}  {t['name']}: {t['value']:.3g} (target {t['direction']} "
                     f"{t['target']:g}; {'margin' if t['pass'] else 'short by'} "
                     f"{t['margin']:.2f}x)")
    lines.append(f"\nwall time {r['wall_s']:.1f} s")
    return "\n".join(lines)


def _single_lines(r: dict[str, Any]) -> list[str]:
    """Python call against Python call, µs per call (baselines: reference backend; the
    compiled step's Python call in parentheses).
    """
    lines = [f"Python call against Python call: joint_velocity(q, twist), µs per call (timer "
             f"overhead {r['timer_overhead_ns']:.0f} ns subtracted; calls: {r['calls']}); the "
             "baselines with backend='reference' (Pinocchio + numpy), their compiled step's "
             "Python call in parentheses; t/tdls: ratio to DLS-SVD (reference)"]
    names = list(dict.fromkeys(n for rs in r["single"].values() for n in rs))
    head = f"{'solver':12}" + "".join(f" | {a + ' med':>12} {'(comp.)':>8} {'t/tdls':>6}"
                                     for a in r["single"])
    lines += [head, "-" * len(head)]
    for n in names:
        row = f"{n:12}"
        for a in r["single"]:
            x = r["single"][a].get(n)
            if x is None:  # not offered by this arm's family
                row += f" | {'—':>12} {'':8} {'':6}"
                continue
            comp = f"({x['compiled_median_us']:.2f})" if "compiled_median_us" in x else ""
            fail = f" ({x['failures']} failed)" if x["failures"] else ""
            row += f" | {x['median_us']:12.2f} {comp:>8} {x['ratio_to_dls']:6.3f}{fail}"
        lines.append(row)
    return lines


def _kernel_lines(r: dict[str, Any]) -> list[str]:
    """Kernel against kernel: ns per call, single and batch, and the ratios."""
    lines = ["kernel against kernel: each solver's compiled step from compiled code, ns per "
             "call (single: row after row through its address; batch: the separation's batch "
             "kernel, the baselines' step in the same loop); x sep: the baseline's time over "
             "the separation kernel's"]
    for arm, k in r.get("kernels", {}).items():
        sep = k["separation"]
        parts = [f"{sep} {k[sep]['single_ns']:.0f} / {k[sep]['batch_ns']:.0f}"]
        for name, x in k.items():
            if isinstance(x, dict) and "ratio_single" in x:
                parts.append(f"{name} {x['single_ns']:.0f} / {x['batch_ns']:.0f} "
                             f"({x['ratio_single']:.1f}x / {x['ratio_batch']:.1f}x sep)")
        lines.append(f"  {arm:10} single / batch ns: " + ", ".join(parts))
    return lines


def _batch_lines(r: dict[str, Any]) -> list[str]:
    lines = ["batch of each arm's EDR solver (sep-edr; UR: sep-edr-dir), "
             "joint_velocity(Q, TW), one core "
             f"({BYTES_JOINT_VELOCITY} B/configuration: q, twist in, rates out; "
             f"{BYTES_WITH_DIAGNOSTICS} B with the diagnostics array of solve()); best of the "
             "repeats (median in parentheses), memory of inputs + outputs"]
    for a, rs in r["batch"].items():
        lines.append(f"  {a:8} " + "   ".join(
            f"N=1e{round(math.log10(x['n']))}: {x['configs_per_s'] / 1e6:5.2f} "
            f"({x['configs_per_s_median'] / 1e6:.2f}) M/s, {x['bytes_total'] / 2**20:.3g} MiB"
            for x in rs))
    return lines


def _loop_lines(loops: dict[str, Any]) -> list[str]:
    lines = [f"closed loop, scenario {loops['scenario']!r} ({loops['tf_s']:g} s of its path, "
             f"dt {loops['dt_s']:g} s; {loops['bytes_per_sample']} B stored per sample): "
             "steps per second of the compiled loop, the Python loop, and the Python loop "
             "before the compiled steps (baselines through Pinocchio's Jacobian)"]
    lines.append(f"  {'solver':12} {'compiled':>10} {'python':>9} {'before':>9} "
                 f"{'x before':>9} {'x python':>9} {'step µs':>8} {'same':>5} "
                 f"{'µs/step':>8} {'tenth':>7} {'marginal':>8}")
    for name, x in loops.items():
        if not isinstance(x, dict) or "compiled_steps_per_s" not in x:
            continue
        step = f"{x['step_median_us']:.2f}" if x["step_median_us"] is not None else "—"
        lines.append(f"  {name:12} {x['compiled_steps_per_s']:10.0f} "
                     f"{x['python_steps_per_s']:9.0f} {x['before_steps_per_s']:9.0f} "
                     f"{x['speedup_vs_before']:9.1f} {x['speedup_vs_python']:9.1f} "
                     f"{step:>8} {'yes' if x['same_as_python'] else 'NO':>5} "
                     f"{x['us_per_step']:8.2f} {x['us_per_step_short']:7.2f} "
                     f"{x['marginal_us_per_step']:8.2f}")
    lines.append("  (same: the compiled loop equals the Python loop bit for bit; µs/step: the "
                 "compiled run's cost per step on the path, on its first tenth, and of the "
                 "steps between)")
    return lines


def _cold_lines(cold: dict[str, Any]) -> list[str]:
    lines = [f"first call from a new process ({cold['method']}; load average "
             f"{cold['load_average']:.1f}): wall s (CPU s) and the in-process breakdown"]
    for arm, x in cold.items():
        if not isinstance(x, dict) or "cold" not in x:
            continue
        for label in ("cold", "warm"):
            y = x[label]
            if "error" in y:
                lines.append(f"  {arm:13} {label}: failed {y['error']}")
                continue
            lines.append(f"  {arm:13} {label}: {y['wall_s']:.2f} s ({y['cpu_s']:.2f} s CPU): "
                         f"numpy {y['numpy_s']:.2f}, import singav {y['import_singav_s']:.2f}, "
                         f"arm {y['arm_s']:.2f}, solver {y['solver_s']:.2f}, first call "
                         f"{y['first_call_s']:.2f}")
    return lines


def _flop_lines(r: dict[str, Any]) -> list[str]:
    lines = ["arithmetic per step (counted in pure Python, EDR; DH arms: _dh_rates, paper "
             "variant, inside at k_i = ε_i/2; URDF arms: their kernel's row function, inside "
             "with regions 1e3 wide; flops = + - * / sqrt; a sincos is one call):"]
    for a, f in r["flops"].items():
        for where in ("inside", "outside"):
            x = f[where]
            lines.append(
                f"  {a:8} {where:7}: {x['flops']:3d} flops ({x['kernel']}; "
                f"add {x['ops'].get('add', 0)}, sub {x['ops'].get('sub', 0)}, mul "
                f"{x['ops'].get('mul', 0)}, div {x['ops'].get('div', 0)}), function calls "
                f"{x['function_calls']}, plus {x['ops'].get('neg', 0)} neg, "
                f"{x['ops'].get('abs', 0)} abs, {x['ops'].get('cmp', 0)} compares, "
                f"{x['ops'].get('isfinite', 0)} isfinite; regions active {x['active']}; "
                f"equals compiled: {x['equals_compiled']}")
    if r["flops"]:
        f = next(iter(r["flops"].values()))
        lines += [f"  DLS-SVD (textbook): Jacobian ≈ {f['jacobian_flops']} flops + "
                  f"{f['jacobian_trig']} trig, 6x6 SVD {SVD_FORMULA} = {f['svd_flops']}, "
                  f"product ≈ {f['product_flops']}: ≈ {f['dls_flops']} flops",
                  "  ratio DLS-SVD / separation: " + ", ".join(
                      f"{a} {x['ratio_inside']:.0f}x inside, {x['ratio_outside']:.0f}x outside"
                      for a, x in r["flops"].items())]
    return lines


def json_safe(x: Any) -> Any:
    """JSON-safe: NaN/inf as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    return x

