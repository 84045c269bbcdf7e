"""The paper's figures (2, 3, 4, 6, 7) and the same panels for the baselines (matplotlib, Agg).

Conventions shared by every figure (so that one figure can be read against another):

- one colour, line style and label per solver, from :func:`style` alone;
- singular regions (|k_i| ≤ ε_i) shaded in time, one colour per region;
- each singular window (:func:`singular_windows`) gets its own zoomed panel column;
- legends outside the data (below the panels); every vertical or horizontal marker line is in
  the legend; failures are marked with ✕ at the failure time;
- rate figures draw the arm's velocity limits (or state them when they lie off the frame);
- y-limits never narrower than a fixed share of the figure's largest value, so that no panel
  zooms onto rounding noise.

Every axis is labelled with its unit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from numpy.typing import ArrayLike  # noqa: E402

from singav import reciprocals as R  # noqa: E402
from singav.params import DampingParams  # noqa: E402

REGION_COLOURS = {"shoulder": "#f4d03f", "elbow": "#f5b7b1", "wrist": "#aed6f1",
                  "singular": "#d7bde2"}
REGIONS = ("shoulder", "elbow", "wrist")
#: The one region of an arm without a family: σ_6 of its Jacobian below ε (units of J).
SIGMA_REGIONS = ("singular",)


def region_names(K: ArrayLike) -> tuple[str, ...]:
    """The regions of the measures K (N, m): the family's three factors (shoulder, elbow,
    wrist), or, for an arm without a family (m = 1), the near-singular region of σ_6.
    """
    return REGIONS if np.shape(K)[1] == 3 else SIGMA_REGIONS


def _region_label(name: str, i: int) -> str:
    if name == "singular":
        return "near-singular region σ6 ≤ ε"
    return f"{name} region |k{i + 1}| ≤ ε{i + 1}"


class Style(NamedTuple):
    """How one solver is drawn in every figure: matplotlib colour, line style, legend label."""

    color: str
    ls: str
    label: str


_STYLES: dict[str, Style] = {
    "sep-exact": Style("#d62728", "-", "direct (separated 1/k)"),
    "sep-dr": Style("#1f77b4", "--", "DR"),
    "sep-edr": Style("#2ca02c", "-", "EDR"),
    "sep-dr-dir": Style("#17becf", "-.", "DR, direction variant"),
    "sep-edr-dir": Style("#9467bd", ":", "EDR, direction variant"),
    "direct": Style("#8c564b", "--", "direct (J⁻¹, Pinocchio)"),
    "dls": Style("#ff7f0e", "-", "DLS"),
    "selective": Style("#bcbd22", "--", "selective damping"),
    "sdls": Style("#e377c2", "-", "SDLS"),
    "qp": Style("#7f7f7f", "-", "QP"),
    "jparse": Style("#000000", "--", "J-PARSE"),
    "servo": Style("#8fbbd9", "-.", "servo scaling"),
    "task-priority": Style("#1b9e77", "-", "task priority (Chiaverini)"),
    "manip-grad": Style("#d95f02", "--", "manipulability gradient (Yoshikawa)"),
    "pink": Style("#e7298a", "-.", "pink (solve_ik)"),
}
_FALLBACK = ("#555555", "#aa3377", "#228833", "#4477aa")


def style(name: str) -> Style:
    """The fixed colour, line style and label of solver ``name`` (the one palette of every figure).

    A name outside the registry gets a grey-family colour chosen from its characters, the same in
    every figure and run, with a dotted line.
    """
    if name in _STYLES:
        return _STYLES[name]
    return Style(_FALLBACK[sum(map(ord, name)) % len(_FALLBACK)], ":", name)


class Window(NamedTuple):
    """A singular window: the region ``name``'s visit, widened for a zoomed panel (t0, t1 in
    s); ``t_min`` is the time of the smallest |k|.
    """

    name: str
    t0: float
    t1: float
    t_min: float


def _intervals(t: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    out = []
    m = np.concatenate([[False], mask, [False]])
    d = np.diff(m.astype(int))
    for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True):
        out.append((float(t[a]), float(t[min(b, len(t)) - 1])))
    return out


def singular_windows(t: ArrayLike, K: ArrayLike, eps: Sequence[float],
                     min_half: float = 0.25) -> list[Window]:
    """One window per visit of a singular region: centred on the smallest |k_i| of the visit,
    half-width the larger of ``min_half`` (s; the paper's 0.5 s elbow window) and half
    the visit plus 15 % of the visit's length (to show the region's exits), cut to the time
    range.
    """
    t, K = np.asarray(t, float), np.asarray(K, float)
    out = []
    for i, name in enumerate(region_names(K)):
        for a, b in _intervals(t, np.abs(K[:, i]) <= eps[i]):
            sel = (t >= a) & (t <= b)
            tm = float(t[sel][np.argmin(np.abs(K[sel, i]))])
            half = 0.5 * (b - a) + max(min_half - 0.5 * (b - a), 0.15 * (b - a), 0.0)
            out.append(Window(name, max(float(t[0]), tm - half), min(float(t[-1]), tm + half),
                              tm))
    return sorted(out, key=lambda w: w.t0)


def shade_regions(ax, t: ArrayLike, K: ArrayLike, eps: Sequence[float]) -> None:
    """Shade the times where |k_i| ≤ ε_i (one colour per region)."""
    t, K = np.asarray(t), np.asarray(K)
    for i, name in enumerate(region_names(K)):
        for a, b in _intervals(t, np.abs(K[:, i]) <= eps[i]):
            ax.axvspan(a, max(b, a + (t[1] - t[0])), color=REGION_COLOURS[name], alpha=0.6,
                       lw=0)


def _region_handles(K, eps) -> list[Line2D]:
    K = np.asarray(K)
    return [matplotlib.patches.Patch(color=REGION_COLOURS[n], alpha=0.6,
                                     label=_region_label(n, i))
            for i, n in enumerate(region_names(K)) if (np.abs(K[:, i]) <= eps[i]).any()]


def _grid(n_rows: int, windows: Sequence[Window], row_h: float = 1.7, main_w: float = 7.5,
          zoom_w: float = 3.2):
    """Figure with a full-time column and one zoom column per window (constrained layout)."""
    n_cols = 1 + len(windows)
    fig, axes = plt.subplots(n_rows, n_cols, squeeze=False, layout="constrained",
                             figsize=(main_w + zoom_w * len(windows), 1.2 + row_h * n_rows),
                             width_ratios=[main_w] + [zoom_w] * len(windows), sharex="col")
    for c, w in enumerate(windows, start=1):
        axes[0, c].set_title(f"zoom: {w.name} window\n{w.t0:.2f}–{w.t1:.2f} s", fontsize=9)
        for ax in axes[:, c]:
            ax.set_xlim(w.t0, w.t1)
        for ax in axes[:, 0]:
            ax.axvspan(w.t0, w.t1, fill=False, ec="0.4", lw=0.6, ls=(0, (1, 2)))
    return fig, axes


def _window_handles(windows: Sequence[Window]) -> list:
    return [matplotlib.patches.Patch(fill=False, ec="0.4", lw=0.6, ls=(0, (1, 2)),
                                     label="zoomed window (right columns)")] if windows else []


def _legend(fig, handles: list, ncol: int = 4) -> None:
    """One legend below every panel, outside the data."""
    seen, hs = set(), []
    for h in handles:
        if h.get_label() not in seen:
            seen.add(h.get_label())
            hs.append(h)
    longest = max([len(h.get_label()) for h in hs] + [1])
    fit = int(fig.get_figwidth() / (0.075 * longest + 0.6))  # columns that fit at 8 pt
    fig.legend(handles=hs, loc="outside lower center", ncol=max(1, min(ncol, fit)), fontsize=8,
               frameon=False)


def _floor_ylim(ax, floor: float) -> None:
    """Widen the y-range to at least ±floor about its centre (no zoom onto rounding noise)."""
    lo, hi = ax.get_ylim()
    if hi - lo < 2 * floor:
        c = 0.5 * (hi + lo)
        ax.set_ylim(c - floor, c + floor)


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def fig2_error_coefficient(params: DampingParams, path: Path) -> Path:
    """Fig. 2: η(k) of DR and EDR across the singular region, for k2 (mm) and k3."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), layout="constrained")
    handles = []
    for ax, i, unit, scale in ((axes[0], 1, "mm", 1e3), (axes[1], 2, "", 1.0)):
        eps, lam0 = params.eps[i], params.lam0[i]
        k = np.linspace(-1.2 * eps, 1.2 * eps, 4001)
        lam = R.schedule(k, eps, lam0)
        for rec, lab in (("dr", "DR: λ²/(k²+λ²)"), ("edr", "EDR: exp(−k²/λ²)")):
            st = style(f"sep-{rec}")
            handles += ax.plot(k * scale, R.error_coefficient(k, lam, rec), color=st.color,
                               ls=st.ls, label=lab)
        handles.append(ax.axvspan(-eps * scale, eps * scale, color="#eeeeee", zorder=0,
                                  label="|k| ≤ ε"))
        ax.set_xlabel(f"k{i + 1} ({unit or '1'})")
        ax.set_ylabel("error coefficient η (1)")
        u = f" {unit}" if unit else ""
        ax.set_title(f"k{i + 1}: ε = {eps * scale:g}{u}, λ0 = {lam0 * scale:g}{u}")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
    _legend(fig, handles, ncol=3)
    fig.suptitle(f"Fig. 2 — error coefficient η = 1 − kρ (eqs. 22–23, 25, reconstructed), "
                 f"preset {params.name!r}")
    return _save(fig, path)


#: The σ6 and κ panels of Fig. 3 show σ6 down to, and κ up to, these (an exact singularity
#: would flatten the rest of the path).
SIGMA_SHOWN = 1e-6
KAPPA_SHOWN = 1e6


def sigma_kappa_row(row, t: ArrayLike, sigma: ArrayLike) -> list:
    """σ6 (left axis, log) and κ = σ1/σ6 (right axis, log) of J along the path in each panel of
    ``row``, with the baselines' package-default thresholds on them (DLS / selective
    ε = 0.05 on σ6; MoveIt Servo κ_low = 17, κ_hard = 30); the legend handles.
    """
    from singav.baselines.dls import EPS as DLS_EPS
    from singav.baselines.servo import KAPPA_HARD, KAPPA_LOW
    from singav.experiments.regions import condition_numbers

    t, S = np.asarray(t), np.asarray(sigma, float)
    kappa = np.minimum(condition_numbers(S), KAPPA_SHOWN)
    s6 = np.maximum(S[:, -1], SIGMA_SHOWN)
    handles: list = []
    for ax in row:
        handles += ax.semilogy(t, s6, color="#7570b3", label=(
            f"σ6 of J (units of J, left; shown down to {SIGMA_SHOWN:g})"))
        ax.set_ylim(float(s6.min()) / 1.5, max(float(s6.max()), DLS_EPS) * 1.5)
        handles.append(ax.axhline(DLS_EPS, color="#7570b3", ls=":", lw=1,
                                  label=f"DLS ε = {DLS_EPS:g} on σ6 (package default)"))
        tw = ax.twinx()
        handles += tw.semilogy(t, kappa, color="#d95f02", label=(
            f"κ = σ1/σ6 (right; shown up to {KAPPA_SHOWN:g})"))
        for k, ls in ((KAPPA_LOW, "--"), (KAPPA_HARD, "-.")):
            handles.append(tw.axhline(k, color="#d95f02", ls=ls, lw=1, label=(
                f"Servo κ = {k:g} ({'slowdown' if k == KAPPA_LOW else 'hard stop'}, "
                "package default)")))
        lo = min(float(kappa.min()), KAPPA_LOW)
        tw.set_ylim(lo / 1.5, max(float(kappa.max()), KAPPA_HARD) * 1.5)
        tw.tick_params(axis="y", labelsize=7, colors="#d95f02")
    row[0].set_ylabel("σ6")
    return handles


def _fig3_events(axes, K, eps, events, wins) -> list:
    """Fig. 3's event lines (boundary touch, wrist crossings or near miss); their handles."""
    handles: list = []
    if abs(events["boundary_k2_m"]) <= eps[1]:
        tb = events["boundary_touch_s"]
        for ax in axes[0]:
            handles.append(ax.axvline(tb, color="k", ls=":", lw=1, label=(
                f"boundary touch, t = {tb:.3f} s (min |k2| = "
                f"{abs(events['boundary_k2_m']) * 1e3:.1e} mm)")))
    for tw in events.get("wrist_crossings_s", []):
        for ax in axes[1]:
            handles.append(ax.axvline(tw, color="k", ls="--", lw=1,
                                      label=f"wrist crossing θ5 = 0, t = {tw:.3f} s"))
    wr = [w for w in wins if w.name == "wrist"]
    if wr and not events.get("wrist_crossings_s"):
        k3min = float(np.min(np.abs(K[:, 2])))
        for w in wr:
            for ax in axes[1]:
                handles.append(ax.axvline(w.t_min, color="k", ls="-.", lw=1, label=(
                    f"wrist near miss, min |k3| = {k3min:.1e} at t = {w.t_min:.3f} s")))
    return handles


def fig3_singular_factors(t, K, params: DampingParams, path: Path, events=None,
                          sigma=None) -> Path:
    """Fig. 3: (a) forearm factors k1, k2 (mm), (b) wrist factor k3 along the path, and (c),
    with ``sigma`` (N, 6) the singular values of J, σ6 and κ = σ1/σ6 (:func:`sigma_kappa_row`),
    with a zoom column per singular window; the event lines (boundary touch, wrist passage)
    are drawn only where the path enters that region, and labelled.
    """
    t, K = np.asarray(t), np.asarray(K)
    eps = params.eps
    wins = singular_windows(t, K, eps)
    fig, axes = _grid(2 if sigma is None else 3, wins, row_h=2.6)
    handles = _region_handles(K, eps) + _window_handles(wins)
    for r, ax in enumerate(axes.ravel()):
        shade_regions(ax, t, K, eps)
        if r < 2 * axes.shape[1]:  # the factors' rows (the σ6 row is logarithmic)
            ax.axhline(0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    for ax in axes[0]:
        handles += ax.plot(t, K[:, 0] * 1e3, color="#1f77b4", label="k1 (internal), mm")
        handles += ax.plot(t, K[:, 1] * 1e3, color="#ff7f0e", label="k2 (boundary), mm")
    for ax in axes[1]:
        handles += ax.plot(t, K[:, 2], color="#2ca02c", label="k3 = sin θ5")
    for c, w in enumerate(wins, start=1):  # zoom onto the factor of the window
        i = REGIONS.index(w.name)
        sel = (t >= w.t0) & (t <= w.t1)
        row, scale = (0, 1e3) if i < 2 else (1, 1.0)
        y = K[sel, i] * scale
        pad = 0.1 * (np.ptp(y) + 1e-12)
        axes[row, c].set_ylim(min(y.min(), -eps[i] * scale) - pad,
                              max(y.max(), eps[i] * scale) + pad)
    if events is not None:
        handles += _fig3_events(axes, K, eps, events, wins)
    axes[0, 0].set_ylabel("k (mm)")
    axes[0, 0].set_title("(a) forearm singular factors", fontsize=10)
    axes[1, 0].set_ylabel("k3 (1)")
    axes[1, 0].set_title("(b) wrist singular factor", fontsize=10)
    if sigma is not None:
        handles += sigma_kappa_row(axes[2], t, sigma)
        axes[2, 0].set_title("(c) smallest singular value σ6 and condition number κ of J",
                             fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    _legend(fig, handles, ncol=3)
    fig.suptitle(f"Fig. 3 — singular factors along the path (regions of preset {params.name!r})")
    return _save(fig, path)


def fig3_sigma_min(t, sigma: ArrayLike, eps: float, path: Path, title: str,
                   singular_values=None) -> Path:
    """Fig. 3 for an arm without a family: σ_6 of the Jacobian along the path (units of J),
    with the near-singular region σ_6 ≤ ε and a zoom column per visit of it; with
    ``singular_values`` (N, 6) of J a second row, σ6 and κ = σ1/σ6 (:func:`sigma_kappa_row`).
    """
    t = np.asarray(t)
    K = np.asarray(sigma, float).reshape(-1, 1)
    wins = singular_windows(t, K, (eps,))
    fig, axes = _grid(1 if singular_values is None else 2, wins, row_h=2.6)
    handles = _region_handles(K, (eps,)) + _window_handles(wins)
    for ax in axes.ravel():
        shade_regions(ax, t, K, (eps,))
        ax.grid(alpha=0.3)
    for ax in axes[0]:
        handles += ax.plot(t, K[:, 0], color="#7570b3", label="σ6 of J (units of J)")
    if singular_values is not None:
        handles += sigma_kappa_row(axes[1], t, singular_values)
    for c, w in enumerate(wins, start=1):
        sel = (t >= w.t0) & (t <= w.t1)
        axes[0, c].set_ylim(0.0, max(float(K[sel, 0].max()), eps) * 1.1)
    axes[0, 0].set_ylabel("σ6")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    _legend(fig, handles, ncol=3)
    fig.suptitle(title)
    return _save(fig, path)


def _mark_failures(axes_row, name: str, failures: Mapping[str, Sequence[float]] | None,
                   y: Sequence[float], handles: list) -> None:
    for t_f in (failures or {}).get(name, [])[:20]:
        for ax, yv in zip(axes_row, y, strict=True):
            handles += ax.plot([t_f], [yv], marker="x", ms=9, mew=2, color=style(name).color,
                               ls="none", label=f"{style(name).label}: failed (✕)")


#: Markers of the stops that are not failures: a halt by design (■), a refusal (◆).
STOP_MARKERS = {"halted": ("s", "■"), "refused": ("D", "◆")}
#: A stop of a run: (time s, outcome "halted" or "refused", reason).
Stop = tuple[float, str, str]


def _mark_stops(axes_row, name: str, stops: Mapping[str, Stop] | None, y: Sequence[float],
                handles: list) -> None:
    """The run's halt or refusal at its time, labelled with its outcome, time and reason."""
    stop = (stops or {}).get(name)
    if stop is None:
        return
    t_s, outcome, why = stop
    marker, glyph = STOP_MARKERS[outcome]
    for ax, yv in zip(axes_row, y, strict=True):
        handles += ax.plot([t_s], [yv], marker=marker, ms=8, mfc="none", mew=2,
                           color=style(name).color, ls="none",
                           label=f"{style(name).label}: {outcome} at {t_s:.3g} s ({why}) {glyph}")


def joint_rate_panels(t, runs: Mapping[str, np.ndarray], K, eps, path: Path, title: str,
                      offset: float = 0.0, clip: float | None = None,
                      qd_max: ArrayLike | None = None,
                      failures: Mapping[str, Sequence[float]] | None = None,
                      notes: Mapping[str, Sequence[tuple[float, str]]] | None = None,
                      stops: Mapping[str, Stop] | None = None) -> Path:
    """Joint rates, one row per joint, a full-time column and a zoom column per singular window.

    Run n is shifted up by n·offset (rad/s), as the paper's "ω+0.1" (the same convention in
    Figs. 4 and 6). Values beyond ±clip (rad/s) leave the frame. ``qd_max`` (6,) rad/s: the
    velocity limits, drawn (or stated, when off the frame). ``failures``: per run, the failure
    times (s), marked ✕; ``stops``: per run, a halt (■) or refusal (◆) with its time and
    reason (:data:`Stop`); ``notes``: per run, (t, text) events such as branch switches, drawn
    as labelled vertical lines.
    """
    t = np.asarray(t)
    wins = singular_windows(t, K, eps)
    n_joints = int(np.shape(next(iter(runs.values())))[1]) if runs else 6
    fig, axes = _grid(n_joints, wins)
    handles: list = _region_handles(K, eps) + _window_handles(wins)
    peak = max([float(np.nanmax(np.abs(np.asarray(QD)))) for QD in runs.values()
                if np.isfinite(QD).any()] + [1e-3])
    floor = 0.02 * min(peak, clip if clip is not None else peak)
    for j in range(n_joints):
        row = axes[j]
        for ax in row:
            shade_regions(ax, t, K, eps)
            ax.grid(alpha=0.3)
        last = []
        for n, (name, QD) in enumerate(runs.items()):
            st = style(name)
            y = np.asarray(QD)[:, j] + n * offset
            lab = st.label + (f" + {n * offset:g} rad/s" if offset and n else "")
            for ax in row:
                handles += ax.plot(t, y, color=st.color, ls=st.ls, lw=1.0, label=lab)
            ok = np.flatnonzero(np.isfinite(y))
            last.append(y[ok[-1]] if ok.size else 0.0)
        _rate_failures(row, t, runs, j, offset, failures, handles)
        _rate_stops(row, t, runs, j, offset, stops, handles)
        _event_lines(row, notes, handles)
        _rate_limits(row, t, wins, runs, j, offset, clip, floor)
        if clip is not None:  # say how far a cut curve goes
            _cut_peaks(row, t, runs, j, clip)
        if qd_max is not None:
            _velocity_limit(row, float(np.asarray(qd_max)[j]), handles)
        row[0].set_ylabel(f"({'abcdefghij'[j]}) ω{j + 1} (rad/s)")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    if clip is not None:
        fig.text(0.995, 0.995, f"frame cut at ±{clip:.2g} rad/s", ha="right", va="top",
                 fontsize=7)
    _legend(fig, handles)
    fig.suptitle(title)
    return _save(fig, path)


def _rate_failures(row, t, runs, j: int, offset: float,
                   failures: Mapping[str, Sequence[float]] | None, handles: list) -> None:
    """✕ at each run's first failure on joint j's curve (the last valid values around it)."""
    for n, name in enumerate(runs):
        fl = (failures or {}).get(name, [])
        if fl:
            y = np.asarray(runs[name])[:, j]
            ok = np.isfinite(y)  # ✕ on the curve: the last valid values around the failure
            yv = [(float(np.interp(fl[0], t[ok], y[ok])) if ok.any() else 0.0)
                  + n * offset] * len(row)
            _mark_failures(row, name, {name: fl}, yv, handles)


def _rate_stops(row, t, runs, j: int, offset: float, stops: Mapping[str, Stop] | None,
                handles: list) -> None:
    """■ / ◆ at each run's halt or refusal on joint j's curve (0 where no rate is left)."""
    for n, name in enumerate(runs):
        if name in (stops or {}):
            y = np.asarray(runs[name])[:, j]
            ok = np.isfinite(y)
            yv = [(float(np.interp(stops[name][0], t[ok], y[ok])) if ok.any() else 0.0)
                  + n * offset] * len(row)
            _mark_stops(row, name, stops, yv, handles)


def _event_lines(row, notes: Mapping[str, Sequence[tuple[float, str]]] | None,
                 handles: list) -> None:
    """Labelled vertical lines at each run's events (t in s, text)."""
    for name, evs in (notes or {}).items():
        for te, text in evs:
            for ax in row:
                handles.append(ax.axvline(te, color=style(name).color, ls=(0, (6, 2, 1, 2)),
                                          lw=1.2, label=f"{style(name).label}: {text}"))


def _rate_limits(row, t, wins, runs, j: int, offset: float, clip: float | None,
                 floor: float) -> None:
    """The y-ranges of a row: each zoom column fits its window's data; all cut at ±clip."""
    for c, ax in enumerate(row):
        if c > 0:  # zoom: y-range of the data inside the window
            w = wins[c - 1]
            sel = (t >= w.t0) & (t <= w.t1)
            ys = np.concatenate([np.asarray(QD)[sel, j] + n * offset
                                 for n, QD in enumerate(runs.values())])
            ys = ys[np.isfinite(ys)]
            if ys.size:
                pad = 0.08 * (np.ptp(ys) + 1e-12)
                ax.set_ylim(ys.min() - pad, ys.max() + pad)
        if clip is not None:
            lo, hi = ax.get_ylim()
            ax.set_ylim(max(lo, -clip), min(hi, clip + offset * len(runs)))
        _floor_ylim(ax, floor)


def _cut_peaks(row, t, runs, j: int, clip: float) -> None:
    """Label the peak (rad/s, s) of each curve the ±clip frame cuts."""
    for name, QD in runs.items():
        y = np.asarray(QD)[:, j]
        if np.isfinite(y).any() and np.nanmax(np.abs(y)) > clip:
            k = int(np.nanargmax(np.abs(y)))
            for ax in row:
                lo, hi = ax.get_ylim()
                x0, x1 = ax.get_xlim()
                if x0 <= t[k] <= x1:
                    right = t[k] > x0 + 0.35 * (x1 - x0)
                    ann = ax.annotate(
                        f"{style(name).label}:\npeak {y[k]:+.3g} rad/s\nat {t[k]:.3f} s "
                        "(cut)", (t[k], hi if y[k] > 0 else lo),
                        xytext=(-4 if right else 4, -4 if y[k] > 0 else 4),
                        textcoords="offset points", fontsize=7, color=style(name).color,
                        ha="right" if right else "left",
                        va="top" if y[k] > 0 else "bottom")
                    ann.set_in_layout(False)


def _velocity_limit(row, lim: float, handles: list) -> None:
    """The velocity limit ±lim (rad/s) drawn on a row, or stated when off the frame."""
    lo, hi = row[0].get_ylim()
    if -lim >= lo or lim <= hi:
        for ax in row:
            handles.append(ax.axhline(lim, color="r", ls="--", lw=0.8,
                                      label="velocity limit ±q̇max"))
            ax.axhline(-lim, color="r", ls="--", lw=0.8)
    row[0].text(0.005, 0.97, f"limit ±{lim:.3g} rad/s"
                + ("" if (-lim >= lo or lim <= hi) else " (off the frame)"),
                transform=row[0].transAxes, fontsize=7, va="top", color="r")


#: Closed-loop abort thresholds (m, rad): a run whose pose error exceeds them is stopped.
ABORT = (0.05, 0.5)


def tracking_error_panels(t, runs: Mapping[str, tuple[np.ndarray, np.ndarray]], K, eps,
                          path: Path, title: str,
                          failures: Mapping[str, Sequence[float]] | None = None,
                          notes: Mapping[str, Sequence[tuple[float, str]]] | None = None,
                          abort: tuple[float, float] = ABORT,
                          stops: Mapping[str, Stop] | None = None) -> Path:
    """Fig. 7: position (mm) and orientation (deg) error vs time for each run (log axes), a
    zoom column per singular window, the abort thresholds ``abort`` (m, rad) drawn, each
    failure marked ✕ at its time and each halt (■) or refusal (◆) at its time on the run's
    error, labelled with its reason (``stops``, :data:`Stop`): the run's errors end there.
    """
    t = np.asarray(t)
    wins = singular_windows(t, K, eps)
    fig, axes = _grid(2, wins, row_h=2.8)
    handles: list = _region_handles(K, eps) + _window_handles(wins)
    floor = 1e-6  # log axes: errors below 1e-6 mm / 1e-6 deg are drawn at the floor
    thr = (abort[0] * 1e3, float(np.degrees(abort[1])))
    for r, ax_row in enumerate(axes):
        for ax in ax_row:
            shade_regions(ax, t, K, eps)
            ax.set_yscale("log")
            ax.grid(alpha=0.3)
            handles.append(ax.axhline(thr[r], color="r", ls="--", lw=0.8, label=(
                f"abort threshold ({abort[0] * 1e3:g} mm, {abort[1]:g} rad)")))
        for name, (ep, eo) in runs.items():
            st = style(name)
            y = (np.asarray(ep) * 1e3, np.degrees(np.asarray(eo)))[r]
            for ax in ax_row:
                handles += ax.plot(t, np.maximum(y, floor), color=st.color, ls=st.ls, lw=1.0,
                                   label=st.label)
            fl = (failures or {}).get(name, [])
            if fl:
                _mark_failures(ax_row, name, {name: fl[:1]}, [thr[r]] * len(ax_row), handles)
            if name in (stops or {}):
                ok = np.isfinite(y)
                yv = float(np.interp(stops[name][0], t[ok], y[ok])) if ok.any() else floor
                _mark_stops(ax_row, name, stops, [max(yv, floor)] * len(ax_row), handles)
        for name, evs in (notes or {}).items():
            for te, text in evs:
                for ax in ax_row:
                    handles.append(ax.axvline(te, color=style(name).color, ls=(0, (6, 2, 1, 2)),
                                              lw=1.2, label=f"{style(name).label}: {text}"))
        for ax in ax_row:
            lo, hi = ax.get_ylim()
            ax.set_ylim(max(lo, floor / 2), max(hi, thr[r] * 2))
    axes[0, 0].set_ylabel("position error (mm)")
    axes[0, 0].set_title("(a) position error", fontsize=10)
    axes[1, 0].set_ylabel("orientation error (deg)")
    axes[1, 0].set_title("(b) orientation error", fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    _legend(fig, handles, ncol=3)
    fig.suptitle(title)
    return _save(fig, path)
