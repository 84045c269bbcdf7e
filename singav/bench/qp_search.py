"""Seeded search for QP inputs the plugin gets wrong near singularities.

Run: ``singav qp-search``.

For each of the seven singular sets of a PUMA-pattern arm (k1, k2, k3 = 0 alone and in every
combination; eq. 14) it draws ``n`` configurations whose named factors are placed at a distance
δ from zero (δ cycling through 0, 1e-12, 1e-9, 1e-6, 1e-3 in the factor's unit, random sign;
the other joints uniform within the limits) and a twist uniform in [-5, 5]⁶ (m/s, rad/s: far
beyond the velocity limits, so the bounds are active). Each input is solved by
:class:`singav.baselines.CasadiQP` (default plugin and λ) and classified by :attr:`CasadiQP.last`:

- ``plugin``: the plugin's point was within ``feas_tol`` (1e-6 rad/s);
- ``clipped``: it violated the bounds by more, but within the plugin's own tolerance
  (:func:`singav.baselines.casadi_qp.daqp_tolerance`), and was clipped — before that safeguard these
  inputs raised :class:`singav.SolverFailure`;
- ``fallback``: solved by the box-QP fallback; ``failure``: :class:`singav.SolverFailure`.

Inputs that were not ``plugin`` are printed as Python literals (``q``, ``twist``) with their
violation, to be kept as regression cases.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np

import singav
from singav.baselines.casadi_qp import CasadiQP

#: The singular sets searched: which factors are placed near zero.
SETS = ("k1", "k2", "k3", "k1k2", "k1k3", "k2k3", "k1k2k3")
#: Distances δ of the placed factors from zero (m for k1, k2; 1 for k3), cycled.
DISTANCES = (0.0, 1e-12, 1e-9, 1e-6, 1e-3)


def near_singular(arm: singav.Arm, which: str, delta: float, rng: np.random.Generator,
                  ) -> np.ndarray | None:
    """A random configuration (rad) of an arm with the factors in ``which`` equal to ±δ
    (random signs; :meth:`singav.Arm.configuration_with_factors`, exact on a DH arm). None if
    out of reach.
    """
    ks = {k: float(rng.choice((-1.0, 1.0))) * delta for k in ("k1", "k2", "k3") if k in which}
    return arm.configuration_with_factors(arm.random_configurations(1, rng)[0], **ks)


def search(arm: singav.Arm, n: int, seed: int = 0, twist_max: float = 5.0,
           ) -> tuple[Counter, list[tuple[str, np.ndarray, np.ndarray, float]]]:
    """Classify ``n`` inputs per singular set (see the module docstring).

    Returns:
        (counts by source, cases) where each case is (source, q, twist, violation in rad/s)
        for every input whose result did not come from the plugin within ``feas_tol``.
    """
    rng = np.random.default_rng(seed)
    qp = CasadiQP(arm)
    counts: Counter = Counter()
    cases: list[tuple[str, np.ndarray, np.ndarray, float]] = []
    for which in SETS:
        done = 0
        while done < n:
            q = near_singular(arm, which, DISTANCES[done % len(DISTANCES)], rng)
            if q is None:
                continue
            done += 1
            twist = rng.uniform(-twist_max, twist_max, 6)
            try:
                qp.joint_velocity(q, twist)
            except singav.SolverFailure:
                counts["failure"] += 1
                cases.append(("failure", q, twist, np.inf))
                continue
            last = qp.last
            counts[last.source] += 1
            if last.source != "plugin":
                cases.append((last.source, q, twist, last.violation))
    return counts, cases


def print_search(robot: str = "puma560", n: int = 14700, seed: int = 0) -> None:
    """Run the search and print the counts and the cases found (``singav qp-search``)."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    arm = singav.load(robot)
    t0 = time.perf_counter()
    counts, cases = search(arm, n, seed)
    total = sum(counts.values())
    print(f"{robot}: {total} inputs near {len(SETS)} singular sets, seed {seed}, "
          f"{time.perf_counter() - t0:.0f} s")
    for key in ("plugin", "clipped", "fallback", "failure"):
        print(f"  {key:9} {counts.get(key, 0)}")
    for source, q, twist, viol in cases:
        print(f"{source}: violation {viol:.3g} rad/s\n  q = {q.tolist()!r}\n"
              f"  twist = {twist.tolist()!r}")
