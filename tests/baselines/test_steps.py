"""The baselines' compiled steps (one signature, the arm's compiled Jacobian), Servo's halt
hook and direction probe, and the period the harness passes to SDLS."""

from __future__ import annotations

import numpy as np
import pytest

import singav
from singav.baselines import DLS, SDLS, CasadiQP, ServoScaling
from singav.baselines.registry import PERIODIC, solvers, takes_period
from singav.solver import HALTED, compiled_step_of, halt_reason

#: A paper6r configuration where κ ≈ 19.6 and the probe's κ grows both ways along u6: its
#: answer depends on the sign of the SVD's u6, which both backends fix the same way.
AMBIGUOUS = np.array([-2.35525226, 0.69908117, 2.05734299, -2.27987867, 1.50413822,
                      -3.49331664])


@pytest.fixture(scope="module")
def paper6r_arm():
    return singav.load("paper6r")


def test_compiled_steps_have_one_signature(paper6r_arm):
    q, tw = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2]), np.array([0.05, 0, 0, 0, 0, 0.1])
    for name, s in solvers(paper6r_arm, params="paper").items():
        step = compiled_step_of(s)
        if name == "qp":
            assert step is None  # the CasADi QP stays Python
            continue
        out = np.empty(6)
        assert step.step(q, tw, step.constants, out) == 0
        assert np.array_equal(out, s.joint_velocity(q, tw)), name  # one implementation
    assert compiled_step_of(DLS(paper6r_arm, backend="reference")) is None
    assert compiled_step_of(CasadiQP(paper6r_arm)) is None


def test_servo_halts_by_design_and_says_why(paper6r_arm):
    s, ref = ServoScaling(paper6r_arm), ServoScaling(paper6r_arm, backend="reference")
    q0 = singav.load("paper6r").configuration_with_factors(
        np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2]), k3=1e-3)
    tw = np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.1])
    assert np.array_equal(s.joint_velocity(q0, tw), np.zeros(6))
    why = halt_reason(s, q0, tw)
    assert why is not None and why.startswith("κ = ") and why.endswith("≥ 30")
    kappa = float(why.split()[2])
    assert kappa >= 30 and halt_reason(ref, q0, tw) == why  # the same κ to 3 digits
    step = compiled_step_of(s)
    out = np.full(6, np.nan)
    assert step.step(q0, tw, step.constants, out) == HALTED and not out.any()
    q1 = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])  # well conditioned: it moves
    assert halt_reason(s, q1, tw) is None and s.joint_velocity(q1, tw).any()
    assert halt_reason(DLS(paper6r_arm), q0, tw) is None  # no hook: never halted


def test_servo_probe_starts_from_the_same_u6_in_both_backends(paper6r_arm):
    s, ref = ServoScaling(paper6r_arm), ServoScaling(paper6r_arm, backend="reference")
    rng = np.random.default_rng(3)
    for _ in range(20):
        tw = rng.normal(size=6)
        a, b = s.joint_velocity(AMBIGUOUS, tw), ref.joint_velocity(AMBIGUOUS, tw)
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def test_sdls_steps_once_per_period(paper6r_arm):
    assert takes_period("sdls") and not takes_period("dls") and set(PERIODIC) == {"sdls"}
    assert SDLS(paper6r_arm).dt == 1.0  # the class default
    sv = solvers(paper6r_arm, ["sdls", "dls"], params="paper", period=1e-3)
    assert sv["sdls"].dt == 1e-3 and sv["sdls"].describe()["dt"] == 1e-3
    assert solvers(paper6r_arm, ["sdls"])["sdls"].dt == 1.0
    with pytest.raises(ValueError, match="period"):
        solvers(paper6r_arm, ["sdls"], period=0.0)


def test_step_refuses_bad_input_by_name(paper6r_arm):
    s = DLS(paper6r_arm)
    with pytest.raises(ValueError, match="q"):
        s.joint_velocity(np.array([0, 0, np.nan, 0, 0, 0]), np.zeros(6))
    with pytest.raises(ValueError, match="twist"):
        s.joint_velocity(np.zeros(6), np.full(6, 1e200))
    np.testing.assert_array_equal(s.joint_velocity(list(np.zeros(6)), [0.0] * 6), np.zeros(6))
