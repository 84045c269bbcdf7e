"""What EDR does on the ``paper`` path under measurement noise (docs/reproduction.md, "With
measurement noise"): with the paper's preset, noise of 0.02 mm / 0.2 mrad (seed 0) makes the
damped elbow stick at k2 = 0 exactly after the boundary touch while the position error grows,
until the arm leaves the stretched elbow onto the other elbow branch in one burst of joint
rate, and then tracks the path to its end.
"""

from __future__ import annotations

import numpy as np
import pytest

from singav.experiments import scenarios
from singav.experiments.simulate import closed_loop
from singav.separation import SeparationSolver

NOISE = (2e-5, 2e-4)  # m, rad


@pytest.fixture(scope="module")
def noisy_run():
    sc = scenarios.get("paper")
    arm = sc.arm()
    run = closed_loop(SeparationSolver(arm, "edr", params="paper"), sc.path(), sc.q0, dt=sc.dt,
                      noise=NOISE, seed=0)
    K = np.array([arm.factors(q) for q in run.Q])
    return sc, run, K


def test_edr_sticks_at_the_stretched_elbow_then_escapes_onto_the_other_branch(noisy_run):
    sc, run, K = noisy_run
    t, k2 = run.t, K[:, 1]
    stuck = t[k2 == 0.0]
    assert stuck.size * sc.dt >= 1.0  # over a second at k2 = 0 exactly (ρ2(0) = 0)
    assert stuck.min() > sc.expected["boundary_touch_t"] - 0.5  # from the touch on
    after = t > stuck.max()
    assert np.all(k2[after] < 0.0)  # left on the other elbow branch, and stays there
    qd_jump = np.abs(np.diff(run.QD, axis=0)).max(axis=1)
    i = int(np.argmax(qd_jump))
    assert 0.0 <= t[i + 1] - stuck.max() <= 0.05  # the largest jump is the escape
    assert qd_jump[i] > 1.0  # rad/s in one 1 ms step: a burst, not a smooth exit
    noiseless = closed_loop(SeparationSolver(sc.arm(), "edr", params="paper"), sc.path(),
                            sc.q0, dt=sc.dt)
    assert qd_jump[i] > 100 * np.abs(np.diff(noiseless.QD, axis=0)).max()


def test_edr_tracks_to_the_end_with_the_error_of_the_stuck_interval(noisy_run):
    sc, run, _ = noisy_run
    assert run.outcome == "tracked" and run.stopped_at is None
    peak = int(np.argmax(run.pos_err))
    assert 1e-3 < run.pos_err[peak] < 0.05  # mm-sized, below the divergence limit (50 mm)
    assert abs(run.t[peak] - run.t[np.argmax(np.abs(np.diff(run.QD, axis=0)).max(axis=1))]) \
        <= 0.01  # the error peaks where the arm escapes
    assert run.pos_err[-1] < 1e-4  # and is corrected by the end
