"""The paper's wrist claim on a near miss (scenario ``paper-nearmiss``, reconstructed).

Along the reference path the direct inverse must follow the exact wrist swing (θ4, θ6 turn by
about π within tens of milliseconds), so its q̇4, q̇6 spike; DR and EDR stay within their
derived bound and continuous.
"""

from __future__ import annotations

import numpy as np
import pytest

from singav.baselines.registry import solvers
from singav.experiments import scenarios
from singav.experiments.simulate import along_path
from singav.experiments.trajectory import track_ik

NAMES = ["direct", "sep-exact", "sep-dr", "sep-edr"]
T_MISS = 15.4  # s, the time of min |k3| (test_scenarios checks it)


@pytest.fixture(scope="module")
def window():
    """Along-path runs in 13.4-17.4 s (1 ms); the wrist region |k3| ≤ 0.05 (13.87-16.93 s)
    lies inside."""
    sc = scenarios.get("paper-nearmiss")
    arm = sc.arm()
    line = sc.line()
    q_start = track_ik(arm, line.at(np.linspace(0.0, 13.4, 13401)), sc.q0)[-1]
    traj = line.at(np.linspace(13.4, 17.4, 4001))
    Q = track_ik(arm, traj, q_start)
    sv = solvers(arm, NAMES, params="paper")
    return sc, arm, line, q_start, traj, Q, sv, {n: along_path(s, traj, Q) for n, s in sv.items()}


def test_window_contains_the_wrist_region(window):
    _, arm, *_, Q, _, _ = window
    k3 = np.abs([arm.factors(q)[2] for q in Q])
    assert k3[0] > 0.05 and k3[-1] > 0.05 and k3.min() < 1.01e-3


def test_direct_spikes_in_joints_4_and_6(window):
    *_, runs = window
    edr = np.nanmax(np.abs(runs["sep-edr"].QD), axis=0)
    for name in ("direct", "sep-exact"):
        r = runs[name]
        assert not r.failed.any()  # k3 ≥ 1e-3: nothing is exactly singular
        peak = np.nanmax(np.abs(r.QD), axis=0)
        for j in (3, 5):
            assert peak[j] >= 10 * edr[j], (name, j)


def test_direct_spike_is_the_exact_swing(window):
    """The spike is the exact joint path's own rate (J⁻¹ẋ = q̇ of the tracked path), ≈ π over
    the swing: finite differences of Q agree with the direct rates to the O(dt²) midpoint
    error (bounded by the largest |Δq̇| over a step, times the step)."""
    *_, traj, Q, _, runs = window
    dt = traj.t[1] - traj.t[0]
    fd = np.diff(Q, axis=0) / dt
    mid = 0.5 * (runs["sep-exact"].QD[1:] + runs["sep-exact"].QD[:-1])
    jump = np.nanmax(np.abs(np.diff(runs["sep-exact"].QD, axis=0)))
    assert np.nanmax(np.abs(fd - mid)) <= jump


def test_damped_within_rate_bound(window):
    *_, traj, Q, sv, runs = window
    for name in ("sep-dr", "sep-edr"):
        B = np.array([sv[name].rate_bound(x) for x in traj.twist])
        assert np.all(np.abs(runs[name].QD) <= B), name


def test_edr_continuous_jumps_shrink_with_the_step(window):
    """Quartering dt quarters EDR's largest sample-to-sample jump across the near miss."""
    sc, arm, line, q_start, *_ = window
    s = solvers(arm, ["sep-edr"], params="paper")["sep-edr"]
    j = []
    for dt in (1e-3, 2.5e-4):
        traj = line.at(np.arange(13.4, 17.4 + dt / 2, dt))
        Q = track_ik(arm, traj, q_start)
        j.append(np.nanmax(np.abs(np.diff(along_path(s, traj, Q).QD, axis=0))))
    assert j[1] / j[0] < 0.35


def test_squared_schedule_prototype():
    """singav.experiments.defaults.SquaredScheduleEDR: the direct inverse outside every region;
    inside the wrist region only, λ0 (1 - r²)² ≤ λ0 (1 - r²) damps less, so |q̇4| is at least the
    linear schedule's (|ρ_EDR| grows as λ falls) and at most the direct inverse's."""
    import singav
    from singav.experiments.defaults import SquaredScheduleEDR
    from singav.params import preset
    from singav.separation import SeparationSolver

    arm = singav.load("paper6r")
    sq, lin = SquaredScheduleEDR(arm), SeparationSolver(arm, "edr", params="default")
    direct = SeparationSolver(arm, "exact")
    eps = np.array(preset("default", arm).eps)
    rng = np.random.default_rng(3)
    n_out = n_in = 0
    for i, q in enumerate(arm.random_configurations(400, rng)):
        if i % 2:  # every other configuration inside the wrist region
            q[4] = rng.uniform(-1.0, 1.0) * np.arcsin(eps[2])
        x = rng.normal(size=6) * np.r_[0.1, 0.1, 0.1, 0.5, 0.5, 0.5]
        k = np.abs(arm.factors(q))
        if np.any(k[:2] <= eps[:2]):
            continue
        a, b, d = sq.joint_velocity(q, x), lin.joint_velocity(q, x), direct.joint_velocity(q, x)
        if k[2] > eps[2]:
            n_out += 1
            assert np.array_equal(a, d)
        else:
            n_in += 1
            assert abs(b[3]) * (1 - 1e-12) <= abs(a[3]) <= abs(d[3]) * (1 + 1e-12)
    assert n_out > 20 and n_in > 20


def test_squared_schedule_prototype_names_a_bad_input():
    """A non-finite twist reaches the kernel's status path and comes back as the validators'
    ValueError naming the argument (not a TypeError from a missing argument)."""
    import singav
    from singav.experiments.defaults import SquaredScheduleEDR

    sq = SquaredScheduleEDR(singav.load("paper6r"))
    with pytest.raises(ValueError, match="twist"):
        sq.joint_velocity([0.3, -0.8, 0.6, 0.4, 0.7, -0.2], [np.nan, 0, 0, 0, 0, 0])
