"""The experiment harness: paths, scenarios, simulation, metrics, figures, the reproduction.

The user-facing names are importable from here::

    from singav.experiments import StraightLine, closed_loop, line_through, track_ik

``load_runs(path)`` (:func:`singav.experiments.stored_runs.load_runs`) loads a ``runs.npz`` written
by ``singav reproduce`` / ``singav compare`` back.
"""

from __future__ import annotations

from typing import Any

from singav.experiments.paths import SingularLine, line_through
from singav.experiments.simulate import LoopRun, PathRun, along_path, closed_loop, limit_rates
from singav.experiments.trajectory import (
    StraightLine,
    Trajectory,
    pose_coordinates,
    straight_line,
    track_ik,
)


def load_runs(path) -> Any:
    """Load a ``runs.npz`` (see :func:`singav.experiments.stored_runs.load_runs`)."""
    from singav.experiments.stored_runs import load_runs as _load

    return _load(path)


__all__ = [
    "LoopRun",
    "PathRun",
    "SingularLine",
    "StraightLine",
    "Trajectory",
    "along_path",
    "closed_loop",
    "limit_rates",
    "line_through",
    "load_runs",
    "pose_coordinates",
    "straight_line",
    "track_ik",
]
