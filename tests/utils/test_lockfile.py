"""The run lock: atomic with its content, held by the kernel, never stolen from another host,
released only by its owner."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from singav.utils.lockfile import LockHeld, RunLock, host_identity

ROOT = Path(__file__).resolve().parents[2]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


CONTENDER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from singav.utils.lockfile import LockHeld, RunLock
    path, hold = Path(sys.argv[1]), float(sys.argv[2])
    lock = RunLock(path, command="test")
    print("ready", flush=True)
    sys.stdin.readline()  # "go": every contender is started and waiting
    try:
        lock.acquire()
    except LockHeld:
        print("refused", flush=True)
        sys.exit(0)
    print("got", flush=True)
    if hold < 0:
        sys.stdin.readline()  # hold until the test says so
    else:
        time.sleep(hold)
    lock.release()
""")


def test_runs_that_start_together_get_exactly_one_lock(tmp_path):
    for trial in range(4):
        path = tmp_path / f".o{trial}.singav-lock"
        procs = [subprocess.Popen([sys.executable, "-c", CONTENDER, str(path), "-1"],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                  env=_env()) for _ in range(6)]
        try:
            for p in procs:
                assert p.stdout.readline().strip() == "ready"
            for p in procs:  # release them together
                p.stdin.write("go\n")
                p.stdin.flush()
            answers = sorted(p.stdout.readline().strip() for p in procs)
            assert answers == ["got"] + ["refused"] * 5, answers
        finally:
            for p in procs:
                p.communicate("done\n", timeout=60)
        assert not path.exists()  # released by its owner


def test_a_live_run_is_named_in_the_refusal(tmp_path):
    path = tmp_path / ".o.singav-lock"
    with RunLock(path, command="reproduce", what="--out o"):
        with pytest.raises(LockHeld, match=rf"--out o is in use by process {os.getpid()} on host "
                                           r".*singav reproduce"):
            RunLock(path, what="--out o").acquire()
    assert not path.exists()


def test_the_lock_is_never_visible_without_its_content(tmp_path):
    path = tmp_path / ".o.singav-lock"
    with RunLock(path, command="x") as lock:
        held = json.loads(path.read_text())
        assert held["pid"] == os.getpid() and held["token"] == lock._token
        assert {k: held[k] for k in ("host", "boot_id", "pid_ns")} == host_identity()
    assert [p.name for p in tmp_path.iterdir()] == []  # no temporary file left either


def test_a_dead_runs_lock_on_this_machine_is_taken_over_with_one_line(tmp_path):
    path = tmp_path / ".o.singav-lock"
    path.write_text(json.dumps({"pid": _dead_pid(), **host_identity(), "command": "compare",
                                "started": "then", "token": "old"}))
    said: list[str] = []
    with RunLock(path, what="--out o", notify=said.append):
        assert json.loads(path.read_text())["pid"] == os.getpid()
    assert len(said) == 1 and "took over the lock of process" in said[0]


def test_a_lock_killed_with_sigkill_is_free_for_the_next_run(tmp_path):
    path = tmp_path / ".o.singav-lock"
    holder = subprocess.Popen([sys.executable, "-c", CONTENDER, str(path), "60"],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                              env=_env())
    assert holder.stdout.readline().strip() == "ready"
    holder.stdin.write("go\n")
    holder.stdin.flush()
    assert holder.stdout.readline().strip() == "got"
    with pytest.raises(LockHeld):
        RunLock(path).acquire()
    holder.kill()
    holder.wait()
    said: list[str] = []
    with RunLock(path, notify=said.append):
        pass
    assert len(said) == 1 and f"process {holder.pid}" in said[0]


def test_another_hosts_lock_is_never_declared_stale(tmp_path):
    path = tmp_path / ".o.singav-lock"
    path.write_text(json.dumps({"pid": _dead_pid(), "host": "elsewhere", "boot_id": "b",
                                "pid_ns": "pid:[1]", "command": "reproduce", "token": "t"}))
    for _ in range(2):
        with pytest.raises(LockHeld, match="on host elsewhere.*another machine's lock"):
            RunLock(path).acquire()
    assert json.loads(path.read_text())["host"] == "elsewhere"  # untouched


@pytest.mark.parametrize("content", ["", "{not json", "[1, 2]"])
def test_an_unreadable_lock_is_treated_as_held(tmp_path, content):
    path = tmp_path / ".o.singav-lock"
    path.write_text(content)
    with pytest.raises(LockHeld, match="cannot be read"):
        RunLock(path).acquire()
    assert path.read_text() == content


def test_a_symlink_as_lock_is_not_followed(tmp_path):
    target = tmp_path / "target.txt"
    target.write_text("precious")
    path = tmp_path / ".o.singav-lock"
    path.symlink_to(target)
    with pytest.raises(LockHeld, match="cannot be read"):
        RunLock(path).acquire()
    assert target.read_text() == "precious"


def test_the_lock_is_released_only_by_its_owner(tmp_path):
    path = tmp_path / ".o.singav-lock"
    lock = RunLock(path).acquire()
    other = {"pid": 1, **host_identity(), "token": "someone else"}
    tmp = tmp_path / "other"
    tmp.write_text(json.dumps(other))
    os.replace(tmp, path)  # the lock file is now another run's
    lock.release()
    assert json.loads(path.read_text())["token"] == "someone else"


SIMULATED_NAMESPACE = textwrap.dedent("""
    import os, sys, time
    from pathlib import Path
    from singav.utils import lockfile
    fake = int(sys.argv[2])
    os.getpid = lambda: fake  # the pid it has in its own namespace: dead in ours
    lock = lockfile.RunLock(Path(sys.argv[1]), command="other-container").acquire()
    print("got", flush=True)
    time.sleep(60)
""")


def test_a_run_in_another_pid_namespace_keeps_its_lock(tmp_path):
    """Its pid means nothing here (simulated: a pid that is dead in this namespace); the
    kernel's flock still shows it alive."""
    path = tmp_path / ".o.singav-lock"
    holder = subprocess.Popen([sys.executable, "-c", SIMULATED_NAMESPACE, str(path),
                               str(_dead_pid())], stdout=subprocess.PIPE, text=True, env=_env())
    try:
        assert holder.stdout.readline().strip() == "got"
        with pytest.raises(LockHeld, match="other-container"):
            RunLock(path).acquire()
        assert path.exists()
    finally:
        holder.kill()
        holder.wait()


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("unshare") is None,
                    reason="a new PID namespace needs root and unshare")
def test_a_run_in_a_real_other_pid_namespace_keeps_its_lock(tmp_path):
    path = tmp_path / ".o.singav-lock"
    holder = subprocess.Popen(["unshare", "--pid", "--fork", sys.executable, "-c", CONTENDER,
                               str(path), "60"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                              text=True, env=_env())
    try:
        assert holder.stdout.readline().strip() == "ready"
        holder.stdin.write("go\n")
        holder.stdin.flush()
        assert holder.stdout.readline().strip() == "got"
        held = json.loads(path.read_text())
        assert held["pid_ns"] != host_identity()["pid_ns"]  # it really is another namespace
        with pytest.raises(LockHeld):
            RunLock(path).acquire()
    finally:
        holder.kill()
        holder.wait()
