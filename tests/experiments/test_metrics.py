"""singav.experiments.metrics on inputs with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from singav import rotation_zyx
from singav.experiments import metrics


def test_rate_metrics_known_values():
    t = np.arange(5) * 0.1
    QD = np.zeros((5, 6))
    QD[2, 1] = -3.0
    QD[4, 0] = 1.0
    m = metrics.rate_metrics(t, QD)
    assert m["peak_rate"][1] == 3.0 and m["peak_rate_time_s"][1] == pytest.approx(0.2)
    assert m["max_jump"][1] == 3.0 and m["max_peak_acc"] == pytest.approx(30.0)
    assert m["max_peak_rate"] == 3.0


def test_rate_metrics_ignore_failed_rows():
    t = np.arange(4) * 1.0
    QD = np.ones((4, 6))
    QD[1] = np.nan
    QD[3] = 5.0
    m = metrics.rate_metrics(t, QD)
    assert m["max_jump_all"] == 4.0  # only the finite pair (2, 3)


def test_pose_errors():
    R0 = np.repeat(np.eye(3)[None], 2, axis=0)
    R1 = np.stack([np.eye(3), rotation_zyx([0.3, 0.0, 0.0])])
    ep, eo = metrics.pose_errors(R0, np.zeros((2, 3)), R1, np.array([[0, 0, 0], [0, 3e-3, 4e-3]]))
    assert ep == pytest.approx([0.0, 5e-3]) and eo == pytest.approx([0.0, 0.3])
    e = metrics.error_metrics(ep, eo)
    assert e["pos_err_peak_mm"] == pytest.approx(5.0)
    assert e["ori_err_rms_deg"] == pytest.approx(np.degrees(0.3) / np.sqrt(2))


def test_twist_error_split_along_least_singular_direction():
    J = np.repeat(np.diag([1.0, 1, 1, 1, 1, 1e-3])[None], 3, axis=0)
    TW = np.zeros((3, 6))
    QD = np.zeros((3, 6))
    QD[:, 5] = 1.0  # error e = J qd = 1e-3 e6, along u6 = e6
    QD[2, 0] = 2.0  # plus 2 e1 on the last row
    s = metrics.twist_error_split(J, QD, TW)
    assert s["singular"] == pytest.approx([1e-3] * 3) and s["other"] == pytest.approx([0, 0, 2])


def test_region_times_and_finite_tree():
    t = np.arange(11) * 0.1
    K = np.zeros((11, 3)) + 1.0
    K[3:6, 2] = 0.0
    r = metrics.region_times(t, K, (0.5, 0.5, 0.5))
    assert r["time_in_wrist_s"] == pytest.approx(0.3) and r["time_in_elbow_s"] == 0.0
    assert metrics.finite_tree({"a": [1.0, {"b": 2}], "c": "x"})
    assert not metrics.finite_tree({"a": [1.0, {"b": float("nan")}]})
