"""Quickstart: load an arm, solve one twist with diagnostics, then make your own arm from its DH
table, run a line near its wrist-singular pose and compare EDR with DLS in a closed loop:
position and orientation error, peak rate against the limit, and which solver wins which.

Run: python examples/quickstart.py [OUT_DIR]   (or set SINGAV_EXAMPLES_OUT; default out/examples)
"""

import os
import sys
from pathlib import Path

import numpy as np

import singav
from singav.experiments import closed_loop, line_through
from singav.experiments.loop_report import report

out = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SINGAV_EXAMPLES_OUT",
                                                                  "out/examples"))
out.mkdir(parents=True, exist_ok=True)

# 1. one call with diagnostics: factors k (m, m, 1), damping, active regions
arm = singav.load("puma560")
solver = singav.SeparationSolver(arm, "edr")
r = solver.solve([0.3, -0.5, 0.4, 1.3, 0.01, -0.2], [0.05, 0.0, 0.0, 0.0, 0.0, 0.1])
print("k =", r.factors, "active =", r.active, "qd =", np.round(r.qd, 3))

# 2. your own arm from its modified-DH table (m) and velocity limits (rad/s), a line near its
#    wrist singularity (th5 = 0), and EDR vs DLS along it in a closed loop
mine = singav.from_dh({"a1": 0.0, "a2": 0.4318, "a3": 0.0203, "d3": 0.15005, "d4": 0.4318,
                       "d6": 0.0}, qd_max=[2.6, 2.6, 2.6, 5.0, 5.0, 5.0], name="mine")
q_star = [0.3, -0.5, 0.4, 1.3, 0.0, -0.2]
sl = line_through(mine, q_star, miss=0.002, tf=4.0, ts=0.5)  # min |k3| = 0.002 at ~2 s
runs = {name: closed_loop(s, sl.line, sl.q0)
        for name, s in singav.solvers(mine, ["sep-exact", "sep-edr", "dls"]).items()}
print(report(runs, mine.qd_max))  # position and orientation error, peak rate vs limit, who wins

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(6, 3))
for name, run in runs.items():
    ax.plot(run.t, run.QD[:, 3], label=f"{name}: joint 4")
ax.set(xlabel="t (s)", ylabel="rad/s", title="your DH arm: line 0.002 off th5 = 0 (t ≈ 2 s)")
ax.legend()
fig.tight_layout()
fig.savefig(out / "quickstart.png", dpi=90)
print("wrote", out / "quickstart.png")
