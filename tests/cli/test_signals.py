"""Signals as a terminal and a scheduler send them: to the whole process group, workers included.

Ctrl-C in a terminal sends SIGINT to every process of the foreground group; a scheduler (or
``kill``) sends SIGTERM. Either stops the run within a second, with exit status 130 / 143, no
traceback from any process, the previous output byte for byte, and no lock or temporary folder
left. ``kill -9`` of the parent leaves no worker behind, and the next run takes the stale lock
over with one line.
"""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import short_scenario_file, sigint_as_from_a_terminal

ROOT = Path(__file__).resolve().parents[2]
SOLVERS = ["--solvers", "sep-edr", "dls", "jparse", "--workers", "2"]


def _cli(*argv: str) -> list[str]:
    return [sys.executable, "-m", "singav.cli", *argv]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if ".singav-" in p.name)


def _children(pid: int) -> list[int]:
    """Process ids whose parent is ``pid`` (from /proc)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has exited


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory) -> Path:
    """A 6 s version of the stored 'shoulder' line, as a TOML file."""
    return short_scenario_file(tmp_path_factory.mktemp("sc"), 6.0)


@pytest.fixture(scope="module")
def previous(tmp_path_factory, scenario_file) -> Path:
    out = tmp_path_factory.mktemp("runs") / "prev"
    r = subprocess.run(_cli("compare", "--scenario", str(scenario_file), "--out", str(out),
                            "--quiet", *SOLVERS), capture_output=True, text=True, env=_env(),
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return out


def _start(out: Path, scenario_file: Path) -> subprocess.Popen:
    """A run into ``out`` in its own process group (as a terminal's foreground job)."""
    return subprocess.Popen(_cli("compare", "--scenario", str(scenario_file), "--out", str(out),
                                 "--quiet", *SOLVERS), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_env(),
                            start_new_session=True, preexec_fn=sigint_as_from_a_terminal)


def _wait_for(p: subprocess.Popen, out: Path, ready) -> list[int]:
    """Wait until ``ready(tmp_folder)``; return the run's worker processes at that moment."""
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        tmp = [q for q in out.parent.iterdir() if ".singav-tmp-" in q.name]
        if tmp and ready(tmp[0]):
            return _children(p.pid)
        assert p.poll() is None, p.communicate()
        time.sleep(0.01)
    raise AssertionError("the run never reached the stage")


STAGES = {"simulation": lambda tmp: not any(tmp.iterdir()),
          "figures": lambda tmp: any(q.suffix == ".png" for q in tmp.iterdir()),
          "animation": lambda tmp: (tmp / "comparison.md").exists()}


@pytest.mark.parametrize("sig, code, stage", [
    (signal.SIGINT, 130, "simulation"), (signal.SIGINT, 130, "figures"),
    (signal.SIGINT, 130, "animation"), (signal.SIGTERM, 143, "simulation"),
    (signal.SIGTERM, 143, "animation"),
])
def test_a_signal_to_the_process_group_stops_everything_cleanly(previous, scenario_file, sig,
                                                               code, stage):
    before = _digest(previous)
    p = _start(previous, scenario_file)
    try:
        workers = _wait_for(p, previous, STAGES[stage])
        sent = time.monotonic()
        os.killpg(p.pid, sig)
        _, err = p.communicate(timeout=60)
        took = time.monotonic() - sent
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == code, err
    assert took < 1.5, f"stopped {took:.2f} s after the signal"
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert _digest(previous) == before
    assert _leftovers(previous.parent) == []
    time.sleep(0.2)
    assert not [w for w in workers if _alive(w)]


def test_kill_9_of_the_parent_leaves_no_worker_and_the_next_run_reclaims_the_lock(
        previous, scenario_file):
    before = _digest(previous)
    p = _start(previous, scenario_file)
    try:
        workers = _wait_for(p, previous, STAGES["simulation"])
        while len(workers) < 2:  # the pool is starting
            time.sleep(0.01)
            workers = _children(p.pid)
        os.kill(p.pid, signal.SIGKILL)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    deadline = time.monotonic() + 5
    while [w for w in workers if _alive(w)] and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [w for w in workers if _alive(w)], "workers outlived their parent"
    assert "Traceback" not in err
    assert _digest(previous) == before
    r = subprocess.run(_cli("compare", "--scenario", str(scenario_file), "--out",
                            str(previous), "--quiet", *SOLVERS), capture_output=True,
                       text=True, env=_env(), timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("took over the lock of process") == 1, r.stderr
    assert _leftovers(previous.parent) == []
