"""Shared fixtures: the shipped arms, loaded once per session."""

from __future__ import annotations

import pytest

import singav
from singav.arms.puma.robots import DH_ROBOTS as DH_ARMS


@pytest.fixture(scope="session", params=DH_ARMS)
def arm(request) -> singav.Arm:
    return singav.load(request.param)


@pytest.fixture(scope="session")
def paper6r() -> singav.Arm:
    return singav.load("paper6r")


@pytest.fixture(scope="session")
def puma560() -> singav.Arm:
    return singav.load("puma560")


