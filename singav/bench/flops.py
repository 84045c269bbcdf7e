"""Flop counts of one separated step, by running the kernels in pure Python with a counting
float, beside a textbook count for DLS-SVD.
"""

from __future__ import annotations

import math
import sys
from types import ModuleType
from typing import Any

import numpy as np
from numba.core.registry import CPUDispatcher

from singav._trig import sincos as _compiled_sincos

#: Golub & Van Loan, Matrix Computations (4th ed., Fig. 8.6.1; 3rd ed. Table 5.4.1): the
#: Golub-Kahan-Reinsch SVD of an m x n matrix costs ≈ 4m²n + 8mn² + 9n³ flops for U, Σ and V.
SVD_FORMULA = "4 m^2 n + 8 m n^2 + 9 n^3 (Golub & Van Loan, Golub-Kahan-Reinsch, U, S, V)"
#: geometric Jacobian of a 6R arm from chained transforms: per joint a 3x3 rotation product
#: (27 mul + 18 add) and a position update R p + t (9 mul + 9 add), 6 joints; plus 6 columns
#: z_i x (p_e - p_i) (3 sub + 6 mul + 3 sub); one sin/cos pair per joint.
JACOBIAN_FLOPS = 6 * (45 + 18) + 6 * 12
JACOBIAN_TRIG = 12
#: DLS product q̇ = V diag(σ/(σ² + λ²)) Uᵀ ẋ: Uᵀ ẋ (36 mul + 30 add), gains (6 x mul, add,
#: div), scaling (6 mul), V (...) (36 mul + 30 add), schedule (≈ 4).
PRODUCT_FLOPS = 66 + 18 + 6 + 66 + 4


# ----------------------------------------------------------------------------- flop counts
class _Count:
    """Tally of the operations of one run."""

    def __init__(self) -> None:
        self.ops: dict[str, int] = {}

    def add(self, op: str) -> None:
        self.ops[op] = self.ops.get(op, 0) + 1


_TALLY = _Count()


class CountingFloat(float):
    """A float that tallies + - * / (and neg, abs, comparisons separately) into ``_TALLY``."""

    def _op(self, name: str, value: float) -> CountingFloat:
        _TALLY.add(name)
        return CountingFloat(value)

    def __add__(self, o): return self._op("add", float(self) + float(o))  # noqa: E704
    def __radd__(self, o): return self._op("add", float(o) + float(self))  # noqa: E704
    def __sub__(self, o): return self._op("sub", float(self) - float(o))  # noqa: E704
    def __rsub__(self, o): return self._op("sub", float(o) - float(self))  # noqa: E704
    def __mul__(self, o): return self._op("mul", float(self) * float(o))  # noqa: E704
    def __rmul__(self, o): return self._op("mul", float(o) * float(self))  # noqa: E704
    def __truediv__(self, o): return self._op("div", float(self) / float(o))  # noqa: E704
    def __rtruediv__(self, o): return self._op("div", float(o) / float(self))  # noqa: E704
    def __neg__(self): return self._op("neg", -float(self))  # noqa: E704
    def __pos__(self): return self  # noqa: E704
    def __abs__(self): return self._op("abs", abs(float(self)))  # noqa: E704

    def _cmp(self, o, f):
        _TALLY.add("cmp")
        return f(float(self), float(o))

    def __lt__(self, o): return self._cmp(o, float.__lt__)  # noqa: E704
    def __le__(self, o): return self._cmp(o, float.__le__)  # noqa: E704
    def __gt__(self, o): return self._cmp(o, float.__gt__)  # noqa: E704
    def __ge__(self, o): return self._cmp(o, float.__ge__)  # noqa: E704
    def __eq__(self, o): return self._cmp(o, float.__eq__)  # noqa: E704
    def __ne__(self, o): return self._cmp(o, float.__ne__)  # noqa: E704
    __hash__ = float.__hash__


class _CountingMath:
    """Stand-in for ``math``: sqrt counts as a flop, sin/cos/exp/expm1 as function calls (the
    kernels' sin-cos pairs come from :func:`singav._trig.sincos`, counted as one call each).
    """

    def __getattr__(self, name: str) -> Any:
        real = getattr(math, name)
        if not callable(real):
            return real

        def f(*args):
            _TALLY.add("isfinite" if name == "isfinite" else name)
            r = real(*(float(a) for a in args))
            return CountingFloat(r) if isinstance(r, float) else r
        return f


def _counting_sincos(x: float) -> tuple[CountingFloat, CountingFloat]:
    """:func:`singav._trig.sincos` (compiled) tallied as one function call ``sincos``."""
    _TALLY.add("sincos")
    sn, co = _compiled_sincos(float(x))
    return CountingFloat(sn), CountingFloat(co)


def _kernel_modules(row: Any) -> list[ModuleType]:
    """The modules whose compiled functions a row function calls: its own module and,
    transitively, the module of every compiled function in their globals (but that of
    :func:`singav._trig.sincos`, counted as one call).
    """
    seen: dict[str, ModuleType] = {}
    todo = [sys.modules[row.py_func.__module__]]
    own = _compiled_sincos.py_func.__module__  # sincos is counted as one call, not patched
    while todo:
        mod = todo.pop()
        if mod.__name__ in seen or mod.__name__ == own:
            continue
        seen[mod.__name__] = mod
        todo += [sys.modules[obj.py_func.__module__] for obj in vars(mod).values()
                 if isinstance(obj, CPUDispatcher)]
    return list(seen.values())

#: Regions wide enough to hold any configuration (ε_i = 1e3, the largest accepted): the
#: "inside" count of an arm without a DH table damps all three factors this way (the count of
#: operations depends only on which branches run, not on the widths).
WIDE_EPS = (1e3, 1e3, 1e3)


def countable(arm: Any) -> bool:
    """Whether :func:`count_step` can count the kernel that serves ``arm``: its family's form
    names the row function it runs (DH closed form, identified DH table, UR planar form; not
    the compiled chains).
    """
    from singav.separation import SeparationSolver

    return SeparationSolver(arm, "edr", params="paper").form.row is not None


def count_step(arm: Any, q: np.ndarray, twist: np.ndarray, reciprocal: str = "edr",
               variant: str | None = "paper", params: Any = "paper") -> dict[str, Any]:
    """Operations of one separated step at ``q``, counted in pure Python.

    The row function of the arm's kernel (``SeparationSolver.form.row``, named by the family)
    runs with a counting float: the module globals of the modules it calls
    (:func:`_kernel_modules`) are patched for the duration of the count, ``math`` by a counting
    stand-in, :func:`singav._trig.sincos` by one counted call, every other compiled function
    by its ``py_func``, so the inner calls run (and count) in Python too. The rates are checked
    to equal the compiled kernel's bit for bit. ``variant=None``: the family's own.
    """
    from singav.separation import SeparationSolver

    s = SeparationSolver(arm, reciprocal, variant=variant, params=params)
    if s.form.row is None:
        raise ValueError(f"{arm.name}: the kernel serving it names no row function to count")
    row_name = s.form.row.py_func.__name__
    modules = _kernel_modules(s.form.row)
    saved: list[tuple[Any, str, Any]] = []
    for mod in modules:
        for name, obj in list(vars(mod).items()):
            if isinstance(obj, CPUDispatcher):
                saved.append((mod, name, obj))
                setattr(mod, name, obj.py_func)
        if "math" in vars(mod):
            saved.append((mod, "math", mod.math))
            mod.math = _CountingMath()
        if "sincos" in vars(mod):
            mod.sincos = _counting_sincos  # one call, like a C library's sincos
    row = getattr(sys.modules[s.form.row.py_func.__module__], row_name)
    _TALLY.ops = {}
    try:
        c = [CountingFloat(x) for x in s._c]
        diag = [0.0] * 6
        status, out = row([CountingFloat(x) for x in q], [CountingFloat(x) for x in twist], c,
                          diag)
        ops = dict(_TALLY.ops)
    finally:
        for mod, name, obj in saved:
            setattr(mod, name, obj)
    ref = s.joint_velocity(np.asarray(q, float), np.asarray(twist, float))
    flops = sum(ops.get(k, 0) for k in ("add", "sub", "mul", "div", "sqrt"))
    calls = {k: v for k, v in ops.items()
             if k in ("sin", "cos", "sincos", "exp", "expm1", "log")}
    return {"status": int(status), "flops": flops, "ops": ops, "function_calls": calls,
            "function_calls_total": sum(calls.values()), "factors": [float(x) for x in diag[:3]],
            "active": [bool(x > 0) for x in diag[3:]], "kernel": row_name,
            "equals_compiled": bool(np.array_equal(np.array(out, float), ref))}


def inside_configuration(arm: Any, frac: float = 0.5) -> np.ndarray:
    """A configuration with k_i = frac·ε_i for all three factors (inside every region)."""
    from singav.params import resolve

    eps = resolve("paper", arm).eps
    q0 = np.array([0.3, 0.0, 0.0, 0.4, 0.0, -0.2])
    return arm.configuration_with_factors(q0, *(frac * e for e in eps))


def bench_flops(arm: Any) -> dict[str, Any]:
    """Counted separated step inside/outside the regions vs the textbook DLS-SVD count.

    DH arms: inside at :func:`inside_configuration` (paper preset), the paper variant. Other
    countable arms (:func:`countable`): the family's first variant, inside with every region
    :data:`WIDE_EPS` wide at the outside configuration.
    """
    from singav.params import DampingParams, resolve

    tw = np.array([0.1, -0.05, 0.08, 0.2, -0.1, 0.3])
    q_out = np.array([0.3, -0.8, 0.6, 0.4, 0.7, -0.2])
    if arm.family.closed_form:
        q_in = inside_configuration(arm)
        inside, outside = count_step(arm, q_in, tw), count_step(arm, q_out, tw)
    else:
        q_in = q_out
        wide = DampingParams(WIDE_EPS, resolve("paper", arm).lam0, "wide")
        inside = count_step(arm, q_in, tw, variant=None, params=wide)
        outside = count_step(arm, q_out, tw, variant=None)
    m = n = 6
    svd = 4 * m * m * n + 8 * m * n * n + 9 * n**3
    dls = JACOBIAN_FLOPS + svd + PRODUCT_FLOPS
    return {"kernel": f"{inside['kernel']}, EDR", "inside": inside, "outside": outside,
            "q_inside": q_in.tolist(), "q_outside": q_out.tolist(),
            "svd_formula": SVD_FORMULA, "svd_flops": svd, "jacobian_flops": JACOBIAN_FLOPS,
            "jacobian_trig": JACOBIAN_TRIG, "product_flops": PRODUCT_FLOPS,
            "dls_flops": dls,
            "ratio_inside": dls / inside["flops"], "ratio_outside": dls / outside["flops"]}


