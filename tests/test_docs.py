"""The API reference builds from the docstrings with pdoc, without a warning."""

from __future__ import annotations

import importlib.util
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _builder():
    spec = importlib.util.spec_from_file_location("api_build", ROOT / "docs" / "api" / "build.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_api_reference_builds_without_warnings(tmp_path):
    build = _builder()
    build._prepare()  # imports the packages (their import-time warnings are not the reference's)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pages = build.build(tmp_path)
    assert [str(w.message) for w in caught] == []
    names = {p.relative_to(tmp_path).as_posix() for p in pages}
    for page in ["index.html", "singav.html", "singav/separation.html", "singav/arms.html",
                 "singav/experiments.html", "singav/experiments/paths.html",
                 "singav/experiments/simulate.html", "singav/baselines.html", "singav/viz.html"]:
        assert page in names, sorted(names)
    paths = (tmp_path / "singav" / "experiments" / "paths.html").read_text()
    assert "line_through" in paths
    assert "Miss distance" in paths and "SingularLine" in paths
    sep = (tmp_path / "singav" / "separation.html").read_text()
    assert "SeparationSolver" in sep and "joint_velocity" in sep
