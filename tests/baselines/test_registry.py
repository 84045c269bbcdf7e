"""The solver registry and the contract every registered solver keeps."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from helpers import BAD_VECTORS, SINGULAR_CASES, singular_configuration

import singav
from singav import baselines
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.baselines import registry

#: The undamped inverses (J⁻¹ or J⁺), refused at the exact singularities.
UNDAMPED = ("direct", "manip-grad")
NAMES = ("direct", "dls", "selective", "sdls", "qp", "jparse", "servo", "task-priority",
         "manip-grad", "pink")


def test_registry_names():
    assert tuple(baselines.ALL) == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_each_builds_and_satisfies_the_protocol(arm, name):
    s = baselines.ALL[name](arm)
    assert isinstance(s, singav.VelocitySolver)
    assert isinstance(s, baselines.PinocchioSolver)
    assert s.name == name and s.arm is arm
    q = arm.random_configurations(1, 0)[0]
    qd = s.joint_velocity(q, 0.01 * np.ones(6))
    assert qd.shape == (6,) and qd.dtype == np.float64 and np.all(np.isfinite(qd))
    assert repr(s).startswith(type(s).__name__)


#: every registry name a six-joint arm builds (the -psi solvers serve SRS arms:
#: tests/baselines/test_srs_registry.py)
SIX = [n for n in baselines.names() if n not in registry.SEPARATION_RULE]


@pytest.mark.parametrize("bad", BAD_VECTORS, ids=repr)
@pytest.mark.parametrize("name", SIX)
def test_every_registered_solver_refuses_bad_inputs(paper6r, name, bad):
    s = baselines.solvers(paper6r, [name])[name]
    with pytest.raises(ValueError):
        s.joint_velocity(bad, np.zeros(6))
    with pytest.raises(ValueError):
        s.joint_velocity(np.zeros(6), bad)


@pytest.mark.parametrize("name", SIX)
def test_every_registered_solver_describes_itself(paper6r, name):
    s = baselines.solvers(paper6r, name)[name]
    d = s.describe()
    assert d and all(isinstance(k, str) for k in d)
    assert isinstance(s.bench_calls, int) and s.bench_calls > 0
    assert s.nominal_call_us > 0


def test_registry_refuses_unknown_names_and_types(paper6r):
    with pytest.raises(ValueError, match="unknown solver"):
        baselines.solvers(paper6r, ["dls", "nope"])
    with pytest.raises(ValueError, match="singav.Arm"):
        baselines.solvers(None)
    with pytest.raises(ValueError, match="names"):
        baselines.solvers(paper6r, 3)
    assert list(baselines.solvers(paper6r, "dls")) == ["dls"]


def test_exports():
    for name in baselines.__all__:
        assert hasattr(baselines, name)
    assert set(baselines.__all__) >= {"DirectInverse", "DLS", "SelectiveDamping", "SDLS",
                                      "CasadiQP", "JParse", "ServoScaling", "ALL"}


def test_singav_registry_includes_the_baselines(paper6r):
    try:
        fac = singav.solver_factories()
    except ImportError as exc:  # the separation solvers live elsewhere
        pytest.skip(f"singav.solver_factories unavailable: {exc}")
    for name in NAMES:
        assert name in fac
    assert isinstance(fac["dls"](paper6r), baselines.DLS)


#: Inputs refused by every baseline, as q or as twist, with ValueError naming the argument:
#: complex (not cast), boolean, text (even of numbers), non-numeric objects, overflow.
CONTRACT_BAD = {
    "complex": np.ones(6) + 1j,
    "complex-zero-imag": np.zeros(6, dtype=complex),
    "bool": np.ones(6, dtype=bool),
    "numeric-text": ["0.1"] * 6,
    "objects": [None] * 6,
    "ragged": [[0.0], [0.0, 0.0]] + [0.0] * 4,
    "huge": np.full(6, 1e308),
    "beyond-bound": np.array([0.0, 0.0, 0.0, 0.0, 0.0, -2.0 * max(TWIST_MAX, ANGLE_MAX)]),
    "scalar": 0.0,
}


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("bad", list(CONTRACT_BAD), ids=str)
def test_contract_bad_input_raises_value_error_naming_it(puma560, name, bad):
    s = baselines.ALL[name](puma560)
    q0 = puma560.random_configurations(1, 0)[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused, not cast with a warning
        with pytest.raises(ValueError, match=r"^q\b"):
            s.joint_velocity(CONTRACT_BAD[bad], 0.1 * np.ones(6))
        with pytest.raises(ValueError, match=r"^twist\b"):
            s.joint_velocity(q0, CONTRACT_BAD[bad])


def test_contract_angle_bound_is_the_documented_one(puma560):
    s = baselines.DLS(puma560)
    q = puma560.random_configurations(1, 0)[0]
    q[3] = ANGLE_MAX  # accepted: the bound itself
    assert np.all(np.isfinite(s.joint_velocity(q, 0.1 * np.ones(6))))
    q[3] = np.nextafter(ANGLE_MAX, np.inf)
    with pytest.raises(ValueError, match=r"q\[3\] \(joint 4\)"):
        s.joint_velocity(q, 0.1 * np.ones(6))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("bad_arm", [None, "puma560", object()], ids=repr)
def test_contract_arm_must_be_an_arm(name, bad_arm):
    with pytest.raises(ValueError, match="arm must be a singav.Arm"):
        baselines.ALL[name](bad_arm)


@pytest.mark.parametrize("name", NAMES)
def test_contract_extreme_valid_input_gives_finite_rates_or_singav_error(arm, name):
    """Twists up to ±TWIST_MAX and down to 1e-300, angles up to ANGLE_MAX, at regular and
    exactly singular configurations: finite rates without a numpy warning, or a SingavError
    (only the undamped inverses may raise, and only at the exact singularities; pink, whose
    frame task's target is the pose one step of the twist ahead, reports a twist near
    TWIST_MAX, whose target pose is not finite, and a q outside the URDF's position limits,
    which it refuses, as a SolverFailure)."""
    s = baselines.ALL[name](arm)
    rng = np.random.default_rng(21)
    regular = [arm.random_configurations(1, rng)[0], np.full(6, ANGLE_MAX)]
    singular = [singular_configuration(arm, w, rng) for w in SINGULAR_CASES]
    twists = [np.full(6, TWIST_MAX), TWIST_MAX * np.sign(rng.normal(size=6)),
              TWIST_MAX * rng.uniform(-1, 1, 6), np.full(6, 1e-300), np.zeros(6)]
    raised = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for i, q in enumerate(regular + singular):
            for tw in twists:
                try:
                    qd = s.joint_velocity(q, tw)
                except singav.SolverFailure:  # pink: its target, or its position limits
                    assert name == "pink" and (np.max(np.abs(tw)) > 1e100
                                               or not arm.within_limits(q))
                    continue
                except singav.SingavError:
                    assert name in UNDAMPED and i >= len(regular)
                    raised += 1
                    continue
                assert qd.shape == (6,) and np.all(np.isfinite(qd))
                if name == "qp":  # the velocity limits hold whatever the command
                    assert np.all(np.abs(qd) <= arm.qd_max)
    assert raised == (len(singular) * len(twists) if name in UNDAMPED else 0)


@pytest.mark.parametrize("backend", ["compiled", "reference"])
@pytest.mark.parametrize("name", ["direct", "dls", "selective", "sdls", "jparse"])
def test_solve_jacobian_never_returns_non_finite_rates(paper6r, name, backend):
    """A finite J so large that the method's products overflow: a SingavError, not NaN."""
    from singav import SingavError

    s = singav.solvers(paper6r, [name])[name]
    s.backend = backend
    J = np.full((6, 6), 1e300)
    J[np.diag_indices(6)] = 1e-300
    for JJ in (J, np.full((6, 6), 1e154) + np.eye(6)):
        try:
            qd = s.solve_jacobian(JJ, np.full(6, 1e150))
        except (SingavError, ValueError) as exc:
            assert str(exc)
        else:
            assert np.all(np.isfinite(qd))


def test_family_neutral_separation_names_build_the_arms_own_form(puma560):
    ur5 = singav.load("ur5")
    built = singav.solvers(ur5, ["sep-edr", "sep-dr", "sep-edr-dir", "sep-dr-dir", "dls"])
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (200, 6))
    q[:100, 4] = rng.uniform(-0.02, 0.02, 100)  # half of them inside the wrist region
    twist = rng.normal(size=(200, 6))
    for neutral in ("sep-edr", "sep-dr"):
        s, own = built[neutral], built[neutral + "-dir"]
        assert s.variant == "direction" and s.reciprocal == own.reciprocal
        np.testing.assert_array_equal(s.joint_velocity(q, twist), own.joint_velocity(q, twist))
    assert list(singav.solvers(ur5))[:3] == ["sep-exact", "sep-dr-dir", "sep-edr-dir"]
    assert {singav.solvers(puma560, [n])[n].variant for n in ("sep-edr", "sep-dr")} == {"paper"}


def test_variant_name_a_family_lacks_is_refused_naming_the_neutral_one(puma560, monkeypatch):
    monkeypatch.setattr(type(puma560.family), "variants", ("paper",))
    with pytest.raises(ValueError, match=r"no 'direction' variant .*use sep-edr, its EDR form"):
        singav.solvers(puma560, ["sep-edr-dir"])
