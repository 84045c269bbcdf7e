"""The stored scenarios of the redundant arms (panda baseline-only, iiwa14 an SRS arm) and a
run on one: σ_6 along the reference path as built, a reconstruction equal to the stored entry, the
separation shown as not applicable in the tables.

Checked from the STORED poses (singav/data/scenarios.json); the reference paths are tracked on
a coarser sampling (every 10 ms) to keep the file fast.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from singav.experiments import outputs, reconstruct, runner, scenarios
from singav.experiments import trajectory as tr
from singav.experiments.measures import sigma_min
from singav.experiments.reconstruct.redundant import SCENARIOS

NAMES = list(SCENARIOS)


def test_random_lines_refuse_a_baseline_only_arm_by_name():
    import singav
    from singav.experiments.random_lines import random_lines

    with pytest.raises(ValueError, match=r"panda is a baseline-only arm \(puma: serves"):
        random_lines(singav.load("panda"), 1)


def test_every_arm_has_its_six_scenarios():
    assert set(NAMES) <= set(scenarios.names())
    for arm in ("panda", "iiwa"):
        assert {f"{arm}-{k}" for k in ("wrist", "shoulder", "elbow", "wrist-nearmiss",
                                       "wrist-leaving", "teleop")} <= set(NAMES)
    assert {"iiwa-shoulder-nearmiss", "iiwa-elbow-nearmiss"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_the_stored_path_has_the_properties_it_was_built_for(name):
    sc = scenarios.get(name)
    arm = sc.arm()
    assert sc.q0.shape == (arm.n_joints,) == (7,)
    assert arm.baseline_only == (arm.name == "panda")
    assert sc.provenance.startswith("reconstructed")
    # a line tracked every 10 ms; a stream at its own step, checked every 10 ms
    traj = sc.line().sample(10 * sc.dt) if sc.stream is None else sc.trajectory()
    Q = tr.track_ik(arm, traj, sc.q0)
    assert np.all(Q >= arm.q_min) and np.all(Q <= arm.q_max)
    every = 1 if sc.stream is None else 10
    s, t = sigma_min(arm, Q[::every]), traj.t[::every]
    e = sc.expected
    if "sigma6_min_lt" in e:
        assert s.min() < e["sigma6_min_lt"]
    if "sigma6_min_gt" in e:
        assert s.min() > e["sigma6_min_gt"]
    if "sigma6_min_t" in e:
        assert abs(t[np.argmin(s)] - e["sigma6_min_t"]) <= e["sigma6_min_t_tol"]
    if "sigma6_end_lt" in e:
        assert s[-1] < e["sigma6_end_lt"]
    if "sigma6_start_lt" in e:
        assert s[0] < e["sigma6_start_lt"]


@pytest.mark.parametrize("name", ["iiwa-wrist", "panda-teleop"])
def test_reconstruction_gives_the_stored_entry(name):
    stored = json.loads(json.dumps(scenarios._table()[name]))
    rebuilt = json.loads(json.dumps(reconstruct.reconstruct(name)))
    for key in ("x0", "xe", "q0"):
        assert np.allclose(rebuilt[key], stored[key], rtol=0, atol=1e-9), key
    if "stream" in stored:
        assert np.allclose(rebuilt["stream"]["twists"], stored["stream"]["twists"], atol=1e-12)


def test_a_run_on_a_baseline_only_arm_shows_the_separation_as_not_applicable(tmp_path):
    """A short run of the panda's wrist line (0.4 s): the separation rows say "n/a: no arm
    family separates panda (...)" in every table; the measure is σ_6; the figures are written.
    """
    sc = scenarios.get("panda-wrist")
    short = sc._replace(tf=0.4, ts=0.1)
    res = runner.run(short, ["sep-edr", "dls", "task-priority"], progress=False, workers=1)
    s = res.summary
    na = s["methods"]["sep-edr"]["not_applicable"]
    assert na.startswith("n/a: no arm family separates panda (puma: serves 6-joint arms")
    assert "sigma6_min" in s["events"] and res.K_ref.shape == (len(res.t), 1)
    assert s["damping"]["eps"] == [0.05]
    outputs.write_outputs(res, tmp_path)
    md = (tmp_path / "comparison.md").read_text()
    assert "| sep-edr | n/a: no arm family separates panda (puma:" in md
    assert (tmp_path / "fig3_sigma_min.png").is_file()
    assert (tmp_path / "fig4_baselines_joint_rates.png").is_file()
    rows = outputs.table_rows(s)
    assert rows[0][0] == "sep-edr" and all(c == "n/a" for c in rows[0][2:])
    assert all(r[1] != "—" for r in rows[1:])  # the baselines have a path peak rate
    from singav.cli._run_options import compact_table

    text = compact_table(s)  # the terminal summary: one line of reasons, ≤ 100 columns
    assert all(len(line) <= 100 for line in text.splitlines())
    assert "sep-edr: n/a: no arm family separates panda" in text


@pytest.mark.parametrize("name", ["iiwa-shoulder-psi", "iiwa-shoulder-psi-nearmiss"])
def test_the_fixed_psi_shoulder_lines_reach_the_stated_shoulder_factor(name):
    """Poses along the stored line, solved with q0's arm angle and branches (what a solver that
    holds ψ follows): |sin θ2| falls to the stated value (0 at t = 5 s through; 0.041 past),
    from a start inside no damping region of the "paper" preset (|sin θ2| > 0.05).
    """
    from singav.experiments.trajectory import pose_from_coordinates

    sc = scenarios.get(name)
    arm = sc.arm()
    x0, xe = np.array(sc.x0), np.array(sc.xe)
    k = np.array([arm.factors(arm.ik(pose_from_coordinates(x0 + u * (xe - x0)), sc.q0)[0])[0]
                  for u in np.linspace(0.0, 1.0, 201)])
    stated = sc.expected["k_shoulder_fixed_psi_min"]
    assert abs(np.abs(k).min() - stated) < 1e-9 and abs(k[0]) > 0.05
    if stated == 0.0:
        assert np.argmin(np.abs(k)) == 100  # the middle pose, t = 5 s
    else:
        assert 0.02 < stated < 0.05
