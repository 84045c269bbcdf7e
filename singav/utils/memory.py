"""Allocations refused before they are made: a request larger than the machine can hold is a
one-line ``ValueError`` naming what asked for it, not a ``MemoryError`` (or a swapping machine)
half-way through a run.
"""

from __future__ import annotations

import os

__all__ = ["SHARE", "available_memory", "check_allocation"]

#: Largest share of the available memory one request may take.
SHARE = 0.5


def available_memory() -> int:
    """Bytes of memory available to new allocations (``MemAvailable`` on Linux; else the
    physical memory).
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - exotic platforms
        return 1 << 34


def _gb(n: float) -> str:
    return f"{n / 1e9:.3g} GB"


def check_allocation(nbytes: float, what: str, fix: str) -> None:
    """Refuse a request of ``nbytes`` beyond :data:`SHARE` of the available memory.

    Args:
        nbytes: the estimated size of the request (bytes).
        what: what asks for it, e.g. ``"tf / dt = 1e+11 samples x 12 solvers"``.
        fix: what the user can change, e.g. ``"shorten tf or coarsen dt"``.

    Raises:
        ValueError: naming ``what``, the estimate, the memory available and ``fix``.
    """
    limit = SHARE * available_memory()
    if not nbytes <= limit:
        raise ValueError(f"{what} needs about {_gb(nbytes)} of memory, more than "
                         f"{SHARE:.0%} of the {_gb(available_memory())} available; {fix}")
