"""The experiment harness: paths, scenarios, simulation, metrics, figures, the reproduction.

``load_runs(path)`` (:func:`singav.experiments.runner.load_runs`) loads a ``runs.npz`` written
by ``singav reproduce`` / ``singav compare`` back.
"""

from __future__ import annotations

from typing import Any


def load_runs(path) -> Any:
    """Load a ``runs.npz`` (see :func:`singav.experiments.runner.load_runs`)."""
    from singav.experiments.runner import load_runs as _load

    return _load(path)


__all__ = ["load_runs"]
