"""What the paper scenario must show (issue: reproduce the paper's simulation and experiment)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from singav.baselines.registry import solvers

from singav.experiments import runner as experiment
from singav.experiments import scenarios
from singav.experiments.simulate import along_path
from singav.experiments.trajectory import track_ik
from singav.params import preset

TRIO = ["sep-exact", "sep-dr", "sep-edr"]
EPS = np.array(preset("paper").eps)


@pytest.fixture(scope="module")
def res():
    return experiment.run("paper", TRIO + ["sep-edr-dir", "dls"], progress=False)


def _inside(res):
    return np.abs(res.K_ref) <= EPS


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
    only the sample at θ5 = 0 exactly is singular (the direct inverse raises).
    docs/reproduction.md discusses this."""
    run = res.path_runs["sep-exact"]
    ins = _inside(res)
    out = ~ins.any(axis=1)
    assert run.failed.sum() == 1 and abs(run.failed_times[0] - 15.4) < 1e-9
    assert np.all(_jumps(run.QD, ins[:, 2]) <= 2 * _jumps(run.QD, out) + 1e-12)


def test_damped_rates_within_derived_bound(res):
    sv = solvers(scenarios.get("paper").arm(), ["sep-dr", "sep-edr", "sep-edr-dir"])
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
    sv = solvers(arm, TRIO)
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
    s = experiment.write_outputs(res, tmp_path)
    d = json.loads((tmp_path / "summary.json").read_text())
    assert d == json.loads(json.dumps(s))
    assert d["robot"] == "paper6r"
    for k in ("x0", "xe", "tf", "ts", "dt"):
        assert k in d["scenario"]
    assert len(d["q0"]) == 6 and {"boundary_touch_s", "wrist_cross_s"} <= set(d["events"])
    for name in TRIO:
        assert {"along_path", "closed_loop"} <= set(d["methods"][name])
    for f in ("fig2_error_coefficient.png", "fig3_singular_factors.png", "fig4_joint_rates.png",
              "fig6_closed_loop_rates.png", "fig7_tracking_errors.png", "comparison.md",
              "comparison.csv", "fig4_baselines_joint_rates.png"):
        assert (tmp_path / f).stat().st_size > 300
    assert "| sep-edr |" in (tmp_path / "comparison.md").read_text()
