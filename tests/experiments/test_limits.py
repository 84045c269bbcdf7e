"""Limits before allocation: sizes, numbers and nesting refused by key in one line, before any
memory is taken; hostile runs.npz files refused before they are loaded."""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest

import singav
from singav.experiments import load_runs, runner, scenarios
from singav.experiments.trajectory import MAX_SAMPLES, StraightLine
from singav.utils import memory

X0 = [0.0, 0.2, 0.0, 0.3, 0.1, 0.2]
XE = [0.0, 0.2, 0.0, 0.3, 0.15, 0.2]


def _scenario(tmp_path: Path, text: str, suffix: str = ".json") -> Path:
    path = tmp_path / f"s{suffix}"
    path.write_text(text)
    return path


def _json(**keys) -> str:
    return json.dumps({"robot": "paper6r", "x0": X0, "xe": XE, "tf": 4.0, "ts": 1.0,
                       "dt": 0.001, **keys})


@pytest.mark.parametrize("keys, match", [
    ({"tf": 1e11, "dt": 1.0}, r"'tf', 'ts', 'dt': tf must be finite, within \[1e-06, 1e\+07\]"),
    ({"tf": 1e6, "dt": 0.1}, r"'tf', 'ts', 'dt': tf / dt = 1e\+07 samples, more than"),
    ({"tf": 1e7, "dt": 1e-3}, r"tf / dt = 1e\+10 samples"),
    ({"tf": 1e-300, "ts": 1e-301}, r"tf must be finite, within \[1e-06, 1e\+07\] s"),
    ({"ts": 1e-9}, r"ts must be finite, within"),
    ({"dt": 1e-12}, r"dt must be finite, within"),
])
def test_degenerate_or_huge_timing_is_refused_by_key(tmp_path, keys, match):
    with pytest.raises(ValueError, match=match):
        scenarios.load_file(_scenario(tmp_path, _json(**keys)))


def test_an_integer_too_large_for_a_float_is_refused_by_key(tmp_path):
    text = _json().replace('"tf": 4.0', '"tf": 1' + "0" * 400)
    with pytest.raises(ValueError, match=r"s\.json: tf = .* is beyond the float64 range"):
        scenarios.load_file(_scenario(tmp_path, text))
    text = _json().replace("0.3, 0.1, 0.2]", "0.3, 1" + "0" * 400 + ", 0.2]", 1)
    with pytest.raises(ValueError, match=r"s\.json: x0 = .* is beyond the float64 range"):
        scenarios.load_file(_scenario(tmp_path, text))


@pytest.mark.parametrize("suffix, text", [
    (".json", '{"description": ' + "[" * 100000 + "]" * 100000 + "}"),
    (".toml", "description = " + "[" * 100000 + "]" * 100000 + "\n"),
])
def test_a_deeply_nested_file_is_refused_before_parsing(tmp_path, suffix, text):
    with pytest.raises(ValueError, match="nested more than 16 levels deep"):
        scenarios.load_file(_scenario(tmp_path, text, suffix))


def test_a_huge_scenario_file_is_refused_unread(tmp_path):
    path = _scenario(tmp_path, _json(description="x" * (2 << 20)))
    with pytest.raises(ValueError, match=r"has \d+ bytes, more than the 1048576"):
        scenarios.load_file(path)


def test_one_path_is_capped_in_samples():
    line = StraightLine(np.zeros(6), np.ones(6) * 0.1, 10.0, 1.0)
    with pytest.raises(ValueError, match=re.escape(f"more than the {MAX_SAMPLES:g} of one path")):
        line.times(1e-6)
    assert len(line.times(1e-3)) == 10001


def test_a_run_beyond_the_memory_is_refused_before_it_starts(monkeypatch):
    sc = scenarios.get("paper")
    runner.check_run_memory(sc, 12)  # 20 s at 1 kHz: a few hundred MB at most
    monkeypatch.setattr(memory, "available_memory", lambda: 100 << 20)  # a 100 MB machine
    with pytest.raises(ValueError, match=r"scenario 'paper': tf / dt = 2e\+04 samples x \d+ "
                                         r"solvers needs about .* GB of memory, more than 50% "
                                         r"of the 0.105 GB available; shorten tf"):
        runner.run(sc, progress=False)


def test_random_configurations_beyond_the_memory_is_a_value_error():
    arm = singav.load("paper6r")
    with pytest.raises(ValueError, match=r"random_configurations\(n=10000000000\) needs about "):
        arm.random_configurations(10**10)


def test_the_cli_answers_a_memory_error_in_one_line(monkeypatch, capsys):
    from singav import cli
    from singav.cli import robots

    def boom(args):
        raise MemoryError

    monkeypatch.setattr(robots, "run", boom)
    assert cli.main(["robots"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "out of memory" in err


# ------------------------------------------------------------------ hostile runs.npz
def _npz(tmp_path: Path, arrays: dict[str, np.ndarray]) -> Path:
    path = tmp_path / "runs.npz"
    np.savez_compressed(path, **arrays)
    return path


def _valid(n: int = 5) -> dict[str, np.ndarray]:
    meta = json.dumps({"along_path": ["dls"], "closed_loop": []})
    out = {"t": np.linspace(0, 1, n), "q_ref": np.zeros((n, 6)),
           "factors_ref": np.zeros((n, 3)), "meta": np.array(meta)}
    out.update({f"along_path/dls/{k}": np.zeros((n, 6)) for k in
                ("qd", "damping", "lin_err", "ang_err")})
    out["along_path/dls/failed"] = np.zeros(n, dtype=bool)
    return out


def test_a_valid_file_loads(tmp_path):
    runs = load_runs(_npz(tmp_path, _valid()))
    assert runs.runs["along_path"]["dls"]["qd"].shape == (5, 6)


def test_a_file_that_would_not_fit_in_memory_is_refused_unloaded(tmp_path, monkeypatch):
    path = _npz(tmp_path, {**_valid(), "pad": np.zeros(1 << 20)})  # 8 MB, compresses to kB
    assert path.stat().st_size < 100_000
    monkeypatch.setattr(memory, "available_memory", lambda: 4 << 20)
    with pytest.raises(ValueError, match=r"uncompressed \d+ bytes\) needs about .* more than"):
        load_runs(path)


@pytest.mark.parametrize("change, match", [
    ({"meta": np.array("{not json")}, "meta is not JSON"),
    ({"meta": np.array(json.dumps({"along_path": "dls"}))}, "meta lacks the solver lists"),
    ({"t": np.zeros((5, 2))}, "t has dtype float64 and shape"),
    ({"along_path/dls/qd": np.zeros((4, 6))}, "along_path/dls/qd has dtype .* shape \\(4, 6\\)"),
    ({"q_ref": np.array(["a"] * 5)}, "q_ref has dtype <U1"),
])
def test_a_crafted_file_is_a_value_error_naming_what_is_wrong(tmp_path, change, match):
    with pytest.raises(ValueError, match=match):
        load_runs(_npz(tmp_path, {**_valid(), **change}))


def test_an_object_array_or_a_foreign_zip_is_refused(tmp_path):
    path = tmp_path / "obj.npz"
    np.savez(path, **{**_valid(), "t": np.array([object()] * 5, dtype=object)})
    with pytest.raises(ValueError, match="t cannot be read: Object arrays cannot be loaded"):
        load_runs(path)
    other = tmp_path / "other.npz"
    with zipfile.ZipFile(other, "w") as zf:
        zf.writestr("readme.txt", "hello")
    with pytest.raises(ValueError, match="members other than .npy arrays"):
        load_runs(other)
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(ValueError, match="not a zip archive"):
        load_runs(tmp_path / "text.npz")
