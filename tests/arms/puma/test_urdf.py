"""The shipped URDFs are exactly what their DH tables generate."""

from __future__ import annotations

import pytest

import singav
from singav.arms.files import urdf_dir
from singav.arms.puma.robots import DH_ROBOTS, robot_spec
from singav.cli import main as cli_main


@pytest.mark.parametrize("name", DH_ROBOTS)
def test_urdf_regenerates_byte_identical(name, tmp_path):
    assert cli_main(["urdf", "--out", str(tmp_path)]) == 0
    assert (tmp_path / f"{name}.urdf").read_bytes() == (urdf_dir() / f"{name}.urdf").read_bytes()


@pytest.mark.parametrize("name", DH_ROBOTS)
def test_urdf_limits_match_spec(name):
    arm, spec = singav.load(name), robot_spec(name)
    assert arm.model.lowerPositionLimit == pytest.approx(spec.q_min, abs=1e-15)
    assert arm.model.upperPositionLimit == pytest.approx(spec.q_max, abs=1e-15)
    assert arm.model.velocityLimit == pytest.approx(spec.qd_max, abs=1e-15)
    assert arm.model.existFrame("tool")


def test_check_mode_reports_up_to_date():
    assert cli_main(["urdf", "--check"]) == 0


def test_check_mode_detects_stale_file(tmp_path):
    cli_main(["urdf", "--out", str(tmp_path)])
    (tmp_path / "paper6r.urdf").write_text("<robot/>")
    assert cli_main(["urdf", "--out", str(tmp_path), "--check"]) == 1
