"""The registry baselines.ALL and the shared interface of every baseline."""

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


@pytest.mark.parametrize("name", NAMES)
def test_each_refuses_bad_inputs(paper6r, name):
    s = baselines.ALL[name](paper6r)
    for bad in BAD_VECTORS:
        with pytest.raises(ValueError):
            s.joint_velocity(bad, np.zeros(6))
        with pytest.raises(ValueError):
            s.joint_velocity(np.zeros(6), bad)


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
