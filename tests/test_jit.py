"""Compilation helpers (:mod:`singav.jit`): the twins of a kernel give its numbers bit for bit;
explicit signatures; the clock and the fused multiply-add inside kernels."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from numba import njit
from numba.core.dispatcher import Dispatcher

import singav
from singav._trig import sincos
from singav.arms.puma._kernels import _dh_rates
from singav.jit import STEP_SIGNATURE, clock_ns, compiled_for, fma, inlined, interpreted


def test_interpreted_twin_gives_the_kernels_numbers():
    """The interpreted twin of a kernel (its calls replaced by their twins) equals the
    compiled kernel bit for bit; it runs in Python (no numba dispatcher in its globals)."""
    rng = np.random.default_rng(0)
    twin = interpreted(sincos)
    for x in np.concatenate([rng.uniform(-1e4, 1e4, 2000), [0.0, np.pi / 2, 1e6]]):
        assert twin(float(x)) == sincos(x)
    s = singav.SeparationSolver(singav.load("paper6r"), "edr", params="paper")
    rates = interpreted(_dh_rates)
    assert not any(isinstance(rates.__globals__.get(n), Dispatcher)
                   for n in rates.__code__.co_names)
    for q, tw in zip(rng.uniform(-3, 3, (50, 6)), rng.normal(size=(50, 6)), strict=True):
        status, r = rates(q, tw, s._c, np.empty(6))
        assert status == 0 and np.array_equal(np.array(r), s.joint_velocity(q, tw))


def test_inlined_twin_gives_the_kernels_numbers():
    twin = inlined(_dh_rates)
    assert twin.targetoptions["inline"] == "always" and inlined(_dh_rates) is twin

    @njit
    def call(q, tw, c):
        return twin(q, tw, c, np.empty(6))

    s = singav.SeparationSolver(singav.load("puma560"), "dr", params="paper")
    rng = np.random.default_rng(1)
    for q, tw in zip(rng.uniform(-3, 3, (50, 6)), rng.normal(size=(50, 6)), strict=True):
        status, r = call(q, tw, s._c)
        assert status == 0 and np.array_equal(np.array(r), s.joint_velocity(q, tw))


def test_compiled_for_adds_one_signature_and_can_freeze():
    @njit
    def step(q, twist, c, out):
        out[:] = q + twist
        return 0

    assert compiled_for(step, STEP_SIGNATURE) is step and len(step.overloads) == 1
    compiled_for(step, STEP_SIGNATURE, frozen=True)
    assert not step._can_compile


def test_clock_and_fma_inside_a_kernel():
    @njit
    def clock_twice():
        a = clock_ns()
        b = clock_ns()
        return a, b

    a, b = clock_twice()
    assert 0 < a <= b

    @njit
    def f(a, b, c):
        return fma(a, b, c)

    rng = np.random.default_rng(2)
    for a, b, c in rng.normal(size=(500, 3)):
        exact = Fraction(a) * Fraction(b) + Fraction(c)  # rounded once, to nearest
        assert f(a, b, c) == float(exact)
