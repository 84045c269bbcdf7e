"""The ``default`` damping against other EDR scalings on near misses (singav's own study).

``singav defaults --sweep`` runs, per arm with a family, seeded near-miss lines
(:func:`singav.experiments.random_lines.random_lines`, one shoulder, one elbow and one wrist
line, min |k| = ``miss`` in the unit of the factor) along the reference path
(:func:`singav.experiments.simulate.along_path`, 1 ms) with EDR at the arm's ``default`` preset
scaled by s ∈ :data:`SCALES` (ε_i and λ0_i = ε_i/2 scaled together; s = 1 is the default), and
records per line

* the peak of |q̇_i| / q̇_max,i (1: at the velocity limit), and
* the accuracy lost on the line: the time integral of the linear (mm) or angular (deg) twist
  error |J q̇ − ẋ| over the whole line, linear for the shoulder and elbow lines (where the
  damped factor loses a linear direction), angular for the wrist lines.

On each line a member *dominates* the default if it is better by more than
:data:`MARGIN` (10 %) on both axes (lower peak rate and lower loss). The sweep also measures
the share of a uniform sample of the joint space inside the union of each member's regions
(:func:`singav.params.region_coverage`, seed 1: a sample independent of the rule's own).
docs/defaults.md shows the tables.
"""

from __future__ import annotations

import sys
import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from singav.arms.arm import Arm
from singav.arms.catalogue import load, robots
from singav.experiments.random_lines import random_lines
from singav.experiments.simulate import along_path
from singav.experiments.trajectory import DT, Trajectory, track_ik
from singav.params import DampingParams, preset, region_coverage
from singav.separation import SeparationSolver

Array = NDArray[np.float64]

#: Scales of the default preset's regions in the sweep (1: the default itself).
SCALES = (0.25, 0.5, 1.0, 2.0, 4.0)
#: A member dominates the default if better by more than this share on both axes.
MARGIN = 0.10
#: Seed of the coverage sample of the sweep (the rule itself uses seed 0).
COVERAGE_SEED = 1


def family_arms() -> list[str]:
    """The catalogue arms that a family serves (the ones with a ``default`` preset)."""
    return [name for name in robots() if load(name).family is not None]


def scaled(params: DampingParams, s: float) -> DampingParams:
    """``params`` with every ε_i and λ0_i multiplied by ``s`` (ε3 kept below 1: k3 ≤ 1)."""
    eps = tuple(min(s * e, 0.999) if i == 2 else s * e for i, e in enumerate(params.eps))
    return DampingParams(eps, tuple(e * lo / hi for e, lo, hi in
                                    zip(eps, params.lam0, params.eps, strict=True)),
                         name=f"default x {s:g}")


def line_result(arm: Arm, solver: SeparationSolver, traj: Trajectory, Q: Array, J: Array,
                kind: str) -> dict[str, float]:
    """Peak rate / limit and the loss (mm on shoulder and elbow lines, deg on wrist lines) of
    ``solver`` along one line (configurations Q, their Jacobians J).
    """
    r = along_path(solver, traj, Q)
    e = np.einsum("nij,nj->ni", J, r.QD) - traj.twist
    dt = float(traj.t[1] - traj.t[0])
    if kind == "wrist":
        loss = float(np.degrees(np.linalg.norm(e[:, 3:], axis=1).sum() * dt))
    else:
        loss = float(np.linalg.norm(e[:, :3], axis=1).sum() * dt * 1e3)
    return {"peak_over_limit": float(np.max(np.abs(r.QD) / arm.qd_max)), "loss": loss,
            "failed": int(r.failed.sum())}


def dominated(rows: dict[float, dict[str, float]], margin: float = MARGIN) -> list[float]:
    """Scales whose member beats s = 1 by more than ``margin`` on both axes of ``rows``."""
    d = rows[1.0]
    return [s for s, r in rows.items() if s != 1.0
            and r["peak_over_limit"] < (1 - margin) * d["peak_over_limit"]
            and r["loss"] < (1 - margin) * d["loss"]]


def arm_sweep(arm: Arm, miss: float = 1e-3, seed: int = 0,
              scales: tuple[float, ...] = SCALES, dt: float = DT) -> dict[str, Any]:
    """The sweep on one arm (module docstring) with the lines sampled every ``dt`` (s): per
    line kind, per scale, the two axes; the dominating scales; the coverage per scale.
    """
    base = preset("default", arm)
    members = {s: scaled(base, s) for s in scales}
    sv = {s: SeparationSolver(arm, "edr", params=p) for s, p in members.items()}
    lines: dict[str, Any] = {}
    out = {"robot": arm.name, "miss": miss, "seed": seed,
           "eps": list(base.eps), "lam0": list(base.lam0),
           "coverage": {s: region_coverage(arm, p.eps, seed=COVERAGE_SEED)
                        for s, p in members.items()},
           "lines": lines}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # a kind left out: said below
            made = random_lines(arm, 3, seed, miss=(miss, miss, miss), dt=dt)
    except RuntimeError as exc:  # no near-miss line within the joint limits
        out["no_lines"] = str(exc)
        return out
    for line in made:
        traj = line.trajectory()
        Q = track_ik(arm, traj, line.q0)
        kind = line.expected["kind"]
        J = np.array([arm.jacobian(q) for q in Q])
        rows = {s: line_result(arm, solver, traj, Q, J, kind) for s, solver in sv.items()}
        lines[kind] = {"rows": rows, "dominated_by": dominated(rows),
                       "loss_unit": "deg" if kind == "wrist" else "mm"}
    return out


def sweep(names: list[str] | None = None, miss: float = 1e-3, seed: int = 0,
          progress: bool = False, log=sys.stderr) -> dict[str, Any]:
    """:func:`arm_sweep` on each named arm (default: :func:`family_arms`)."""
    out: dict[str, Any] = {}
    for name in names or family_arms():
        out[name] = arm_sweep(load(name), miss, seed)
        if progress:
            print(f"sweep: {name} done", file=log)
    return out


def markdown(res: dict[str, Any]) -> str:
    """One table per arm: scale, coverage, and per line kind peak / limit and loss."""
    out = []
    for name, r in res.items():
        kinds = list(r["lines"])
        head = ["scale", "coverage"] + [f"{k}: peak / limit | {k}: loss "
                                        f"({r['lines'][k]['loss_unit']})" for k in kinds]
        eps = r["eps"]
        out += [f"**{name}** (default ε = {eps[0] * 1e3:.1f} mm, {eps[1] * 1e3:.1f} mm, "
                f"{eps[2]:.3f}; miss {r['miss']:g})", "",
                "| " + " | ".join(head) + " |", "|---|---|" + "---|---|" * len(kinds)]
        for s, cov in r["coverage"].items():
            cells = [f"{s:g}", f"{cov:.3f}"]
            for k in kinds:
                row = r["lines"][k]["rows"][s]
                cells += [f"{row['peak_over_limit']:.3g}", f"{row['loss']:.3g}"]
            out.append("| " + " | ".join(cells) + " |")
        dom = {k: v["dominated_by"] for k, v in r["lines"].items() if v["dominated_by"]}
        out += [""] + ([f"no near-miss lines: {r['no_lines']}"] if "no_lines" in r else [])
        out += ["default dominated (> 10 % on both axes) by: "
                + (", ".join(f"{k}: x {v}" for k, v in dom.items()) if dom else "none"), ""]
    return "\n".join(out)
