"""``singav stress``: near-singular sampling, the checks it reports, and a quick run."""

from __future__ import annotations

import numpy as np
import pytest

import singav
from singav.bench import stress as S
from singav.cli import main
from singav.exceptions import SolverFailure


def test_quick_run_reports_every_arm_and_damped_solver(capsys):
    assert main(["stress", "--n", "300", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines()
            if line.split() and line.split()[0] in singav.robots() and len(line.split()) == 8]
    served = [n for n in singav.robots() if singav.load(n).family is not None]
    assert {r[0] for r in rows} == set(served)  # baseline-only arms have no separation
    for arm_name in served:
        names = set(S.damped_solvers(singav.load(arm_name)))
        assert names and {r[1] for r in rows if r[0] == arm_name} == names
    for r in rows:
        assert r[2] == "300" and r[3] == "0" and r[4] in ("0", "n/a") and r[6] == "0"
        if r[5] != "n/a":
            assert 0.0 < float(r[5]) <= 1.0


def test_dh_samples_lie_on_the_surfaces(puma560):
    eps = singav.SeparationSolver(puma560, "edr").params.eps
    smp = S.dh_samples(puma560, 700, eps, np.random.default_rng(0))
    K = np.abs(np.array([puma560.factors(q) for q in smp.q]))
    assert smp.q.shape == smp.twist.shape == (700, 6)
    # first round of every set: exact zeros of the placed factors (δ = 0)
    for r, which in enumerate(S.SETS):
        assert np.all(K[r, list(which)] < 1e-15), (which, K[r])
    assert np.count_nonzero(K == 0.0) > 0  # exact zeros reached
    assert np.all(np.isfinite(smp.twist))
    assert np.max(np.abs(smp.twist)) <= singav._validate.TWIST_MAX


class _Broken:
    """A solver whose rates exceed its bound on every row and are NaN on row 3."""

    def __init__(self, solver):
        self.s = solver

    def rate_bound(self, tw):
        return self.s.rate_bound(tw)

    def joint_velocity(self, q, tw):
        q = np.asarray(q)
        if q.ndim == 2:
            if len(q) > 3:
                raise SolverFailure("non-finite joint rates")
            return 2.0 * np.array([self.rate_bound(t) for t in tw]) + 1.0
        if np.array_equal(q, self._bad):
            raise SolverFailure("non-finite joint rates")
        return 2.0 * self.rate_bound(tw) + 1.0


def test_stress_counts_non_finite_rates_and_violations(paper6r):
    s = singav.SeparationSolver(paper6r, "edr")
    smp = S.dh_samples(paper6r, 10, s.params.eps, np.random.default_rng(3))
    broken = _Broken(s)
    broken._bad = smp.q[3]
    row = S.stress_solver("paper6r", "broken", broken, smp)
    assert row.non_finite == 1 and row.violations == 9 and row.max_ratio >= 2.0
    assert S.failed([row])
    good = S.stress_solver("paper6r", "sep-edr", s, smp)
    assert good.non_finite == good.violations == good.batch_mismatch == 0
    assert not S.failed([good])


def test_stress_refuses_bad_n():
    for n in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="n must be"):
            S.stress(n)
