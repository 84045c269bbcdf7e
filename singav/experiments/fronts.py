"""Fronts and the matched rate budget of the fronts study (:mod:`singav.experiments.pareto`).

singav's own analysis. A *point* is one member of a family on one group of benchmark paths
(a singularity kind: its through, near-miss and leaving paths; or the unreachable target, or
the teleoperation stream), each metric the worst (largest) value over the group's paths
(:func:`points`). A member counts on a group's fronts (``on_fronts``) only if it gave rates at
every sample along the group's paths and neither halted nor refused in closed loop: a
closed loop that *failed* (its pose error beyond the divergence limits, 50 mm / 0.5 rad) stays
on them with the errors it reached (its metrics end at the failure); ``tracked``: every run
tracked to the end.

:func:`pareto` keeps the non-dominated points (both metrics minimised: no other point is at
least as good in both and better in one). :func:`fronts` gives, per group and metric pair,
each family's front and the front of all families together. :func:`matched_budget` picks per
family the least-damping member that keeps the peak rate within the velocity limits on every
near miss (all kinds, every δ) and neither halts nor refuses there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

#: The metric pairs of the fronts: (x, y), both minimised.
PAIRS = (("path_peak", "win_lin_mm_s"), ("path_peak", "win_ang_deg_s"),
         ("path_jump", "win_lin_mm_s"), ("path_jump", "win_ang_deg_s"),
         ("loop_jump", "loop_pos_mm"), ("loop_jump", "loop_ori_deg"))
#: Metrics taken as the worst over a group's paths (closed-loop ones over both noise settings).
METRICS = ("path_peak", "path_jump", "win_lin_mm_s", "win_ang_deg_s", "path_lin_mm_s",
           "path_ang_deg_s", "loop_pos_mm", "loop_ori_deg", "loop_peak", "loop_jump")
#: Units and labels of the metrics.
LABELS = {"path_peak": "peak |qd_i| / qd_max_i along the path",
          "path_jump": "largest one-step change of qd along the path (rad/s)",
          "win_lin_mm_s": "RMS linear twist error in the window (mm/s)",
          "win_ang_deg_s": "RMS angular twist error in the window (deg/s)",
          "path_lin_mm_s": "RMS linear twist error, whole path (mm/s)",
          "path_ang_deg_s": "RMS angular twist error, whole path (deg/s)",
          "loop_pos_mm": "closed-loop position error peak (mm)",
          "loop_ori_deg": "closed-loop orientation error peak (deg)",
          "loop_peak": "closed-loop peak |qd_i| / qd_max_i (after limiting)",
          "loop_jump": "closed-loop largest one-step change of qd (rad/s)"}
_LOOPS = ("loop", "noisy")


def _worst(values: Sequence[float]) -> float:
    v = [x for x in values if isinstance(x, float) and math.isfinite(x)]
    return max(v) if v else float("nan")


def _stops(r: dict[str, Any]) -> list[str]:
    """The non-tracked outcomes of one row, as text."""
    out = []
    for what in ("refused", "halted", "failed"):
        if r.get(f"path_{what}", 0):
            out.append(f"{r['path']} (path): {r[f'path_{what}']} samples {what}")
    for lp in _LOOPS:
        o = r.get(f"{lp}_outcome")
        if o is not None and o != "tracked":
            out.append(f"{r['path']} ({lp}): {o} at {r[f'{lp}_at_s']:.3f} s "
                       f"({r[f'{lp}_reason']})")
    return out


def _aggregate(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The point of one member on a group of paths (module docstring)."""
    out: dict[str, Any] = {}
    for m in METRICS:
        if m.startswith("loop_"):
            vals = [r[f"{lp}{m[4:]}"] for r in rows for lp in _LOOPS if f"{lp}{m[4:]}" in r]
        else:
            vals = [r[m] for r in rows if m in r]
        out[m] = _worst(vals)
    out["step_us"] = _worst([r["loop_step_us"] for r in rows])
    stops = [s for r in rows for s in _stops(r)]
    out["tracked"] = not stops
    out["on_fronts"] = all(_loop_failure(s) for s in stops)
    out["stops"] = stops
    return out


def _loop_failure(stop: str) -> bool:
    return "(loop): failed" in stop or "(noisy): failed" in stop


def points(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One point per (family, value, group) (module docstring), in the rows' order; the
    group ``near-misses`` holds every near-miss path of every kind.
    """
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for r in rows:
        keys = [r["kind"]] + (["near-misses"] if r["label"] == "miss" else [])
        for g in keys:
            groups.setdefault((r["family"], r["value"], r["package_default"], g), []).append(r)
    return [{"family": f, "value": v, "package_default": d, "group": g, **_aggregate(rs)}
            for (f, v, d, g), rs in groups.items()]


def pareto(xy: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the non-dominated points of ``xy`` (both coordinates minimised; NaN points
    never on the front), sorted by x then y.
    """
    idx = [i for i, (x, y) in enumerate(xy) if math.isfinite(x) and math.isfinite(y)]
    idx.sort(key=lambda i: (xy[i][0], xy[i][1], i))
    front: list[int] = []
    best_y = math.inf
    for i in idx:
        x, y = xy[i]
        if y < best_y or (front and (x, y) == xy[front[-1]]):
            front.append(i)
            best_y = min(best_y, y)
    return front


def dominated(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether ``a`` is dominated by ``b`` (b ≤ a in both, < in one)."""
    return b[0] <= a[0] and b[1] <= a[1] and (b[0] < a[0] or b[1] < a[1])


def fronts(pts: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per group and metric pair: ``{"families": {family: [values on its front]}, "all":
    [[family, value], ...]}`` over the points with ``on_fronts`` (module docstring).
    """
    out: dict[str, dict[str, Any]] = {}
    for g in dict.fromkeys(p["group"] for p in pts):
        ok = [p for p in pts if p["group"] == g and p["on_fronts"]]
        for x, y in PAIRS:
            key = f"{g}: {y} vs {x}"
            xy = [(p[x], p[y]) for p in ok]
            fam: dict[str, list[float]] = {}
            for f in dict.fromkeys(p["family"] for p in ok):
                sub = [i for i, p in enumerate(ok) if p["family"] == f]
                fam[f] = [ok[sub[i]]["value"] for i in pareto([xy[j] for j in sub])]
            out[key] = {"group": g, "x": x, "y": y, "families": fam,
                        "all": [[ok[i]["family"], ok[i]["value"]] for i in pareto(xy)]}
    return out


def within_budget(p: dict[str, Any]) -> bool:
    """Whether a near-miss point meets the matched rate budget: peak rate within the limits
    along every near miss, and no halt or refusal (along the path or in closed loop).
    """
    stops = [s for s in p["stops"] if "halted" in s or "refused" in s]
    return bool(np.isfinite(p["path_peak"]) and p["path_peak"] <= 1.0 and not stops)


def matched_budget(pts: Sequence[dict[str, Any]],
                   order: dict[str, Sequence[float]]) -> dict[str, dict[str, Any]]:
    """Per family (``order``: its values from the least to the most damping): the first
    member whose near-miss point is :func:`within_budget`, with that point; or
    ``{"value": None, "closest": the member of the smallest peak rate}``.
    """
    near = {(p["family"], p["value"]): p for p in pts if p["group"] == "near-misses"}
    out: dict[str, dict[str, Any]] = {}
    for fam, values in order.items():
        cand = [near[(fam, v)] for v in values if (fam, v) in near]
        hit = next((p for p in cand if within_budget(p)), None)
        if hit is not None:
            out[fam] = {"value": hit["value"], "point": hit}
        elif cand:
            best = min(cand, key=lambda p: (p["path_peak"] if math.isfinite(p["path_peak"])
                                            else math.inf))
            out[fam] = {"value": None, "closest": best}
    return out
