"""singav.experiments.loop_report: errors, peak rate vs limit, and who wins which."""

from __future__ import annotations

import numpy as np
import pytest

import singav
from singav.experiments import closed_loop, line_through
from singav.experiments.loop_report import TIE_RTOL, report, score, winners


@pytest.fixture(scope="module")
def runs():
    arm = singav.load("paper6r")
    sl = line_through(arm, [0.3, -0.8, 0.6, 0.4, 0.0, -0.2], miss=0.002, tf=2.0, ts=0.5)
    return arm, {n: closed_loop(s, sl.line, sl.q0, dt=1e-2)
                 for n, s in singav.solvers(arm, ["sep-exact", "sep-edr", "dls"]).items()}


def test_score_is_the_runs_own_peaks(runs):
    arm, rs = runs
    for name, run in rs.items():
        s = score(run, arm.qd_max)
        assert s.name == name and s.outcome == "tracked"
        assert s.pos_err_max == run.pos_err.max() and s.ori_err_max == run.ori_err.max()
        share = np.abs(run.QD).max(axis=0) / arm.qd_max
        assert s.peak_share == share.max() and s.peak_joint == int(np.argmax(share)) + 1
        assert s.peak_rate == np.abs(run.QD).max()


def test_winners_are_the_smallest_tracked_values_with_ties(runs):
    arm, rs = runs
    scores = [score(r, arm.qd_max) for r in rs.values()]
    won = winners(scores)
    for key in ("pos_err_max", "ori_err_max", "peak_share"):
        best = min(getattr(s, key) for s in scores)
        assert won[key] == [s.name for s in scores
                            if getattr(s, key) - best <= 1e-12 + TIE_RTOL * best]
    # DLS damps every direction, so near the wrist it pays in position (the separation only
    # in the wrist's lost rotation)
    assert "dls" not in won["pos_err_max"]
    halted = scores[0]._replace(outcome="halted at 1.000 s", pos_err_max=0.0, ori_err_max=0.0,
                                peak_share=0.0)
    assert halted.name not in sum(winners([halted, *scores[1:]]).values(), [])


def test_report_names_each_measure_and_its_winner(runs):
    arm, rs = runs
    text = report(rs, arm.qd_max)
    lines = text.splitlines()
    assert len(lines) == len(rs) + 1
    won = winners([score(r, arm.qd_max) for r in rs.values()])
    assert lines[-1] == ("smallest: position " + " = ".join(won["pos_err_max"])
                         + "; orientation " + " = ".join(won["ori_err_max"])
                         + "; peak rate vs limit " + " = ".join(won["peak_share"]))
    for name, line in zip(rs, lines, strict=False):
        s = score(rs[name], arm.qd_max)
        assert line.startswith(name) and f"{np.degrees(s.ori_err_max):.4g} deg" in line
        assert f"{s.peak_share:.0%} of joint {s.peak_joint}'s limit" in line


def test_bad_limits_are_refused(runs):
    arm, rs = runs
    with pytest.raises(ValueError, match="qd_max"):
        score(rs["dls"], np.zeros(6))
    with pytest.raises(ValueError, match="qd_max"):
        score(rs["dls"], np.ones(5))
