"""Every script in examples/ runs (< 60 lines) and writes its picture or page."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = {
    "quickstart.py": "quickstart.png",
    "own_urdf_arm.py": "own_urdf_arm.png",
    "teleoperation.py": "teleoperation.png",
    "animate_run.py": "animation.html",
    "factor_map.py": "factor_map.png",
}

#: The examples comparing solvers in a closed loop: they print singav.experiments.loop_report.
VERDICT = ("quickstart.py", "own_urdf_arm.py", "teleoperation.py")


def test_every_example_is_listed():
    assert sorted(p.name for p in (ROOT / "examples").glob("*.py")) == sorted(EXAMPLES)


@pytest.mark.parametrize("script", sorted(EXAMPLES))
def test_example_runs_and_writes_its_output(script, tmp_path):
    path = ROOT / "examples" / script
    assert len(path.read_text().splitlines()) < 60
    env = {**os.environ, "SINGAV_EXAMPLES_OUT": str(tmp_path), "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    r = subprocess.run([sys.executable, str(path)], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    out = tmp_path / EXAMPLES[script]
    assert f"wrote {out}" in r.stdout
    data = out.read_bytes()
    if out.suffix == ".png":
        assert data.startswith(b"\x89PNG") and len(data) > 10_000
    else:
        assert b"<html" in data[:2000].lower() and len(data) > 100_000
    assert "Traceback" not in r.stderr and "Warning" not in r.stderr, r.stderr
    if script in VERDICT:  # position and orientation error, peak rate vs limit, who wins
        lines = r.stdout.splitlines()
        assert sum(" mm, " in ln and " deg; peak |qd| " in ln and "'s limit; " in ln
                   for ln in lines) >= 2, r.stdout
        assert any(ln.startswith("smallest: position ") and "; orientation " in ln
                   and "; peak rate vs limit " in ln for ln in lines), r.stdout
