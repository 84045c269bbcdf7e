"""singav.arms.singular: configurations on a chosen singular surface, by bisection."""

from __future__ import annotations

import numpy as np
import pytest

import singav
from singav.arms import singular as S


def test_generic_placement_reaches_the_targets():
    jaco2 = singav.load("jaco2")
    rng = np.random.default_rng(2)
    dep = S.factor_dependence(jaco2, rng)
    plan = S.placement_plan(dep)
    assert sorted(i for i, _ in plan) == [0, 1, 2]
    placed: list[int] = []
    for i, j in plan:  # the joint of each factor moves none placed before it
        assert dep[i, j] and not dep[placed, j].any()
        placed.append(i)
    q0 = jaco2.random_configurations(1, rng)[0]
    for i, j in plan:
        for target in (0.0, 1e-6, -1e-3):
            q = S.bisect_factor(jaco2, q0, i, j, target, rng)
            if q is None:
                continue
            assert abs(jaco2.factors(q)[i] - target) < 1e-12
            assert np.array_equal(np.delete(q, j), np.delete(q0, j))


def test_placement_plan_refuses_an_unplaceable_factor():
    dep = np.zeros((3, 6), dtype=bool)
    dep[0, 1] = dep[1, 1] = dep[2, 4] = True  # k1 and k2 move with joint 2 only
    with pytest.raises(ValueError, match="cannot be placed"):
        S.placement_plan(dep)
