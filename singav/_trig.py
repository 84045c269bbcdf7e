"""Sine and cosine of one angle in one compiled call, for the separation kernels.

A kernel row needs the sine and cosine of five joint angles (the batch loops compute them a
block of rows at a time, :func:`singav.kernels_common.block_sincos`). The C library's ``sin``
and ``cos`` are two opaque calls each (about 22 ns per pair on the 2.1 GHz Xeon of
``singav bench``), which made the trigonometry three quarters of a batch row. :func:`sincos`
computes both from one argument reduction and two short polynomials (about 3 ns per pair in a
loop, which the compiler can vectorise), written out so that the compiler can inline it
(:data:`sincos_inline` in the batch loops' vectorised block).

Method (the textbook one, as in fdlibm): n = round(x·2/π); r = x - n·π/2 with π/2 split into
four parts, three of 33 bits and a tail (Cody-Waite), so that n·(part) is exact for |n| < 2^20,
i.e. |x| ≤ 1.6e6 rad, which covers :data:`singav._validate.ANGLE_MAX` (1e6 rad); then the minimax
polynomials of fdlibm's ``__kernel_sin`` / ``__kernel_cos`` on |r| ≤ π/4 and the quadrant n mod 4.

Accuracy (``tests/test_trig.py``: 4·10^5 random angles per range up to 1e6 rad, and the
multiples of π/2 up to 1e6 rad with their neighbours): |error| ≤ 2.3e-16 absolute against
``numpy.sin`` / ``numpy.cos``, within 2 units in the last place of the result (also where the
result is tiny, beside multiples of π/2). sincos(±0) = (0, 1) (the sign of a zero sine is not
kept); a non-finite x gives a non-finite result (the kernels test their inputs before), an x
beyond :data:`SINCOS_MAX` a wrong one.
"""

from __future__ import annotations

import math

from numba import njit

# π/2 = _PIO2_1 + _PIO2_2 + _PIO2_3 + _PIO2_3T (fdlibm's split); the first three have 33
# significant bits, so n times each is exact for |n| < 2^20
_PIO2_1 = 1.57079632673412561417e+00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
_PIO2_3T = 8.47842766036889956997e-32
_TWO_OVER_PI = 6.36619772367581382433e-01
#: The argument range over which the reduction is exact (rad): |n| < 2^20.
SINCOS_MAX = 1.6e6

# fdlibm __kernel_sin: sin(r) ≈ r + r³ (S1 + r² S2 + ... + r^10 S6) on |r| ≤ π/4
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
# fdlibm __kernel_cos: cos(r) ≈ 1 - r²/2 + r⁴ (C1 + r² C2 + ... + r^10 C6) on |r| ≤ π/4
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@njit(cache=True)
def sincos(x: float) -> tuple[float, float]:
    """(sin x, cos x) for |x| ≤ :data:`SINCOS_MAX` rad (module docstring: method, accuracy)."""
    # n = round(x 2/π) (an integer); beyond the range (or NaN) n = 0 so that no out-of-range
    # float is converted to an integer, and r = x stays non-finite for a non-finite x
    n = math.floor((x if abs(x) <= SINCOS_MAX else 0.0) * _TWO_OVER_PI + 0.5)
    r = (((x - n * _PIO2_1) - n * _PIO2_2) - n * _PIO2_3) - n * _PIO2_3T
    z = r * r
    z2 = z * z
    z4 = z2 * z2
    # Estrin's scheme: three independent pairs, then two levels (a short dependency chain)
    ps = (_S1 + z * _S2) + z2 * (_S3 + z * _S4) + z4 * (_S5 + z * _S6)
    pc = (_C1 + z * _C2) + z2 * (_C3 + z * _C4) + z4 * (_C5 + z * _C6)
    s = r + (r * z) * ps
    c = (1.0 - 0.5 * z) + z2 * pc
    m = n & 3
    if m & 1:
        s, c = c, s
    if m == 1 or m == 2:
        c = -c
    if m >= 2:
        s = -s
    return s, c


#: :func:`sincos` itself (its source), inlined by the compiler where it is called: the batch
#: loops' block of sines and cosines (:func:`singav.kernels_common.block_sincos`), which the
#: compiler vectorises only with the body in the loop. A single call calls :func:`sincos`.
sincos_inline = njit(inline="always")(sincos.py_func)
