"""Closed-loop and along-path simulation: failures, limits, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from singav import SeparationSolver, SingularConfiguration
from singav.experiments import scenarios
from singav.experiments.simulate import along_path, closed_loop, limit_rates
from singav.experiments.trajectory import straight_line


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


@pytest.mark.parametrize("mode, outcome", [("raise", "refused"), ("nan", "failed")])
def test_failures_are_reported_with_time(short, mode, outcome):
    """A SingularConfiguration is a refusal, non-finite rates a failure; both stop the run."""
    arm, line, q0 = short
    r = closed_loop(_Flaky(arm, 100, mode), line, q0)
    assert r.outcome == outcome and r.outcome_at == pytest.approx(0.1) and r.error
    assert r.failed_at == (pytest.approx(0.1) if outcome == "failed" else None)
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


# --------------------------------------------------------------------------- any path
def test_a_sampled_trajectory_runs_like_its_line(short):
    arm, line, q0 = short
    s = SeparationSolver(arm, "edr")
    a = closed_loop(s, line, q0, dt=1e-3)
    b = closed_loop(s, straight_line(line.x0, line.xe, line.tf, line.ts, 1e-3), q0)
    assert np.array_equal(a.t, b.t) and np.array_equal(a.Q, b.Q)
    p = along_path(s, line, a.Q)  # a StraightLine evaluated at N evenly spaced times
    assert np.array_equal(p.t, a.t) and not p.failed.any()
    with pytest.raises(ValueError, match="differs from the sampled path's step"):
        closed_loop(s, line.sample(2e-3), q0, dt=1e-3)


def test_a_twist_callback_is_followed(short):
    arm = short[0]
    q0 = np.array([0.3, -1.2, -1.0, 0.5, 0.9, 0.2])  # |k| = (0.42 m, 0.15 m, 0.78): regular
    s = SeparationSolver(arm, "edr")
    v = np.array([0.02, -0.01, 0.015, 0.0, 0.0, 0.0])  # constant translation, m/s
    r = closed_loop(s, lambda t, q: v, q0, tf=0.5, dt=1e-3, limit=False)
    assert r.failed_at is None and np.all(np.isnan(r.pos_err))
    P = np.array([arm.fk(q).translation for q in r.Q])
    R0 = arm.fk(q0).rotation
    # Euler integration of q' = J^-1 v: the tool moves at v to O(dt) per unit time, and
    # away from singularities EDR's damping is off, so J q' = v to rounding
    assert np.abs(P[-1] - P[0] - v[:3] * r.t[-1]).max() < 2e-5
    assert np.abs(arm.fk(r.Q[-1]).rotation - R0).max() < 1e-5
    assert not any(s.solve(q, v).active.any() for q in r.Q[::50])
    J = arm.jacobian(r.Q[100])
    assert np.abs(J @ r.QD[100] - np.r_[v]).max() < 1e-9


def test_a_twist_callback_gets_the_velocity_limits(short):
    arm, _, q0 = short
    s = SeparationSolver(arm, "edr")
    qd_max = np.full(6, 0.05)
    r = closed_loop(s, lambda t, q: np.r_[0.5, 0, 0, 0, 0, 0], q0, tf=0.1, qd_max=qd_max)
    assert r.limited.all() and np.abs(r.QD).max() <= 0.05 * (1 + 1e-12)
    seen = []
    r = closed_loop(s, lambda t, q: seen.append(t) or np.zeros(6), q0, tf=0.01)
    assert seen == pytest.approx(list(r.t)) and np.all(r.QD == 0.0)


def test_a_failing_callback_stops_the_run(short):
    arm, _, q0 = short
    s = SeparationSolver(arm, "edr")

    def bad(t, q):
        if t > 0.05:
            raise RuntimeError("camera lost")
        return np.zeros(6)
    r = closed_loop(s, bad, q0, tf=0.1)
    assert r.failed_at == pytest.approx(0.051) and "camera lost" in r.error
    r = closed_loop(s, lambda t, q: np.full(6, np.nan), q0, tf=0.1)
    assert r.failed_at == 0.0 and "not 6 finite" in r.error


@pytest.mark.parametrize("kwargs, match", [
    ({"path": lambda t, q: np.zeros(6)}, "tf .s. is required"),
    ({"tf": 1.0}, "tf applies to a twist callback only"),
    ({"path": "paper"}, "path must be a StraightLine"),
    ({"qd_max": np.r_[1, 1, 1, 1, 1, 0.0]}, "qd_max must be > 0"),
    ({"noise": (-1.0, 0.0)}, "noise must be finite and >= 0"),
    ({"dt": 0.0}, "dt"),
])
def test_closed_loop_refuses(short, kwargs, match):
    arm, line, q0 = short
    args = {"path": line, **kwargs}
    with pytest.raises(ValueError, match=match):
        closed_loop(SeparationSolver(arm), q0=q0, **args)
