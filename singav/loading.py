"""``singav.load`` / ``singav.robots``: the arms singav knows by name."""

from __future__ import annotations

from collections.abc import Callable

import pinocchio as pin

from .arm import Arm
from .robots import DH_ROBOTS, robot_spec, urdf_dir


def _load_dh(name: str) -> Arm:
    spec = robot_spec(name)
    path = urdf_dir() / f"{name}.urdf"
    model = pin.buildModelFromUrdf(str(path))
    return Arm(name, model, "tool", path, dh=spec.dh, q_min=spec.q_min, q_max=spec.q_max,
               qd_max=spec.qd_max)


_LOADERS: dict[str, Callable[[], Arm]] = {n: (lambda n=n: _load_dh(n)) for n in DH_ROBOTS}


def register(name: str, loader: Callable[[], Arm]) -> None:
    """Register a named arm loader (used for arms built from URDFs of other packages)."""
    _LOADERS[name] = loader


def robots() -> list[str]:
    """Names accepted by :func:`load`."""
    return list(_LOADERS)


def load(name: str) -> Arm:
    """Load a named arm (see :func:`robots`).

    Raises:
        ValueError: for an unknown name, listing the known ones.
    """
    if name not in _LOADERS:
        raise ValueError(f"unknown robot {name!r}; known robots: {', '.join(robots())}")
    return _LOADERS[name]()
