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
    assert "paper6r" in out and "k2 =" not in out
    assert all(len(line) <= 100 for line in out.splitlines())
    assert main(["robots", "--details"]) == 0
    assert "k2 =" in capsys.readouterr().out


def test_robots_lists_dof_family_and_the_reason():
    """Every catalogue arm: its DOF, its family or "baseline only" with the reason."""
    from singav.cli.robots import listing

    arms = [singav.load(n) for n in singav.robots()]
    lines = listing(arms)
    text = "\n".join(lines)
    assert all(len(line) <= 100 for line in lines)
    for arm in arms:
        row = next(line for line in lines if line.startswith(f"{arm.name} "))
        assert f" {arm.n_joints} " in row
        assert (arm.family.name if arm.family else "baseline only") in row
    assert "reason: puma: serves 6-joint arms, this one has 7" in text
    assert {"panda", "xarm7", "iiwa14", "bravo7"} <= set(singav.robots())
    panda = singav.load("panda")
    assert panda.n_joints == 7 and panda.baseline_only
    assert panda.locked == {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
