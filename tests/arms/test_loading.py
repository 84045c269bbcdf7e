"""singav.load / singav.arms.puma.robots and the Arm's attributes."""

from __future__ import annotations

import numpy as np
import pytest

import singav


def test_robots_lists_shipped_arms():
    assert {"paper6r", "puma560"} <= set(singav.robots())


def test_unknown_robot_lists_known():
    with pytest.raises(ValueError, match="paper6r"):
        singav.load("r2d2")


def test_paper6r_table():
    a = singav.load("paper6r")
    d = a.family.dh
    assert (d.a1, d.a2, d.a3, d.d3, d.d4, d.d6) == (0.050, 0.330, 0.035, 0.0, 0.335, 0.0)
    assert a.urdf_path.exists() and a.urdf_path.suffix == ".urdf"
    assert a.q_min.shape == a.q_max.shape == a.qd_max.shape == (6,)
    assert np.all(a.q_min < a.q_max) and np.all(a.qd_max > 0)


def test_puma560_table():
    a = singav.load("puma560")
    d = a.family.dh
    assert (d.a1, d.a2, d.a3, d.d3, d.d4) == (0.0, 0.4318, 0.0203, 0.15005, 0.4318)
    assert np.degrees(a.q_max[0]) == pytest.approx(160.0)


def test_cli_help_and_robots(capsys):
    from singav.cli import main

    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    assert "paper6r" in out and "k2 =" in out
