"""Animate your own run: EDR and DLS along a line near puma560's wrist singularity, written
as a self-contained HTML page (singav.viz.animate; open it from disk in a browser).

Run: python examples/animate_run.py [OUT_DIR]   (or SINGAV_EXAMPLES_OUT; default out/examples)
"""

import os
import sys
from pathlib import Path

import singav
from singav.experiments import closed_loop, line_through
from singav.viz import animate

out = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SINGAV_EXAMPLES_OUT",
                                                                  "out/examples"))
out.mkdir(parents=True, exist_ok=True)
arm = singav.load("puma560")
sl = line_through(arm, [0.3, -0.5, 0.4, 1.3, 0.0, -0.2], miss=0.002, tf=4.0, ts=0.5)
runs = {n: closed_loop(s, sl.line, sl.q0, dt=1e-2)
        for n, s in singav.solvers(arm, ["sep-edr", "dls"]).items()}
t = next(iter(runs.values())).t
page = animate(arm, t, {n: r.Q for n, r in runs.items()},
               desired=sl.line.at(t).position, out=out / "animation.html", fps=15)
print("wrote", page)
