"""Shared helpers of the baseline tests (synthetic Jacobians, regular configurations)."""

from __future__ import annotations

import numpy as np

import singav

#: The exactly singular cases of conftest.singular_configuration exercised by every baseline.
SINGULAR_CASES = ("k1", "k2", "k3", "k1k3")
#: Inputs that every solver must refuse with ValueError.
BAD_VECTORS = (np.zeros(5), np.zeros(7), np.zeros((6, 1)), np.array([0, 0, np.nan, 0, 0, 0]),
               np.array([0, np.inf, 0, 0, 0, 0]), "abcdef")


def orthogonal(rng: np.random.Generator) -> np.ndarray:
    """A random 6x6 orthogonal matrix (QR of a Gaussian matrix, signs fixed)."""
    Q, R = np.linalg.qr(rng.normal(size=(6, 6)))
    return Q * np.sign(np.diag(R))


def synthetic(sigma, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(J, U, V)`` with ``J = U diag(sigma) Vᵀ`` for random orthogonal U, V."""
    U, V = orthogonal(rng), orthogonal(rng)
    return U @ np.diag(np.asarray(sigma, dtype=float)) @ V.T, U, V


def regular_configurations(arm: singav.Arm, n: int, seed: int = 0, smin: float = 0.08,
                           kappa_max: float = np.inf) -> np.ndarray:
    """``n`` random configurations with σ_6 ≥ ``smin`` and σ_1/σ_6 ≤ ``kappa_max``."""
    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    while len(out) < n:
        for q in arm.random_configurations(64, rng):
            s = np.linalg.svd(arm.pin_jacobian(q), compute_uv=False)
            if s[-1] >= smin and s[0] / s[-1] <= kappa_max:
                out.append(q)
                if len(out) == n:
                    break
    return np.array(out)


def twist_within_limits(arm: singav.Arm, q: np.ndarray, rng: np.random.Generator,
                        fraction: float = 0.5) -> np.ndarray:
    """A random twist whose exact joint rates are ``fraction`` of the velocity limits."""
    J = arm.pin_jacobian(q)
    t = rng.normal(size=6)
    return t * fraction / np.max(np.abs(np.linalg.solve(J, t)) / arm.qd_max)


def test_synthetic_jacobian_has_the_chosen_singular_values():
    rng = np.random.default_rng(1)
    sigma = [2.0, 1.0, 0.5, 0.1, 0.01, 0.0]
    J, U, V = synthetic(sigma, rng)
    np.testing.assert_allclose(np.linalg.svd(J, compute_uv=False), sigma, atol=1e-14)
    np.testing.assert_allclose(U.T @ U, np.eye(6), atol=1e-14)
    np.testing.assert_allclose(J @ V[:, 2], 0.5 * U[:, 2], atol=1e-14)


def test_regular_configurations_are_regular(paper6r):
    qs = regular_configurations(paper6r, 3, seed=2, smin=0.1, kappa_max=15)
    for q in qs:
        s = np.linalg.svd(paper6r.pin_jacobian(q), compute_uv=False)
        assert s[-1] >= 0.1 and s[0] / s[-1] <= 15


def assert_equals_solve(solver, configs: np.ndarray, seed: int = 0) -> None:
    """``solver`` equals J⁻¹ẋ (Pinocchio's J) to 1e-8 relative at ``configs``, random twists."""
    rng = np.random.default_rng(seed)
    for q in configs:
        twist = rng.normal(size=6)
        ref = np.linalg.solve(solver.arm.pin_jacobian(q), twist)
        np.testing.assert_allclose(solver.joint_velocity(q, twist), ref, rtol=1e-8,
                                   atol=1e-8 * np.max(np.abs(ref)))
