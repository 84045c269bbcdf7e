"""Timing of the compiled chain kernels: ``python -m singav.bench.chain_timing``.

In one process, single calls from Python (the cost a caller pays: dispatch + arithmetic) of

* :func:`singav.arms.puma.separated_chain_puma` on puma560 loaded from ``urdf/puma560.urdf``
  and on example-robot-data's Kinova Jaco2 (``j2s6s200_end_effector``),
* :func:`singav.arms.puma.separated_dh` on paper6r (the DH closed form, the reference),
* :func:`singav.arms.puma.separated_dh_mapped` on the Jaco2, the DH closed form of its
  identified table (:mod:`singav.arms.puma.dh_identify`; what ``singav.load("jaco2")`` runs),

all with the EDR reciprocal and the paper preset; and the batch throughput (configurations/s,
one core) of :func:`singav.arms.puma.separated_chain_puma_batch` and
:func:`singav.arms.puma.separated_dh_batch`. The kernels are timed in interleaved rounds, each
round a block of calls per kernel; the minimum over rounds is reported (the least disturbed
by other processes on the machine) beside the median. Targets: single call ≤ 1.5x paper6r
and ≤ 2 µs; batch ≥ 5e6 configurations/s.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import pinocchio as pin

from singav.arms.chain import chain_from_model, verify_chain
from singav.arms.files import urdf_dir
from singav.arms.puma import (
    PAPER,
    chain_constants,
    check_pattern,
    separated_chain_puma,
    separated_chain_puma_batch,
)
from singav.reciprocals import EDR


def _arms() -> dict[str, tuple]:
    """Name -> (kernel, batch kernel, constants) for the three arms timed."""
    import singav
    from singav.arms.catalogue import JACO2_TOOL, jaco2_urdf_path
    from singav.separation import SeparationSolver

    out = {}
    paper6r = SeparationSolver(singav.load("paper6r"), "edr", "paper")
    out["paper6r (DH)"] = paper6r.form[:3]
    for name, path, tool in (("puma560 (URDF chain)", urdf_dir() / "puma560.urdf", "tool"),
                             ("jaco2 (URDF chain)", jaco2_urdf_path(), JACO2_TOOL)):
        model = pin.buildModelFromUrdf(str(path))
        ids = tuple(j for j in range(1, model.njoints) if model.joints[j].nv == 1)
        chain = chain_from_model(model, ids, model.getFrameId(tool))
        verify_chain(chain, model)
        pattern = check_pattern(model, ids)
        solver = SeparationSolver(singav.load("puma560"), "edr", "paper")  # the preset's p
        c = chain_constants(chain, pattern.a2, solver.params.as_array(), EDR, PAPER)
        out[name] = (separated_chain_puma, separated_chain_puma_batch, c)
    jaco2 = SeparationSolver(singav.load("jaco2"), "edr", "paper")
    out["jaco2 (identified DH)"] = jaco2.form[:3]
    return out


def measure(rounds: int = 40, block: int = 20000, batch_n: int = 100000,
            seed: int = 0) -> dict[str, dict[str, float]]:
    """Single-call time (µs, min and median over rounds) and batch rate (configurations/s)."""
    arms = _arms()
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, 6)
    tw = rng.normal(size=6)
    out = np.empty(6)
    Q = rng.uniform(-np.pi, np.pi, (batch_n, 6))
    TW = rng.normal(size=(batch_n, 6))
    OUT = np.empty((batch_n, 6))
    D = np.empty((1, 6))
    single: dict[str, list[float]] = {n: [] for n in arms}
    batch: dict[str, list[float]] = {n: [] for n in arms}
    for kernel, kb, c in arms.values():  # compile / load from the cache
        kernel(q, tw, c, out)
        kb(Q[:10], TW[:10], c, OUT[:10], D)
    for _ in range(rounds):
        for name, (kernel, kb, c) in arms.items():
            t0 = time.perf_counter()
            for _ in range(block):
                kernel(q, tw, c, out)
            single[name].append((time.perf_counter() - t0) / block * 1e6)
            t0 = time.perf_counter()
            kb(Q, TW, c, OUT, D)
            batch[name].append(batch_n / (time.perf_counter() - t0))
    res = {}
    for name in arms:
        res[name] = {"single_us_min": min(single[name]),
                     "single_us_median": float(np.median(single[name])),
                     "batch_per_s_max": max(batch[name]),
                     "batch_per_s_median": float(np.median(batch[name]))}
    return res


def main(argv: list[str] | None = None) -> int:
    """``python -m singav.bench.chain_timing [--rounds N] [--json]``: print the timings."""
    p = argparse.ArgumentParser(prog="python -m singav.bench.chain_timing",
                                description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=40)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    res = measure(rounds=args.rounds)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    ref = res["paper6r (DH)"]["single_us_min"]
    print(f"{'arm':24s} {'single µs (min/median)':>24s} {'x paper6r':>10s} "
          f"{'batch M/s (max/median)':>24s}")
    for name, r in res.items():
        print(f"{name:24s} {r['single_us_min']:11.3f} /{r['single_us_median']:7.3f}     "
              f"{r['single_us_min'] / ref:8.2f}   {r['batch_per_s_max'] / 1e6:10.2f} /"
              f"{r['batch_per_s_median'] / 1e6:6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
