"""One damping default everywhere: the API, ``compare``, ``stats``, ``defaults``, ``animate``,
``view`` and ``singav.viz`` use the per-robot ``default`` preset; ``reproduce`` the paper's.
"""

from __future__ import annotations

import argparse
import inspect

import numpy as np
import pytest

import singav
from singav.params import preset

DEFAULT_ENTRY_POINTS = ("compare", "stats", "animate", "view")


def _parsed(command: str, *argv: str) -> argparse.Namespace:
    import importlib

    module = importlib.import_module(f"singav.cli.{command}")
    parser = argparse.ArgumentParser()
    module.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_the_api_uses_the_default_preset(puma560):
    p = preset("default", puma560)
    assert singav.SeparationSolver(puma560).params == p
    assert singav.SeparationSolver(puma560, "dr").params == p
    sv = singav.solvers(puma560, ["sep-edr", "sep-dr"])
    assert all(s.params == p for s in sv.values())
    assert p != preset("paper")


@pytest.mark.parametrize("command", DEFAULT_ENTRY_POINTS)
def test_each_command_defaults_to_the_default_preset(command):
    assert _parsed(command).params == "default"
    assert _parsed(command, "--params", "paper").params == "paper"


def test_reproduce_keeps_the_papers_preset():
    assert _parsed("reproduce").params == "paper"
    assert _parsed("reproduce", "--params", "default").params == "default"


def test_the_harness_functions_default_to_the_default_preset():
    from singav.experiments import runner, statistics

    assert inspect.signature(runner.run).parameters["params"].default == "default"
    stats = inspect.signature(statistics.random_line_stats)
    assert stats.parameters["params"].default == "default"


def test_singav_defaults_studies_the_same_default(paper6r):
    from singav.experiments import default_sweep, defaults

    p = singav.SeparationSolver(paper6r).params
    assert defaults.build(paper6r)["sep-edr(default)"].params == p
    assert default_sweep.scaled(preset("default", paper6r), 1.0).eps == p.eps


def test_viz_draws_the_default_regions_unless_told(paper6r, monkeypatch):
    """animate() and serve() without eps draw the regions of SeparationSolver(arm)'s damping;
    an arm without a family keeps a placeholder it does not use."""
    from singav import viz
    from singav.viz import _data, export, live

    seen = []

    def stop(arm, t, runs, desired, eps, *rest):
        seen.append(tuple(eps))
        raise ValueError("checked")

    monkeypatch.setattr(export, "check_inputs", stop)
    monkeypatch.setattr(live, "check_inputs", stop)
    t = np.linspace(0.0, 1.0, 3)
    runs = {"a": np.zeros((3, 6))}
    for f in (viz.animate, viz.serve):
        with pytest.raises(ValueError, match="checked"):
            f(paper6r, t, runs)
        with pytest.raises(ValueError, match="checked"):
            f(paper6r, t, runs, eps=preset("paper").eps)
    d = singav.SeparationSolver(paper6r).params.eps
    assert seen == [d, preset("paper").eps] * 2
    assert _data.default_eps(paper6r) == d


def test_the_cli_animation_draws_the_regions_of_the_preset_that_ran(monkeypatch):
    """``singav animate`` / ``view``: the eps handed to the page are the run's own damping
    (summary "damping"), or --epsilon where given."""
    from singav.cli import _viz_options
    from singav.experiments import outputs, runner, scenarios

    captured = {}

    class FakeRes:
        summary = {"damping": {"eps": [0.01, 0.02, 0.3]}}

    def fake_run(sc, names, modes, params):
        captured["params"] = params
        return FakeRes()

    monkeypatch.setattr(runner, "run", fake_run)
    monkeypatch.setattr(outputs, "animation_inputs", lambda res, names: ("arm", 1, 2, 3))
    args = _parsed("animate", "--scenario", "paper", "--solvers", "sep-edr")
    assert _viz_options.scenario_runs(args, sc=scenarios.get("paper")
                                      )[-1] == [0.01, 0.02, 0.3]
    assert captured["params"] == "default"
    args = _parsed("animate", "--solvers", "sep-edr", "--params", "paper", "--epsilon", "1", "2",
                   "0.5")
    assert _viz_options.scenario_runs(args, sc=scenarios.get("paper")
                                      )[-1] == [1.0, 2.0, 0.5]
    assert captured["params"] == "paper"
