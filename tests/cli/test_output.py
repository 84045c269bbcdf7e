"""Outputs are never lost or mixed: atomic folders, a manifest of singav's own files, a lock,
and every option (the output's writability included) checked before the simulation."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from singav.cli._output import MANIFEST, Output, read_manifest
from singav.experiments import scenarios

ROOT = Path(__file__).resolve().parents[1]
SOLVERS = ["--solvers", "sep-edr", "dls", "--workers", "1"]


def _cli(*argv: str) -> list[str]:
    return [sys.executable, "-m", "singav.cli", *argv]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _digest(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if ".singav-" in p.name and p.name != MANIFEST)


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory) -> Path:
    """A 10 s version of the stored 'shoulder' line, as a TOML file."""
    sc = scenarios.get("shoulder")
    path = tmp_path_factory.mktemp("sc") / "short.toml"
    path.write_text(f'robot = "{sc.robot}"\nx0 = {sc.x0.tolist()}\nxe = {sc.xe.tolist()}\n'
                    f"tf = 10.0\nts = 1.0\ndt = 0.001\nq0 = {sc.q0.tolist()}\n")
    return path


@pytest.fixture(scope="module")
def done(tmp_path_factory, scenario_file) -> tuple[Path, subprocess.CompletedProcess]:
    """One complete run of the scenario file (the 'previous output' of the other tests)."""
    out = tmp_path_factory.mktemp("runs") / "prev"
    r = subprocess.run(_cli("compare", "--scenario", str(scenario_file), "--out", str(out),
                            "--quiet", *SOLVERS), capture_output=True, text=True, env=_env(),
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return out, r


def test_complete_run_lists_its_files_and_keeps_a_manifest(done):
    out, r = done
    names = {p.name for p in out.iterdir()}
    assert set(read_manifest(out)) == names - {MANIFEST}
    assert {"summary.json", "comparison.md", "comparison.csv", "animation.html"} <= names
    assert "animation.html" in r.stdout and "summary.json" in r.stdout
    assert max(len(line) for line in r.stdout.splitlines()) <= 100
    assert "—" not in (out / "comparison.csv").read_text()  # empty cells: not applicable
    assert _leftovers(out.parent) == []
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["tf"] == 10.0 and set(summary["methods"]) == {"sep-edr", "dls"}


def _interrupt_when(out: Path, scenario_file: Path, ready, extra=()) -> tuple[int, str]:
    """Start a run into ``out``, send SIGINT once ``ready(tmp_folder)`` holds."""
    p = subprocess.Popen(_cli("compare", "--scenario", str(scenario_file), "--out", str(out),
                              "--quiet", *SOLVERS, *extra), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=_env())
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline:
            tmp = [q for q in out.parent.iterdir() if ".singav-tmp-" in q.name]
            if tmp and ready(tmp[0]):
                break
            assert p.poll() is None, p.communicate()
            time.sleep(0.02)
        else:
            raise AssertionError("the run never reached the stage")
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    return p.returncode, err


@pytest.mark.parametrize("stage", ["simulation", "figures", "animation"])
def test_sigint_leaves_the_previous_output_untouched(done, scenario_file, stage):
    out, _ = done
    before = _digest(out)
    ready = {"simulation": lambda tmp: not any(tmp.iterdir()),
             "figures": lambda tmp: any(q.suffix == ".png" for q in tmp.iterdir()),
             "animation": lambda tmp: (tmp / "comparison.md").exists()}[stage]
    code, err = _interrupt_when(out, scenario_file, ready)
    assert code == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert _digest(out) == before
    assert _leftovers(out.parent) == []  # no temporary folder, no lock


def test_second_run_into_the_same_out_is_refused_naming_the_first(done, scenario_file):
    out, _ = done
    before = _digest(out)
    first = subprocess.Popen(_cli("compare", "--scenario", str(scenario_file), "--out",
                                  str(out), "--quiet", *SOLVERS), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=_env())
    try:
        deadline = time.monotonic() + 300
        while not any(".singav-tmp-" in q.name for q in out.parent.iterdir()):
            assert time.monotonic() < deadline and first.poll() is None
            time.sleep(0.02)
        second = subprocess.run(_cli("compare", "--scenario", str(scenario_file), "--out",
                                     str(out), "--quiet", *SOLVERS), capture_output=True,
                                text=True, env=_env(), timeout=120)
        assert second.returncode == 2
        assert second.stderr.strip().count("\n") == 0
        assert f"in use by process {first.pid}" in second.stderr
        first.send_signal(signal.SIGINT)
        first.communicate(timeout=120)
    finally:
        if first.poll() is None:
            first.kill()
    assert _digest(out) == before


def test_foreign_file_in_out_is_refused_before_the_simulation(tmp_path, scenario_file):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "summary.json").write_text("my own notes\n")
    r = subprocess.run(_cli("compare", "--scenario", str(scenario_file), "--out", str(out),
                            *SOLVERS), capture_output=True, text=True, env=_env(), timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "singav did not write (summary.json)" in r.stderr and "--force" in r.stderr
    assert "solvers x modes" not in r.stderr  # the progress bar never started
    assert (out / "summary.json").read_text() == "my own notes\n"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("argv", [
    ("compare", "--scenario", "shoulder", "--out", "/proc/x"),
    ("reproduce", "--out", "/proc/x/y"),
    ("animate", "--out", "/proc/x.html"),
    ("stats", "--out", "/proc/x"),
])
def test_unwritable_out_fails_in_one_line_before_the_simulation(argv):
    r = subprocess.run(_cli(*argv, *SOLVERS[:3]), capture_output=True, text=True, env=_env(),
                       timeout=120)
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and "--out /proc/x" in r.stderr
    assert "Traceback" not in r.stderr and "solvers x modes" not in r.stderr


# ------------------------------------------------------------------ the mechanism itself
def test_output_replaces_only_its_own_files_with_force(tmp_path):
    out = tmp_path / "o"
    with Output(out) as o:
        (o.path / "a.txt").write_text("1")
        (o.path / "stale.png").write_text("old figure")
    assert o.files == [out / "a.txt", out / "stale.png"]
    (out / "notes.txt").write_text("user")
    with pytest.raises(ValueError, match=r"--out .* holds files singav did not write \(notes"):
        Output(out).__enter__()
    with Output(out, force=True) as o:
        (o.path / "a.txt").write_text("2")
    assert (out / "a.txt").read_text() == "2"
    assert (out / "notes.txt").read_text() == "user"  # kept
    assert not (out / "stale.png").exists()  # singav's own, not produced again: removed
    assert read_manifest(out) == ["a.txt"]
    assert _leftovers(tmp_path) == []


def test_output_swaps_a_folder_of_its_own_files_and_drops_stale_ones(tmp_path):
    out = tmp_path / "o"
    with Output(out) as o:
        (o.path / "fig.png").write_text("1")
    with Output(out) as o:
        (o.path / "summary.json").write_text("{}")
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "summary.json"]
    assert _leftovers(tmp_path) == []


def test_failed_run_keeps_the_previous_output_and_cleans_up(tmp_path):
    out = tmp_path / "o"
    with Output(out) as o:
        (o.path / "a.txt").write_text("1")
    with pytest.raises(KeyboardInterrupt), Output(out) as o:
        (o.path / "a.txt").write_text("partial")
        raise KeyboardInterrupt
    assert (out / "a.txt").read_text() == "1"
    assert _leftovers(tmp_path) == []


def test_stale_lock_of_a_dead_process_is_taken_over(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "o"
    (tmp_path / ".o.singav-lock").write_text(json.dumps({"pid": dead.pid}))
    with Output(out) as o:
        (o.path / "a.txt").write_text("1")
    assert (out / "a.txt").read_text() == "1" and _leftovers(tmp_path) == []


def test_temporary_folder_of_a_killed_run_is_removed_by_the_next(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    orphan = tmp_path / f".o.singav-tmp-{dead.pid}-abc"
    orphan.mkdir()
    (orphan / "fig.png").write_text("partial")
    alive = tmp_path / f".o.singav-tmp-{os.getpid()}-def"  # a live process's: kept
    alive.mkdir()
    with Output(tmp_path / "o") as o:
        (o.path / "a.txt").write_text("1")
    assert not orphan.exists() and alive.is_dir()


def test_file_output_refuses_a_foreign_file_and_records_its_own(tmp_path):
    page = tmp_path / "anim.html"
    page.write_text("user page")
    with pytest.raises(ValueError, match="singav did not write"):
        Output(page, kind="file").__enter__()
    assert page.read_text() == "user page"
    own = tmp_path / "mine.html"
    with Output(own, kind="file") as o:
        o.path.write_text("v1")
    with Output(own, kind="file") as o:  # singav's own: replaced without --force
        o.path.write_text("v2")
    assert own.read_text() == "v2" and read_manifest(tmp_path) == ["mine.html"]
    assert _leftovers(tmp_path) == []
