"""Argument types and name checks of the command line: every mistake is refused in one line
before any work starts (argparse types for numbers, :func:`known` for names).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterable


def _number(text: str, cast: type) -> float | int:
    try:
        v = cast(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not {'an integer' if cast is int else 'a number'}") from None
    if cast is float and not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite")
    return v


def positive_int(text: str) -> int:
    """An integer > 0 (counts, workers)."""
    v = int(_number(text, int))
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{v} must be > 0")
    return v


#: Largest accepted seed: seeds are stored in summary.json and used by numpy's generators;
#: 2**63 - 1 keeps them a signed 64-bit integer everywhere.
SEED_MAX = 2**63 - 1


def seed(text: str) -> int:
    """A seed: an integer in [0, 2**63 - 1]."""
    v = int(_number(text, int))
    if not 0 <= v <= SEED_MAX:
        raise argparse.ArgumentTypeError(f"a seed must be an integer in [0, 2**63 - 1], got {text}")
    return v


def positive_float(text: str) -> float:
    """A finite number > 0 (time steps in s, frame rates in 1/s, distances in m)."""
    v = float(_number(text, float))
    if v <= 0.0:
        raise argparse.ArgumentTypeError(f"{v} must be > 0")
    return v


def nonneg_float(text: str) -> float:
    """A finite number >= 0 (noise standard deviations, miss distances)."""
    v = float(_number(text, float))
    if v < 0.0:
        raise argparse.ArgumentTypeError(f"{v} must be >= 0")
    return v


def known(what: str, given: str | Iterable[str] | None, names: Iterable[str]) -> None:
    """Refuse names not in ``names`` in one line listing the known ones.

    Raises:
        ValueError: ``unknown <what> [...]; known: a, b, c``.
    """
    if given is None:
        return
    wanted = [given] if isinstance(given, str) else list(given)
    names = list(names)
    bad = [n for n in wanted if n not in names]
    if bad:
        raise ValueError(f"unknown {what} {', '.join(map(repr, bad))}; known: {', '.join(names)}")
