"""Files of the fronts study: ``points.csv``, ``pareto.json``, ``matched_budget.md/.csv`` and
the front figures (matplotlib, Agg), from :func:`singav.experiments.pareto.study` results.

Figures, per arm: ``fronts_<arm>_rate.png`` (window twist error vs peak rate / limit),
``fronts_<arm>_jump.png`` (vs the largest one-step jump) and ``fronts_<arm>_loop.png``
(closed-loop error peaks vs the closed-loop jump); rows linear / angular (position /
orientation), one column per singularity kind; each family's front a line (all its tracked
members as small dots), its package-default member a square, its matched-budget member a
star.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

from singav.experiments import bench_paths as B  # noqa: E402
from singav.experiments import fronts as F  # noqa: E402

#: One colour per family (the direct inverse is drawn as a black cross without a legend entry).
COLOURS = {"EDR": "#c0392b", "DR": "#e67e22", "DLS": "#2471a3", "selective": "#17a589",
           "SDLS": "#7d3c98", "J-PARSE": "#b7950b", "QP": "#566573", "Servo": "#d35400",
           "direct": "#000000"}
#: Floor of the log axes (an exact inverse's twist error is rounding, ~1e-12).
FLOOR = 1e-9
_FIGS = {"rate": (("path_peak", "win_lin_mm_s"), ("path_peak", "win_ang_deg_s")),
         "jump": (("path_jump", "win_lin_mm_s"), ("path_jump", "win_ang_deg_s")),
         "loop": (("loop_jump", "loop_pos_mm"), ("loop_jump", "loop_ori_deg"))}


def _clean(x: Any) -> Any:
    """JSON-safe: NaN and infinities as None."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    return x


def analyse(res: dict[str, Any]) -> dict[str, Any]:
    """Points, fronts and the matched budget of one arm's study results."""
    pts = F.points(res["rows"])
    order = {f["name"]: f["values"] for f in res["families"] if f["name"] != "direct"}
    return {"points": pts, "fronts": F.fronts(pts), "matched": F.matched_budget(pts, order)}


def write_points(results: list[dict[str, Any]], path: Path) -> None:
    """Every (member, path) row of every arm as CSV (NaN as an empty cell)."""
    keys: list[str] = []
    for res in results:
        for r in res["rows"]:
            keys += [k for k in r if k not in keys]
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for res in results:
            for r in res["rows"]:
                w.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v)
                            for k, v in r.items()})


def _fmt(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{digits}g}"


_TABLE = [("peak / limit", "path_peak"), ("jump (rad/s)", "path_jump"),
          ("lin err (mm/s)", "win_lin_mm_s"), ("ang err (deg/s)", "win_ang_deg_s"),
          ("loop pos (mm)", "loop_pos_mm"), ("loop ori (deg)", "loop_ori_deg"),
          ("step (µs)", "step_us")]


def matched_rows(res: dict[str, Any], an: dict[str, Any]) -> list[list[str]]:
    """The matched-budget table of one arm: family, parameter, matched value, package default,
    then the near-miss metrics of the matched member (worst over the near misses).
    """
    rows = []
    for f in res["families"]:
        m = an["matched"].get(f["name"])
        if m is None:
            continue
        if m["value"] is None:
            c = m["closest"]
            rows.append([res["arm"], f["name"], f["parameter"],
                         f"none (closest: {c['value']:.3g}, peak / limit "
                         f"{_fmt(c['path_peak'])})", _fmt(f["package_default"])]
                        + ["—"] * len(_TABLE))
            continue
        p = m["point"]
        rows.append([res["arm"], f["name"], f["parameter"], f"{m['value']:.3g}",
                     _fmt(f["package_default"])] + [_fmt(p[k]) for _, k in _TABLE])
    return rows


_HEAD = ["arm", "family", "parameter", "matched", "package default"] + [h for h, _ in _TABLE]


def write_matched(results: list[dict[str, Any]], analyses: list[dict[str, Any]],
                  folder: Path) -> None:
    """``matched_budget.csv`` and ``matched_budget.md`` (one table per arm)."""
    with (folder / "matched_budget.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(_HEAD)
        for res, an in zip(results, analyses, strict=True):
            w.writerows(matched_rows(res, an))
    lines = ["# Matched rate budget", "",
             "Per family the least-damping member whose peak joint rate stays within the "
             "arm's velocity limits on every near miss (shoulder, elbow, wrist; "
             f"δ = {', '.join(f'{m:g}' for m in B.MISSES)}) and that neither halts nor "
             "refuses there; its metrics are the worst over those near misses (closed loop: "
             "with and without measurement noise).", ""]
    for res, an in zip(results, analyses, strict=True):
        lines += [f"## {res['arm']}", "", "| " + " | ".join(_HEAD[1:]) + " |",
                  "|" + "---|" * (len(_HEAD) - 1)]
        lines += ["| " + " | ".join(r[1:]) + " |" for r in matched_rows(res, an)]
        lines.append("")
    (folder / "matched_budget.md").write_text("\n".join(lines))


def write_json(results: list[dict[str, Any]], analyses: list[dict[str, Any]],
               path: Path) -> None:
    """``pareto.json``: settings, paths, families, points, fronts and matched budget per arm."""
    out = {"window": B.WINDOW, "misses": list(B.MISSES), "noise": list(B.NOISE),
           "metrics": F.LABELS, "arms": {}}
    for res, an in zip(results, analyses, strict=True):
        matched = {f: {"value": m["value"]} if m["value"] is not None else
                   {"value": None, "closest": m["closest"]["value"]}
                   for f, m in an["matched"].items()}
        out["arms"][res["arm"]] = {"grid": res["grid"], "seed": res["seed"],
                                   "qd_max": res["qd_max"], "families": res["families"],
                                   "paths": res["paths"], "points": an["points"],
                                   "fronts": an["fronts"], "matched_budget": matched}
    path.write_text(json.dumps(_clean(out), indent=1) + "\n")


def _panel(ax: Any, pts: list[dict[str, Any]], matched: dict[str, Any], x: str, y: str,
           front: dict[str, Any]) -> None:
    for fam, values in front["families"].items():
        mine = [p for p in pts if p["family"] == fam]
        c = COLOURS.get(fam, "grey")
        ax.plot([max(p[x], FLOOR) for p in mine], [max(p[y], FLOOR) for p in mine], ".",
                color=c, ms=3, alpha=0.5)
        on = sorted((p for p in mine if p["value"] in values), key=lambda p: p[x])
        ax.plot([max(p[x], FLOOR) for p in on], [max(p[y], FLOOR) for p in on], "-",
                color=c, lw=1.4, label=None if fam == "direct" else fam,
                marker="x" if fam == "direct" else None)
        for p in mine:
            xy = (max(p[x], FLOOR), max(p[y], FLOOR))
            if p["package_default"]:
                ax.plot(*xy, "s", mfc="none", mec=c, ms=7, mew=1.4)
            m = matched.get(fam)
            if m is not None and m["value"] == p["value"]:
                ax.plot(*xy, "*", color=c, ms=11, mec="black", mew=0.5)
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        axis.set_minor_formatter(NullFormatter())  # the minor labels overprint each other
        if hi < 10.0 * lo:  # less than a decade: widen it so that major ticks are labelled
            mid = (lo * hi) ** 0.5
            (ax.set_xlim if axis is ax.xaxis else ax.set_ylim)(mid / 10 ** 0.75, mid * 10 ** 0.75)
    ax.grid(True, which="major", alpha=0.3)


def write_figures(res: dict[str, Any], an: dict[str, Any], folder: Path) -> list[Path]:
    """The three front figures of one arm (module docstring); their paths."""
    out = []
    kinds = [k for k in B.KINDS if any(p["group"] == k for p in an["points"])]
    for tag, pairs in _FIGS.items():
        if not kinds:
            break
        fig, axes = plt.subplots(2, len(kinds), figsize=(3.6 * len(kinds) + 0.6, 6.4),
                                 squeeze=False)
        for j, kind in enumerate(kinds):
            pts = [p for p in an["points"] if p["group"] == kind and p["on_fronts"]]
            for i, (x, y) in enumerate(pairs):
                ax = axes[i][j]
                _panel(ax, pts, an["matched"], x, y, an["fronts"][f"{kind}: {y} vs {x}"])
                if i == 0:
                    ax.set_title(f"{kind}", fontsize=10)
                if j == 0:
                    ax.set_ylabel(F.LABELS[y].replace(" in the window", "\nin the window"),
                                  fontsize=8)
                if i == len(pairs) - 1:
                    ax.set_xlabel(F.LABELS[x], fontsize=8)
                ax.tick_params(labelsize=7)
        handles, labels = [], []
        for ax in axes.flat:
            for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
                if lab not in labels:
                    handles.append(h)
                    labels.append(lab)
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8,
                   frameon=False)
        fig.suptitle(f"{res['arm']}: fronts ({tag}); line = a family's non-dominated members, "
                     "□ package default, ★ matched budget, × direct", fontsize=9)
        fig.tight_layout(rect=(0, 0.05, 1, 0.96))
        path = folder / f"fronts_{res['arm']}_{tag}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        out.append(path)
    return out
