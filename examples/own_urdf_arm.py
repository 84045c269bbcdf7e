"""Your own URDF arm: example-robot-data's Kinova Jaco2, a line near its wrist singularity
(q5 = π: axes 4 and 6 aligned), EDR vs DLS in a closed loop (position and orientation error,
peak rate against the limit, which solver wins which), a plot of rates and errors.

Run: python examples/own_urdf_arm.py [OUT_DIR]   (or SINGAV_EXAMPLES_OUT; default out/examples)
"""

import math
import os
import sys
from pathlib import Path

import matplotlib
import numpy as np

import singav
from singav.experiments import closed_loop, line_through
from singav.experiments.loop_report import report

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SINGAV_EXAMPLES_OUT",
                                                                  "out/examples"))
out.mkdir(parents=True, exist_ok=True)

urdf, tool = singav.robot_urdf("jaco2")  # any PUMA-pattern URDF; here example-robot-data's
arm = singav.from_urdf(urdf, tool)
q_star = np.array([0.2, 3.6, 1.2, -1.0, math.pi, 0.5])
print(arm, "factors at q*:", np.round(arm.factors(q_star), 6))
sl = line_through(arm, q_star, miss=0.005, tf=4.0, ts=0.5)
runs = {n: closed_loop(s, sl.line, sl.q0)
        for n, s in singav.solvers(arm, ["sep-edr", "dls"]).items()}

fig, ax = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
for name, run in runs.items():
    ax[0].plot(run.t, np.linalg.norm(run.QD, axis=1), label=name)
    ax[1].semilogy(run.t, np.maximum(run.pos_err, 1e-12) * 1e3, label=name)
print(report(runs, arm.qd_max))  # position and orientation error, peak rate vs limit, who wins
ax[0].set(ylabel="|qd| (rad/s)", title="Jaco2 (URDF): line 0.005 off its wrist singularity")
ax[1].set(xlabel="t (s)", ylabel="position error (mm)")
ax[0].legend()
fig.tight_layout()
fig.savefig(out / "own_urdf_arm.png", dpi=90)
print("wrote", out / "own_urdf_arm.png")
