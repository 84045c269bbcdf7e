"""Configurations on a chosen singular surface of any arm, by bisection on one joint.

The default of :meth:`singav.arms.family.ArmFamily.configuration_with_factors`
(:func:`place_factors`), and used by ``singav stress`` (near-singular samples of arms without
closed forms) and by :func:`singav.experiments.random_lines.random_lines` (random lines through
singular configurations of such arms). Families with the inverse of their factors in closed
form (the PUMA DH family: eq. 14 inverted) override the default.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from singav import _validate

if TYPE_CHECKING:
    from singav.arms.arm import Arm


def factor_dependence(arm: Arm, rng: np.random.Generator, step: float = 1e-3,
                      ) -> np.ndarray:
    """(3, n) booleans: whether factor k_i changes with joint j (finite differences at eight
    random configurations; a change above 1e-9 in the factor's unit counts).
    """
    n = arm.n_joints
    dep = np.zeros((3, n), dtype=bool)
    for q in arm.random_configurations(8, rng):
        k0 = arm.factors(q)
        for j in range(n):
            dq = q.copy()
            dq[j] += step
            dep[:, j] |= np.abs(arm.factors(dq) - k0) > 1e-9
    return dep


def placement_plan(dep: np.ndarray) -> list[tuple[int, int]]:
    """(factor, joint) pairs in placement order: each factor is set by a joint that moves no
    factor placed before it (fewest dependencies first).

    Raises:
        ValueError: if some factor cannot be placed that way (or depends on no joint).
    """
    plan: list[tuple[int, int]] = []
    n = dep.shape[1]
    moved = np.zeros(n, dtype=bool)  # joints that move an already placed factor
    for i in sorted(range(3), key=lambda i: int(dep[i].sum())):
        free = [j for j in range(n) if dep[i, j] and not moved[j]]
        if not free:
            raise ValueError(f"factor k{i + 1} cannot be placed by a joint that leaves the "
                             "other factors unchanged")
        plan.append((i, free[-1]))
        moved |= dep[i]
    return plan


def bisect_factor(arm: Arm, q: np.ndarray, i: int, j: int, target: float,
                  rng: np.random.Generator, grid: int = 48) -> np.ndarray | None:
    """``q`` with joint j moved so that k_i = target (to adjacent floats of q_j), or None.

    Scans q_j over its limits (±π if unlimited) for sign changes of k_i - target, picks one
    at random and bisects it.
    """
    lo = arm.q_min[j] if math.isfinite(arm.q_min[j]) else -math.pi
    hi = arm.q_max[j] if math.isfinite(arm.q_max[j]) else math.pi
    xs = np.linspace(lo, hi, grid)
    qq = q.copy()

    def g(x: float) -> float:
        qq[j] = x
        return float(arm.factors(qq)[i]) - target

    vals = np.array([g(x) for x in xs])
    brackets = np.flatnonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) <= 0)
    if len(brackets) == 0:
        return None
    b = int(rng.choice(brackets))
    a, c, ga = xs[b], xs[b + 1], vals[b]
    for _ in range(80):
        m = 0.5 * (a + c)
        if m in (a, c):
            break
        gm = g(m)
        if gm == 0.0:
            a = c = m
            break
        if (gm < 0) == (ga < 0):
            a, ga = m, gm
        else:
            c = m
    qq[j] = a if abs(g(a)) <= abs(g(c)) else c
    return qq.copy()


def place_factors(arm: Arm, q: ArrayLike, targets: tuple[float | None, float | None, float | None],
                  rng: np.random.Generator | int | None = None) -> np.ndarray | None:
    """``q`` (rad) with the factors k_i whose target is not None brought to it by bisection.

    The placement order is :func:`placement_plan` of :func:`factor_dependence` (each factor
    set by a joint that moves no factor set before it); each named factor is bisected on its
    joint (:func:`bisect_factor`, within the joint limits, to adjacent floats of the joint, in
    the factor's unit); factors left None may change. ``rng`` (a Generator, a seed, or None:
    seed 0) draws the dependence probes and picks among several roots.

    Returns:
        The configuration, or None where a target is not reached within the limits.

    Raises:
        ValueError: for a bad ``q``, or a factor that cannot be placed by its own joint.
    """
    out = _validate.angles(q, "q", arm.n_joints).copy()
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(
        0 if rng is None else rng)
    for i, j in placement_plan(factor_dependence(arm, gen)):
        target = targets[i]
        if target is None:
            continue
        placed = bisect_factor(arm, out, i, j, float(target), gen)
        if placed is None:
            return None
        out = placed
    return out
