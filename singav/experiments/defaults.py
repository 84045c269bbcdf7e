"""Default damping on near misses: EDR ("default" and "paper" presets), DLS and the direct inverse.

``singav defaults [--n N] [--seed S] [--out DIR]`` evaluates, along the reference path
(:func:`singav.experiments.simulate.along_path`, 1 ms), the ``paper-nearmiss`` scenario
(reconstructed) and seeded near-miss lines (:func:`singav.experiments.random_lines.random_lines`
with ``miss``) on ``paper6r`` and ``puma560``, and prints per solver the median over the lines of

* the peak joint rate (rad/s) and the peak of |q̇_i| / q̇_max,i (1: at the velocity limit),
* the largest sample-to-sample jump (rad/s),
* the RMS twist error inside the singular regions (linear mm/s, angular deg/s) and its time
  integral (mm, deg: the pose error a closed loop would have to correct).

The regions are those of the per-robot "default" preset (the widest of the presets), the same
for every solver. docs/defaults.md shows the tables.

``edr-sq`` is a prototype, singav's own and not the paper's: the EDR reciprocal with the
schedule λ = λ0 (1 - (k/ε)²)² (C¹ at the region's edge, λ' = 0 there) and the default preset's
(ε, λ0). It runs the compiled kernel unchanged, by setting per call the kernel's λ0 to
λ0 (1 - (k/ε)²), so that the kernel's own eq. (23) returns the squared schedule.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav.arms.arm import Arm
from singav.arms.catalogue import load
from singav.baselines.registry import solvers as build_solvers
from singav.experiments import metrics, scenarios, wrist_loss
from singav.experiments.random_lines import random_lines
from singav.experiments.simulate import along_path
from singav.experiments.trajectory import Trajectory, track_ik
from singav.params import preset
from singav.separation import SeparationSolver

Array = NDArray[np.float64]

#: Miss distances of the random lines: k1 (m), k2 (m), k3 (sin th5).
MISS = (1e-3, 1e-3, 1e-3)
SOLVERS = ("direct", "sep-edr(paper)", "sep-edr(default)", "edr-sq", "dls")


class SquaredScheduleEDR:
    """Prototype (singav's own, not the paper's): EDR with λ = λ0 (1 - (k/ε)²)² in |k| ≤ ε.

    Same interface as the other solvers: ``joint_velocity(q, twist)`` with q (6,) rad and
    twist [v; w] (m/s, rad/s) returns joint rates (6,) rad/s. It runs the compiled kernel of the
    arm's family (``SeparationSolver.form``) with its λ0_i entries (``form.params_at``) set per
    call.
    """

    def __init__(self, arm: Arm, params: str = "default") -> None:
        self._base = SeparationSolver(arm, "edr", params=params)
        self.arm = arm
        self.name = "edr-sq"
        self._eps = np.array(self._base.params.eps)
        self._lam0 = np.array(self._base.params.lam0)
        self._kernel = self._base.form.single
        self._c = self._base.form.constants.copy()
        at = self._base.form.params_at
        self._lam0_at = [at + 1, at + 3, at + 5]  # p = [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3]

    def joint_velocity(self, q: ArrayLike, twist: ArrayLike) -> Array:
        """Joint rates (rad/s) for the tool twist at q (see the class docstring)."""
        q = np.ascontiguousarray(q, dtype=float)
        twist = np.ascontiguousarray(twist, dtype=float)
        r = self.arm.factors(q) / self._eps
        self._c[self._lam0_at] = self._lam0 * np.clip(1.0 - r * r, 0.0, None)
        out = np.empty(6)
        st = self._kernel(q, twist, self._c, out)
        if st:
            self._base._raise(st, q, twist)
        return out


def build(arm: Arm) -> dict[str, Any]:
    """The compared solvers for ``arm`` (names in :data:`SOLVERS`)."""
    base = build_solvers(arm, ["direct", "dls"])
    return {"direct": base["direct"],
            "sep-edr(paper)": SeparationSolver(arm, "edr", params="paper"),
            "sep-edr(default)": SeparationSolver(arm, "edr", params="default"),
            "edr-sq": SquaredScheduleEDR(arm),
            "dls": base["dls"]}


def line_metrics(arm: Arm, traj: Trajectory, Q: Array, sv: dict[str, Any]) -> dict[str, dict]:
    """Per solver: peak rate, peak rate / limit, max jump, region errors (module docstring)."""
    eps = np.array(preset("default", arm).eps)
    K = np.array([arm.factors(q) for q in Q])
    inside = (np.abs(K) <= eps).any(axis=1)
    J = np.array([arm.jacobian(q) for q in Q])
    dt = float(traj.t[1] - traj.t[0])
    out: dict[str, dict] = {}
    for name, s in sv.items():
        r = along_path(s, traj, Q)
        rm = metrics.rate_metrics(r.t, r.QD)
        row = {"peak_rate": rm["max_peak_rate"],
               "peak_over_limit": float(np.nanmax(np.abs(r.QD) / arm.qd_max)),
               "max_jump": rm["max_jump_all"], "failed": int(r.no_rates.sum())}
        m = inside & ~r.no_rates
        if m.any():
            e = np.einsum("nij,nj->ni", J[m], r.QD[m]) - traj.twist[m]
            lin, ang = np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)
            row |= {"lin_rms_mm_s": float(np.sqrt(np.mean(lin**2)) * 1e3),
                    "ang_rms_deg_s": float(np.degrees(np.sqrt(np.mean(ang**2)))),
                    "lin_int_mm": float(lin.sum() * dt * 1e3),
                    "ang_int_deg": float(np.degrees(ang.sum() * dt))}
        out[name] = row
    return out


def closed_loop_metrics(name: str = "paper-nearmiss") -> dict[str, dict[str, float]]:
    """Closed loop (:func:`singav.experiments.simulate.closed_loop`, 1 kHz, K = 10 1/s, velocity
    limits) on a stored scenario: per solver the peaks of q̇4, q̇6 (rad/s), the largest jump
    (rad/s), the peak position (mm) and orientation (deg) errors, and the time of failure if any.
    """
    from .simulate import closed_loop

    sc = scenarios.get(name)
    arm = sc.arm()
    out: dict[str, dict[str, float]] = {}
    for sname, s in build(arm).items():
        r = closed_loop(s, sc.line(), sc.q0, dt=sc.dt)
        m = r.n_ok
        QD = r.QD[:m]
        out[sname] = {"peak_qd4": float(np.abs(QD[:, 3]).max()),
                      "peak_qd6": float(np.abs(QD[:, 5]).max()),
                      "max_jump": float(np.abs(np.diff(QD, axis=0)).max()),
                      "pos_err_peak_mm": float(np.nanmax(r.pos_err[:m]) * 1e3),
                      "ori_err_peak_deg": float(np.degrees(np.nanmax(r.ori_err[:m]))),
                      "failed_at_s": -1.0 if r.failed_at is None else float(r.failed_at)}
    return out


def _median(rows: list[dict[str, dict]]) -> dict[str, dict[str, float]]:
    agg: dict[str, dict[str, float]] = {}
    for name in rows[0]:
        keys = rows[0][name].keys()
        agg[name] = {k: float(np.median([r[name][k] for r in rows if k in r[name]]))
                     for k in keys}
    return agg


def study(n: int = 12, seed: int = 0, robots: tuple[str, ...] = ("paper6r", "puma560"),
          miss: tuple[float, float, float] = MISS, progress: bool = False,
          log=sys.stderr) -> dict[str, Any]:
    """The near-miss scenario and ``n`` near-miss lines per robot (see the module docstring)."""
    res: dict[str, Any] = {"miss": list(miss), "n": n, "seed": seed, "cases": {}}
    sc = scenarios.get("paper-nearmiss")
    arm = sc.arm()
    traj, Q = sc.track(arm)
    res["cases"]["paper-nearmiss (paper6r)"] = {"lines": 1,
                                                "solvers": line_metrics(arm, traj, Q, build(arm))}
    for robot in robots:
        arm = load(robot)
        sv = build(arm)
        by_kind: dict[str, list] = {}
        for k, line in enumerate(random_lines(arm, n, seed, miss=miss)):
            traj = line.trajectory()
            Q = track_ik(arm, traj, line.q0)
            by_kind.setdefault(line.expected["kind"], []).append(line_metrics(arm, traj, Q, sv))
            if progress:
                print(f"{robot}: line {k + 1}/{n} ({line.expected['kind']})", file=log)
        res["cases"][f"{robot}, all lines"] = {
            "lines": n, "solvers": _median([r for v in by_kind.values() for r in v])}
        for kind, rows in by_kind.items():
            res["cases"][f"{robot}, {kind}"] = {"lines": len(rows), "solvers": _median(rows)}
    return res


COLUMNS = [("peak rate (rad/s)", "peak_rate"), ("peak / limit", "peak_over_limit"),
           ("max jump (rad/s)", "max_jump"), ("lin. err RMS (mm/s)", "lin_rms_mm_s"),
           ("ang. err RMS (deg/s)", "ang_rms_deg_s"), ("lin. err ∫ (mm)", "lin_int_mm"),
           ("ang. err ∫ (deg)", "ang_int_deg")]


def markdown(res: dict[str, Any]) -> str:
    """One Markdown table per case (medians over its lines)."""
    out = []
    for case, c in res["cases"].items():
        out += [f"**{case}** ({c['lines']} line{'s' if c['lines'] > 1 else ''}"
                + (", medians" if c["lines"] > 1 else "") + ")", "",
                "| solver | " + " | ".join(h for h, _ in COLUMNS) + " |",
                "|---|" + "---|" * len(COLUMNS)]
        for name, row in c["solvers"].items():
            out.append(f"| {name} | " + " | ".join(
                f"{row[k]:.3g}" if k in row else "—" for _, k in COLUMNS) + " |")
        out.append("")
    return "\n".join(out)


def report(n: int = 12, seed: int = 0, out: Path | None = None) -> dict[str, Any]:
    """``singav defaults``: run :func:`study`, the closed loop and the wrist-loss sweep
    (:func:`singav.experiments.wrist_loss.sweep`), print the tables (and write
    ``nearmiss.json`` into ``out``).
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    res = study(n, seed, progress=True)
    res["closed_loop"] = closed_loop_metrics()
    print(markdown(res))
    print("**closed loop, paper-nearmiss** (failed_at_s = -1: tracked to the end)\n")
    keys = list(next(iter(res["closed_loop"].values())))
    print("| solver | " + " | ".join(keys) + " |\n|---|" + "---|" * len(keys))
    for sname, row in res["closed_loop"].items():
        print(f"| {sname} | " + " | ".join(f"{row[k]:.3g}" for k in keys) + " |")
    res["wrist_loss"] = wrist_loss.sweep()
    print("\n**orientation lost on the wrist near miss vs the bound of its peak wrist rate**\n")
    print(wrist_loss.markdown(res["wrist_loss"]))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "nearmiss.json").write_text(json.dumps(res, indent=1) + "\n")
    return res
