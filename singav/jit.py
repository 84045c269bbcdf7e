"""What singav's compiled kernels share for calls between them: signatures, a clock, an FMA.

* The two **call signatures** of kernels that are passed to other kernels as first-class
  functions (numba ``FunctionType``; the callee is called through its address, so one compiled
  loop serves every arm and solver, and its cache entry does not depend on which):

  - :data:`STEP_SIGNATURE` ``step(q, twist, c, out) -> status``: a solver's step, q (6,) rad,
    twist (6,) [v; w] (m/s, rad/s), c the solver's constants, out (6,) the joint rates
    (rad/s); status 0 ok, anything else stops (each solver's codes, :mod:`singav.solver`);
  - :data:`FK_SIGNATURE` ``fk(q, c, R, p) -> status``: an arm's forward kinematics, R (3, 3)
    and p (3,) (m) of the tool frame in the base frame (:mod:`singav.arms.compiled`).

* :func:`compiled_for` — a kernel compiled (or loaded from numba's cache) for one explicit
  signature, the first time it is needed (nothing is compiled at import).
* :func:`inlined` — a kernel's fully inlined twin (its source, and that of every kernel it
  calls, inlined by numba into the caller): for the batch loops, whose rows run fastest with
  the whole row in the loop (a single call calls the separately compiled functions, which
  compiles much faster: numba copies an inlined body at every call site). The same
  operations, the same numbers bit for bit.
* :func:`interpreted` — a kernel's pure-Python twin (the same source run by the interpreter,
  every kernel it calls replaced by its twin): for one-off computations at load time (the
  checks of an arm's chain against Pinocchio, its constant geometry), which then compile
  nothing. The same IEEE operations and the same C-library sines and cosines give the same
  numbers, bit for bit (``tests/test_jit.py``); what the interpreter does differently is only
  raising where a kernel returns inf or NaN (``ZeroDivisionError``, ``ValueError``), so the
  twins serve input away from such values.
* :func:`clock_ns` — a monotonic clock in ns inside a kernel (``clock_gettime``), for the
  per-step compute times of the compiled loops.
* :func:`fma` — the fused multiply-add ``a b + c`` with one rounding (LLVM ``llvm.fma``; the
  hardware instruction where there is one, a correctly rounded library call otherwise): the
  rounding of the BLAS kernels that numpy's 3x3 products and norms use (:mod:`singav.pose_error`).
"""

from __future__ import annotations

import types as pytypes
from functools import cache
from typing import Any

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.dispatcher import Dispatcher
from numba.extending import intrinsic

_VEC = types.float64[::1]
#: ``step(q, twist, c, out) -> status`` (module docstring).
STEP_SIGNATURE = types.int64(_VEC, _VEC, _VEC, _VEC)
#: ``fk(q, c, R, p) -> status`` (module docstring).
FK_SIGNATURE = types.int64(_VEC, _VEC, types.float64[:, ::1], _VEC)
#: The numba types of a step and of a forward kinematics passed as arguments.
STEP = types.FunctionType(STEP_SIGNATURE)
FK = types.FunctionType(FK_SIGNATURE)


def compiled_for(kernel: Any, signature: Any, frozen: bool = False) -> Any:
    """``kernel`` with an overload for ``signature``, compiled or loaded from the cache now if
    it has none (a kernel passed as a first-class function must have it before the call).

    ``frozen``: compile nothing else afterwards, so that arguments are converted to the
    signature (a kernel taking first-class functions: a compiled function passed to it is
    then called through its address instead of giving a new specialization per function,
    which could not be cached).
    """
    if signature.args not in kernel.overloads:
        kernel.compile(signature)
    if frozen and getattr(kernel, "_can_compile", False):
        kernel.disable_compile()
    return kernel


def inlined(kernel: Dispatcher) -> Dispatcher:
    """The fully inlined twin of a compiled kernel (module docstring)."""
    return _inline_twin(kernel.py_func, kernel.targetoptions.get("error_model", "python"))


@cache
def _inline_twin(func: Any, error_model: str) -> Dispatcher:
    """``func`` compiled to inline, every compiled function it names replaced by its own
    inlined twin.
    """
    from numba import njit  # the decorator (the module imports numba's types)

    g = dict(func.__globals__)
    for name in func.__code__.co_names:
        value = g.get(name)
        if isinstance(value, Dispatcher):
            g[name] = _inline_twin(value.py_func,
                                   value.targetoptions.get("error_model", "python"))
    twin = pytypes.FunctionType(func.__code__, g, func.__name__, func.__defaults__,
                                func.__closure__)
    return njit(inline="always", error_model="numpy" if error_model == "numpy" else "python")(
        twin)


def interpreted(kernel: Dispatcher) -> Any:
    """The pure-Python twin of a compiled kernel (module docstring)."""
    return _twin(kernel.py_func)


@cache
def _twin(func: Any) -> Any:
    """``func`` with its own globals in which every compiled function it names is its twin."""
    g = dict(func.__globals__)
    for name in func.__code__.co_names:
        value = g.get(name)
        if isinstance(value, Dispatcher):
            g[name] = _twin(value.py_func)
    return pytypes.FunctionType(func.__code__, g, func.__name__, func.__defaults__,
                                func.__closure__)


_CLOCK_MONOTONIC = 1


@intrinsic
def clock_ns(typingctx: Any) -> Any:
    """Nanoseconds of ``CLOCK_MONOTONIC`` (``clock_gettime``), callable inside a kernel."""
    sig = types.int64()

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        i32, i64 = ir.IntType(32), ir.IntType(64)
        timespec = ir.LiteralStructType([i64, i64])
        fnty = ir.FunctionType(i32, [i32, timespec.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        ts = cgutils.alloca_once(builder, timespec)
        builder.call(fn, [ir.Constant(i32, _CLOCK_MONOTONIC), ts])
        zero = ir.Constant(i32, 0)
        sec = builder.load(builder.gep(ts, [zero, zero]))
        nsec = builder.load(builder.gep(ts, [zero, ir.Constant(i32, 1)]))
        return builder.add(builder.mul(sec, ir.Constant(i64, 1_000_000_000)), nsec)

    return sig, codegen


@intrinsic
def fma(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
    """``a b + c`` rounded once (float64), callable inside a kernel."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.fma(*args)

    return sig, codegen
