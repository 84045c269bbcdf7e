"""The terminal report of a scenario run: the wrist's closest approach of a near miss."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from singav.cli._run_options import WIDTH, print_report
from singav.experiments import runner


@pytest.fixture(scope="module")
def nearmiss():
    return runner.run("paper-nearmiss", ["sep-edr"], progress=False, modes=("along_path",))


def test_wrist_near_miss_report_gives_min_k3(nearmiss, capsys):
    s = nearmiss.summary
    k3 = np.abs(nearmiss.K_ref[:, 2])
    ev = s["events"]
    assert ev["wrist_crossings_s"] == [] and ev["k3_min"] == k3.min() > 0.0
    assert ev["k3_min_at_s"] == nearmiss.t[int(np.argmin(k3))]
    print_report(s, Path("out/x"), 1.0)
    out = capsys.readouterr().out
    text = " ".join(out.split())
    assert f"wrist crossings (θ5 = 0) at none (min |k3| = {k3.min():.3g} at " \
           f"{ev['k3_min_at_s']:.3f} s)" in text
    assert f"paper-nearmiss on {s['robot']} " in text
    assert max(len(line) for line in out.splitlines()) <= WIDTH


def test_a_crossing_path_reports_no_closest_approach(nearmiss, capsys):
    s = {**nearmiss.summary, "events": {**nearmiss.summary["events"],
                                       "wrist_crossings_s": [15.4]}}
    print_report(s, Path("out/x"), 1.0)
    text = " ".join(capsys.readouterr().out.split())
    assert "at 15.400 s; shoulder" in text and "min |k3|" not in text
