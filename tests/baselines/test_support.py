"""The baseline tests' helpers (tests/helpers.py): synthetic Jacobians, regular configurations."""

from __future__ import annotations

import numpy as np
from helpers import regular_configurations, synthetic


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


