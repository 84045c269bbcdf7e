"""``singav robots --details``: factors at poses within each arm's joint limits."""

from __future__ import annotations

import re

import numpy as np
import pytest

import singav
from singav.cli import main
from singav.cli.robots import DEFAULT_Q, WIDTH, pose_within_limits

SIX = [n for n in singav.robots()
       if singav.load(n).family is not None and singav.load(n).n_joints == 6]


@pytest.mark.parametrize("name", SIX)
def test_default_pose_is_within_the_limits(name):
    arm = singav.load(name)
    q, changed = pose_within_limits(DEFAULT_Q, arm.q_min, arm.q_max)
    assert np.all((arm.q_min <= q) & (q <= arm.q_max))
    outside = [i for i, v in enumerate(DEFAULT_Q) if not arm.q_min[i] <= v <= arm.q_max[i]]
    assert changed == outside
    keep = [i for i in range(6) if i not in outside]
    assert np.array_equal(q[keep], np.array(DEFAULT_Q)[keep])
    if name in ("jaco2", "z1"):  # their limits exclude the default pose
        assert outside


def test_whole_turn_is_preferred_to_clipping():
    q, changed = pose_within_limits([-3.0, 0.5], [0.0, 0.0], [2 * np.pi, 1.0])
    assert changed == [0] and q[0] == pytest.approx(2 * np.pi - 3.0) and q[1] == 0.5
    q, _ = pose_within_limits([2.0], [0.0], [1.0])
    assert q[0] == pytest.approx(0.9)  # clipped, 10 % of the range off the limit


def test_details_print_factors_at_poses_within_limits(capsys):
    assert main(["robots", "--details"]) == 0
    out = capsys.readouterr().out
    blocks = re.split(r"\n(?=\S+: )", out.split("\n", 1)[1])
    seen = set()
    for b in blocks:
        name = b.split(":", 1)[0]
        m = re.search(r"at q = \[([^\]]*)\]", b)
        if name not in SIX or m is None:
            continue
        arm, q = singav.load(name), np.array(m.group(1).split(), dtype=float)
        assert np.all((arm.q_min - 1e-3 <= q) & (q <= arm.q_max + 1e-3)), (name, q)
        k = re.search(r"k1 = (\S+) m, k2 = (\S+) m, k3 = (\S+)", b)
        np.testing.assert_allclose([float(x) for x in k.groups()], arm.factors(q), atol=2e-3)
        seen.add(name)
    assert seen == set(SIX)
    assert "joint(s) 2 brought within the limits" in " ".join(out.split())
    long = [ln for ln in out.splitlines() if len(ln) > WIDTH and not ln.startswith("  file: ")]
    assert long == []


def test_a_given_pose_outside_the_limits_is_named(capsys):
    assert main(["robots", "--urdf", str(singav.robot_urdf("z1").path), "--tool",
                 "gripperStator", "--details", "--q", "0.3", "-0.8", "0.6", "0.4", "0.7",
                 "-0.2"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "(outside the joint limits at joint(s) 2, 3)" in out


def test_seven_joint_family_arm_prints_its_factors_within_limits(capsys):
    """The SRS arm's details: the default pose padded with joint 7 at 0, within its limits,
    and the three factors of its family (dimensionless sines) as ``arm.factors`` gives them."""
    assert main(["robots", "--details"]) == 0
    block = next(b for b in re.split(r"\n(?=\S+: )", capsys.readouterr().out)
                 if b.startswith("iiwa14:"))
    arm = singav.load("iiwa14")
    q = np.array(re.search(r"at q = \[([^\]]*)\]", block).group(1).split(), dtype=float)
    assert q.shape == (7,) and np.all((arm.q_min <= q) & (q <= arm.q_max))
    k = re.search(r"k1 = (\S+), k2 = (\S+), k3 = (\S+)", block)
    np.testing.assert_allclose([float(x) for x in k.groups()], arm.factors(q), atol=2e-4)
