"""Input validation shared by every public function (shape, dtype, finiteness)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray


def vector(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """Return ``x`` as a float64 array of shape ``(n,)``.

    Raises:
        ValueError: naming ``name`` if the shape is not exactly ``(n,)`` (no broadcasting)
            or if an entry is NaN or infinite.
    """
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real array of shape ({n},): {exc}") from None
    if a.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {a.shape}")
    if not math.isfinite(a.sum()) and not np.all(np.isfinite(a)):  # finite sum: finite entries
        raise ValueError(f"{name} must be finite, got {a}")
    return a


def batch(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """Return ``x`` as a float64 array of shape ``(N, n)`` (N ≥ 0); checks as :func:`vector`."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real array of shape (N, {n}): {exc}") from None
    if a.ndim != 2 or a.shape[1] != n:
        raise ValueError(f"{name} must have shape (N, {n}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def vector_or_batch(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """Accept shape ``(n,)`` or ``(N, n)``; same checks as :func:`vector`."""
    a = np.asarray(x, dtype=np.float64) if not isinstance(x, np.ndarray) else x
    if a.ndim == 1:
        return vector(a, n, name)
    return batch(a, n, name)


def matrix(x: ArrayLike, shape: tuple[int, int], name: str) -> NDArray[np.float64]:
    """Return ``x`` as a finite float64 array of exactly ``shape``."""
    a = np.asarray(x, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def positive(x: float, name: str, *, allow_zero: bool = False) -> float:
    """Return ``x`` as float if it is finite and > 0 (≥ 0 with ``allow_zero``)."""
    v = float(x)
    ok = np.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        rel = "≥ 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {rel}, got {x!r}")
    return v
