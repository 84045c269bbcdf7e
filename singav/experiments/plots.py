"""The paper's figures (2, 3, 4, 6, 7) and the same panels for the baselines (matplotlib, Agg).

Every axis is labelled with its unit; singular regions (|k_i| ≤ ε_i) are shaded in time.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import ArrayLike  # noqa: E402

from singav import reciprocals as R  # noqa: E402
from singav.params import DampingParams  # noqa: E402

REGION_COLOURS = {"shoulder": "#f4d03f", "elbow": "#f5b7b1", "wrist": "#aed6f1"}
REGIONS = ("shoulder", "elbow", "wrist")
LABELS = {"sep-exact": "direct (separated 1/k)", "sep-dr": "DR", "sep-edr": "EDR",
          "sep-dr-dir": "DR, direction variant", "sep-edr-dir": "EDR, direction variant"}


def _intervals(t: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    out = []
    m = np.concatenate([[False], mask, [False]])
    d = np.diff(m.astype(int))
    for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True):
        out.append((float(t[a]), float(t[min(b, len(t)) - 1])))
    return out


def shade_regions(ax, t: ArrayLike, K: ArrayLike, eps: Sequence[float], legend: bool = False):
    """Shade the times where |k_i| ≤ ε_i (one colour per region)."""
    t, K = np.asarray(t), np.asarray(K)
    for i, name in enumerate(REGIONS):
        for j, (a, b) in enumerate(_intervals(t, np.abs(K[:, i]) <= eps[i])):
            ax.axvspan(a, max(b, a + (t[1] - t[0])), color=REGION_COLOURS[name], alpha=0.6,
                       lw=0, label=f"{name} region" if (legend and j == 0) else None)


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig2_error_coefficient(params: DampingParams, path: Path) -> Path:
    """Fig. 2: η(k) of DR and EDR across the singular region, for k2 (mm) and k3."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, i, unit, scale in ((axes[0], 1, "mm", 1e3), (axes[1], 2, "", 1.0)):
        eps, lam0 = params.eps[i], params.lam0[i]
        k = np.linspace(-1.2 * eps, 1.2 * eps, 4001)
        lam = R.schedule(k, eps, lam0)
        ax.plot(k * scale, R.error_coefficient(k, lam, "dr"), label="DR: λ²/(k²+λ²)")
        ax.plot(k * scale, R.error_coefficient(k, lam, "edr"), label="EDR: exp(−k²/λ²)")
        ax.axvspan(-eps * scale, eps * scale, color="#eeeeee", zorder=0, label="|k| ≤ ε")
        ax.set_xlabel(f"k{i + 1} ({unit or '1'})")
        ax.set_ylabel("error coefficient η")
        u = f" {unit}" if unit else ""
        ax.set_title(f"k{i + 1}: ε = {eps * scale:g}{u}, λ0 = {lam0 * scale:g}{u}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 2 — error coefficient η = 1 − kρ (eqs. 22–23, 25, reconstructed)")
    fig.tight_layout()
    return _save(fig, path)


def fig3_singular_factors(t, K, params: DampingParams, path: Path, events=None) -> Path:
    """Fig. 3: (a) forearm factors k1, k2 (mm), (b) wrist factor k3 along the path."""
    t, K = np.asarray(t), np.asarray(K)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax in axes:
        shade_regions(ax, t, K, params.eps, legend=ax is axes[0])
    axes[0].plot(t, K[:, 0] * 1e3, label="k1 (internal)")
    axes[0].plot(t, K[:, 1] * 1e3, label="k2 (boundary)")
    axes[0].set_ylabel("k (mm)")
    axes[0].set_title("(a) forearm singular factors")
    axes[1].plot(t, K[:, 2], color="C2", label="k3 = sin θ5")
    axes[1].set_ylabel("k3 (1)")
    axes[1].set_xlabel("t (s)")
    axes[1].set_title("(b) wrist singular factor")
    if events is not None:
        axes[0].axvline(events["boundary_touch_s"], color="k", ls=":", lw=1)
        for tw in events.get("wrist_crossings_s", []):
            axes[1].axvline(tw, color="k", ls=":", lw=1)
    for ax in axes:
        ax.axhline(0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle("Fig. 3 — singular factors along the path")
    fig.tight_layout()
    return _save(fig, path)


def joint_rate_panels(t, runs: Mapping[str, np.ndarray], K, eps, path: Path, title: str,
                      offset: float = 0.0, clip: float | None = None) -> Path:
    """Six panels (one per joint) of joint rates; run j is shifted up by j·offset (rad/s), as
    the paper's "ω+0.1". Values beyond ±clip (rad/s) are cut at the frame and marked."""
    t = np.asarray(t)
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), sharex=True)
    for j, ax in enumerate(axes.T.ravel()):
        shade_regions(ax, t, K, eps, legend=j == 0)
        for n, (name, QD) in enumerate(runs.items()):
            y = np.asarray(QD)[:, j] + n * offset
            lab = LABELS.get(name, name) + (f" + {n * offset:g}" if offset and n else "")
            ax.plot(t, y, lw=1.0, label=lab)
        if clip is not None:
            lo, hi = ax.get_ylim()
            ax.set_ylim(max(lo, -clip), min(hi, clip + offset * len(runs)))
        ax.set_title(f"({'abcdef'[j]}) joint {j + 1}", fontsize=10)
        ax.set_ylabel("ω (rad/s)")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=7, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def tracking_error_panels(t, runs: Mapping[str, tuple[np.ndarray, np.ndarray]], K, eps,
                          path: Path, title: str) -> Path:
    """Fig. 7: position (mm) and orientation (deg) error vs time for each run."""
    t = np.asarray(t)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax in axes:
        shade_regions(ax, t, K, eps, legend=ax is axes[0])
    floor = 1e-6  # log axes: errors below 1e-6 mm / 1e-6 deg are drawn at the floor
    for name, (ep, eo) in runs.items():
        axes[0].plot(t, np.maximum(np.asarray(ep) * 1e3, floor), lw=1.0,
                     label=LABELS.get(name, name))
        axes[1].plot(t, np.maximum(np.degrees(np.asarray(eo)), floor), lw=1.0,
                     label=LABELS.get(name, name))
    axes[0].set_ylabel("position error (mm)")
    axes[0].set_title("(a) position error")
    axes[1].set_ylabel("orientation error (deg)")
    axes[1].set_title("(b) orientation error")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best", ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)
