"""Outputs that are never lost or mixed: one mechanism for every command that writes files.

A run writes into a fresh hidden temporary folder beside ``--out`` and moves it into place only
when it is complete, so an interrupted run (Ctrl-C at any point) leaves the previous complete
output untouched and removes its temporary folder. singav keeps a manifest
(``.singav-manifest.json``) of the files it wrote; it never overwrites or deletes any other
file: an ``--out`` holding other files is refused unless ``--force``, and then only singav's own
files are replaced. A lock file beside ``--out`` (``.NAME.singav-lock``, holding the process id)
makes a second run into the same ``--out`` fail while the first one runs, naming the process.
Everything (the folder's writability included) is checked on entering :class:`Output`, before
any simulation starts.

Usage::

    with Output(Path("out/paper"), force=args.force, command="reproduce") as o:
        ...write files into o.path...
    print(o.files)     # final paths, after the move
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import os
import shutil
import signal
import tempfile
import time
from pathlib import Path
from types import TracebackType

#: Name of the manifest of the files singav wrote into a folder.
MANIFEST = ".singav-manifest.json"

_RENAME_EXCHANGE = 2  # renameat2 flag (Linux >= 3.15)
_AT_FDCWD = -100


def _lock_path(out: Path) -> Path:
    return out.parent / f".{out.name}.singav-lock"


def read_manifest(folder: Path) -> list[str]:
    """Names of the files singav wrote into ``folder`` (empty if it has no manifest)."""
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return []
    files = data.get("files", []) if isinstance(data, dict) else []
    return [f for f in files if isinstance(f, str)]


def _write_manifest(folder: Path, files: list[str], command: str) -> None:
    tmp = folder / f"{MANIFEST}.tmp"
    tmp.write_text(json.dumps({"files": sorted(set(files)), "command": command,
                               "completed": time.strftime("%Y-%m-%dT%H:%M:%S%z")},
                              indent=1) + "\n")
    os.replace(tmp, folder / MANIFEST)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2); ``False`` if unsupported."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0


class _DeferSignals:
    """Hold SIGINT/SIGTERM while the finished output is moved into place, then deliver them."""

    def __enter__(self) -> _DeferSignals:
        self.caught: list[int] = []
        self.old = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self.old[sig] = signal.signal(sig, lambda s, f: self.caught.append(s))
            except ValueError:  # not the main thread: nothing to defer
                pass
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, h in self.old.items():
            signal.signal(sig, h)
        if self.caught:
            signal.raise_signal(self.caught[0])


class Output:
    """An output folder (``kind="dir"``) or file (``kind="file"``) written atomically.

    Args:
        out: the folder (or file) to produce. force: allow a folder that holds files singav did
            not write (they are kept; only singav's own files are replaced). command: recorded
            in the lock and the manifest. kind: ``"dir"`` or ``"file"``.

    Raises (on entering):
        ValueError: if ``out`` is of the wrong kind, holds files singav did not write (without
            ``force``), is locked by a running process, or cannot be written.
    """

    def __init__(self, out: str | Path, *, force: bool = False, command: str = "singav",
                 kind: str = "dir") -> None:
        if kind not in ("dir", "file"):
            raise ValueError(f"kind must be 'dir' or 'file', got {kind!r}")
        self.out = Path(out).absolute()
        self.shown = Path(out)
        self.force = force
        self.command = command
        self.kind = kind
        self.files: list[Path] = []
        self._tmp: Path | None = None
        self._lock: Path | None = None

    # ------------------------------------------------------------------ checks and lock
    @property
    def folder(self) -> Path:
        """The folder holding the manifest: ``out`` itself, or the file's parent."""
        return self.out if self.kind == "dir" else self.out.parent

    def _foreign(self) -> list[str]:
        if self.kind == "file":
            own = set(read_manifest(self.folder))
            return [self.out.name] if self.out.exists() and self.out.name not in own else []
        if not self.out.exists():
            return []
        own = set(read_manifest(self.out)) | {MANIFEST}
        return sorted(p.name for p in self.out.iterdir() if p.name not in own)

    def _check(self) -> None:
        o = self.shown
        if self.kind == "dir" and self.out.exists() and not self.out.is_dir():
            raise ValueError(f"--out {o} exists and is not a folder")
        if self.kind == "file" and self.out.is_dir():
            raise ValueError(f"--out {o} is a folder; give a file name")
        foreign = self._foreign()
        if foreign and not self.force:
            shown = ", ".join(foreign[:5]) + (" ..." if len(foreign) > 5 else "")
            raise ValueError(f"--out {o} holds files singav did not write ({shown}); choose "
                             "another folder or pass --force (they are kept)")
        try:
            self.out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"--out {o} cannot be created: {exc.strerror or exc}") from None
        if not os.access(self.out.parent, os.W_OK | os.X_OK):
            raise ValueError(f"--out {o}: folder {self.out.parent} is not writable")
        if self.kind == "dir" and self.out.exists() and not os.access(self.out, os.W_OK):
            raise ValueError(f"--out {o} is not writable")

    def _acquire(self) -> None:
        lock = _lock_path(self.out)
        info = json.dumps({"pid": os.getpid(), "command": self.command,
                           "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
        for _ in range(2):
            try:
                fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                try:
                    held = json.loads(lock.read_text())
                    pid = int(held["pid"])
                except (OSError, ValueError, KeyError, TypeError):
                    held, pid = {}, -1
                if pid > 0 and _pid_alive(pid):
                    raise ValueError(
                        f"--out {self.shown} is in use by process {pid} (singav "
                        f"{held.get('command', '?')}, started {held.get('started', '?')}); "
                        f"wait for it or remove {lock} if that process is not singav") from None
                lock.unlink(missing_ok=True)  # stale: its process is gone
                continue
            except OSError as exc:
                raise ValueError(f"--out {self.shown} is not writable: cannot create a file in "
                                 f"{self.out.parent} ({exc.strerror or exc})") from None
            with os.fdopen(fd, "w") as f:
                f.write(info + "\n")
            self._lock = lock
            return
        raise ValueError(f"--out {self.shown}: cannot take the lock {lock}")

    def _release(self) -> None:
        if self._lock is not None:
            self._lock.unlink(missing_ok=True)
            self._lock = None

    # ------------------------------------------------------------------ context
    def __enter__(self) -> Output:
        self._check()
        self._acquire()
        try:
            self._check()  # again under the lock: another run may have finished meanwhile
            self._drop_orphans()
            prefix = f".{self.out.name}.singav-tmp-{os.getpid()}-"
            self._tmp = Path(tempfile.mkdtemp(prefix=prefix, dir=self.out.parent))
            umask = os.umask(0)
            os.umask(umask)
            self._tmp.chmod(0o777 & ~umask)  # mkdtemp's 0700 would stay on the moved folder
        except BaseException:
            self._release()
            raise
        return self

    def _drop_orphans(self) -> None:
        """Remove temporary folders of runs into ``out`` whose process is gone (killed)."""
        for p in self.out.parent.glob(f".{self.out.name}.singav-tmp-*"):
            try:
                pid = int(p.name.rsplit(".singav-tmp-", 1)[1].split("-", 1)[0])
            except ValueError:
                continue
            if not _pid_alive(pid) and p.is_dir():
                shutil.rmtree(p, ignore_errors=True)

    @property
    def path(self) -> Path:
        """Where to write now: the temporary folder (``kind="dir"``) or a file inside it."""
        if self._tmp is None:
            raise RuntimeError("Output.path is only valid inside the with block")
        return self._tmp if self.kind == "dir" else self._tmp / self.out.name

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        try:
            if exc_type is None:
                with _DeferSignals():
                    self._commit()
        finally:
            if self._tmp is not None and self._tmp.exists():
                shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None
            self._release()

    # ------------------------------------------------------------------ commit
    def _commit(self) -> None:
        assert self._tmp is not None
        if self.kind == "file":
            self._commit_file()
            return
        new = sorted(p.name for p in self._tmp.iterdir())
        _write_manifest(self._tmp, new, self.command)
        if not self.out.exists():
            os.rename(self._tmp, self.out)
        elif not self._foreign():
            # only singav's own files: swap the whole folder, then drop the old one
            if _exchange(self._tmp, self.out):
                shutil.rmtree(self._tmp, ignore_errors=True)
            else:
                old = self.out.parent / f".{self.out.name}.singav-old-{os.getpid()}"
                os.rename(self.out, old)
                os.rename(self._tmp, self.out)
                shutil.rmtree(old, ignore_errors=True)
        else:  # --force with foreign files: replace singav's files one by one, keep the rest
            old_own = set(read_manifest(self.out))
            (self.out / MANIFEST).unlink(missing_ok=True)  # incomplete until the new manifest
            for name in new:
                target = self.out / name
                if target.is_dir() and not target.is_symlink():  # a folder singav wrote
                    shutil.rmtree(target)
                os.replace(self._tmp / name, target)
            for name in old_own - set(new):
                p = self.out / name
                if p.is_file() or p.is_symlink():
                    p.unlink()
                elif p.is_dir():
                    shutil.rmtree(p, ignore_errors=True)
            _write_manifest(self.out, new, self.command)
        self.files = [self.shown / n for n in new]

    def _commit_file(self) -> None:
        assert self._tmp is not None
        src = self._tmp / self.out.name
        if not src.exists():
            return
        os.replace(src, self.out)
        own = read_manifest(self.folder)
        _write_manifest(self.folder, [*own, self.out.name], self.command)
        self.files = [self.shown]


def summary_line(files: list[Path]) -> str:
    """``wrote FOLDER: a, b, c`` (or the one file) for the terminal."""
    if not files:
        return "wrote nothing"
    if len(files) == 1:
        return f"wrote {files[0]}"
    return f"wrote {files[0].parent}/: " + ", ".join(p.name for p in files)

