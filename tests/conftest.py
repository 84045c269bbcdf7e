"""Shared fixtures: the shipped arms, loaded once per session."""

from __future__ import annotations

import numpy as np
import pytest

import singav

DH_ARMS = ("paper6r", "puma560")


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
    """A random configuration made exactly singular in the named factors ('k1', 'k2', 'k3').

    k2 = 0: th3 = atan2(-d4, a3) (stretched elbow). k1 = 0: with P = a2 + a3 c3 - d4 s3,
    Q = a3 s3 + d4 c3, k1 = a1 + P c2 - Q s2 = a1 + hypot(P, Q) cos(th2 + atan2(Q, P)),
    redrawn while hypot(P, Q) ≤ |a1|.
    k3 = 0: th5 = 0.
    """
    d = arm.dh
    q = arm.random_configurations(1, rng)[0]
    while "k1" in which and np.hypot(d.a2 + d.a3 * np.cos(q[2]) - d.d4 * np.sin(q[2]),
                                     d.a3 * np.sin(q[2]) + d.d4 * np.cos(q[2])) <= abs(d.a1):
        q = arm.random_configurations(1, rng)[0]  # folded so far that k1 = 0 has no solution
    if "k2" in which:
        q[2] = np.arctan2(-d.d4, d.a3)
    if "k1" in which:
        P = d.a2 + d.a3 * np.cos(q[2]) - d.d4 * np.sin(q[2])
        Q = d.a3 * np.sin(q[2]) + d.d4 * np.cos(q[2])
        q[1] = np.arccos(-d.a1 / np.hypot(P, Q)) - np.arctan2(Q, P)
    if "k3" in which:
        q[4] = 0.0
    return q


def configuration_with_factors(arm: singav.Arm, rng: np.random.Generator, k1=None, k2=None,
                               k3=None) -> np.ndarray:
    """A random configuration whose named singular factors take exactly the given values.

    k3 = sin th5; k2 = L cos(th3 - atan2(a3, d4)) with L = hypot(a3, d4);
    k1 = a1 + hypot(P, Q) cos(th2 + atan2(Q, P)) (see :func:`singular_configuration`).
    Factors left as None keep their random value.
    """
    d = arm.dh
    L = np.hypot(d.a3, d.d4)
    for _ in range(1000):
        q = arm.random_configurations(1, rng)[0]
        if k3 is not None:
            q[4] = np.arcsin(k3)
        if k2 is not None:
            q[2] = np.arctan2(d.a3, d.d4) - np.arccos(k2 / L)
        if k1 is not None:
            P = d.a2 + d.a3 * np.cos(q[2]) - d.d4 * np.sin(q[2])
            Q = d.a3 * np.sin(q[2]) + d.d4 * np.cos(q[2])
            c = (k1 - d.a1) / np.hypot(P, Q)
            if abs(c) > 1.0:
                continue
            q[1] = np.arccos(c) - np.arctan2(Q, P)
        return q
    raise RuntimeError("could not place the factors")
