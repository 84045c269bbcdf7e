"""The compiled pose error against numpy and Pinocchio, bit for bit (:mod:`singav.pose_error`).

numpy's 3x3 products and norms are its BLAS's (OpenBLAS): on FMA hardware (every x86-64 CPU
since 2013) ``fma(a2, b2, fma(a1, b1, a0 b0))``; the kernels round the same way. Where numpy's
BLAS does not (detected below), the two agree to 2 ulp instead.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from singav.pose_error import log3, matmul3, matmul3_bt, norm3

RNG = np.random.default_rng(11)


def _blas_uses_fma() -> bool:
    """Whether numpy's 3x3 product rounds as an FMA chain (on 200 random products)."""
    C = np.empty((3, 3))
    for _ in range(200):
        A, B = RNG.normal(size=(3, 3)), RNG.normal(size=(3, 3))
        matmul3(A, B, C)
        if not np.array_equal(C, A @ B):
            return False
    return True


EXACT = _blas_uses_fma()


def _check(got, want):
    if EXACT:
        assert np.array_equal(got, want)
    else:  # pragma: no cover - a BLAS without FMA
        np.testing.assert_allclose(got, want, rtol=4e-16, atol=4e-16)


def _rotations(n: int) -> list[np.ndarray]:
    """Rotations of angles from π (the singular branch of log3) down to 1e-13 rad, and their
    products with others (slightly off orthonormal, as R_d Rᵀ of a closed loop is)."""
    out = []
    for scale in (np.pi, 1.0, 1e-2, 1e-4, 1e-6, 1e-9, 1e-13):
        for _ in range(n):
            v = RNG.normal(size=3)
            v *= (scale - RNG.uniform(0, 1e-3) * scale if scale == np.pi
                  else RNG.uniform(0, scale)) / np.linalg.norm(v)
            out.append(pin.exp3(v))
            out.append(pin.exp3(v) @ pin.exp3(RNG.normal(size=3)).T @ pin.exp3(RNG.normal(size=3)))
    return out


def test_log3_is_pinocchios_bit_for_bit():
    w = np.empty(3)
    for R in _rotations(400):
        log3(R, w)
        assert np.array_equal(w, pin.log3(R)), R


@pytest.mark.parametrize("layout", ["C", "F"])
def test_products_and_norms_are_numpys(layout):
    C = np.empty((3, 3))
    for _ in range(3000):
        A, B = (np.asarray(RNG.normal(size=(3, 3)), order=layout) for _ in range(2))
        matmul3(np.ascontiguousarray(A), np.ascontiguousarray(B), C)
        _check(C, A @ B)
        matmul3_bt(np.ascontiguousarray(A), np.ascontiguousarray(B), C)
        _check(C, A @ B.T)
        x = RNG.normal(size=3) * 10.0 ** RNG.uniform(-10, 2)
        _check(norm3(x[0], x[1], x[2]), np.linalg.norm(x))


def test_the_closed_loops_orientation_error():
    """log3(R_d Rᵀ) as the Python loop computes it, with R from Pinocchio's SE3."""
    w, M = np.empty(3), np.empty((3, 3))
    for _ in range(2000):
        Rd = pin.exp3(RNG.normal(size=3))
        R = pin.SE3(pin.exp3(RNG.normal(size=3) * 1e-3) @ Rd, np.zeros(3)).rotation
        matmul3_bt(np.ascontiguousarray(Rd), np.ascontiguousarray(R), M)
        log3(M, w)
        _check(w, pin.log3(Rd @ R.T))
