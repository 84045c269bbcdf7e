"""The one interface every velocity solver satisfies, and the registry that builds them all.

A solver maps a configuration ``q`` (rad, shape (6,)) and a desired tool twist
``twist = [v; w]`` (m/s, rad/s; tool point, base frame; Pinocchio ``LOCAL_WORLD_ALIGNED``)
to joint rates (rad/s, shape (6,)). Bad input (wrong shape, NaN, inf) raises ``ValueError``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate

if TYPE_CHECKING:
    from .arm import Arm


@runtime_checkable
class VelocitySolver(Protocol):
    """Resolved-rate solver: ``joint_velocity(q, twist) -> qd``."""

    name: str
    arm: Arm

    def joint_velocity(self, q: ArrayLike, twist: ArrayLike) -> NDArray[np.float64]:
        """Joint rates (rad/s, (6,)) for the tool twist ``[v; w]`` (m/s, rad/s) at ``q`` (rad)."""
        ...


def check_inputs(q: ArrayLike, twist: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate ``q`` and ``twist`` as finite (6,) float arrays (``ValueError`` otherwise)."""
    return _validate.vector(q, 6, "q"), _validate.vector(twist, 6, "twist")


SolverFactory = Callable[["Arm"], VelocitySolver]


def separation_factories(params="paper") -> dict[str, SolverFactory]:
    """The paper's method in its variants, by registry name, with the damping ``params``
    (a preset name or :class:`~singav.params.DampingParams`; default the paper's)."""
    from .separation import SeparationSolver

    out: dict[str, SolverFactory] = {}
    for rec in ("exact", "dr", "edr"):
        out[f"sep-{rec}"] = lambda arm, rec=rec: SeparationSolver(arm, reciprocal=rec,
                                                                  params=params)
    for rec in ("dr", "edr"):
        out[f"sep-{rec}-dir"] = lambda arm, rec=rec: SeparationSolver(
            arm, reciprocal=rec, params=params, variant="direction")
    return out


def solver_factories(params="paper") -> dict[str, SolverFactory]:
    """Every solver singav compares: separation variants (damping ``params``), then the
    baselines (``baselines.ALL``)."""
    import baselines

    return {**separation_factories(params), **baselines.ALL}


def solvers(arm: Arm, names: list[str] | None = None, params="paper",
            ) -> dict[str, VelocitySolver]:
    """Build every solver (or those in ``names``) for ``arm`` with documented defaults; the
    separation solvers use the damping ``params`` (default: the "paper" preset).

    Raises:
        ValueError: for an unknown solver name, listing the known ones.
    """
    fac = solver_factories(params)
    names = list(fac) if names is None else list(names)
    unknown = [n for n in names if n not in fac]
    if unknown:
        raise ValueError(f"unknown solver(s) {unknown}; known: {', '.join(fac)}")
    return {n: fac[n](arm) for n in names}
