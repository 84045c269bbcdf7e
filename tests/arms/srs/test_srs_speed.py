"""The timing module runs and reports every figure (its numbers are in docs/srs.md; timings on a
shared machine are not asserted)."""

from __future__ import annotations

import math

from singav.arms.srs import speed


def test_measure_reports_every_figure():
    r = speed.measure(n_single=200, n_batch=500, repeat=2)
    for name in ("srs", "paper6r"):
        for key in ("call_us", "kernel_us", "row_us", "batch_Mps"):
            v = r[f"{name}_{key}"]
            assert math.isfinite(v) and v > 0, (name, key, v)
        assert abs(r[f"{name}_row_us"] * r[f"{name}_batch_Mps"] - 1.0) < 1e-9  # µs × M/s
    assert r["call_ratio"] == r["srs_call_us"] / r["paper6r_call_us"]


def test_main_prints_the_table(capsys):
    assert speed.main(["--calls", "100", "--rows", "200", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert "iiwa14 EDR" in out and "paper6r EDR" in out and "SRS / paper6r" in out
