"""The first call from a new process: cold (an empty numba cache) and warm (the cache it wrote).

For each arm, a fresh interpreter is started with ``NUMBA_CACHE_DIR`` set to an empty folder
and runs :data:`_SCRIPT`: ``import singav``, the arm (``singav.load`` or ``singav.from_urdf``),
``SeparationSolver(arm, "edr")`` and its first ``joint_velocity``; then a second interpreter
does the same with the cache the first one wrote. Reported per run: the wall time from the
start of the process to the result (what a user waits), the process's CPU time (user +
system; on a machine shared with other work the wall time grows, the CPU time much less), and
the in-process breakdown: the imports, the arm, the solver, the first call (compiling or
loading the kernels it runs, and numba's own first-use setup).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from typing import Any

#: The arms of the first-call measurement: the paper's DH arm, a URDF PUMA arm (the puma560
#: URDF read with ``singav.from_urdf``), a named URDF PUMA arm, a UR arm.
COLD_ARMS = ("paper6r", "puma560.urdf", "jaco2", "ur5")

_SCRIPT = r"""
import json, sys, time
t0 = time.perf_counter()
import numpy as np
t1 = time.perf_counter()
import singav
t2 = time.perf_counter()
which = sys.argv[1]
if which.endswith(".urdf"):
    from singav.arms.files import urdf_dir
    arm = singav.from_urdf(str(urdf_dir() / which), "tool")
else:
    arm = singav.load(which)
t3 = time.perf_counter()
s = singav.SeparationSolver(arm, "edr")
t4 = time.perf_counter()
s.joint_velocity(np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2]), np.array([0.1, 0, 0, 0, 0, 0.1]))
t5 = time.perf_counter()
print(json.dumps({"numpy_s": t1 - t0, "import_singav_s": t2 - t1, "arm_s": t3 - t2,
                  "solver_s": t4 - t3, "first_call_s": t5 - t4}))
"""


def _run(arm: str, cache: str) -> dict[str, Any]:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", _SCRIPT, arm], env=env, capture_output=True,
                       text=True, timeout=600, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        return {"error": (r.stderr.strip().splitlines() or ["failed"])[-1]}
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {**json.loads(r.stdout.strip().splitlines()[-1]), "wall_s": wall, "cpu_s": cpu}


def bench_cold(arms: tuple[str, ...] = COLD_ARMS) -> dict[str, Any]:
    """Cold and warm first calls per arm (module docstring)."""
    out: dict[str, Any] = {"method": "fresh interpreter per run, NUMBA_CACHE_DIR an empty "
                                     "folder (cold), then the cache it wrote (warm); wall = "
                                     "process start to the first joint_velocity's result",
                           "load_average": os.getloadavg()[0] if hasattr(os, "getloadavg")
                           else None}
    for arm in arms:
        with tempfile.TemporaryDirectory(prefix="singav-cold-") as cache:
            out[arm] = {"cold": _run(arm, cache), "warm": _run(arm, cache)}
    return out
