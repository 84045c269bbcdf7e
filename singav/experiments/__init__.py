"""Experiments: reference paths, simulations, scenarios and their metrics.

The user-facing names are importable from here::

    from singav.experiments import StraightLine, closed_loop, line_through, track_ik
"""

from singav.experiments.paths import SingularLine, line_through
from singav.experiments.simulate import LoopRun, PathRun, along_path, closed_loop, limit_rates
from singav.experiments.trajectory import (
    StraightLine,
    Trajectory,
    pose_coordinates,
    straight_line,
    track_ik,
)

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
    "pose_coordinates",
    "straight_line",
    "track_ik",
]
