"""A lock file that holds: one run per output, on one host or across hosts sharing a folder.

The lock is a small JSON file (``.NAME.singav-lock`` beside the output) that names its owner:
process id, host name, boot id, PID namespace, the command and a random token. It is

* **atomic with its content**: the content is written to a private temporary file first and
  linked into place (``link(2)`` fails if the lock exists), so no reader ever sees an empty or
  half-written lock;
* **held by the kernel for the run's lifetime**: the owner keeps ``flock(LOCK_EX)`` on it, so
  on the same machine (other PID namespaces and containers sharing the folder included) a lock
  whose owner died — ``kill -9`` too — is recognised by the free ``flock``, not by guessing from
  a process id;
* **never declared stale from another machine**: a lock naming another host or boot id, or one
  that cannot be read, is treated as held; the message names the owner and the file to remove
  once the user knows that run is gone;
* **released only by its owner**: the file is removed only if it is still the owner's (same
  inode and token).

A lock without host information (written by an older singav) is taken over when its process
is gone and its ``flock`` is free, as before.
"""

from __future__ import annotations

import fcntl
import json
import os
import secrets
import socket
import time
from collections.abc import Callable
from pathlib import Path

__all__ = ["LockHeld", "RunLock", "host_identity"]


class LockHeld(ValueError):
    """Another run holds the lock (or may hold it: another host's or an unreadable lock)."""


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:  # pragma: no cover - not Linux
        return ""


def _pid_namespace() -> str:
    try:
        return os.readlink("/proc/self/ns/pid")
    except OSError:  # pragma: no cover - not Linux
        return ""


def host_identity() -> dict[str, str]:
    """Host name, boot id and PID namespace of this process (what a lock records)."""
    return {"host": socket.gethostname(), "boot_id": _boot_id(), "pid_ns": _pid_namespace()}


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _describe(held: dict) -> str:
    where = f" on host {held['host']}" if held.get("host") else ""
    return (f"process {held.get('pid', '?')}{where} (singav {held.get('command', '?')}, "
            f"started {held.get('started', '?')})")


class RunLock:
    """The lock of one output path; use :meth:`acquire` and :meth:`release` (or ``with``).

    Args:
        path: the lock file.
        command: recorded in the lock (shown to a second run).
        what: how a refusal names the locked thing, e.g. ``"--out out/paper"``.
        notify: called with one line when a stale lock is taken over.
    """

    def __init__(self, path: Path, *, command: str = "singav", what: str | None = None,
                 notify: Callable[[str], None] | None = None) -> None:
        self.path = Path(path)
        self.command = command
        self.what = what or str(path)
        self.notify = notify or (lambda line: None)
        self._fd: int | None = None
        self._token = ""

    # ------------------------------------------------------------------ acquire
    def _content(self) -> bytes:
        self._token = secrets.token_hex(16)
        info = {"pid": os.getpid(), **host_identity(), "command": self.command,
                "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "token": self._token}
        return (json.dumps(info) + "\n").encode()

    def _link_new(self) -> int | None:
        """Create the lock with its content and its ``flock`` in one step.

        The content is written to a private temporary file that is locked first and then
        linked into place, so the lock is never visible empty or unlocked. Returns the locked
        fd, or None if a lock exists already.
        """
        tmp = self.path.parent / f".{self.path.name}.{os.getpid()}.{secrets.token_hex(4)}"
        fd = os.open(tmp, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            os.write(fd, self._content())
            os.fsync(fd)
            os.link(tmp, self.path)
        except FileExistsError:
            os.close(fd)
            return None
        except BaseException:
            os.close(fd)
            raise
        finally:
            tmp.unlink(missing_ok=True)
        return fd

    def _open_locked(self) -> int | None:
        """An fd of the current lock file with ``flock`` held; None if a live process on this
        machine holds it; -1 if the file went away meanwhile.
        """
        try:
            fd = os.open(self.path, os.O_RDONLY | os.O_NOFOLLOW)
        except FileNotFoundError:
            return -1
        except OSError as exc:  # a symlink or unreadable: never ours to take
            raise LockHeld(f"{self.what}: the lock {self.path} cannot be read "
                           f"({exc.strerror or exc}); remove it if no singav run uses it"
                           ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None
        return fd

    def _same_file(self, fd: int) -> bool:
        try:
            a, b = os.fstat(fd), os.stat(self.path, follow_symlinks=False)
        except FileNotFoundError:
            return False
        return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)

    def _read(self, fd: int) -> dict | None:
        try:
            data = json.loads(os.pread(fd, 65536, 0).decode())
        except (OSError, ValueError, UnicodeDecodeError):
            return None
        return data if isinstance(data, dict) else None

    def _refuse(self, held: dict | None, why: str) -> LockHeld:
        owner = _describe(held) if held else "another run"
        return LockHeld(f"{self.what} is in use by {owner}{why}; wait for it, or remove "
                        f"{self.path} if that run is gone")

    def acquire(self) -> RunLock:
        """Take the lock or raise :class:`LockHeld` naming its owner.

        Raises:
            LockHeld: another run holds it (or may: another host's or an unreadable lock).
            ValueError: the lock cannot be created (the folder is not writable).
        """
        for _ in range(20):
            try:
                fd = self._link_new()
            except OSError as exc:
                raise ValueError(f"{self.what} is not writable: cannot create a file in "
                                 f"{self.path.parent} ({exc.strerror or exc})") from None
            if fd is not None:
                self._fd = fd
                return self
            fd = self._open_locked()
            if fd == -1:
                continue
            if fd is None:  # a live process on this machine holds its flock
                raise self._refuse(self._peek(), "")
            if not self._same_file(fd):  # replaced between open and flock
                os.close(fd)
                continue
            held = self._read(fd)
            try:
                self._check_stale(held)
            except BaseException:
                os.close(fd)
                raise
            self.path.unlink(missing_ok=True)  # stale: removed while holding its flock
            os.close(fd)
            self.notify(f"{self.what}: took over the lock of {_describe(held or {})}, which "
                        "is no longer running")
        raise ValueError(f"{self.what}: cannot take the lock {self.path}")

    def _peek(self) -> dict | None:
        try:
            held = json.loads(self.path.read_text())
        except (OSError, ValueError, UnicodeDecodeError):
            return None
        return held if isinstance(held, dict) else None

    def _check_stale(self, held: dict | None) -> None:
        """Raise :class:`LockHeld` unless a lock whose ``flock`` is free is provably stale:
        this machine's (same host name and boot id: the kernel released its ``flock``, so its
        process is gone), or an older singav's (no host recorded) whose process is gone.
        """
        if held is None:
            raise LockHeld(f"{self.what}: the lock {self.path} cannot be read; remove it if "
                           "no singav run uses it")
        if "host" in held:
            ident = host_identity()
            if held.get("host") != ident["host"] or held.get("boot_id") != ident["boot_id"]:
                raise self._refuse(held, " (another machine's lock is never taken over)")
            return
        pid = held.get("pid")
        if isinstance(pid, int) and pid > 0 and _pid_alive(pid):
            raise self._refuse(held, "")

    # ------------------------------------------------------------------ release
    def release(self) -> None:
        """Remove the lock if it is still this run's (same file, same token)."""
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            held = self._read(fd)
            if self._same_file(fd) and held is not None and held.get("token") == self._token:
                self.path.unlink(missing_ok=True)
        finally:
            os.close(fd)

    @property
    def held(self) -> bool:
        """Whether this object holds the lock."""
        return self._fd is not None

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()
