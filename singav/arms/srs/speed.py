"""Time the SRS separated inverse beside the paper's arm in the same run.

``python -m singav.arms.srs.speed`` prints, for the iiwa 14 (``urdf/iiwa14.urdf``, EDR) and for
paper6r (``singav.SeparationSolver(singav.load("paper6r"), "edr")``): the time of one call from
Python through the solver object (µs), of one direct call of the compiled kernel from Python
(µs), of one row inside the compiled batch loop (µs), and the batch throughput (million rows/s)
for N rows. Each figure is the best of ``repeat`` runs (the least disturbed by other load).
"""

from __future__ import annotations

import argparse
import sys
import timeit

import numpy as np


def measure(n_single: int = 20000, n_batch: int = 100_000, repeat: int = 7,
            seed: int = 0) -> dict[str, float]:
    """The timings of the module docstring, keys ``{srs,paper6r}_{call,kernel,row}_us``,
    ``{srs,paper6r}_batch_Mps`` and ``call_ratio`` (SRS over paper6r per solver call).
    """
    from singav.arms.catalogue import load
    from singav.arms.srs.iiwa_urdf import TOOL_FRAME, urdf_path
    from singav.arms.srs.pattern import srs_from_urdf
    from singav.arms.srs.separation import SRSSeparation
    from singav.separation import SeparationSolver

    _, geom = srs_from_urdf(urdf_path(), TOOL_FRAME)
    srs = SRSSeparation(geom, "edr")
    p6 = SeparationSolver(load("paper6r"), "edr")  # singav.SeparationSolver, singav.load
    rng = np.random.default_rng(seed)
    q7, q6 = rng.uniform(-1.0, 1.0, 7), rng.uniform(-1.0, 1.0, 6)
    tw = rng.normal(size=6)
    psi = 0.1
    out7, out6 = np.empty(7), np.empty(6)
    ns = {"srs": srs, "p6": p6, "q7": q7, "q6": q6, "tw": tw, "psi": psi, "out7": out7,
          "out6": out6, "k7": srs.single, "c7": srs.constants, "k6": p6._kernel, "c6": p6._c}
    calls = {
        "srs_call": "srs.joint_velocity(q7, tw, psi)",
        "paper6r_call": "p6.joint_velocity(q6, tw)",
        "srs_kernel": "k7(q7, tw, psi, c7, out7)",
        "paper6r_kernel": "k6(q6, tw, c6, out6)",
    }
    res: dict[str, float] = {}
    for name, stmt in calls.items():
        eval(stmt, ns)
        res[f"{name}_us"] = min(timeit.repeat(stmt, globals=ns, number=n_single,
                                              repeat=repeat)) / n_single * 1e6
    Q = rng.uniform(-np.pi, np.pi, (n_batch, 7))
    TW = rng.normal(size=(n_batch, 6))
    P = rng.normal(size=n_batch)
    OUT7, D7 = np.empty((n_batch, 7)), np.empty((1, 9))
    Q6, OUT6, D6 = np.ascontiguousarray(Q[:, :6]), np.empty((n_batch, 6)), np.empty((1, 6))
    batches = {
        "srs": lambda: srs.batch(Q, TW, P, srs.constants, OUT7, D7),
        "paper6r": lambda: p6._batch_kernel(Q6, TW, p6._c, OUT6, D6),
    }
    for name, f in batches.items():
        f()
        t = min(timeit.repeat(f, number=1, repeat=repeat))
        res[f"{name}_row_us"] = t / n_batch * 1e6
        res[f"{name}_batch_Mps"] = n_batch / t / 1e6
    res["call_ratio"] = res["srs_call_us"] / res["paper6r_call_us"]
    return res


def main(argv: list[str] | None = None) -> int:
    """Print :func:`measure`'s table."""
    ap = argparse.ArgumentParser(prog="python -m singav.arms.srs.speed",
                                 description="Time the SRS separated inverse beside paper6r.")
    ap.add_argument("--calls", type=int, default=20000, help="single calls per timing")
    ap.add_argument("--rows", type=int, default=100_000, help="rows of the batch")
    ap.add_argument("--repeat", type=int, default=7, help="timings, the best one reported")
    a = ap.parse_args(argv)
    r = measure(a.calls, a.rows, a.repeat)
    print(f"{'':10s} {'call (µs)':>10s} {'kernel (µs)':>12s} {'row (µs)':>10s} "
          f"{'batch (M/s)':>12s}")
    for name in ("srs", "paper6r"):
        label = "iiwa14 EDR" if name == "srs" else "paper6r EDR"
        print(f"{label:10s} {r[f'{name}_call_us']:10.3f} {r[f'{name}_kernel_us']:12.3f} "
              f"{r[f'{name}_row_us']:10.4f} {r[f'{name}_batch_Mps']:12.2f}")
    print(f"per call, SRS / paper6r: {r['call_ratio']:.2f} (N = {a.rows} rows per batch)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
