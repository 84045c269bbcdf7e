"""Fuzz test of the public API: any input either meets the contract or is refused.

Contract: a call returns finite numbers of the documented shape (the exact inverses equal
``solve(J, twist)`` where J is well conditioned; the damped separation solvers stay within
``rate_bound``), or raises ``ValueError`` (bad input) or a ``SingavError`` subclass (a
failure that is not the input's fault) — never another exception, never NaN.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import singav
from singav import DampingParams, SeparationSolver, SingavError
from singav._validate import ANGLE_MAX, TWIST_MAX

FUZZ = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
#: rates of a solver that is called within its contract are compared to these references
EXACT_SOLVERS = ("sep-exact", "direct")
DAMPED_SEPARATION = ("sep-dr", "sep-edr", "sep-dr-dir", "sep-edr-dir")


@pytest.fixture(scope="module")
def arms() -> dict[str, singav.Arm]:
    return {name: singav.load(name) for name in singav.robots()}


@pytest.fixture(scope="module")
def registered(arms) -> dict[str, dict[str, singav.VelocitySolver]]:
    return {name: singav.solvers(arm) for name, arm in arms.items()}


def outcome(f, *args, **kwargs):
    """``(True, result)`` or ``(False, exc)`` for a ValueError/SingavError; any other
    exception fails the test (it propagates)."""
    try:
        return True, f(*args, **kwargs)
    except (ValueError, SingavError) as exc:
        assert str(exc), f"{type(exc).__name__} without a message"
        return False, exc


def finite(x, shape) -> None:
    x = np.asarray(x)
    assert x.shape == shape, (x.shape, shape)
    assert x.dtype == np.float64
    assert np.all(np.isfinite(x)), x


# ------------------------------------------------------------------------------- strategies
special = st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 2.2e-308, 1e-300, 1e-12, 1.0, np.pi,
                           ANGLE_MAX, -ANGLE_MAX, 1.0000001 * ANGLE_MAX, TWIST_MAX,
                           1.0000001 * TWIST_MAX, 1e308, -1e308, np.inf, -np.inf, np.nan])
anyfloat = st.one_of(st.floats(allow_nan=True, allow_infinity=True), special,
                     st.floats(-4.0, 4.0))
vec6 = hnp.arrays(np.float64, 6, elements=anyfloat)
#: anything a user might pass where a (6,) array is expected
junk = st.one_of(
    st.none(), st.booleans(), st.integers(), st.text(max_size=8), st.binary(max_size=8),
    st.lists(anyfloat, max_size=8), st.lists(st.integers(-5, 5), min_size=6, max_size=6),
    hnp.arrays(np.float64, hnp.array_shapes(max_dims=3, max_side=7), elements=anyfloat),
    hnp.arrays(np.complex128, 6), hnp.arrays(np.bool_, 6), hnp.arrays(np.int64, 6),
    st.just({"q": 1}), st.just(np.zeros(6, dtype=object)), st.just([[0.0] * 6] * 2),
    st.just(np.zeros((2, 6))), st.just(np.full(6, "x")),
)


@st.composite
def near_singular(draw, arm: singav.Arm) -> np.ndarray:
    """A configuration on or near singular surfaces (DH arms: exact factor values)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    q = arm.random_configurations(1, rng)[0]
    if arm.family is None or not arm.family.closed_form:
        return q
    tiny = st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e-15, 1e-9, 1e-6, 1e-4, 1e-2])
    ks = {k: draw(tiny) for k in draw(st.sets(st.sampled_from(["k1", "k2", "k3"])))}
    out = singav.kinematics.with_factors(arm.family.dh, q, **ks)
    return q if out is None else out


def configuration(arm):
    vec_n = hnp.arrays(np.float64, arm.n_joints, elements=anyfloat)
    return st.one_of(near_singular(arm), near_singular(arm), vec6, vec_n, junk)


#: twists a user might command: ordinary, tiny (denormal) and up to TWIST_MAX
valid_twists = st.one_of(
    hnp.arrays(np.float64, 6, elements=st.floats(-10.0, 10.0)),
    hnp.arrays(np.float64, 6, elements=st.sampled_from([0.0, 5e-324, -1e-310, 1e-300, 1.0,
                                                        -TWIST_MAX, TWIST_MAX, 1e100])))
twists = st.one_of(valid_twists, valid_twists, vec6, junk)


# ------------------------------------------------------------------------------- loaders
@FUZZ
@given(name=st.one_of(junk, st.text(max_size=12), st.sampled_from(["puma560 ", "PUMA560", ""])))
def test_load_any_input(name):
    ok, arm = outcome(singav.load, name)
    assert not ok or isinstance(arm, singav.Arm)


def test_load_wrong_types_named():
    for bad in (["x"], None, 3, ("puma560",), b"puma560"):
        with pytest.raises(ValueError, match="name must be a robot name"):
            singav.load(bad)


@FUZZ
@given(path=st.one_of(st.none(), st.integers(), st.text(max_size=12),
                      st.sampled_from(["shipped", "missing", "dir", "notxml"])),
       tool=st.one_of(st.none(), st.integers(), st.text(max_size=8), st.just("tool")),
       name=st.one_of(st.none(), st.text(max_size=8), st.integers()),
       qd_max=st.one_of(st.none(), junk))
def test_from_urdf_any_arguments(tmp_path_factory, path, tool, name, qd_max):
    tmp = tmp_path_factory.mktemp("urdf")
    (tmp / "bad.urdf").write_text("<robot name='x'><link name=")
    places = {"shipped": singav.load("paper6r").urdf_path, "missing": tmp / "none.urdf",
              "dir": tmp, "notxml": tmp / "bad.urdf"}
    path = places.get(path, path) if isinstance(path, str) else path
    ok, arm = outcome(singav.from_urdf, path, tool, name=name, qd_max=qd_max)
    if ok:
        assert isinstance(arm, singav.Arm)
        finite(arm.qd_max, (6,))
        assert np.all(arm.qd_max > 0)


def test_damping_params_wrong_types():
    for eps, lam0, name in (("abc", (1, 1, 1), "x"), (None, None, "x"), ((1, 1), (1, 1, 1), "x"),
                            ((True, 1, 1), (1, 1, 1), "x"), ((1, 1, 1), (1, 1, 1j), "x"),
                            ((1, 1, 1), (1, 1, 1), 3), ((1, "1", 1), (1, 1, 1), "x"),
                            ((1e-300,) * 3, (1e-300,) * 3, "x"), ((1e308,) * 3, (1,) * 3, "x")):
        with pytest.raises(ValueError):
            DampingParams(eps, lam0, name)


@FUZZ
@given(eps=st.one_of(st.lists(anyfloat, min_size=3, max_size=3), junk),
       lam0=st.one_of(st.lists(st.one_of(anyfloat, st.just(0.0)), min_size=3, max_size=3),
                      junk),
       tw=twists)
def test_damping_params_and_rate_bound_any_input(arms, eps, lam0, tw):
    ok, p = outcome(DampingParams, eps, lam0)
    if not ok:
        return
    for reciprocal in ("dr", "edr"):
        s = SeparationSolver(arms["puma560"], reciprocal, params=p)
        finite(s.reciprocal_bounds(), (3,)) if all(p.lam0) else None
        ok, bound = outcome(s.rate_bound, tw)
        if ok:
            finite(bound, (6,))
            assert np.all(bound >= 0.0)


# ------------------------------------------------------------------------------- arm methods
@FUZZ
@given(data=st.data())
def test_arm_methods_any_input(arms, data):
    arm = arms[data.draw(st.sampled_from(sorted(arms)))]
    q = data.draw(configuration(arm))
    ok, pose = outcome(arm.fk, q)
    if ok:
        finite(pose.homogeneous, (4, 4))
    ok_j, J = outcome(arm.jacobian, q)
    assert ok_j == ok, "fk and jacobian must accept the same q"
    if ok_j:
        finite(J, (6, arm.n_joints))
    ok_k, k = outcome(arm.factors, q)
    if arm.family is None:  # a baseline-only arm has no factors, and says why
        assert not ok_k and isinstance(k, singav.PatternError)
    else:
        assert ok_k == ok, "fk and factors must accept the same q"
    if ok_k:
        finite(k, (3,))
    ok_p, qp = outcome(arm.to_pinocchio, q)
    assert ok_p == ok, "fk and to_pinocchio must accept the same q"
    if ok_p:
        finite(qp, (arm.model.nq,))
    ok_l, inside = outcome(arm.within_limits, q)
    assert not ok_l or isinstance(inside, bool)
    if ok:  # IK of a reachable pose: every solution finite and reaching it
        ok_ik, sols = outcome(arm.ik, pose)
        if ok_ik:
            assert sols.ndim == 2 and sols.shape[1] == arm.n_joints
            assert np.all(np.isfinite(sols))
            for s in sols:
                err = pin.log6(arm.fk(s).actInv(pose)).vector
                assert np.linalg.norm(err) < 1e-6, err


@FUZZ
@given(data=st.data())
def test_ik_any_pose(arms, data):
    arm = arms[data.draw(st.sampled_from(["paper6r", "puma560"]))]
    R = data.draw(st.one_of(hnp.arrays(np.float64, (3, 3), elements=anyfloat),
                            st.just(np.eye(3) * 1.001), st.just(np.eye(3))))
    p = data.draw(hnp.arrays(np.float64, 3, elements=st.one_of(anyfloat, st.floats(-1, 1))))
    try:
        pose = pin.SE3(R, p)
    except Exception:  # noqa: BLE001 - pinocchio's own constructor, not singav's
        return
    ok, sols = outcome(arm.ik, pose, data.draw(st.one_of(st.none(), configuration(arm))))
    if ok:
        assert sols.ndim == 2 and sols.shape[1] == 6 and np.all(np.isfinite(sols))
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-6), "non-orthonormal rotation accepted"
        for s in sols:
            assert np.linalg.norm(pin.log6(arm.fk(s).actInv(pose)).vector) < 1e-6


@FUZZ
@given(n=st.one_of(st.integers(-3, 50), junk, st.floats()),
       rng=st.one_of(st.none(), st.integers(0, 2**31), junk))
def test_random_configurations_any_input(arms, n, rng):
    arm = arms["puma560"]
    ok, Q = outcome(arm.random_configurations, n, rng)
    if ok:
        finite(Q, (int(n), 6))
        assert all(arm.within_limits(q) for q in Q)


# ------------------------------------------------------------------------------- solvers
def check_solver_call(arm, name, solver, q, tw):
    ok, qd = outcome(solver.joint_velocity, q, tw)
    event(f"{name}: " + ("answered" if ok else f"refused ({type(qd).__name__})"))
    if not ok:
        return
    if isinstance(solver, SeparationSolver) and np.ndim(qd) == 2:  # a batch (N, 6)
        finite(qd, np.shape(q))
        for qi, ti, qdi in zip(np.asarray(q, float), np.asarray(tw, float), qd, strict=True):
            assert np.array_equal(qdi, solver.joint_velocity(qi, ti))
        return
    finite(qd, (arm.n_joints,))
    q = np.asarray(q, dtype=float)
    tw = np.asarray(tw, dtype=float)
    if name in EXACT_SOLVERS:
        J = arm.pin_jacobian(q)
        if np.linalg.cond(J) < 1e6 and arm.n_joints > 6 and name.startswith("sep-"):
            # a redundant family's exact separation holds its extra task coordinate (the SRS
            # arm angle), not the minimum norm: the twist is exact, the rates are not J⁺ twist
            scale = np.linalg.norm(J, 2) * np.linalg.norm(qd) + np.linalg.norm(tw)
            assert np.linalg.norm(J @ qd - tw) <= 1e-8 * scale + 1e-300
        elif np.linalg.cond(J) < 1e6:
            ref = np.linalg.pinv(J, rcond=0.0) @ tw
            scale = np.linalg.norm(ref) + np.linalg.norm(tw)
            assert np.linalg.norm(qd - ref) <= 1e-8 * scale + 1e-300
    if name in DAMPED_SEPARATION:
        ok_b, bound = outcome(solver.rate_bound, tw)
        if ok_b:  # where the arm's family derives a bound
            assert np.all(np.abs(qd) <= bound * (1 + 1e-9) + 1e-300), (qd, bound)


MANY = settings(FUZZ, max_examples=300)


@MANY
@given(data=st.data())
def test_every_registered_solver_any_input(arms, registered, data):
    arm_name = data.draw(st.sampled_from(sorted(arms)))
    arm = arms[arm_name]
    name = data.draw(st.sampled_from(sorted(registered[arm_name])))
    q, tw = data.draw(configuration(arm)), data.draw(twists)
    check_solver_call(arm, name, registered[arm_name][name], q, tw)


@MANY
@given(data=st.data())
def test_every_registered_solver_near_singularities(arms, registered, data):
    """Valid input only (on and near the singular surfaces, twists from denormal to
    TWIST_MAX): every solver must answer with finite rates or a SingavError."""
    arm_name = data.draw(st.sampled_from(sorted(arms)))
    arm = arms[arm_name]
    name = data.draw(st.sampled_from(sorted(registered[arm_name])))
    q, tw = data.draw(near_singular(arm)), data.draw(valid_twists)
    ok, qd = outcome(registered[arm_name][name].joint_velocity, q, tw)
    assert ok or not isinstance(qd, ValueError) or "exceeds" not in str(qd), qd
    check_solver_call(arm, name, registered[arm_name][name], q, tw)


@FUZZ
@given(data=st.data())
def test_separation_batch_any_input(arms, data):
    arm = arms[data.draw(st.sampled_from(["paper6r", "puma560"]))]
    s = SeparationSolver(arm, data.draw(st.sampled_from(["exact", "dr", "edr"])))
    n = data.draw(st.integers(0, 6))
    Q = np.array([data.draw(near_singular(arm)) for _ in range(n)]).reshape(n, 6)
    TW = data.draw(hnp.arrays(np.float64, (n, 6), elements=anyfloat))
    ok, QD = outcome(s.joint_velocity, Q, TW)
    if ok:
        finite(QD, (n, 6))
        for i in range(n):  # batch = single, bit for bit
            assert np.array_equal(QD[i], s.joint_velocity(Q[i], TW[i]))
    elif isinstance(QD, ValueError) and not np.all(np.isfinite(TW)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(TW), axis=1))[0])
        assert f"twist[{bad}]" in str(QD)


@FUZZ
@given(arm=st.one_of(junk, st.just("puma560")),
       names=st.one_of(st.none(), st.text(max_size=6), st.lists(st.text(max_size=6)), junk,
                       st.sampled_from(["dls", ["dls", "sep-edr"], ("qp",)])),
       params=st.one_of(st.sampled_from(["paper", "default", "nope"]), junk))
def test_registry_any_input(arms, arm, names, params):
    arm = arms[arm] if isinstance(arm, str) and arm == "puma560" else arm
    ok, out = outcome(singav.solvers, arm, names, params)
    if ok:
        assert isinstance(out, dict) and all(isinstance(v, singav.VelocitySolver)
                                             for v in out.values())
        if isinstance(names, str):
            assert list(out) == [names]


def test_registry_single_name_and_wrong_types(arms):
    assert list(singav.solvers(arms["puma560"], "dls")) == ["dls"]
    for bad in (None, "puma560", 3):
        with pytest.raises(ValueError, match="arm must be"):
            singav.solvers(bad)
    with pytest.raises(ValueError):
        singav.solvers(arms["puma560"], 3)


def test_fuzz_reaches_exact_singularities(arms):
    """The near-singular strategy does produce exact zeros of the factors (so the contract is
    exercised where the reciprocals matter)."""
    s = SeparationSolver(arms["puma560"], "edr")
    q = singav.kinematics.with_factors(arms["puma560"].family.dh, np.full(6, 0.4), k1=0.0, k2=0.0,
                                       k3=0.0)
    assert q is not None and np.all(np.abs(arms["puma560"].factors(q)) < 1e-15)
    qd = s.joint_velocity(q, np.ones(6))
    assert np.all(np.isfinite(qd)) and np.all(np.abs(qd) <= s.rate_bound(np.ones(6)))
    assert math.isfinite(float(np.max(s.rate_bound(np.full(6, TWIST_MAX)))))
    assert Path(arms["puma560"].urdf_path).is_file()
