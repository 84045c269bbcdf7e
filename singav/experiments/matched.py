"""Comparison at matched cost: each damped baseline tuned to EDR's smoothness, then its accuracy.

A method can look smoother or more accurate only because its damping is tuned differently. Here each
SVD-based family is scanned over its damping parameter and, in each singular window of the paper
path (the boundary touch and the wrist crossing), the member is chosen that is *at least as smooth
as EDR there* — peak |q̈| along the reference path (rad/s², finite differences at the path's 1 ms)
no larger than EDR's — and *most accurate* among those (RMS twist error in the window: linear for
the boundary, angular for the wrist). ``singav matched`` prints the table; docs/reproduction.md
shows it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from singav.baselines.registry import solvers as build_solvers
from singav.experiments import metrics, scenarios
from singav.experiments.simulate import along_path

#: (label, constructor keyword, scanned values): λ_max = ε for DLS and selective damping, as
#: their defaults.
FAMILIES = {
    "dls": ("epsilon = lambda_max", np.geomspace(1e-4, 0.1, 10)),
    "selective": ("epsilon = lambda_max", np.geomspace(1e-4, 0.1, 10)),
    "jparse": ("gamma", np.geomspace(1e-3, 0.2, 10)),
}
#: Windows of the paper path (s) and which twist error measures accuracy there.
WINDOWS = {"boundary touch": ((2.8, 3.8), "linear"), "wrist crossing": ((13.5, 17.5), "angular")}


def _build(arm, family: str, value: float):
    from singav.baselines import DLS, JParse, SelectiveDamping

    if family == "dls":
        return DLS(arm, lambda_max=value, eps=value)
    if family == "selective":
        return SelectiveDamping(arm, lambda_max=value, eps=value)
    return JParse(arm, gamma=value)


def _cost_and_error(s, traj, Q, J, sl: slice, kind: str) -> tuple[float, float]:
    run = along_path(s, traj, Q)
    QD = run.QD[sl]
    ok = np.all(np.isfinite(QD), axis=1)
    dt = float(traj.t[1] - traj.t[0])
    pair = ok[1:] & ok[:-1]
    acc = float(np.abs(np.diff(QD, axis=0))[pair].max() / dt)
    e = np.einsum("nij,nj->ni", J[sl][ok], QD[ok]) - traj.twist[sl][ok]
    part = e[:, :3] if kind == "linear" else e[:, 3:]
    rms = metrics.rms_norm(part)
    return acc, rms * (1e3 if kind == "linear" else np.degrees(1.0))


def matched_table(scenario: str = "paper", reference: str = "sep-edr") -> dict[str, Any]:
    """For each window: the reference's cost and error, and each family's matched member."""
    sc = scenarios.get(scenario)
    arm = sc.arm()
    traj, Q = sc.track(arm)
    J = np.array([arm.jacobian(q) for q in Q])
    ref = build_solvers(arm, [reference], params="paper")[reference]
    out: dict[str, Any] = {"scenario": scenario, "reference": reference, "windows": {}}
    for wname, ((t0, t1), kind) in WINDOWS.items():
        sl = slice(int(np.searchsorted(traj.t, t0)), int(np.searchsorted(traj.t, t1)))
        r_cost, r_err = _cost_and_error(ref, traj, Q, J, sl, kind)
        rows = {reference: {"parameter": "paper preset", "peak_acc": r_cost, "error": r_err}}
        for fam, (label, values) in FAMILIES.items():
            scan = [(v, *_cost_and_error(_build(arm, fam, v), traj, Q, J, sl, kind))
                    for v in values]
            ok = [c for c in scan if c[1] <= r_cost]
            if ok:
                v, c, e = min(ok, key=lambda c: c[2])
                rows[fam] = {"parameter": f"{label} = {v:.3g}", "peak_acc": c, "error": e}
            else:
                v, c, e = min(scan, key=lambda c: c[1])
                rows[fam] = {"parameter": f"{label} = {v:.3g} (smoothest scanned)",
                             "peak_acc": c, "error": e, "not_matched": True}
        out["windows"][wname] = {"t": [t0, t1], "error": kind, "rows": rows}
    return out


def markdown(tab: dict[str, Any]) -> str:
    """The matched-cost table as Markdown."""
    lines = []
    for wname, w in tab["windows"].items():
        unit = "mm/s" if w["error"] == "linear" else "deg/s"
        lines += [f"**{wname}** ({w['t'][0]}–{w['t'][1]} s; cost: peak |q̈|, error: RMS "
                  f"{w['error']} twist error)", "",
                  f"| method | parameter | peak q̈ (rad/s²) | error ({unit}) |", "|---|---|---|---|"]
        for name, r in w["rows"].items():
            lines.append(f"| {name} | {r['parameter']} | {r['peak_acc']:.4g} | {r['error']:.4g} |")
        lines.append("")
    return "\n".join(lines)
