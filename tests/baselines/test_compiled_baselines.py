"""Compiled baselines (:mod:`singav.baselines._compiled`) against their numpy references.

The compiled thin SVD against ``np.linalg.svd``; each compiled method against its reference
function on ≥ 10⁴ Pinocchio Jacobians per arm (paper6r, puma560, ur5; random and exactly
singular configurations) through the batch kernel, on 6 x 7 Jacobians made by appending a
column, and on a few hundred through the single call and the solver classes; single call =
batch bit for bit; bad input refused by name.

Tolerances. Two backward-stable computations of the same rates differ by the rounding of J
(‖δJ‖ ≈ ε_mach σ_1) times the sensitivity of the rates to J:

* DLS, selective damping, J-PARSE, pseudo-inverse (rates ``Σ g(σ_i) v_i u_iᵀ ẋ``): the
  sensitivity is bounded by the Lipschitz constant L of the gain g, so the bound is
  ``‖a − b‖ ≤ 1e-12 ‖b‖ + 4 ε_mach σ_1 L ‖ẋ‖`` (:func:`spectral_floor`). The floor matters
  where the rates are much smaller than the twist times the largest gain, or at exactly
  singular configurations, where σ_6 is rounding noise of size ε σ_1 in both codes and
  DLS's gain σ_6/λ² turns it into ε σ_1 ‖ẋ‖/λ².
* SDLS clamps each singular direction on its own, so its rates depend on the singular vectors
  themselves, which two SVDs fix only up to a rotation ≈ n ε σ_1/δ within a pair of singular
  values δ apart: ``‖a − b‖ ≤ 1e-12 ‖b‖ + 64 ε_mach (σ_1/δ) γ_max/dt`` (:func:`sdls_floor`;
  each clamped term is at most γ_max/dt).
* The direct inverse is undamped: ``np.linalg.solve`` and the SVD solve differ by up to
  ≈ κ(J) ε_mach relative. Asserted: 1e-12 relative where κ < 1e3, ``8 κ ε_mach`` relative
  elsewhere; both refuse the same configurations (σ_6 < rcond σ_1).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import singav
from singav.arms.chain import chain_jacobian
from singav.arms.compiled import compiled_kinematics
from singav.baselines import DLS, SDLS, DirectInverse, JParse, SelectiveDamping, ServoScaling
from singav.baselines import _compiled as C
from singav.baselines.direct import direct_rates
from singav.baselines.dls import dls_rates
from singav.baselines.jparse import jparse_rates
from singav.baselines.sdls import RANK_TOL, sdls_step
from singav.baselines.selective import selective_rates
from singav.baselines.servo import pinv_rates

EPS = np.finfo(np.float64).eps
ARMS = ("paper6r", "puma560", "ur5")
N_RANDOM, N_SINGULAR = 10_000, 2_000
SINGULAR_MESSAGE = re.compile(r"Jacobian is singular: σ_min/σ_max = \S+ < 1e-12$")


# ----------------------------------------------------------------------------- samples
@cache
def load(name: str) -> singav.Arm:
    return singav.load(name)


def singular_configurations(arm: singav.Arm, n: int, rng: np.random.Generator) -> np.ndarray:
    """n exactly singular configurations: DH arms k1 = 0, k2 = 0, k3 = 0, k1 = k3 = 0 and
    k2 = k3 = 0 in turn (:func:`singav.kinematics.with_factors`); ur5 (k2 = a3 sin θ3,
    k3 = sin θ5) θ5 = 0, θ3 = 0 and both."""
    dh = getattr(arm.family, "dh", None)
    cases = ([{"k1": 0.0}, {"k2": 0.0}, {"k3": 0.0}, {"k1": 0.0, "k3": 0.0},
              {"k2": 0.0, "k3": 0.0}] if dh is not None else [(4,), (2,), (2, 4)])
    out: list[np.ndarray] = []
    while len(out) < n:
        q = arm.random_configurations(1, rng)[0]
        case = cases[len(out) % len(cases)]
        if dh is not None:
            q = singav.kinematics.with_factors(dh, q, **case)
            if q is None:
                continue
        else:
            q[list(case)] = 0.0
        out.append(q)
    return np.array(out)


@cache
def sample(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Js, TW, singular): N_RANDOM random then N_SINGULAR exactly singular Pinocchio
    Jacobians of the arm, standard normal twists, and which rows are the singular ones."""
    arm = load(name)
    rng = np.random.default_rng(sum(map(ord, name)))
    Q = np.vstack([arm.random_configurations(N_RANDOM, rng),
                   singular_configurations(arm, N_SINGULAR, rng)])
    Js = np.array([arm.pin_jacobian(q) for q in Q])
    singular = np.arange(len(Q)) >= N_RANDOM
    return Js, rng.standard_normal((len(Q), 6)), singular


def with_seventh_column(Js: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """6 x 7 Jacobians: a random column on even rows, on odd rows a column in the range of J
    (J times a random vector), so that singular Jacobians stay singular."""
    even = (np.arange(len(Js)) % 2 == 0)[:, None]
    extra = np.where(even, 0.5 * rng.standard_normal((len(Js), 6)),
                     np.einsum("nij,nj->ni", Js, rng.standard_normal((len(Js), 6))))
    return np.concatenate([Js, extra[:, :, None]], axis=2)


# ----------------------------------------------------------------------------- methods
#: The absolute floor of a tolerance, from the singular values s of J and the twist.
Floor = Callable[[np.ndarray, np.ndarray], float]


def spectral_floor(L: float) -> Floor:
    """``4 ε_mach σ_1 L ‖ẋ‖`` for a method whose gain has Lipschitz constant L (units J⁻²)."""
    return lambda s, twist: 4 * EPS * s[0] * L * np.linalg.norm(twist)


def jparse_floor(gamma: float, kp: float, kw: float) -> Floor:
    """J-PARSE's gains 1/σ (σ > γσ_1) and kσ/(γσ_1)² have |g'| ≤ (1 + k)/(γσ_1)²."""
    return lambda s, twist: (4 * EPS * s[0] * (1 + max(kp, kw)) / (gamma * s[0]) ** 2
                             * np.linalg.norm(twist))


def sdls_floor(gamma_max: float, dt: float) -> Floor:
    """``64 ε_mach (σ_1/δ) γ_max/dt`` with δ the smallest gap between two live σ_i."""
    def floor(s: np.ndarray, twist: np.ndarray) -> float:
        live = s[s > RANK_TOL * s[0]]
        delta = np.min(-np.diff(live)) if live.size > 1 else s[0]
        return 64 * EPS * s[0] / max(delta, 1e-300) * gamma_max / dt
    return floor


def dls_L(lambda_max: float, epsilon: float) -> float:
    """A bound on the Lipschitz constant of the DLS and selective gains: σ/(σ² + λ²) has
    |g'| ≤ 1/(σ² + λ²), which the schedule keeps ≤ 1/min(λ_max, ε)² ≤ 1/λ_max² + 1/ε²."""
    return 1 / lambda_max**2 + 1 / epsilon**2


#: name -> (kernel, reference rates of a 6x6 J, floor of the tolerance)
METHODS: dict[str, tuple[C.Kernel, Callable[[np.ndarray, np.ndarray], np.ndarray], Floor]] = {
    "dls": (C.Kernel("dls", (0.05, 0.05)), lambda J, t: dls_rates(J, t),
            spectral_floor(dls_L(0.05, 0.05))),
    "dls-const": (C.Kernel("dls", (0.01, np.inf)), lambda J, t: dls_rates(J, t, 0.01, np.inf),
                  spectral_floor(dls_L(0.01, np.inf))),
    "selective": (C.Kernel("selective", (0.05, 0.05, 0)), lambda J, t: selective_rates(J, t),
                  spectral_floor(dls_L(0.05, 0.05))),
    "selective-smallest": (C.Kernel("selective", (0.02, 0.1, 1)),
                           lambda J, t: selective_rates(J, t, 0.02, 0.1, "smallest"),
                           spectral_floor(dls_L(0.02, 0.1))),
    "sdls": (C.Kernel("sdls", (np.pi / 4, 1.0, RANK_TOL)), lambda J, t: sdls_step(J, t),
             sdls_floor(np.pi / 4, 1.0)),
    "sdls-dt": (C.Kernel("sdls", (np.pi / 4, 0.01, RANK_TOL)),
                lambda J, t: sdls_step(J, t * 0.01) / 0.01, sdls_floor(np.pi / 4, 0.01)),
    "jparse": (C.Kernel("jparse", (0.1, 1.0, 1.0)), lambda J, t: jparse_rates(J, t),
               jparse_floor(0.1, 1.0, 1.0)),
    "jparse-gains": (C.Kernel("jparse", (0.2, 2.0, 3.0)),
                     lambda J, t: jparse_rates(J, t, 0.2, 2.0, 3.0), jparse_floor(0.2, 2.0, 3.0)),
}
DIRECT = C.Kernel("direct", (1e-12,))
#: The methods with the default parameters of their solver classes.
DEFAULTS = ("dls", "selective", "sdls", "jparse")


def reference_or_singular(ref: Callable[[np.ndarray, np.ndarray], np.ndarray], J: np.ndarray,
                          twist: np.ndarray) -> np.ndarray | None:
    try:
        return ref(J, twist)
    except singav.SingularConfiguration:
        return None


def assert_agree(got: np.ndarray, ref: np.ndarray, floor: float, what: str) -> None:
    err = np.linalg.norm(got - ref)
    bound = 1e-12 * np.linalg.norm(ref) + floor
    assert err <= bound, f"{what}: |a - b| = {err:.3g} > {bound:.3g}, |b| = {ref}"


def assert_direct_agrees(got: np.ndarray, ref: np.ndarray, kappa: float, what: str) -> None:
    err = np.linalg.norm(got - ref) / np.linalg.norm(ref)
    bound = 1e-12 if kappa < 1e3 else 8 * kappa * EPS
    assert err <= bound, f"{what}: relative error {err:.3g} > {bound:.3g} (κ = {kappa:.3g})"


# ----------------------------------------------------------------------------- SVD
def assert_svd(J: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    U, s, V = C.svd(J)
    ref = np.linalg.svd(J, compute_uv=False)
    s1 = max(ref[0], np.finfo(float).tiny)
    assert U.shape == (6, 6) and s.shape == (6,) and V.shape == (J.shape[1], 6)
    assert np.all(s >= 0) and np.all(np.diff(s) <= 0)
    assert np.max(np.abs(U * s @ V.T - J)) <= 1e-14 * s1
    assert np.max(np.abs(U.T @ U - np.eye(6))) <= 1e-14
    assert np.max(np.abs(V.T @ V - np.eye(6))) <= 1e-14
    assert np.max(np.abs(s - ref)) <= 1e-14 * s1
    return U, s, V


@pytest.mark.parametrize("name", ARMS)
def test_svd_of_pinocchio_jacobians(name):
    Js, _, singular = sample(name)
    rng = np.random.default_rng(1)
    pick = np.r_[np.arange(0, N_RANDOM, 10), np.flatnonzero(singular)[::4]]
    J7 = with_seventh_column(Js[pick], rng)
    for J, J7_ in zip(Js[pick], J7, strict=True):
        assert_svd(J)
        assert_svd(J7_)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([6, 7]), zeros=st.integers(0, 3),
       spread=st.floats(0.0, 16.0), exponent=st.integers(-900, 900))
def test_svd_of_constructed_matrices(seed, n, zeros, spread, exponent):
    """U diag(σ) Vᵀ scaled by 2^exponent, σ spread over 10^-spread..1, some exactly 0."""
    rng = np.random.default_rng(seed)
    U0 = np.linalg.qr(rng.standard_normal((6, 6)))[0]
    V0 = np.linalg.qr(rng.standard_normal((n, 6)))[0]
    sigma = np.sort(10.0 ** rng.uniform(-spread, 0.0, 6))[::-1]
    sigma[6 - zeros:] = 0.0
    assert_svd(np.ldexp(U0 * sigma @ V0.T, exponent))


def test_svd_exact_zeros_and_power_of_two_scaling():
    rng = np.random.default_rng(2)
    J = load("puma560").pin_jacobian(rng.uniform(-3, 3, 6))
    for k in (-600, 600):  # the scaling by a power of two is exact: the same digits
        U, s, V = C.svd(J)
        U2, s2, V2 = C.svd(np.ldexp(J, k))
        assert np.array_equal(np.ldexp(s, k), s2) and np.array_equal(U, U2)
        assert np.array_equal(V, V2)
    Jr = J.copy()
    Jr[2] = 0.0  # a task direction no joint moves: σ_6 = 0 exactly
    U, s, V = assert_svd(Jr)
    assert s[5] == 0.0 and abs(abs(U[2, 5]) - 1.0) <= 1e-15
    U, s, V = assert_svd(np.hstack([J, np.zeros((6, 1))]))  # a joint that moves nothing
    assert np.array_equal(V[6], np.zeros(6))
    np.testing.assert_allclose(s, np.linalg.svd(J, compute_uv=False), rtol=0, atol=1e-14 * s[0])
    U, s, V = assert_svd(np.zeros((6, 7)))
    assert np.array_equal(s, np.zeros(6)) and np.array_equal(U, np.eye(6))


# ----------------------------------------------------------------------------- batch = reference
@pytest.mark.parametrize("name", ARMS)
def test_batch_kernels_equal_their_references(name):
    """Every row (12000: 10⁴ random, 2000 singular) for the default parameters, every fifth
    row for the others."""
    Js, TW, _ = sample(name)
    S = np.linalg.svd(Js, compute_uv=False)
    for method, (kernel, ref, floor) in METHODS.items():
        rows = np.arange(len(Js)) if method in DEFAULTS else np.arange(0, len(Js), 5)
        OUT = kernel.batch(Js[rows], TW[rows])
        for out, i in zip(OUT, rows, strict=True):
            assert_agree(out, ref(Js[i], TW[i]), floor(S[i], TW[i]), f"{name} {method} row {i}")


@pytest.mark.parametrize("name", ARMS)
def test_direct_batch_equals_reference_and_refuses_the_same_rows(name):
    Js, TW, singular = sample(name)
    OUT, ST = DIRECT.batch_status(Js, TW)
    kappa = np.linalg.cond(Js)
    refused = []
    for i in range(len(Js)):
        ref = reference_or_singular(direct_rates, Js[i], TW[i])
        refused.append(ref is None)
        if ref is not None:
            assert ST[i] == C.OK
            assert_direct_agrees(OUT[i], ref, kappa[i], f"{name} row {i}")
    assert np.array_equal(ST == C.SINGULAR, np.array(refused))
    assert np.all(ST[singular] == C.SINGULAR) and np.all(np.isnan(OUT[singular]))
    assert np.all(ST[~singular] == C.OK)
    with pytest.raises(singav.SingularConfiguration, match=r"^Js\[10000\]: Jacobian is singular"):
        DIRECT.batch(Js, TW)


@pytest.mark.parametrize("name", ARMS)
def test_pinv_batch_equals_reference_where_applied(name):
    """Servo applies J⁺ẋ only at κ < κ_hard = 30; compared up to κ < 1e3."""
    Js, TW, _ = sample(name)
    kernel = C.Kernel("pinv")
    OUT = kernel.batch(Js, TW)
    for i in np.flatnonzero(np.linalg.cond(Js) < 1e3):
        s = np.linalg.svd(Js[i], compute_uv=False)
        ref = pinv_rates(*np.linalg.svd(Js[i]), TW[i])
        assert_agree(OUT[i], ref, spectral_floor(1 / s[-1] ** 2)(s, TW[i]), f"{name} row {i}")


# ----------------------------------------------------------------------------- 6 x 7
def sdls_loops(J: np.ndarray, e: np.ndarray, gamma_max: float) -> np.ndarray:
    """SDLS of a 6 x n Jacobian written out loop by loop (Buss & Kim 2005, 6-D adaptation)."""
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    n = J.shape[1]
    rho = [np.linalg.norm(J[:3, j]) + np.linalg.norm(J[3:, j]) for j in range(n)]
    total = np.zeros(n)
    for i in range(6):
        if s[i] <= RANK_TOL * s[0]:
            continue
        N = np.linalg.norm(U[:3, i]) + np.linalg.norm(U[3:, i])
        M = sum(abs(Vt[i, j]) * rho[j] for j in range(n)) / s[i]
        gamma = min(1.0, N / M) * gamma_max
        phi = (U[:, i] @ e) / s[i] * Vt[i]
        if np.max(np.abs(phi)) > gamma:
            phi = gamma * phi / np.max(np.abs(phi))
        total += phi
    if np.max(np.abs(total)) > gamma_max:
        total = gamma_max * total / np.max(np.abs(total))
    return total


@pytest.mark.parametrize("name", ARMS)
def test_seven_column_jacobians(name):
    """6 x 7: spectral methods through J = Lᵀ Qᵀ (Jᵀ = Q R, L = Rᵀ 6 x 6), whose rates are
    Q times the reference rates of L; SDLS against :func:`sdls_loops`; the direct inverse is
    the minimum-norm J⁺ẋ; a zero seventh column gives the 6x6 rates and 0."""
    Js6, TW6, _ = sample(name)
    rng = np.random.default_rng(3)
    pick = np.r_[np.arange(0, N_RANDOM, 20), np.arange(N_RANDOM, len(Js6), 8)]
    Js, TW = with_seventh_column(Js6[pick], rng), TW6[pick]
    zero = np.concatenate([Js6[pick], np.zeros((len(pick), 6, 1))], axis=2)
    for method, (kernel, ref, floor) in METHODS.items():
        OUT, OUT0 = kernel.batch(Js, TW), kernel.batch(zero, TW)
        for i in range(len(Js)):
            s = np.linalg.svd(Js[i], compute_uv=False)
            if method.startswith("sdls"):
                dt = kernel.params[1]
                expected = sdls_loops(Js[i], TW[i] * dt, kernel.params[0]) / dt
            else:
                Q, R = np.linalg.qr(Js[i].T)
                expected = Q @ ref(R.T, TW[i])
            assert_agree(OUT[i], expected, floor(s, TW[i]), f"{name} {method} 6x7 row {i}")
            s6 = np.linalg.svd(Js6[pick[i]], compute_uv=False)
            assert_agree(OUT0[i], np.r_[ref(Js6[pick[i]], TW[i]), 0.0], floor(s6, TW[i]),
                         f"{name} {method} zero column row {i}")
            assert OUT0[i, 6] == 0.0
    OUT, ST = DIRECT.batch_status(Js, TW)
    for i in range(len(Js)):
        Q, R = np.linalg.qr(Js[i].T)
        ref = reference_or_singular(direct_rates, R.T, TW[i])
        assert (ref is None) == (ST[i] == C.SINGULAR)
        if ref is not None:
            assert_direct_agrees(OUT[i], Q @ ref, np.linalg.cond(Js[i]), f"{name} 6x7 row {i}")
            residual = np.linalg.norm(Js[i] @ OUT[i] - TW[i])
            assert residual <= 64 * EPS * np.linalg.cond(Js[i]) * np.linalg.norm(TW[i])


# ----------------------------------------------------------------------------- single calls
@pytest.mark.parametrize("name", ARMS)
def test_single_call_is_the_batch_bit_for_bit(name):
    Js, TW, _ = sample(name)
    rows = np.r_[np.arange(0, N_RANDOM, 100), np.arange(N_RANDOM, len(Js), 40)]
    J7 = with_seventh_column(Js[rows], np.random.default_rng(4))
    for kernel, _, _ in [*METHODS.values(), (DIRECT, None, None), (C.Kernel("pinv"), None, None)]:
        for batch in (Js[rows], J7):
            OUT, ST = kernel.batch_status(batch, TW[rows])
            for J, tw, out, status in zip(batch, TW[rows], OUT, ST, strict=True):
                single_status, single = kernel.call(J, tw)
                assert single_status == status and np.array_equal(single, out, equal_nan=True)


def solver_floor(solver: object) -> Floor:
    """The tolerance floor of a solver's method (as in the batch tests; Servo: κ < 30)."""
    if isinstance(solver, (DLS, SelectiveDamping)):
        return spectral_floor(dls_L(solver.lambda_max, solver.eps))
    if isinstance(solver, SDLS):
        return sdls_floor(solver.gamma_max, solver.dt)
    if isinstance(solver, JParse):
        return jparse_floor(solver.gamma, solver.gain_position, solver.gain_angular)
    return spectral_floor(0.0)


def solver_pairs(arm: singav.Arm) -> list[tuple[object, object]]:
    """(compiled, reference) pairs of every baseline class with a compiled backend."""
    out = []
    for cls, kw in ((DLS, {}), (DLS, {"lambda_max": 0.01, "eps": np.inf}),
                    (SelectiveDamping, {}), (SelectiveDamping, {"variant": "smallest"}),
                    (SDLS, {}), (SDLS, {"dt": 0.01}), (JParse, {}),
                    (JParse, {"gamma": 0.2, "singular_direction_gain": 2.0}),
                    (DirectInverse, {}), (ServoScaling, {})):
        out.append((cls(arm, **kw), cls(arm, **kw, backend="reference")))
    return out


@pytest.mark.parametrize("name", ARMS)
def test_solver_classes_compiled_equal_reference(name):
    """A few hundred single calls through ``joint_velocity``: the compiled backend equals the
    reference one (bounds as in the batch tests); the same exception where it refuses; and the
    compiled step is the kernel on the compiled chain's Jacobian, bit for bit."""
    arm = load(name)
    rng = np.random.default_rng(5)
    Q = np.vstack([arm.random_configurations(150, rng), singular_configurations(arm, 50, rng)])
    chain = compiled_kinematics(arm).chain
    for fast, ref in solver_pairs(arm):
        assert fast.describe() == {**ref.describe(), "backend": "compiled"}
        step = fast._step()
        assert step is not None
        kernel = None if isinstance(fast, ServoScaling) else C.Kernel(step.method, step.params)
        for q in Q:
            twist = rng.standard_normal(6)
            J = arm.pin_jacobian(q)
            try:
                b = ref.joint_velocity(q, twist)
            except singav.SingularConfiguration as exc:
                assert SINGULAR_MESSAGE.match(str(exc))
                with pytest.raises(singav.SingularConfiguration, match=SINGULAR_MESSAGE):
                    fast.joint_velocity(q, twist)
                continue
            a = fast.joint_velocity(q, twist)
            s = np.linalg.svd(J, compute_uv=False)
            if isinstance(fast, DirectInverse):
                assert_direct_agrees(a, b, s[0] / s[-1], f"{fast!r}")
                continue
            assert_agree(a, b, solver_floor(fast)(s, twist), f"{fast!r} at {q}")
            if kernel is not None:  # the step: the kernel on the chain's Jacobian
                assert np.array_equal(a, kernel.solve(chain_jacobian(q, chain), twist))


def test_a_parameter_changed_after_construction_is_used():
    arm = load("paper6r")
    s = DLS(arm)
    q, twist = arm.random_configurations(1, 6)[0], np.ones(6)
    s.joint_velocity(q, twist)
    s.lambda_max = 0.2
    np.testing.assert_allclose(s.joint_velocity(q, twist),
                               dls_rates(arm.pin_jacobian(q), twist, 0.2, 0.05), rtol=1e-12)


# ----------------------------------------------------------------------------- bad input
def test_bad_input_is_refused_by_name():
    k = METHODS["dls"][0]
    J, tw = load("paper6r").pin_jacobian(np.full(6, 0.3)), np.ones(6)
    bad_J = J.copy()
    bad_J[1, 2] = np.nan
    for args, name in (((bad_J, tw), "J"), ((np.ones((6, 5)), tw), "J"),
                       ((np.ones((5, 6)), tw), "J"), ((np.ones((1, 6, 6)), tw), "J"),
                       ((J, [0, 0, np.inf, 0, 0, 0]), "twist"),
                       ((J, np.ones(7)), "twist"), ((J, np.full(6, 1e151)), "twist"),
                       ((J, "abcdef"), "twist")):
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            k.rates(*args)
    Js, TW = np.stack([J] * 5), np.ones((5, 6))
    bad_Js, bad_TW = Js.copy(), TW.copy()
    bad_Js[3, 0, 0] = np.inf
    bad_TW[2, 4] = np.nan
    for args, pattern in (((bad_Js, TW), r"^Js\[3\]"), ((Js, bad_TW), r"^TW\[2\]"),
                          ((Js[:, :, :5], TW), r"^Js\b"), ((Js, TW[:4]), r"^TW\b"),
                          ((Js, TW[:, :5]), r"^TW\b"), ((J, tw), r"^Js\b")):
        with pytest.raises(ValueError, match=pattern):
            k.batch(*args)
    frozen_J, frozen_tw = J.copy(), tw.copy()  # read-only input is read, not refused
    frozen_J.setflags(write=False)
    frozen_tw.setflags(write=False)
    assert np.array_equal(k.rates(frozen_J, frozen_tw), k.rates(J, tw))
    assert np.array_equal(k.batch(frozen_J[None], frozen_tw[None])[0], k.rates(J, tw))
    assert np.array_equal(k.rates(np.asfortranarray(J), tw), k.rates(J, tw))
    for solver in (DLS(load("paper6r")), SDLS(load("paper6r")), DirectInverse(load("paper6r"))):
        with pytest.raises(ValueError, match=r"^J\b"):
            solver.solve_jacobian(bad_J, tw)
        with pytest.raises(ValueError, match=r"^twist\b"):
            solver.solve_jacobian(J, [np.nan] * 6)


def test_sdls_step_beyond_the_twist_bound_is_refused_as_in_the_reference():
    arm = load("paper6r")
    J, twist = arm.pin_jacobian(np.full(6, 0.3)), np.full(6, 1e149)
    messages = []
    for backend in ("compiled", "reference"):
        with pytest.raises(ValueError, match=r"^twist\[0\]") as exc:
            SDLS(arm, dt=100.0, backend=backend).solve_jacobian(J, twist)
        messages.append(str(exc.value))
    assert messages[0] == messages[1]


def test_backend_is_validated():
    arm = load("paper6r")
    for cls in (DLS, SelectiveDamping, SDLS, JParse, DirectInverse, ServoScaling):
        assert cls(arm).backend == "compiled"
        for bad in ("numba", None, 1):
            with pytest.raises(ValueError, match="backend"):
                cls(arm, backend=bad)
    with pytest.raises(ValueError, match="method"):
        C.Kernel("qp")
    with pytest.raises(ValueError, match="parameters"):
        C.Kernel("dls", (0.05,))
