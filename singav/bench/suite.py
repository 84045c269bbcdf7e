"""``singav bench``: every solver side by side, from Python and kernel against kernel; the
separation batch; the closed loop; the first call; flop counts.

In one process, on paper6r, puma560, the Jaco2 and the UR5 (plus any arm named with
``--robot`` or read with ``--urdf PATH --tool FRAME``), over the same seeded configurations
and twists:

* Python call against Python call: median and p95 time per ``joint_velocity(q, twist)`` for
  every solver of :func:`singav.solvers`, the baselines with ``backend="reference"``
  (Pinocchio and numpy) and, beside, with their compiled step (warm-up excluded; the
  ``perf_counter_ns`` overhead of an empty timed pair is measured and subtracted), and each
  solver's ratio to DLS-SVD (``"dls"``) (:func:`singav.bench.timing.bench_single`);
* kernel against kernel: the separation kernel and the compiled DLS-SVD, selective damping,
  SDLS, J-PARSE and direct inverse steps timed from compiled code, single call and batch, and
  their ratios (:mod:`singav.bench.kernels`);
* batch throughput (configurations/s, one core) of the EDR separation solver for
  N = 10³ … 10⁶, with the memory it needs per configuration;
* the closed loop's steps per second, the compiled loop against the Python loop and the
  Python loop as it ran before the compiled steps (:mod:`singav.bench.loops`);
* with ``--cold``: the first call from a new process with an empty numba cache and with the
  cache it wrote, per arm (:mod:`singav.bench.cold`);
* the arithmetic of one closed-form step (DH arms), counted by running the pure-Python versions
  (``py_func``) of the compiled kernels with a counting float and a counting ``math``, beside a
  textbook count for the Jacobian + SVD + pseudo-inverse product of DLS-SVD;
* the targets with pass/miss and the margin (:mod:`singav.bench.report`).

``--json`` prints the same as one JSON object; ``--quick`` uses tiny repetition counts (for
tests: the numbers are then only indicative).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from singav.baselines.registry import paper_trio
from singav.bench.cold import bench_cold
from singav.bench.constants import ARMS, BATCH_N, QUICK_FRACTION, REFERENCE
from singav.bench.flops import bench_flops, countable
from singav.bench.kernels import bench_kernels
from singav.bench.loops import bench_loops
from singav.bench.report import NOTE, evaluate_targets
from singav.bench.timing import (
    bench_batch,
    bench_single,
    inputs,
    machine_info,
    timer_overhead_ns,
)


def bench_arms(robots: Sequence[str] = (), urdf: str | Path | None = None,
               tool: str | None = None) -> dict[str, Any]:
    """The arms timed: :data:`ARMS`, then ``robots`` (names of :func:`singav.robots`) and the
    arm of ``urdf`` with tool frame ``tool`` (keyed ``urdf:<file stem>``), each once.

    Raises:
        ValueError: an unknown robot name, ``urdf`` without ``tool`` or the reverse, a URDF
            that :func:`singav.from_urdf` refuses, or a baseline-only arm (no separation to time).
    """
    from singav.arms.catalogue import load
    from singav.arms.from_urdf import from_urdf

    if (urdf is None) != (tool is None):
        raise ValueError("--urdf PATH and --tool FRAME go together")
    if isinstance(robots, str):
        raise ValueError("robots must be a sequence of robot names, not a str")
    names = list(dict.fromkeys([REFERENCE, *ARMS, *robots]))
    arms = {name: load(name) for name in names}
    if urdf is not None:
        arms[f"urdf:{Path(urdf).stem}"] = from_urdf(urdf, tool)
    for name, arm in arms.items():
        if arm.family is None:
            raise ValueError(f"{name} is a baseline-only arm ({arm.no_family_reason}): the bench "
                             "times the separation beside the baselines; compare the baselines "
                             "on its scenarios with singav compare")
    return arms


def run_all(quick: bool = False, seed: int = 0, cold: bool = False,
            calls: int | None = None, robots: Sequence[str] = (),
            urdf: str | Path | None = None, tool: str | None = None,
            loops: bool = True) -> dict[str, Any]:
    """Everything ``singav bench`` reports, as one dict (arms: :func:`bench_arms`); ``cold``:
    the first-call measurement too (fresh processes, :func:`singav.bench.cold.bench_cold`);
    ``loops``: the closed-loop measurement.
    """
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
    arms = bench_arms(robots, urdf, tool)
    result["arms"] = {name: {"family": arm.family.name, "urdf": not arm.family.closed_form,
                             "kernel": _kernel_name(arm), "edr": paper_trio(arm)[2]}
                      for name, arm in arms.items()}
    single, batch, kernels = {}, {}, {}
    for name, arm in arms.items():
        Q, TW = inputs(arm, 1000, seed)
        single[name] = bench_single(arm, Q, TW, cfg, overhead)
        kernels[name] = bench_kernels(arm, Q, TW, quick)
    for name, arm in arms.items():
        batch[name] = bench_batch(arm, sizes, seed, 0.05 if quick else 0.3)
    result["single"] = single
    result["kernels"] = kernels
    result["batch"] = batch
    result["loops"] = bench_loops(quick) if loops else None
    result["flops"] = {name: bench_flops(arm) for name, arm in arms.items() if countable(arm)}
    result["cold"] = bench_cold() if cold else None
    result["targets"] = evaluate_targets(
        single, batch, [n for n, a in arms.items() if not a.family.closed_form],
        {n: x["edr"] for n, x in result["arms"].items()}, kernels, result["loops"],
        result["cold"])
    result["wall_s"] = time.perf_counter() - t_start
    return result


def _kernel_name(arm: Any) -> str:
    """The compiled kernel serving the arm's separated inverse."""
    from singav.separation import SeparationSolver

    return SeparationSolver(arm, "edr").form.single.py_func.__name__
