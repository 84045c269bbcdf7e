"""Shared fixtures: the shipped arms, loaded once per session."""

from __future__ import annotations

import numpy as np
import pytest

import singav
from singav.arms.robots import DH_ROBOTS as DH_ARMS


@pytest.fixture(scope="session", params=DH_ARMS)
def arm(request) -> singav.Arm:
    return singav.load(request.param)


@pytest.fixture(scope="session")
def paper6r() -> singav.Arm:
    return singav.load("paper6r")


@pytest.fixture(scope="session")
def puma560() -> singav.Arm:
    return singav.load("puma560")


def singular_configuration(arm: singav.Arm, which: str, rng: np.random.Generator) -> np.ndarray:
    """A random configuration made exactly singular in the named factors ('k1', 'k2', 'k3')."""
    zeros = {k: 0.0 for k in ("k1", "k2", "k3") if k in which}
    return configuration_with_factors(arm, rng, **zeros)


def configuration_with_factors(arm: singav.Arm, rng: np.random.Generator, k1=None, k2=None,
                               k3=None) -> np.ndarray:
    """A random configuration whose named singular factors take exactly the given values
    (:func:`singav.kinematics.with_factors` on random draws until reachable)."""
    for _ in range(1000):
        q = singav.kinematics.with_factors(arm.dh, arm.random_configurations(1, rng)[0],
                                           k1=k1, k2=k2, k3=k3)
        if q is not None:
            return q
    raise RuntimeError("could not place the factors")
