"""What the paper scenario must show (issue: reproduce the paper's simulation and experiment)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import check_png

from singav.baselines.registry import solvers
from singav.experiments import load_runs, outputs, runner, scenarios, stored_runs
from singav.experiments.simulate import along_path
from singav.experiments.trajectory import track_ik
from singav.params import preset

TRIO = ["sep-exact", "sep-dr", "sep-edr"]
EPS = np.array(preset("paper").eps)


@pytest.fixture(scope="module")
def res():
    return runner.run("paper", TRIO + ["sep-edr-dir", "dls", "sdls", "servo"], progress=False,
                      params="paper")


def _inside(res):
    return np.abs(res.K_ref) <= EPS


def test_sigma6_kappa_and_each_methods_own_region_along_the_path(res, tmp_path):
    """σ6 and κ of J along the path in the events (from J's SVD at every sample); each
    method's share of the path inside its own region: the separation's factor regions (the
    samples with some |k_i| ≤ ε_i), DLS / selective σ6 < ε, J-PARSE σ6 ≤ γ σ1, Servo κ > κ_low;
    none for the exact inverse and SDLS; the table shows them in %."""
    ev = res.summary["events"]
    S = res.sigma_ref
    s6, kappa = S[:, -1], S[:, 0] / np.maximum(S[:, -1], 1e-300)
    assert ev["sigma6_min"] == pytest.approx(s6.min(), abs=1e-18)
    assert ev["sigma6_max"] == pytest.approx(s6.max(), rel=1e-12) and ev["sigma6_max"] < 0.05
    assert ev["kappa_q0"] == pytest.approx(kappa[0], rel=1e-12) and ev["kappa_min"] > 30
    m = res.summary["methods"]
    inside = _inside(res).any(axis=1).mean()
    assert 0 < inside < 1
    for name in ("sep-dr", "sep-edr", "sep-edr-dir"):
        assert m[name]["own_region"]["share"] == pytest.approx(inside, rel=1e-12)
    for name in ("dls", "servo"):  # the package defaults' thresholds cover the whole path
        assert m[name]["own_region"]["share"] == 1.0
    assert "own_region" not in m["sep-exact"] and "own_region" not in m["sdls"]
    outputs.write_outputs(res, tmp_path)
    head = [h for h, _ in outputs.COLUMNS]
    rows = {r[0]: r for r in outputs.table_rows(res.summary)}
    col = head.index("path in own region (%)")
    assert rows["dls"][col] == "100" and rows["sep-exact"][col] == "none"
    assert float(rows["sep-edr"][col]) == pytest.approx(100 * inside, rel=1e-3)


def test_events_at_the_papers_times(res):
    ev = res.summary["events"]
    assert abs(ev["boundary_touch_s"] - 3.30) <= 0.05 and abs(ev["boundary_k2_m"]) <= 1e-5
    assert len(ev["wrist_crossings_s"]) == 1 and abs(ev["wrist_cross_s"] - 15.40) <= 0.05
    assert ev["k1_min_m"] > EPS[0]


def test_outside_regions_direct_dr_edr_coincide(res):
    out = ~_inside(res).any(axis=1)
    d = res.path_runs["sep-exact"].QD[out]
    for n in ("sep-dr", "sep-edr"):
        assert np.nanmax(np.abs(res.path_runs[n].QD[out] - d)) <= 1e-9


def _jumps(QD, mask):
    d = np.abs(np.diff(QD, axis=0))
    m = mask[1:] | mask[:-1]
    return np.nanmax(d[m], axis=0)


def test_direct_jumps_at_the_boundary_in_joints_2_3_5_and_4_6(res):
    ins = _inside(res)
    out = ~ins.any(axis=1)
    direct = res.path_runs["sep-exact"].QD
    base = _jumps(direct, out)  # the path's own sample-to-sample change outside the regions
    elbow = _jumps(direct, ins[:, 1])
    for j in (1, 2, 4):  # joints 2, 3, 5
        assert elbow[j] > 30 * base[j]
    for j in (3, 5):  # joints 4, 6
        assert elbow[j] > 10 * base[j]
    for n in ("sep-dr", "sep-edr"):
        assert np.all(_jumps(res.path_runs[n].QD, ins[:, 1]) < 0.05 * elbow.max())


def test_direct_wrist_crossing_of_the_reconstructed_path_is_smooth(res):
    """Recorded as it is (unlike the paper's Fig. 4): on a smooth pose path through θ5 = 0 the
    exact joint path is smooth (θ4 follows the path's tangent), so J⁻¹ẋ shows no jump there;
    only the sample at θ5 = 0 exactly is singular (the direct inverse refuses it).
    docs/reproduction.md discusses this."""
    run = res.path_runs["sep-exact"]
    ins = _inside(res)
    out = ~ins.any(axis=1)
    refused = run.times_of("refused")
    assert not run.failed.any() and len(refused) == 1 and abs(refused[0] - 15.4) < 1e-9
    assert np.all(_jumps(run.QD, ins[:, 2]) <= 2 * _jumps(run.QD, out) + 1e-12)


def test_damped_rates_within_derived_bound(res):
    sv = solvers(scenarios.get("paper").arm(), ["sep-dr", "sep-edr", "sep-edr-dir"],
                 params="paper")
    tw = scenarios.get("paper").trajectory().twist
    for n, s in sv.items():
        QD = res.path_runs[n].QD
        B = np.array([s.rate_bound(x) for x in tw[::50]])
        assert np.all(np.abs(QD[::50]) <= B)


def test_damped_jumps_shrink_with_the_step_while_the_direct_jump_does_not():
    """Continuity made measurable: a solver continuous along the path has sample-to-sample
    jumps O(dt) (quartering dt quarters them); the direct inverse's jump at the boundary
    touch is a discontinuity of q̇ (O(1), dt-independent)."""
    sc = scenarios.get("paper")
    arm = sc.arm()
    line = sc.line()
    traj0 = line.at(np.linspace(0.0, 2.9, 2901))
    q_start = track_ik(arm, traj0, sc.q0)[-1]
    sv = solvers(arm, TRIO, params="paper")
    ratios = {}
    for name, s in sv.items():
        j = []
        for dt in (1e-3, 2.5e-4):
            t = np.arange(2.9, 3.7 + dt / 2, dt)
            traj = line.at(t)
            Q = track_ik(arm, traj, q_start)
            j.append(np.nanmax(np.abs(np.diff(along_path(s, traj, Q).QD, axis=0))))
        ratios[name] = j[1] / j[0]
    assert ratios["sep-exact"] > 0.7
    assert ratios["sep-dr"] < 0.35 and ratios["sep-edr"] < 0.35


def test_edr_loses_less_accuracy_than_dr(res):
    m = res.summary["methods"]
    for key in ("wrist_region_twist_err_ang_rms_deg_s", "elbow_region_twist_err_lin_rms_mm_s"):
        assert m["sep-edr"]["along_path"][key] < m["sep-dr"]["along_path"][key]
    assert (m["sep-edr"]["closed_loop"]["wrist_region_ori_err_rms_deg"]
            < m["sep-dr"]["closed_loop"]["wrist_region_ori_err_rms_deg"])


def test_direction_variant_keeps_the_elbow_more_accurate(res):
    m = res.summary["methods"]
    key = "elbow_region_twist_err_lin_rms_mm_s"
    assert m["sep-edr-dir"]["along_path"][key] < 0.2 * m["sep-edr"]["along_path"][key]


def test_closed_loop_edr_tracks_the_whole_path(res):
    r = res.loop_runs["sep-edr"]
    assert r.failed_at is None
    assert np.all(np.isfinite(r.QD)) and np.all(np.abs(r.QD) <= r.Q.shape[1] * 10)
    m = res.summary["methods"]["sep-edr"]["closed_loop"]
    assert m["pos_err_peak_mm"] < 0.1 and m["ori_err_peak_deg"] < 1.0


def test_summary_is_finite_json_with_required_fields(res, tmp_path):
    s = outputs.write_outputs(res, tmp_path)
    d = json.loads((tmp_path / "summary.json").read_text())
    assert d == json.loads(json.dumps(s))
    assert d["robot"] == "paper6r"
    for k in ("x0", "xe", "tf", "ts", "dt"):
        assert k in d["scenario"]
    assert len(d["q0"]) == 6 and {"boundary_touch_s", "wrist_cross_s"} <= set(d["events"])
    for name in TRIO:
        assert {"along_path", "closed_loop"} <= set(d["methods"][name])
    for f in ("comparison.md", "comparison.csv"):
        assert (tmp_path / f).stat().st_size > 300
    for f in ("fig2_error_coefficient", "fig3_singular_factors", "fig4_joint_rates",
              "fig6_closed_loop_rates", "fig7_tracking_errors", "fig4_baselines_joint_rates",
              "fig6_baselines_closed_loop_rates", "fig7_baselines_tracking_errors"):
        check_png(tmp_path / f"{f}.png")
    assert "| sep-edr |" in (tmp_path / "comparison.md").read_text()
    assert d["damping"]["preset"] == "paper"  # the paper's figures keep the paper's preset


def test_runs_npz_round_trip(res, tmp_path):
    """runs.npz holds every run's time series; load_runs gives back the same arrays."""
    path = stored_runs.write_runs(res, tmp_path / "runs.npz")
    back = load_runs(path)
    assert np.array_equal(back.t, res.t) and np.array_equal(back.q_ref, res.Q_ref)
    assert back.meta["scenario"] == "paper" and back.meta["damping"]["preset"] == "paper"
    for name, r in res.path_runs.items():
        b = back.runs["along_path"][name]
        assert set(b) == {*stored_runs.RUN_KEYS, "outcome"}
        assert np.array_equal(b["qd"], r.QD, equal_nan=True)
        assert np.array_equal(b["failed"], r.no_rates)
        assert np.array_equal(b["outcome"], r.outcome)
        assert np.array_equal(b["factors"], res.K_ref)
    for name, r in res.loop_runs.items():
        b = back.runs["closed_loop"][name]
        for key, want in (("q", r.Q), ("qd", r.QD), ("lin_err", r.pos_err),
                          ("ang_err", r.ori_err)):
            assert np.array_equal(b[key], want, equal_nan=True), (name, key)
    arm = scenarios.get("paper").arm()
    b = back.runs["closed_loop"]["sep-edr"]
    i = len(res.t) // 3
    assert np.allclose(b["factors"][i], arm.factors(b["q"][i]), rtol=0, atol=1e-15)
    lam = b["damping"]
    inside = np.abs(b["factors"]) <= EPS
    assert np.all(lam[~inside] == 0) and np.all(lam[inside] > 0)
    assert np.all(np.isnan(back.runs["closed_loop"]["dls"]["damping"]))
    # along the path the twist error is |J q̇ − ẋ|: zero outside the regions for EDR
    out = ~_inside(res).any(axis=1)
    assert np.nanmax(back.runs["along_path"]["sep-edr"]["lin_err"][out]) < 1e-12
    with pytest.raises(ValueError, match="path"):
        load_runs(tmp_path / "nope.npz")
    np.savez(tmp_path / "other.npz", t=res.t)
    with pytest.raises(ValueError, match="path"):
        load_runs(tmp_path / "other.npz")


def test_closed_loop_direct_elbow_branch_switch_is_found(res):
    """The direct inverse crosses k2 = 0 at the boundary touch in closed loop and stays on the
    other elbow branch (docs/reproduction.md); the separated DR and EDR keep the branch."""
    sw = outputs.branch_switches(res)
    assert not {"sep-dr", "sep-edr", "sep-edr-dir"} & set(sw)
    (te, text), = sw["sep-exact"]
    assert abs(te - 3.30) <= 0.02 and "elbow" in text and "k2 < 0" in text


def test_nearmiss_wrist_peaks_direct_spikes_and_edr_within_bound(tmp_path):
    """paper-nearmiss (paper preset, along the path): the direct inverse's peak |q̇4|, |q̇6| are
    at least 10x EDR's and hundreds of times the path's nominal rate; DR and EDR stay within
    rate_bound() at every sample."""
    nm = runner.run("paper-nearmiss", ["sep-exact", "sep-dr", "sep-edr"], progress=False,
                    modes=("along_path",), params="paper")
    peaks = stored_runs.wrist_peaks(load_runs(stored_runs.write_runs(nm, tmp_path / "r.npz")))
    d, e = peaks["sep-exact"], peaks["sep-edr"]
    for j in ("4", "6"):
        assert d[f"peak_qd{j}_rad_s"] >= 10 * e[f"peak_qd{j}_rad_s"]
        assert d[f"peak_qd{j}_over_nominal"] > 100
    for n in ("sep-dr", "sep-edr"):
        assert peaks[n]["within_rate_bound"] and peaks[n]["max_share_of_rate_bound"] <= 1.0


def test_a_halted_solver_is_reported_halted_not_as_tracking_error(res, tmp_path):
    """Servo halts at t = 0 (κ(q0) ≈ 417 ≥ 30, MoveIt's hard stop): the closed loop stops
    there with no error numbers, along the path every sample is halted; the summary, the
    table and the terminal summary say so, with the reason."""
    m = res.summary["methods"]["servo"]
    loop = m["closed_loop"]
    assert loop["outcome"] == "halted" and loop["outcome_at_s"] == 0.0
    assert loop["outcome_reason"] == "κ = 417 ≥ 30" and "failed_at_s" not in loop
    assert "pos_err_peak_mm" not in loop and "max_peak_rate" not in loop
    path = m["along_path"]
    assert path["outcome"] == "halted" and path["halted_samples"] == len(res.t)
    assert path["halt_reason"] == "κ = 417 ≥ 30" and "twist_err_lin_rms_mm_s" not in path
    outputs.write_outputs(res, tmp_path)
    row = next(line for line in (tmp_path / "comparison.md").read_text().splitlines()
               if line.startswith("| servo |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    head = [h for h, _ in outputs.COLUMNS]
    assert cells[head.index("loop: outcome")] == "halted at 0 s (κ = 417 ≥ 30)"
    assert cells[head.index("loop: pos err peak (mm)")] == "halted at 0 s (κ = 417 ≥ 30)"
    assert cells[head.index("path: outcome")].startswith("halted at 0 s (κ = 417 ≥ 30)")
    assert res.loop_runs["servo"].n_ok == 0 and res.loop_runs["servo"].compiled


def test_sdls_steps_at_the_control_period_and_tracks_the_paper_path(res):
    """One SDLS step per control period (dt = the loop's 1 ms, the path's 1 ms samples):
    Buss & Kim's γ_max per step; the closed loop tracks the whole paper path to < 1 mm."""
    m = res.summary["methods"]["sdls"]
    assert m["parameters"]["dt"] == 1e-3 and "parameters_closed_loop" not in m
    assert m["closed_loop"]["outcome"] == "tracked"
    assert m["closed_loop"]["pos_err_peak_mm"] < 1.0
