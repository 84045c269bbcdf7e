"""The solver registry and the contract every registered solver keeps."""

from __future__ import annotations

import numpy as np
import pytest
from test_baselines_support import BAD_VECTORS

import singav
from singav import baselines

NAMES = ("direct", "dls", "selective", "sdls", "qp", "jparse", "servo")


def test_registry_names():
    assert tuple(baselines.ALL) == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_each_builds_and_satisfies_the_protocol(arm, name):
    s = baselines.ALL[name](arm)
    assert isinstance(s, singav.VelocitySolver)
    assert isinstance(s, baselines.PinocchioSolver)
    assert s.name == name and s.arm is arm
    q = arm.random_configurations(1, 0)[0]
    qd = s.joint_velocity(q, 0.01 * np.ones(6))
    assert qd.shape == (6,) and qd.dtype == np.float64 and np.all(np.isfinite(qd))
    assert repr(s).startswith(type(s).__name__)


@pytest.mark.parametrize("bad", BAD_VECTORS, ids=repr)
@pytest.mark.parametrize("name", baselines.names())
def test_every_registered_solver_refuses_bad_inputs(paper6r, name, bad):
    s = baselines.solvers(paper6r, [name])[name]
    with pytest.raises(ValueError):
        s.joint_velocity(bad, np.zeros(6))
    with pytest.raises(ValueError):
        s.joint_velocity(np.zeros(6), bad)


@pytest.mark.parametrize("name", baselines.names())
def test_every_registered_solver_describes_itself(paper6r, name):
    s = baselines.solvers(paper6r, name)[name]
    d = s.describe()
    assert d and all(isinstance(k, str) for k in d)
    assert isinstance(s.bench_calls, int) and s.bench_calls > 0
    assert s.nominal_call_us > 0


def test_registry_refuses_unknown_names_and_types(paper6r):
    with pytest.raises(ValueError, match="unknown solver"):
        baselines.solvers(paper6r, ["dls", "nope"])
    with pytest.raises(ValueError, match="singav.Arm"):
        baselines.solvers(None)
    with pytest.raises(ValueError, match="names"):
        baselines.solvers(paper6r, 3)
    assert list(baselines.solvers(paper6r, "dls")) == ["dls"]


def test_exports():
    for name in baselines.__all__:
        assert hasattr(baselines, name)
    assert set(baselines.__all__) >= {"DirectInverse", "DLS", "SelectiveDamping", "SDLS",
                                      "CasadiQP", "JParse", "ServoScaling", "ALL"}


def test_singav_registry_includes_the_baselines(paper6r):
    try:
        fac = singav.solver_factories()
    except ImportError as exc:  # the separation solvers live elsewhere
        pytest.skip(f"singav.solver_factories unavailable: {exc}")
    for name in NAMES:
        assert name in fac
    assert isinstance(fac["dls"](paper6r), baselines.DLS)
