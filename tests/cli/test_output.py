"""Outputs are never lost or mixed: atomic folders, a manifest of singav's own files, a lock,
and every option (the output's writability included) checked before the simulation."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import short_scenario_file, sigint_as_from_a_terminal

from singav.utils.outdir import MANIFEST, Output, read_manifest

ROOT = Path(__file__).resolve().parents[2]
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
    return short_scenario_file(tmp_path_factory.mktemp("sc"), 10.0)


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
                         stderr=subprocess.PIPE, text=True, env=_env(),
                         preexec_fn=sigint_as_from_a_terminal)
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
                             stderr=subprocess.PIPE, text=True, env=_env(),
                         preexec_fn=sigint_as_from_a_terminal)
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


# ------------------------------------------------------------------ only what it wrote
def _write(o: Output, files: dict[str, str]) -> None:
    for rel, text in files.items():
        p = o.path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


def _tree(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): p.read_text() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != MANIFEST}


def test_force_moves_a_user_file_or_folder_with_an_output_name_aside_never_deletes(tmp_path):
    out = tmp_path / "o"
    (out / "paper-nearmiss").mkdir(parents=True)
    (out / "summary.json").write_text("my summary")
    (out / "paper-nearmiss" / "notes.txt").write_text("my notes")
    said: list[str] = []
    with Output(out, force=True, notify=said.append) as o:
        _write(o, {"summary.json": "{}", "paper-nearmiss/fig.png": "png"})
    tree = _tree(out)
    assert tree["summary.json"] == "{}" and tree["paper-nearmiss/fig.png"] == "png"
    kept = {k: v for k, v in tree.items() if ".bak-" in k}
    assert sorted(kept.values()) == ["my notes", "my summary"]  # both kept, under new names
    assert len(said) == 2 and all("moved aside" in line for line in said)
    assert set(read_manifest(out)) == {"summary.json", "paper-nearmiss/fig.png"}


def test_a_user_file_inside_a_singav_subfolder_is_foreign(tmp_path):
    out = tmp_path / "o"
    with Output(out) as o:
        _write(o, {"summary.json": "1", "paper-nearmiss/fig.png": "1"})
    (out / "paper-nearmiss" / "my_analysis.txt").write_text("notes")
    with pytest.raises(ValueError, match=r"singav did not write \(paper-nearmiss/my_analysis"):
        Output(out).__enter__()
    with Output(out, force=True) as o:
        _write(o, {"summary.json": "2", "paper-nearmiss/fig.png": "2"})
    assert _tree(out) == {"summary.json": "2", "paper-nearmiss/fig.png": "2",
                          "paper-nearmiss/my_analysis.txt": "notes"}
    with Output(out, force=True) as o:  # the subfolder is no longer produced: the user's file
        _write(o, {"summary.json": "3"})  # keeps it alive, singav's own file goes
    assert _tree(out) == {"summary.json": "3", "paper-nearmiss/my_analysis.txt": "notes"}
    assert _leftovers(tmp_path) == []


def test_a_singav_file_the_user_edited_is_the_users(tmp_path):
    out = tmp_path / "o"
    with Output(out) as o:
        _write(o, {"a.txt": "singav", "b.txt": "singav"})
    (out / "a.txt").write_text("edited by the user")
    with pytest.raises(ValueError, match=r"singav did not write \(a\.txt\)"):
        Output(out).__enter__()
    with Output(out, force=True, notify=lambda line: None) as o:
        _write(o, {"a.txt": "new"})
    tree = _tree(out)
    assert tree.pop("a.txt") == "new"
    assert list(tree.values()) == ["edited by the user"]  # b.txt (own) gone, the edit kept


@pytest.mark.parametrize("entry", ["../outside.txt", "/etc/hostname", "sub/../../outside.txt",
                                   "./a.txt", ""])
def test_a_manifest_listing_paths_outside_out_is_refused_even_with_force(tmp_path, entry):
    outside = tmp_path / "outside.txt"
    outside.write_text("precious")
    out = tmp_path / "o"
    out.mkdir()
    (out / "a.txt").write_text("x")
    (out / MANIFEST).write_text(json.dumps({"format": 2, "folders": [], "files": {
        entry: {"size": 8, "sha256": hashlib.sha256(b"precious").hexdigest()},
        "a.txt": {"size": 1, "sha256": hashlib.sha256(b"x").hexdigest()}}}))
    for force in (False, True):
        with pytest.raises(ValueError, match=r"manifest .* lists .* not a plain path"):
            Output(out, force=force).__enter__()
    assert outside.read_text() == "precious" and (out / "a.txt").read_text() == "x"
    assert _leftovers(tmp_path) == []


def test_a_format_1_manifest_listing_paths_outside_out_is_refused(tmp_path):
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "keep.txt").write_text("precious")
    out = tmp_path / "o"
    out.mkdir()
    (out / MANIFEST).write_text(json.dumps({"files": ["../x"]}))
    with pytest.raises(ValueError, match=r"lists '\.\./x'"):
        Output(out, force=True).__enter__()
    assert (tmp_path / "x" / "keep.txt").read_text() == "precious"


def test_a_manifest_path_through_a_symlink_is_never_followed(tmp_path):
    victim = tmp_path / "elsewhere"
    victim.mkdir()
    (victim / "fig.png").write_text("precious")
    out = tmp_path / "o"
    with Output(out) as o:
        _write(o, {"sub/fig.png": "singav"})
    shutil.rmtree(out / "sub")
    (out / "sub").symlink_to(victim)  # the manifest still lists sub/ and sub/fig.png
    with Output(out, force=True, notify=lambda line: None) as o:
        _write(o, {"summary.json": "{}"})
    assert (victim / "fig.png").read_text() == "precious"
    assert (out / "sub").is_symlink()  # the user's link, kept


def test_a_mount_point_out_is_filled_in_place(tmp_path, monkeypatch):
    out = tmp_path / "vol"
    with Output(out) as o:
        _write(o, {"a.txt": "1"})
    ino = os.stat(out).st_ino
    real_ismount = os.path.ismount
    monkeypatch.setattr(os.path, "ismount", lambda p: Path(p) == out or real_ismount(p))
    with Output(out) as o:
        assert o.path.parent == out  # the temporary folder lives inside it
        _write(o, {"a.txt": "2", "b/c.txt": "3"})
    assert os.stat(out).st_ino == ino  # never renamed (a mount point cannot be)
    assert _tree(out) == {"a.txt": "2", "b/c.txt": "3"} and _leftovers(out) == []


@pytest.mark.skipif(os.geteuid() != 0 or sys.platform != "linux", reason="mounting needs root")
def test_a_real_tmpfs_mount_point_as_out(tmp_path):
    out = tmp_path / "vol"
    out.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "tmpfs", str(out)]).returncode != 0:
        pytest.skip("mount -t tmpfs is not permitted here")
    try:
        for k in range(2):
            with Output(out) as o:
                _write(o, {"a.txt": str(k)})
        assert _tree(out) == {"a.txt": "1"} and os.path.ismount(out)
    finally:
        subprocess.run(["umount", str(out)], check=True)


def test_out_dot_leaves_the_working_folder_in_place(tmp_path, monkeypatch):
    out = tmp_path / "o"
    with Output(out) as o:
        _write(o, {"a.txt": "1"})
    monkeypatch.chdir(out)
    with Output(Path(".")) as o:
        _write(o, {"a.txt": "2"})
    assert Path.cwd() == out and Path("a.txt").read_text() == "2"  # not a removed folder


def test_force_on_a_foreign_file_output_moves_it_aside(tmp_path):
    page = tmp_path / "anim.html"
    page.write_text("user page")
    with Output(page, kind="file", force=True, notify=lambda line: None) as o:
        o.path.write_text("singav page")
    assert page.read_text() == "singav page"
    assert [p.read_text() for p in tmp_path.glob("anim.html.bak-*")] == ["user page"]


def test_cli_force_keeps_a_user_summary_and_says_where(tmp_path, scenario_file):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "summary.json").write_text("my own notes\n")
    r = subprocess.run(_cli("compare", "--scenario", str(scenario_file), "--out", str(out),
                            "--force", "--quiet", "--no-animation", *SOLVERS),
                       capture_output=True, text=True, env=_env(), timeout=600)
    assert r.returncode == 0, r.stderr
    assert "your summary.json was moved aside to summary.json.bak-" in r.stderr
    assert [p.read_text() for p in out.glob("summary.json.bak-*")] == ["my own notes\n"]
    assert json.loads((out / "summary.json").read_text())["robot"] == "paper6r"
