"""Closed-loop and along-path simulation: failures, limits, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from singav import SeparationSolver, SingularConfiguration
from singav.experiments import scenarios
from singav.experiments.simulate import along_path, closed_loop, limit_rates


@pytest.fixture(scope="module")
def short():
    sc = scenarios.get("paper")
    arm = sc.arm()
    line = scenarios.StraightLine(sc.x0, sc.xe, 2.0, 0.5)
    return arm, line, sc.q0


def test_limit_rates_scales_uniformly():
    qd, lim = limit_rates(np.array([2.0, -1.0, 0, 0, 0, 0]), np.ones(6))
    assert lim and np.allclose(qd, [1.0, -0.5, 0, 0, 0, 0])
    qd, lim = limit_rates(np.array([0.5, 0, 0, 0, 0, 0]), np.ones(6))
    assert not lim and qd[0] == 0.5


def test_closed_loop_tracks_and_is_deterministic(short):
    arm, line, q0 = short
    s = SeparationSolver(arm, "edr", params="paper")
    a = closed_loop(s, line, q0, noise=(1e-4, 1e-4), seed=3)
    b = closed_loop(s, line, q0, noise=(1e-4, 1e-4), seed=3)
    assert a.failed_at is None and np.array_equal(a.Q, b.Q)
    assert np.nanmax(a.pos_err) < 2e-3
    c = closed_loop(s, line, q0, noise=(1e-4, 1e-4), seed=4)
    assert not np.array_equal(a.Q, c.Q)


class _Flaky:
    name = "flaky"

    def __init__(self, arm, when, mode):
        self.arm, self.n, self.when, self.mode = arm, 0, when, mode

    def joint_velocity(self, q, twist):
        self.n += 1
        if self.n > self.when:
            if self.mode == "raise":
                raise SingularConfiguration("test")
            return np.full(6, np.nan)
        return np.zeros(6)


@pytest.mark.parametrize("mode", ["raise", "nan"])
def test_failures_are_reported_with_time(short, mode):
    arm, line, q0 = short
    r = closed_loop(_Flaky(arm, 100, mode), line, q0)
    assert r.failed_at == pytest.approx(0.1) and r.error
    assert r.n_ok == 100 and np.all(np.isnan(r.QD[100:]))


def test_divergence_is_reported(short):
    arm, line, q0 = short
    r = closed_loop(_Flaky(arm, 10**9, "raise"), line, q0, diverge=(1e-4, 1.0))
    assert r.failed_at is not None and "diverged" in r.error


def test_along_path_continues_after_a_failed_sample(short):
    arm, line, q0 = short
    traj = line.sample(1e-2)
    Q = np.repeat(q0[None], len(traj), axis=0)
    r = along_path(_Flaky(arm, 5, "nan"), traj, Q)
    assert r.failed.sum() == len(traj) - 5 and r.error


def test_closed_loop_validates(short):
    arm, line, q0 = short
    with pytest.raises(ValueError):
        closed_loop(SeparationSolver(arm), line, q0[:5])
    with pytest.raises(ValueError):
        closed_loop(SeparationSolver(arm), line, q0, gain=(-1.0, 1.0))
