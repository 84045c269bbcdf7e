"""A closed loop driven by a twist callback f(t, q) -> twist with velocity limits: a joystick
turns the tool through puma560's wrist region (about an axis 3 degrees off a clean th5 = 0
crossing, so th4 must swing); errors against the commanded pose, peak rate vs limit, who wins.

Run: python examples/teleoperation.py [OUT_DIR]   (or SINGAV_EXAMPLES_OUT; default out/examples)
"""

import os
import sys
from pathlib import Path

import matplotlib
import numpy as np
import pinocchio as pin

import singav
from singav.experiments import closed_loop
from singav.experiments.loop_report import report

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SINGAV_EXAMPLES_OUT",
                                                                  "out/examples"))
out.mkdir(parents=True, exist_ok=True)
arm = singav.load("puma560")
q0 = np.array([0.3, -0.5, 0.4, 1.3, 0.3, -0.2])
z5 = arm.jacobian(q0)[3:, 4]  # the angular velocity that turns th5 alone
axis = pin.exp3(np.radians(3.0) * np.cross(z5, [0.0, 0.0, 1.0])) @ z5
T0, qd_max = arm.fk(q0), np.full(6, 1.0)  # the start pose; the velocity limits (rad/s)


def operator(t, q):  # the joystick: turn at -0.15 rad/s about `axis`, tool point still
    omega = -0.15 * axis * min(1.0, t / 0.5)  # 0.5 s ramp
    return np.r_[0.0, 0.0, 0.0, omega]


def errors(run):  # position (m) and orientation (rad) errors against the commanded pose
    T = [arm.fk(q) for q in run.Q]
    R = [pin.exp3(-0.15 * (t * t if t < 0.5 else t - 0.25) * axis) @ T0.rotation for t in run.t]
    ori = [np.linalg.norm(pin.log3(Rd.T @ X.rotation)) for Rd, X in zip(R, T, strict=True)]
    return np.array([np.linalg.norm(X.translation - T0.translation) for X in T]), np.array(ori)


fig, ax = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
runs = {}
for name, s in singav.solvers(arm, ["sep-exact", "sep-edr", "dls"]).items():
    run = closed_loop(s, operator, q0, tf=4.0, qd_max=qd_max)
    pos_err, ori_err = errors(run)
    runs[name] = run._replace(pos_err=pos_err, ori_err=ori_err)
    ax[0].plot(run.t, np.abs(run.QD).max(axis=1), label=name)
    ax[1].plot(run.t, [arm.factors(q)[2] for q in run.Q], label=name)
print(report(runs, qd_max))  # error against the commanded pose, peak rate vs limit, who wins
ax[0].axhline(1.0, color="k", lw=0.8, ls="--")
ax[0].set(ylabel="max |qd_i| (rad/s)", title="puma560 teleoperated through the wrist region")
ax[1].set(xlabel="t (s)", ylabel="k3 = sin th5")
ax[0].legend(), fig.tight_layout()
fig.savefig(out / "teleoperation.png", dpi=90)
print("wrote", out / "teleoperation.png")
