"""Input validation shared by every public function (type, shape, finiteness, magnitude).

Accepted numbers are real: integer and floating arrays (and sequences of Python numbers).
Complex values are refused rather than cast (numpy would drop the imaginary part with only a
warning), and so are booleans, strings, bytes and other non-numeric objects.

Magnitude bounds (singav's own choice, not the paper's):

* :data:`ANGLE_MAX` = 1e6 rad on joint angles. Above it the angle's rounding (its ulp,
  1.2e-10 rad at 1e6) grows past the kinematics' own accuracy, and beyond 2⁵³ ≈ 9e15 rad
  an angle is not even resolved to 1 rad; ``math.sin`` refuses inf. Every kinematic function
  therefore refuses ``|q_i| > ANGLE_MAX`` the same way (:func:`angles`).
* :data:`TWIST_MAX` = 1e150 (m/s, rad/s) on commanded twists. The solvers form products of
  at most two twist-sized factors with Jacobian entries and gains (``‖ẋ‖²``, ``Jᵀẋ``,
  ``σ⁻¹ uᵀẋ``); below 1e150 none of them overflows float64 (max ≈ 1.8e308), so a finite
  twist within the bound gives finite intermediate values. Larger twists would overflow and
  are refused (:func:`twist`); no physical command comes near the bound.
"""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Largest accepted |joint angle| (rad); see the module docstring.
ANGLE_MAX = 1e6
#: Largest accepted |twist component| (m/s for v, rad/s for w); see the module docstring.
TWIST_MAX = 1e150

_REAL_KINDS = frozenset("iuf")  # signed/unsigned integers, floating point


def real_array(x: ArrayLike, name: str, shape: str) -> NDArray[np.float64]:
    """``x`` as a float64 array, refusing complex, boolean, string and object input.

    Args:
        x: the input.
        name: argument name used in the error message.
        shape: the expected shape, as text for the message (e.g. ``"(6,)"``).

    Raises:
        ValueError: naming ``name`` if ``x`` is not real numeric data.
    """
    if type(x) is np.ndarray and x.dtype == np.float64:  # fast path (the common case)
        return x
    try:
        raw = np.asarray(x)
    except (TypeError, ValueError) as exc:  # e.g. ragged sequences
        raise ValueError(f"{name} must be a real array of shape {shape}: {exc}") from None
    kind = raw.dtype.kind
    if kind == "c":
        raise ValueError(f"{name} must be real, got complex values (dtype {raw.dtype})")
    if kind == "O":  # Python objects: convertible only if each is a real number
        if any(isinstance(v, (complex, np.complexfloating, bool, np.bool_, str, bytes))
               for v in raw.ravel().tolist()):
            raise ValueError(f"{name} must be a real array of shape {shape}, got {raw!r}")
        try:
            return np.asarray(raw, dtype=np.float64)
        except OverflowError:  # a Python int beyond float64
            raise ValueError(f"{name} must be a real array of shape {shape} within float64 "
                             "range; an integer is too large") from None
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} must be a real array of shape {shape}: {exc}") from None
    if kind not in _REAL_KINDS:
        raise ValueError(f"{name} must be a real array of shape {shape}, got dtype {raw.dtype}")
    return np.asarray(raw, dtype=np.float64)


def vector(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """Return ``x`` as a float64 array of shape ``(n,)``.

    Raises:
        ValueError: naming ``name`` if ``x`` is not real numeric data (:func:`real_array`), if
            the shape is not exactly ``(n,)`` (no broadcasting) or if an entry is NaN or
            infinite.
    """
    a = real_array(x, name, f"({n},)")
    if a.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {a.shape}")
    if not all(map(math.isfinite, a.tolist())):  # faster than numpy for a few entries
        raise ValueError(f"{name} must be finite, got {a}")
    return a


def batch(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """Return ``x`` as a float64 array of shape ``(N, n)`` (N ≥ 0); checks as :func:`vector`."""
    a = real_array(x, name, f"(N, {n})")
    if a.ndim != 2 or a.shape[1] != n:
        raise ValueError(f"{name} must have shape (N, {n}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        row = int(np.flatnonzero(~np.all(np.isfinite(a), axis=1))[0])
        raise ValueError(f"{name}[{row}] must be finite, got {a[row]}")
    return a


def vector_or_batch(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """Accept shape ``(n,)`` or ``(N, n)``; same checks as :func:`vector`."""
    a = real_array(x, name, f"({n},) or (N, {n})")
    if a.ndim == 1:
        return vector(a, n, name)
    return batch(a, n, name)


def matrix(x: ArrayLike, shape: tuple[int, int], name: str) -> NDArray[np.float64]:
    """Return ``x`` as a finite float64 array of exactly ``shape``; checks as :func:`vector`."""
    a = real_array(x, name, str(shape))
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def angles(q: ArrayLike, name: str = "q", n: int = 6) -> NDArray[np.float64]:
    """Joint angles (rad) as a float64 array of shape ``(n,)`` with ``|q_i| ≤ ANGLE_MAX``.

    Raises:
        ValueError: as :func:`vector`, or naming ``name`` and the joint if an angle exceeds
            :data:`ANGLE_MAX` in magnitude.
    """
    a = vector(q, n, name)
    return _bounded(a, ANGLE_MAX, name, "rad", "joint")


def angle_batch(q: ArrayLike, name: str = "q", n: int = 6) -> NDArray[np.float64]:
    """Joint angles (rad) of shape ``(N, n)``; checks as :func:`batch` and :func:`angles`."""
    a = batch(q, n, name)
    return _bounded(a, ANGLE_MAX, name, "rad", "joint")


def twist(x: ArrayLike, name: str = "twist") -> NDArray[np.float64]:
    """A twist ``[v; w]`` (m/s, rad/s) as a float64 (6,) array with ``|x_i| ≤ TWIST_MAX``.

    Raises:
        ValueError: as :func:`vector`, or naming ``name`` and the component if it exceeds
            :data:`TWIST_MAX` in magnitude (the solvers' products of it would overflow).
    """
    a = vector(x, 6, name)
    return _bounded(a, TWIST_MAX, name, "m/s or rad/s", "component")


def twist_batch(x: ArrayLike, name: str = "twist") -> NDArray[np.float64]:
    """Twists of shape ``(N, 6)``; checks as :func:`batch` and :func:`twist`, naming the row."""
    a = batch(x, 6, name)
    return _bounded(a, TWIST_MAX, name, "m/s or rad/s", "component")


def _bounded(a: NDArray[np.float64], bound: float, name: str, unit: str,
             what: str) -> NDArray[np.float64]:
    """``a`` unchanged if every ``|a_i| ≤ bound``, else ``ValueError`` naming the index."""
    if a.size and (max(map(abs, a.tolist())) if a.ndim == 1 else float(np.max(np.abs(a)))) > bound:
        if a.ndim == 2:  # a batch: the first row beyond the bound, named by its index
            row = int(np.flatnonzero(np.max(np.abs(a), axis=1) > bound)[0])
            col = int(np.argmax(np.abs(a[row])))
            raise ValueError(f"{name}[{row}] ({what} {col + 1}) = {float(a[row, col])!r} "
                             f"exceeds the accepted magnitude {bound:g} {unit}")
        j = int(np.argmax(np.abs(a)))
        raise ValueError(f"{name}[{j}] ({what} {j + 1}) = {float(a[j])!r} exceeds the accepted "
                         f"magnitude {bound:g} {unit}")
    return a


def real_number(x: float, name: str) -> float:
    """``x`` as a Python float: the one numeric validator for scalars.

    Accepts Python ints of any size, floats, ``fractions.Fraction``, ``decimal.Decimal`` and
    numpy integer and floating scalars (and 0-d arrays of them); refuses complex, boolean,
    string and other non-numeric input, and numbers beyond the float64 range (an int too large
    for a float, a Decimal that would round to infinity).

    Raises:
        ValueError: naming ``name`` unless ``x`` is a real scalar within float64's range.
    """
    if isinstance(x, (bool, np.bool_, complex, np.complexfloating, str, bytes)):
        raise ValueError(f"{name} must be a real number, got {x!r}")
    if isinstance(x, np.ndarray) and (x.ndim != 0 or x.dtype.kind not in _REAL_KINDS):
        raise ValueError(f"{name} must be a real number, got an array of shape {x.shape}")
    try:
        v = float(x)
    except OverflowError:
        raise ValueError(f"{name} = {_short(x)} is beyond the float64 range") from None
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {_short(x)}") from None
    if math.isinf(v) and isinstance(x, (int, np.integer, Fraction, Decimal)):
        raise ValueError(f"{name} = {_short(x)} is beyond the float64 range")
    return v


def _short(x: object) -> str:
    """``repr(x)``, cut to 60 characters; an integer beyond float64 by its size."""
    if isinstance(x, int) and x.bit_length() > 1024:
        digits = int(x.bit_length() * math.log10(2)) + 1
        return f"{'-' if x < 0 else ''}an integer of about {digits} digits"
    try:
        r = repr(x)
    except ValueError:  # pragma: no cover - e.g. a huge integer inside another number type
        return f"<{type(x).__name__}>"
    return r if len(r) <= 60 else f"{r[:28]}...{r[-28:]} ({len(r)} characters)"


def positive(x: float, name: str, *, allow_zero: bool = False) -> float:
    """Return ``x`` as float if it is real, finite and > 0 (≥ 0 with ``allow_zero``)."""
    v = real_number(x, name)
    ok = np.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        rel = "≥ 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {rel}, got {x!r}")
    return v
