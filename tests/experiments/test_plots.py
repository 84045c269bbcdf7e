"""The figures: one palette for every figure, zoom windows, markers, and files worth looking at."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import check_png
from matplotlib.colors import to_hex
from matplotlib.lines import Line2D

from singav.baselines.registry import names as registry_names
from singav.experiments import plots
from singav.params import preset

EPS = preset("paper").eps


def _synthetic(n: int = 2001):
    """A 20 s time base whose k2 touches 0 at 3.3 s and k3 crosses 0 at 15.4 s."""
    t = np.linspace(0.0, 20.0, n)
    K = np.column_stack([0.02 + 0.0 * t, 1e-3 * np.abs(t - 3.3) / 0.3, (15.4 - t) * 0.03])
    rng = np.random.default_rng(0)
    return t, K, rng


def _capture(monkeypatch):
    """Record every figure at save time (instead of writing it) and every style() request."""
    figs, asked = [], []
    real = plots.style

    def spy(name):
        asked.append(name)
        return real(name)

    monkeypatch.setattr(plots, "style", spy)
    monkeypatch.setattr(plots, "_save", lambda fig, path: figs.append(fig) or path)
    return figs, asked


def _solver_lines(fig):
    by_label = {plots.style(n).label: n for n in registry_names()}
    for ax in fig.axes:
        for ln in ax.get_lines():
            base = ln.get_label().split(" + ")[0]
            if base in by_label and ln.get_marker() in ("None", "", None):
                yield by_label[base], ln


def test_every_registry_solver_has_its_own_fixed_style():
    names = registry_names()
    styles = [plots.style(n) for n in names]
    assert len({(s.color, s.ls) for s in styles}) == len(names)
    assert len({s.label for s in styles}) == len(names)
    assert all(plots.style(n) == s for n, s in zip(names, styles, strict=True))  # stable
    assert plots.style("someone-else") == plots.style("someone-else")


def test_rate_and_error_figures_draw_each_solver_in_its_style(monkeypatch, tmp_path):
    """The same solver has the same colour and line style in Figs. 4/6 and 7 and in any
    subset of solvers: every solver curve comes from style()."""
    figs, asked = _capture(monkeypatch)
    t, K, rng = _synthetic()
    sets = [["sep-exact", "sep-dr", "sep-edr"], ["sep-edr", "dls", "qp", "servo"]]
    for names in sets:
        runs = {n: rng.normal(scale=0.1, size=(len(t), 6)) for n in names}
        plots.joint_rate_panels(t, runs, K, EPS, tmp_path / "a.png", "x", offset=0.1, clip=1.0,
                                qd_max=np.full(6, 2.0))
        plots.tracking_error_panels(t, {n: (np.abs(r[:, 0]) * 1e-3, np.abs(r[:, 1]) * 1e-3)
                                        for n, r in runs.items()}, K, EPS, tmp_path / "b.png", "x")
    plots.fig2_error_coefficient(preset("paper"), tmp_path / "c.png")
    assert set(asked) >= {n for s in sets for n in s} | {"sep-dr", "sep-edr"}
    seen = 0
    for fig in figs:
        for name, ln in _solver_lines(fig):
            st = plots.style(name)
            assert to_hex(ln.get_color()) == to_hex(st.color), name
            assert ln.get_linestyle() == Line2D([], [], ls=st.ls).get_linestyle(), name
            seen += 1
    assert seen > 0


def test_windows_cover_the_elbow_touch_and_the_wrist_region():
    t, K, _ = _synthetic(20001)
    w = plots.singular_windows(t, K, EPS)
    assert [x.name for x in w] == ["elbow", "wrist"]
    elbow, wrist = w
    assert abs(elbow.t_min - 3.3) < 2e-3 and elbow.t1 - elbow.t0 >= 0.5 - 2e-3
    inside = t[np.abs(K[:, 2]) <= EPS[2]]
    assert wrist.t0 < inside[0] and wrist.t1 > inside[-1]  # the region and its exits


def test_rate_panels_mark_failures_limits_and_notes(monkeypatch, tmp_path):
    figs, _ = _capture(monkeypatch)
    t, K, rng = _synthetic()
    qd = rng.normal(scale=0.1, size=(len(t), 6))
    qd[1500:] = np.nan
    plots.joint_rate_panels(t, {"sep-exact": qd, "sep-edr": qd * 0.5}, K, EPS,
                            tmp_path / "a.png", "x", clip=0.5, qd_max=np.full(6, 0.3),
                            failures={"sep-exact": [float(t[1500])]},
                            notes={"sep-exact": [(3.3, "branch switch")]})
    fig = figs[-1]
    labels = {ln.get_label() for ax in fig.axes for ln in ax.get_lines()}
    assert any("failed (✕)" in x for x in labels)
    assert "velocity limit ±q̇max" in labels
    assert any("branch switch" in x for x in labels)
    crosses = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_marker() == "x"]
    assert crosses and all(np.isclose(ln.get_xdata()[0], t[1500]) for ln in crosses)
    # every line in the figure is in the legend (no unlabelled marker line)
    legend = {x.get_text() for x in fig.legends[0].get_texts()}
    for ax in fig.axes:
        for ln in ax.get_lines():
            if ln.get_label().startswith("_"):  # the mirrored -limit line shares the entry
                assert to_hex(ln.get_color()) == to_hex("r")
            else:
                assert ln.get_label() in legend


def test_y_range_never_zooms_onto_rounding_noise(monkeypatch, tmp_path):
    figs, _ = _capture(monkeypatch)
    t, K, rng = _synthetic()
    qd = rng.normal(scale=0.1, size=(len(t), 6))
    qd[:, 0] = 1e-9 * rng.normal(size=len(t))  # a joint that does not move
    plots.joint_rate_panels(t, {"sep-edr": qd}, K, EPS, tmp_path / "a.png", "x")
    lo, hi = figs[-1].axes[0].get_ylim()
    assert hi - lo >= 2 * 0.02 * np.abs(qd).max() * (1 - 1e-12)


@pytest.mark.parametrize("name", ["fig4_joint_rates", "fig7_tracking_errors"])
def test_figure_files_are_non_trivial(name, tmp_path):
    t, K, rng = _synthetic()
    runs = {n: rng.normal(scale=0.1, size=(len(t), 6)) for n in ("sep-exact", "sep-edr")}
    p = tmp_path / f"{name}.png"
    if name.startswith("fig4"):
        plots.joint_rate_panels(t, runs, K, EPS, p, "x", offset=0.1)
    else:
        plots.tracking_error_panels(t, {n: (np.abs(r[:, 0]), np.abs(r[:, 1]))
                                        for n, r in runs.items()}, K, EPS, p, "x")
    w, h = check_png(p)
    assert w > h * 0.9  # the zoom columns widen the figure


def test_halts_and_refusals_are_marked_with_their_reason(monkeypatch, tmp_path):
    """A halted or refused run gets its own marker (■, ◆) at its time, labelled with the
    outcome, the time and the reason, in the rate and the error figures."""
    figs, _ = _capture(monkeypatch)
    t, K, rng = _synthetic()
    qd = rng.normal(scale=0.1, size=(len(t), 6))
    halted = np.full_like(qd, np.nan)
    stops = {"servo": (0.0, "halted", "κ = 417 ≥ 30"), "direct": (1.2, "refused", "singular")}
    plots.joint_rate_panels(t, {"servo": halted, "direct": qd}, K, EPS, tmp_path / "a.png",
                            "x", stops=stops)
    plots.tracking_error_panels(t, {"servo": (np.full(len(t), np.nan),) * 2,
                                    "direct": (np.abs(qd[:, 0]), np.abs(qd[:, 1]))}, K, EPS,
                                tmp_path / "b.png", "x", stops=stops)
    for fig in figs[-2:]:
        lines = [ln for ax in fig.axes for ln in ax.get_lines()]
        labels = {ln.get_label() for ln in lines}
        assert any("halted at 0 s (κ = 417 ≥ 30) ■" in x for x in labels), labels
        assert any("refused at 1.2 s (singular) ◆" in x for x in labels)
        squares = [ln for ln in lines if ln.get_marker() == "s"]
        assert squares and all(ln.get_xdata()[0] == 0.0 for ln in squares)


def test_fig3_draws_sigma6_and_kappa_with_the_package_default_thresholds(monkeypatch, tmp_path):
    """With the singular values, Fig. 3 gets a third row: σ6 and κ = σ1/σ6 of J (log axes,
    clipped at 1e-6 and 1e6 where the path meets an exact singularity) and the thresholds of
    DLS (ε = 0.05) and Servo (κ = 17, 30), each labelled a package default."""
    figs, _ = _capture(monkeypatch)
    t, K, _ = _synthetic()
    S = np.column_stack([np.full_like(t, 1.5)] + [np.full_like(t, 0.5)] * 4
                        + [np.abs(t - 15.4) * 1e-3])  # σ6 = 0 exactly at one sample
    plots.fig3_singular_factors(t, K, preset("paper"), tmp_path / "f.png", sigma=S)
    plots.fig3_singular_factors(t, K, preset("paper"), tmp_path / "g.png")
    with_s, without = figs
    assert len(with_s.axes) > len(without.axes)
    lines = {ln.get_label(): ln for ax in with_s.axes for ln in ax.get_lines()}
    s6 = next(ln for k, ln in lines.items() if k.startswith("σ6 of J"))
    kap = next(ln for k, ln in lines.items() if k.startswith("κ = σ1/σ6"))
    np.testing.assert_allclose(s6.get_ydata(), np.maximum(S[:, -1], plots.SIGMA_SHOWN))
    np.testing.assert_allclose(kap.get_ydata(), np.minimum(S[:, 0] / np.maximum(
        S[:, -1], 1e-300), plots.KAPPA_SHOWN))
    assert s6.axes.get_yscale() == "log" and kap.axes.get_yscale() == "log"
    marks = [k for k in lines if "package default" in k]
    assert any("DLS ε = 0.05" in k for k in marks)
    assert any("κ = 17" in k for k in marks) and any("κ = 30" in k for k in marks)
