"""A map of the singular factors over a workspace slice: puma560's tool on a vertical plane
through the base (fixed orientation, one IK branch), all points in one batch call of the
separated solver, which returns k1, k2, k3 for every row; dashed: the singular regions |k| = eps.
The blank column at x = 0 is where the wrist centre would lie inside the cylinder r = d3 about
axis 1 (the shoulder offset d3 = 0.15005 m, just above the plane's y = 0.15 m): out of reach.

Run: python examples/factor_map.py [OUT_DIR]   (or SINGAV_EXAMPLES_OUT; default out/examples)
"""

import os
import sys
from pathlib import Path

import matplotlib
import numpy as np

import singav
from singav import kinematics

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SINGAV_EXAMPLES_OUT",
                                                                  "out/examples"))
out.mkdir(parents=True, exist_ok=True)
arm = singav.load("puma560")
solver = singav.SeparationSolver(arm, "edr")
x, z = np.meshgrid(np.linspace(-0.9, 0.9, 241), np.linspace(-0.9, 0.9, 241))
P = np.stack([x.ravel(), np.full(x.size, 0.15), z.ravel()], axis=1)  # plane y = 0.15 m
R = np.repeat(kinematics.rotation_zyx([0.0, 0.6, 0.4])[None], len(P), axis=0)
C, _ = kinematics.ik_candidates(arm.family.dh, R, P)
Q = C[:, 1]  # one branch (th1 +, th3 +, th5 -); NaN where it does not reach
ok = ~np.isnan(Q[:, 0])
K = np.full((len(P), 3), np.nan)
K[ok] = solver.solve(Q[ok], np.zeros((ok.sum(), 6))).factors  # the batch call
print(f"{ok.sum()} of {len(P)} points reachable on this branch")

fig, axes = plt.subplots(1, 3, figsize=(10, 3.6), sharey=True)
for i, ax in enumerate(axes):
    k = np.abs(K[:, i]).reshape(x.shape)
    im = ax.pcolormesh(x, z, k, shading="auto", cmap="viridis")
    ax.contour(x, z, k, levels=[solver.params.eps[i]], colors="w", linestyles="--")
    unit = "m" if i < 2 else "1"
    ax.set(title=f"|k{i + 1}| ({unit})", xlabel="x (m)", aspect="equal")
    fig.colorbar(im, ax=ax, shrink=0.8)
axes[0].set_ylabel("z (m)")
fig.suptitle("puma560 singular factors on the plane y = 0.15 m")
fig.tight_layout()
fig.savefig(out / "factor_map.png", dpi=90)
print("wrote", out / "factor_map.png")
