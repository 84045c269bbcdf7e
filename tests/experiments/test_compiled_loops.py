"""The compiled closed loop and along-path run give the Python loops' runs bit for bit, with
the same outcomes (tracked, halted, refused, failed) at the same times and for the same
reasons."""

from __future__ import annotations

import numpy as np
import pytest

from singav.baselines.registry import solvers
from singav.experiments import scenarios
from singav.experiments.simulate import OUTCOMES, along_path, closed_loop
from singav.experiments.trajectory import StraightLine

NAMES = ["sep-edr", "sep-exact", "dls", "sdls", "direct", "servo"]


@pytest.fixture(scope="module")
def setting():
    sc = scenarios.get("paper")
    arm = sc.arm()
    return sc, arm, solvers(arm, NAMES, params="paper", period=sc.dt)


def _same_loop(a, b) -> None:
    for key in ("Q", "QD", "pos_err", "ori_err", "limited", "t"):
        assert np.array_equal(getattr(a, key), getattr(b, key), equal_nan=True), key
    assert (a.outcome, a.outcome_at, a.reason, a.failed_at, a.error) == (
        b.outcome, b.outcome_at, b.reason, b.failed_at, b.error)
    assert len(a.step_ns) == len(b.step_ns) == a.n_ok


@pytest.mark.parametrize("noise", [(0.0, 0.0), (2e-4, 2e-3)])
def test_closed_loop_compiled_equals_python(setting, noise):
    sc, arm, sv = setting
    line = StraightLine(sc.x0, sc.xe, 2.0, 0.5)
    for s in sv.values():
        a = closed_loop(s, line, sc.q0, noise=noise, seed=7)
        b = closed_loop(s, line, sc.q0, noise=noise, seed=7, engine="python")
        assert a.compiled and not b.compiled
        _same_loop(a, b)
        assert np.all(a.step_ns > 0)
    assert a.outcome == "halted" and a.outcome_at == 0.0 and "≥ 30" in a.reason  # servo


def test_a_divergence_is_the_same_failure(setting):
    sc, arm, sv = setting
    line = StraightLine(sc.x0, sc.xe, 2.0, 0.5)
    a = closed_loop(sv["dls"], line, sc.q0, diverge=(1e-7, 1e-7))
    b = closed_loop(sv["dls"], line, sc.q0, diverge=(1e-7, 1e-7), engine="python")
    _same_loop(a, b)
    assert a.outcome == "failed" and a.failed_at is not None and "diverged" in a.error


def test_along_path_compiled_equals_python(setting):
    """Along the paper path (θ5 = 0 exactly at 15.4 s): the exact inverses refuse that one
    sample, Servo halts at every sample (κ ≥ 30 all along), the others track."""
    sc, arm, sv = setting
    traj, Q = sc.track(arm)
    sl = slice(15200, 15600)
    traj = type(traj)(*(np.asarray(x)[sl] for x in traj))
    Q = Q[sl]
    for name, s in sv.items():
        a, b = along_path(s, traj, Q), along_path(s, traj, Q, engine="python")
        assert a.compiled and not b.compiled
        assert np.array_equal(a.QD, b.QD, equal_nan=True) and np.array_equal(a.outcome,
                                                                              b.outcome)
        assert a.reasons == b.reasons and a.error == b.error and len(a.step_ns) == len(
            b.step_ns)
        counts = {o: len(a.times_of(o)) for o in OUTCOMES}
        if name in ("sep-exact", "direct"):
            assert counts["refused"] == 1 and abs(a.times_of("refused")[0] - 15.4) < 1e-9
        elif name == "servo":
            assert counts["halted"] == len(Q) and not a.QD.any()
        else:
            assert counts["tracked"] == len(Q)


def test_engines(setting):
    sc, arm, sv = setting
    qp = solvers(arm, ["qp"], params="paper")["qp"]
    line = StraightLine(sc.x0, sc.xe, 0.1, 0.05)
    with pytest.raises(ValueError, match="engine"):
        closed_loop(sv["dls"], line, sc.q0, engine="fast")
    with pytest.raises(ValueError, match="compiled step"):
        closed_loop(qp, line, sc.q0, engine="compiled")
    with pytest.raises(ValueError, match="compiled"):
        closed_loop(sv["dls"], lambda t, q: np.zeros(6), sc.q0, tf=0.01, engine="compiled")
    r = closed_loop(sv["dls"], lambda t, q: np.zeros(6), sc.q0, tf=0.01)
    assert not r.compiled and r.outcome == "tracked"
    assert not closed_loop(qp, line, sc.q0).compiled
