"""singav.from_dh: an arm from a user's own DH table, against Pinocchio, and its refusals."""

from __future__ import annotations

import math
import os
import stat

import numpy as np
import pytest

import singav
from singav.arms.puma import PumaCoordinateFree, PumaDH
from singav.utils.private_files import private_folder_ok

TABLES = [
    {"a1": 0.1, "a2": 0.5, "a3": 0.05, "d3": 0.1, "d4": 0.45, "d6": 0.08},
    {"a1": 0.0, "a2": 0.3, "a3": -0.04, "d3": -0.12, "d4": 0.6, "d6": 0.0},
    singav.DH(a1=0.2, a2=0.8, a3=0.0, d3=0.0, d4=0.3, d6=-0.05),
]


@pytest.fixture(scope="module", params=range(len(TABLES)))
def custom(request, tmp_path_factory) -> singav.Arm:
    out = tmp_path_factory.mktemp("dh") / "custom.urdf"
    return singav.from_dh(TABLES[request.param], qd_max=[2.0, 2.0, 2.5, 3.0, 3.0, 4.0],
                          name="custom", urdf_out=out)


def test_family_limits_and_written_urdf(custom):
    assert isinstance(custom.family, PumaDH)
    assert custom.urdf_path.name == "custom.urdf" and custom.urdf_path.is_file()
    np.testing.assert_array_equal(custom.q_min, -np.pi * np.ones(6))
    np.testing.assert_array_equal(custom.q_max, np.pi * np.ones(6))
    np.testing.assert_array_equal(custom.qd_max, [2.0, 2.0, 2.5, 3.0, 3.0, 4.0])


def test_fk_and_jacobian_equal_pinocchio(custom):
    rng = np.random.default_rng(1)
    for q in rng.uniform(-np.pi, np.pi, size=(20, 6)):
        np.testing.assert_allclose(custom.fk(q).homogeneous, custom.pin_fk(q).homogeneous,
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(custom.jacobian(q), custom.pin_jacobian(q), rtol=0,
                                   atol=1e-12)


def test_the_written_urdf_loads_as_the_same_arm(custom):
    """from_urdf on the written file: the compiled chain equals the DH closed form."""
    other = singav.from_urdf(custom.urdf_path, "tool")
    assert isinstance(other.family, PumaCoordinateFree)
    np.testing.assert_array_equal(other.qd_max, custom.qd_max)
    rng = np.random.default_rng(2)
    a = singav.SeparationSolver(custom, "edr", params="default")
    b = singav.SeparationSolver(other, "edr", params="default")
    for q in rng.uniform(-np.pi, np.pi, size=(10, 6)):
        np.testing.assert_allclose(other.factors(q), custom.factors(q), rtol=0, atol=1e-12)
        tw = rng.normal(size=6)
        ref = a.joint_velocity(q, tw)
        assert np.linalg.norm(b.joint_velocity(q, tw) - ref) <= 1e-9 * np.linalg.norm(ref)


def test_default_urdf_location_and_limits():
    arm = singav.from_dh(TABLES[0], q_min=[-1] * 6, q_max=[2] * 6)
    assert arm.urdf_path.is_file() and private_folder_ok(arm.urdf_path.parent)
    assert np.all(np.isinf(arm.qd_max))  # no velocity limits given
    np.testing.assert_array_equal(arm.q_min, -np.ones(6))
    with pytest.raises(ValueError, match=r"joint 1 has no velocity limit.*qd_max="):
        singav.SeparationSolver(arm, "edr", params="default")
    assert singav.SeparationSolver(arm, "edr", params="paper").params.name == "paper"


@pytest.mark.parametrize("dh,match", [
    ([0.1, 0.5, 0.0, 0.0, 0.4, 0.0], r"^dh must be a singav.DH or a mapping"),
    ({"a1": 0.1, "a2": 0.5, "a3": 0.0, "d3": 0.0, "d4": 0.4}, r"^dh: missing lengths \['d6'\]"),
    ({**TABLES[0], "d5": 0.1}, r"^dh: unknown keys \['d5'\]"),
    ({**TABLES[0], "a3": "0.1"}, r"^dh\['a3'\] must be a real number"),
    ({**TABLES[0], "d4": True}, r"^dh\['d4'\] must be a real number"),
    ({**TABLES[0], "a2": 0.0}, r"DH.a2 must be > 0"),
    ({**TABLES[0], "d3": math.nan}, r"DH.d3 must be finite"),
])
def test_refuses_bad_tables(dh, match):
    with pytest.raises(ValueError, match=match):
        singav.from_dh(dh)


@pytest.mark.parametrize("kwargs,match", [
    ({"q_min": [0.0] * 5}, r"^q_min must have shape \(6,\)"),
    ({"q_max": [1.0, 1, 1, 1, 1, math.inf]}, r"^q_max must be finite"),
    ({"q_min": [0.0] * 6, "q_max": [1, 1, 0, 1, 1, 1]}, r"^q_min must be < q_max: joint 3"),
    ({"qd_max": [1, 1, 1, 1, 0, 1]}, r"^qd_max must be > 0: joint 5"),
    ({"qd_max": [1, 1, 1, 1, 1, math.nan]}, r"^qd_max must be finite"),
    ({"name": ""}, r"^name must be a non-empty str"),
    ({"name": "a<b"}, r"^name must be a non-empty str"),
    ({"urdf_out": 3}, r"^urdf_out must be a str or os.PathLike"),
    ({"urdf_out": "/nonexistent-dir/x.urdf"}, r"^urdf_out: no directory"),
])
def test_refuses_bad_limits_and_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        singav.from_dh(TABLES[0], **kwargs)


# ------------------------------------------------------------------ the generated URDF's folder
def test_default_urdf_is_written_into_a_private_cache_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("SINGAV_CACHE_DIR", str(tmp_path / "cache"))
    arm = singav.from_dh(TABLES[0])
    assert arm.urdf_path.parent == tmp_path / "cache" / "from-dh"
    for folder in (tmp_path / "cache", tmp_path / "cache" / "from-dh"):
        assert stat.S_IMODE(os.lstat(folder).st_mode) & 0o077 == 0  # nobody else's


def test_a_symlink_planted_at_the_urdf_name_is_replaced_never_written_through(tmp_path,
                                                                              monkeypatch):
    monkeypatch.setenv("SINGAV_CACHE_DIR", str(tmp_path / "cache"))
    arm = singav.from_dh(TABLES[0])
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    arm.urdf_path.unlink()
    arm.urdf_path.symlink_to(victim)  # what another user could plant in a shared folder
    again = singav.from_dh(TABLES[0])
    assert victim.read_text() == "precious"
    assert again.urdf_path == arm.urdf_path and not again.urdf_path.is_symlink()
    assert again.urdf_path.read_text().startswith("<?xml")


def test_a_cache_folder_others_can_write_is_not_used(tmp_path, monkeypatch):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)  # like the old shared $TMPDIR/singav-from-dh
    monkeypatch.setenv("SINGAV_CACHE_DIR", str(shared))
    arm = singav.from_dh(TABLES[0])
    assert shared not in arm.urdf_path.parents and not any(shared.iterdir())
    assert private_folder_ok(arm.urdf_path.parent) and arm.urdf_path.is_file()


def test_a_cache_folder_owned_by_another_user_is_not_used(tmp_path, monkeypatch):
    other = tmp_path / "other"
    other.mkdir(mode=0o700)
    monkeypatch.setenv("SINGAV_CACHE_DIR", str(other))
    if os.geteuid() == 0:
        os.chown(other, 65534, 65534)  # nobody
        arm = singav.from_dh(TABLES[0])
        assert other not in arm.urdf_path.parents and private_folder_ok(arm.urdf_path.parent)
    else:  # the same check, seen from a user who does not own it
        monkeypatch.setattr(os, "geteuid", lambda: os.lstat(other).st_uid + 1)
        assert not private_folder_ok(other)
