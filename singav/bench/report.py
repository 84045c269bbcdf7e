"""The report of ``singav bench``: targets with pass/miss and margin, the text table, JSON."""

from __future__ import annotations

import math
from typing import Any

from singav.bench.constants import BYTES_JOINT_VELOCITY, BYTES_WITH_DIAGNOSTICS, REFERENCE, SEP
from singav.bench.flops import SVD_FORMULA

TARGETS = {
    "single_us": 2.0,  # EDR separation median per call from Python (paper6r), at most
    "vs_dls": 8.0,  # at least this many times faster than DLS-SVD
    "vs_qp": 10.0,  # ... and than the CasADi QP
    "batch_mps": 5.0,  # batch throughput for N ≥ 1e5, M configurations/s on one core
    "urdf_vs_paper6r": 1.5,  # a URDF arm's EDR separation call, at most this x paper6r's
}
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
                     edr: dict[str, str] | None = None) -> list[dict[str, Any]]:
    """The targets with pass/miss and margin; ``urdf_arms`` (arms read from a URDF) get their
    own: single call ≤ 2 µs and ≤ 1.5x paper6r's, batch (N ≥ 1e5) ≥ 5 M/s. ``edr``: the
    registry name of each arm's EDR solver (default ``sep-edr``; UR arms: ``sep-edr-dir``).
    """
    edr = edr or {}
    ref = single[REFERENCE][SEP]["median_us"]
    big = [r["configs_per_s"] for arm, rs in batch.items() if arm not in urdf_arms
           for r in rs if r["n"] >= 10**5]
    out = [_target(f"{SEP} median per call, {REFERENCE} (µs)", ref, TARGETS["single_us"],
                   False)]
    for arm, rs in single.items():
        e = edr.get(arm, SEP)
        out.append(_target(f"DLS-SVD / {e}, {arm}", rs["dls"]["median_us"]
                           / rs[e]["median_us"], TARGETS["vs_dls"], True))
        out.append(_target(f"CasADi QP / {e}, {arm}", rs["qp"]["median_us"]
                           / rs[e]["median_us"], TARGETS["vs_qp"], True))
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
                                  for a, x in r.get("arms", {}).items()), "",
             f"single call joint_velocity(q, twist), µs per call (timer overhead "
             f"{r['timer_overhead_ns']:.0f} ns subtracted; calls: {r['calls']})"]
    names = list(dict.fromkeys(n for rs in r["single"].values() for n in rs))
    head = f"{'solver':12}" + "".join(f" | {a + ' med':>12} {'p95':>8} {'t/tdls':>6}"
                                     for a in r["single"])
    lines += [head, "-" * len(head)]
    for n in names:
        row = f"{n:12}"
        for a in r["single"]:
            x = r["single"][a].get(n)
            if x is None:  # not offered by this arm's family
                row += f" | {'—':>12} {'':8} {'':6}"
                continue
            fail = f" ({x['failures']} failed)" if x["failures"] else ""
            row += f" | {x['median_us']:12.2f} {x['p95_us']:8.2f} {x['ratio_to_dls']:6.3f}{fail}"
        lines.append(row)
    lines += ["", "batch of each arm's EDR solver (sep-edr; UR: sep-edr-dir), "
              "joint_velocity(Q, TW), one core "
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
    lines += ["", "arithmetic per step (counted in pure Python, EDR; DH arms: _dh_rates, paper "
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


def json_safe(x: Any) -> Any:
    """JSON-safe: NaN/inf as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    return x

