"""Stress test of the damped separation solvers on and near every singular surface.

Run: ``singav stress --n 100000``.

For every arm of :func:`singav.robots` that a family serves (the others have no damped
separation) it draws ``n`` configurations on or near the singular
surfaces k1 = 0, k2 = 0, k3 = 0 (eq. 14) and on their intersections (the seven non-empty sets
of factors), with each placed factor at a distance δ from zero (random sign) cycling through
exact zero, denormals (5e-324, 1e-310), 1e-300 … 1e-2 and the edges of the singular regions
(ε_i and ε_i (1 ± 1e-9)). Placement:

* arms whose family has the paper's closed forms (``arm.family.closed_form``: the DH arms):
  :meth:`singav.Arm.configuration_with_factors` (the factors' closed form inverted, eq. 14),
  other joints uniform within the limits;
* other arms (any family): a generic method — the joints each factor depends on are found by
  finite differences, a placement order is chosen in which each factor is set by a joint that
  moves no factor placed before it, and the factor is brought to ±δ by a sign-change scan and
  bisection on that joint down to adjacent floats (exact zeros are then out of reach: the
  smallest |k| reached is printed). Each placed base configuration is reused for many samples:
  the joints no factor depends on are redrawn, and the bisected joints are offset by δ (rad).

Each configuration gets a twist of random direction in [-1, 1]⁶ scaled by a magnitude cycling
through 0, 5e-324, 1e-300, 1e-6, 1, 1e3, 1e100 and :data:`singav._validate.TWIST_MAX`
(m/s, rad/s). Every damped separation solver of the registry (the variants the arm's family
offers, "paper" damping) solves all samples in one batch call; reported per arm and solver:
samples; non-finite rates (counted row by row when a batch raises); violations of
:meth:`~singav.SeparationSolver.rate_bound`, |q̇_i| > bound_i (1 + 1e-12) + 1e-300 rad/s
("n/a" where the family derives no bound); max |q̇_i| / bound_i over bounds ≥ 1e-290 rad/s;
rows where the batch and the single call differ (every 97th row compared bit for bit).
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

import singav
from singav._validate import TWIST_MAX
from singav.arms.singular import bisect_factor, factor_dependence, placement_plan
from singav.baselines.registry import SEPARATION
from singav.exceptions import SingavError

#: The singular sets: which of the factors (k1, k2, k3) are placed near zero.
SETS = ((0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2))
#: Distances δ of a placed factor from zero (m for k1, k2; 1 for k3), cycled; the region edges
#: ε_i, ε_i (1 ± 1e-9) are added per arm.
DISTANCES = (0.0, 5e-324, 1e-310, 1e-300, 1e-200, 1e-100, 1e-30, 1e-15, 1e-12, 1e-9, 1e-6,
             1e-4, 1e-3, 1e-2)
#: Twist magnitudes (m/s, rad/s), cycled.
TWIST_SCALES = (0.0, 5e-324, 1e-300, 1e-6, 1.0, 1e3, 1e100, TWIST_MAX)
#: Relative slack of the bound check (the bound's own rounding).
BOUND_RTOL = 1e-12
#: Absolute slack (rad/s) of the bound check: a subnormal twist (|x| < 2.2e-308) keeps no
#: relative precision, so rates and bound round in absolute steps of 5e-324 amplified by the
#: reciprocals (≤ 1e6 for the shipped damping): up to ≈ 1e-316. 1e-300 rad/s covers it and
#: is far below any resolvable rate.
BOUND_ATOL = 1e-300
#: max |q̇_i| / bound_i is taken over bounds ≥ this (rad/s): subnormal rows have no relative
#: precision (they are checked with :data:`BOUND_ATOL`).
RATIO_MIN_BOUND = 1e-290
#: Every how many rows the batch result is compared with the single call.
SINGLE_EVERY = 97


class Samples(NamedTuple):
    """Near-singular samples of one arm: q (N, n) rad, twist (N, 6) m/s and rad/s."""

    q: np.ndarray
    twist: np.ndarray


class StressRow(NamedTuple):
    """One line of the report: an arm and a damped separation solver.

    ``violations`` and ``max_ratio`` (max |q̇_i| / bound_i) are None where the arm's family
    derives no rate bound.
    """

    arm: str
    solver: str
    samples: int
    non_finite: int
    violations: int | None
    max_ratio: float | None
    batch_mismatch: int
    seconds: float


def damped_solvers(arm: singav.Arm) -> dict[str, singav.SeparationSolver]:
    """Every damped separation solver of the registry that the arm's family offers."""
    names = [n for n, (rec, var) in SEPARATION.items()
             if rec != "exact" and var in arm.family.variants]
    return singav.solvers(arm, names)


def _distances(eps: tuple[float, float, float], i: int) -> tuple[float, ...]:
    e = eps[i]
    return (*DISTANCES, e * (1 - 1e-9), e, e * (1 + 1e-9))


def _twists(n: int, rng: np.random.Generator) -> np.ndarray:
    scale = np.resize(np.array(TWIST_SCALES), n)
    return rng.uniform(-1.0, 1.0, (n, 6)) * scale[:, None]


def dh_samples(arm: singav.Arm, n: int, eps: tuple[float, float, float],
               rng: np.random.Generator) -> Samples:
    """``n`` samples of a DH arm by :meth:`singav.Arm.configuration_with_factors` (exact
    placement, eq. 14 inverted).
    """
    Q = np.empty((n, arm.n_joints))
    done = 0
    while done < n:
        which = SETS[done % len(SETS)]
        ks = {}
        for i in which:
            d = _distances(eps, i)
            ks[f"k{i + 1}"] = float(rng.choice((-1.0, 1.0))) * d[(done // len(SETS)) % len(d)]
        q = arm.configuration_with_factors(arm.random_configurations(1, rng)[0], **ks)
        if q is None:
            continue
        Q[done] = q
        done += 1
    return Samples(Q, _twists(n, rng))


def generic_samples(arm: singav.Arm, n: int, eps: tuple[float, float, float],
                    rng: np.random.Generator, per_base: int = 100) -> Samples:
    """``n`` samples of any arm by bisection (see the module docstring)."""
    plan = placement_plan(factor_dependence(arm, rng))
    joint_of = dict(plan)
    dep_any = factor_dependence(arm, rng).any(axis=0)
    free = np.flatnonzero(~dep_any)
    lo = np.where(np.isfinite(arm.q_min), arm.q_min, -np.pi)
    hi = np.where(np.isfinite(arm.q_max), arm.q_max, np.pi)
    Q = np.empty((n, arm.n_joints))
    done = base_count = 0
    offsets = np.array(DISTANCES)
    while done < n:
        which = SETS[base_count % len(SETS)]
        q = arm.random_configurations(1, rng)[0]
        for i, j in plan:
            if i in which:
                d = _distances(eps, i)
                target = float(rng.choice((-1.0, 1.0))) * d[(base_count // len(SETS)) % len(d)]
                q = bisect_factor(arm, q, i, j, target, rng)
                if q is None:
                    break
        base_count += 1
        if q is None:
            continue
        m = min(per_base, n - done)
        block = np.repeat(q[None, :], m, axis=0)
        block[:, free] = rng.uniform(lo[free], hi[free], (m, len(free)))
        for i in which:  # offsets δ (rad) of the bisected joints, the first sample kept exact
            j = joint_of[i]
            block[1:, j] += rng.choice((-1.0, 1.0), m - 1) * rng.choice(offsets, m - 1)
        Q[done:done + m] = block
        done += m
    return Samples(Q, _twists(n, rng))


def samples_for(arm: singav.Arm, n: int, eps: tuple[float, float, float],
                rng: np.random.Generator) -> Samples:
    """Near-singular samples: exact placement for DH arms, bisection for the others."""
    if arm.family.closed_form:
        return dh_samples(arm, n, eps, rng)
    return generic_samples(arm, n, eps, rng)


def _rates(solver: singav.SeparationSolver, S: Samples, chunk: int = 20000,
           ) -> tuple[np.ndarray, int]:
    """Batch rates (N, n), NaN where a row failed, and the count of failed rows."""
    out = np.full(S.q.shape, np.nan)
    for a in range(0, len(S.q), chunk):
        sl = slice(a, a + chunk)
        try:
            out[sl] = solver.joint_velocity(S.q[sl], S.twist[sl])
        except SingavError:  # a non-finite row: count the rows one by one
            for r in range(a, min(a + chunk, len(S.q))):
                try:
                    out[r] = solver.joint_velocity(S.q[r], S.twist[r])
                except SingavError:
                    pass
    bad = int(np.count_nonzero(~np.all(np.isfinite(out), axis=1)))
    return out, bad


def stress_solver(arm_name: str, name: str, solver: singav.SeparationSolver,
                  S: Samples) -> StressRow:
    """Run one solver over the samples and check finiteness, the bound and batch = single."""
    t0 = time.perf_counter()
    QD, non_finite = _rates(solver, S)
    mismatch = 0
    for r in range(0, len(S.q), SINGLE_EVERY):
        try:
            single = solver.joint_velocity(S.q[r], S.twist[r])
        except SingavError:
            single = np.full(6, np.nan)
        if not np.array_equal(single, QD[r], equal_nan=True):
            mismatch += 1
    try:
        solver.rate_bound(S.twist[0])
    except ValueError:
        return StressRow(arm_name, name, len(S.q), non_finite, None, None, mismatch,
                         time.perf_counter() - t0)
    B = np.array([solver.rate_bound(tw) for tw in S.twist])
    A = np.abs(QD)
    ok = np.isfinite(A)
    over = ok & (A > B * (1 + BOUND_RTOL) + BOUND_ATOL)
    violations = int(np.count_nonzero(np.any(over, axis=1)))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # normal-range bounds
        ratio = np.where(ok & (B >= RATIO_MIN_BOUND), A / B, 0.0)
    return StressRow(arm_name, name, len(S.q), non_finite, violations, float(np.max(ratio)),
                     mismatch, time.perf_counter() - t0)


def stress(n: int, seed: int = 0, robots: list[str] | None = None,
           out=print) -> list[StressRow]:
    """Stress every damped separation solver on every arm (see the module docstring).

    Args:
        n: samples per arm (≥ 1).
        seed: seed of the sampling.
        robots: arm names (default: every arm of :func:`singav.robots`).
        out: where the per-arm summary lines go (``print``).

    Raises:
        ValueError: for n < 1 or an unknown robot.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    rows: list[StressRow] = []
    for arm_name in (singav.robots() if robots is None else robots):
        arm = singav.load(arm_name)
        if arm.family is None:  # baseline-only: no damped separation to stress
            continue
        solvers = damped_solvers(arm)
        eps = next(iter(solvers.values())).params.eps
        rng = np.random.default_rng(seed)
        t0 = time.perf_counter()
        S = samples_for(arm, n, eps, rng)
        K = np.abs(np.array([arm.factors(q) for q in S.q]))
        inside = [int(np.count_nonzero(K[:, i] <= eps[i])) for i in range(3)]
        how = "DH with_factors" if arm.family.closed_form else "bisection"
        out(f"{arm_name}: {n} samples ({how}, {time.perf_counter() - t0:.1f} s); inside the "
            f"regions (k1, k2, k3): {inside[0]}, {inside[1]}, {inside[2]}; min |k|: "
            + ", ".join(f"{m:.3g}" for m in K.min(axis=0))
            + f"; exact zeros: {int(np.count_nonzero(K == 0.0))}")
        rows.extend(stress_solver(arm_name, name, s, S) for name, s in solvers.items())
    return rows


def format_rows(rows: list[StressRow]) -> str:
    """The report table."""
    head = (f"{'arm':10} {'solver':12} {'samples':>8} {'non-finite':>10} {'violations':>10} "
            f"{'max|qd|/bound':>13} {'batch!=single':>13} {'s':>6}")
    lines = [head]
    for r in rows:
        viol = "n/a" if r.violations is None else str(r.violations)
        ratio = "n/a" if r.max_ratio is None else f"{r.max_ratio:.4f}"
        lines.append(f"{r.arm:10} {r.solver:12} {r.samples:8d} {r.non_finite:10d} {viol:>10} "
                     f"{ratio:>13} {r.batch_mismatch:13d} {r.seconds:6.1f}")
    return "\n".join(lines)


def failed(rows: list[StressRow]) -> bool:
    """Whether any row has a non-finite rate, a bound violation or a batch/single mismatch."""
    return any(r.non_finite or r.violations or r.batch_mismatch for r in rows)
