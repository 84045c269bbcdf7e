"""Output folders that own only what they wrote: nothing of the user's is lost or overwritten.

Every command that writes files goes through :class:`Output`:

* **Atomic.** A run writes into a fresh hidden temporary folder and moves its files into place
  only when it is complete, so an interrupted run (Ctrl-C, SIGTERM, an error) leaves the
  previous output as it was and removes its temporary folder.
* **A manifest of what singav wrote.** ``.singav-manifest.json`` lists every file singav wrote
  (its path relative to the output, at any depth, with size and SHA-256) and every folder it
  made. A file is singav's own only if it is listed *and* unchanged; anything else — a file a
  user added (also inside singav's subfolders), a file of singav's that the user edited, a
  symlink, a folder singav did not make — is the user's (*foreign*).
* **Foreign items are kept.** An output holding foreign items is refused unless ``--force``;
  with ``--force`` singav replaces and removes only its own files and keeps every foreign item
  in place. Where a new file or folder of singav's takes the name of a foreign item, the
  foreign item is moved aside to ``NAME.bak-YYYYmmdd-HHMMSS`` first, and one line says so.
* **The manifest is not trusted blindly.** Only plain relative paths inside the output are
  accepted from it (no ``..``, no absolute path, no path through a symlink); a manifest with
  anything else is refused, naming the entry, before anything is written.
* **Any folder works.** A folder that is a mount point (a container volume), on another file
  system than its parent, the current working folder, or a symlink to a folder, gets its
  temporary folder inside it and its files moved one by one (each move atomic); otherwise the
  whole folder is swapped in one step.
* **One run at a time.** :class:`~singav.utils.lockfile.RunLock` beside the output (or inside
  it, if its parent is not writable) refuses a second run while the first one runs, naming it.

Everything (writability, the manifest, foreign items, the lock) is checked on entering
:class:`Output`, before any simulation starts.

Usage::

    with Output(Path("out/paper"), force=args.force, command="reproduce") as o:
        ...write files into o.path...
    print(o.files)     # final top-level paths, after the move
"""

from __future__ import annotations

import ctypes
import ctypes.util
import hashlib
import json
import os
import shutil
import signal
import stat
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path, PurePosixPath
from types import TracebackType
from typing import NamedTuple

from singav.utils.lockfile import RunLock

__all__ = ["MANIFEST", "Manifest", "Output", "UnsafeManifest", "load_manifest", "read_manifest",
           "summary_line"]

#: Name of the manifest of the files singav wrote into a folder.
MANIFEST = ".singav-manifest.json"
#: Format of the manifest written now (1: the top-level names only, without sizes or hashes).
FORMAT = 2
_TMP_MARK = ".singav-tmp-"
_RENAME_EXCHANGE = 2  # renameat2 flag (Linux >= 3.15)
_AT_FDCWD = -100


class UnsafeManifest(ValueError):
    """A manifest listing a path that is not a plain relative path inside its folder."""


class Manifest(NamedTuple):
    """What a manifest says singav wrote.

    Attributes:
        files: relative path → (size in bytes, SHA-256 hex); (-1, "") in a format-1 manifest.
        folders: relative paths of the folders singav made.
        legacy: a format-1 manifest (top-level names only: nothing below them is trusted).
    """

    files: dict[str, tuple[int, str]]
    folders: frozenset[str]
    legacy: bool


_EMPTY = Manifest({}, frozenset(), False)


def _plain_relative(entry: object) -> str | None:
    """``entry`` as a normalised relative POSIX path inside the folder, or None if it is not
    one (absolute, with ``..`` or ``.`` or empty parts, a NUL, or the manifest itself).
    """
    if not isinstance(entry, str) or not entry or "\0" in entry or entry.startswith("/"):
        return None
    parts = entry.split("/")
    if any(p in ("", ".", "..") for p in parts) or entry == MANIFEST:
        return None
    return str(PurePosixPath(*parts))


def load_manifest(folder: Path) -> Manifest:
    """The manifest of ``folder`` (empty if it has none or it is not a manifest of singav's).

    Raises:
        UnsafeManifest: if it lists a path that is not a plain relative path inside the
            folder, naming the entry.
    """
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError, UnicodeDecodeError, RecursionError):
        return _EMPTY
    if not isinstance(data, dict):
        return _EMPTY
    files, folders = data.get("files", []), data.get("folders", [])
    if not isinstance(files, dict | list):  # not a manifest singav wrote: nothing is its own
        return _EMPTY
    entries = list(files)
    if not isinstance(folders, list):
        folders = []
    for entry in [*entries, *folders]:
        if not isinstance(entry, str) or _plain_relative(entry) != entry:
            shown = repr(entry) if len(repr(entry)) <= 80 else repr(entry)[:77] + "..."
            raise UnsafeManifest(
                f"its manifest {folder / MANIFEST} lists {shown}, which is not a plain path "
                f"inside the folder; singav does not trust it (remove the manifest to keep "
                f"every file there as yours)")
    if isinstance(files, list):  # format 1: top-level names, no hashes
        return Manifest({f: (-1, "") for f in entries if "/" not in f}, frozenset(), True)
    out: dict[str, tuple[int, str]] = {}
    for name, meta in files.items():
        if (isinstance(meta, dict) and isinstance(meta.get("size"), int)
                and isinstance(meta.get("sha256"), str)):
            out[name] = (meta["size"], meta["sha256"])
    return Manifest(out, frozenset(folders), False)


def read_manifest(folder: Path) -> list[str]:
    """Relative paths of the files singav wrote into ``folder`` (empty without a manifest)."""
    try:
        return sorted(load_manifest(folder).files)
    except UnsafeManifest:
        return []


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    with os.fdopen(fd, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _real_dir(path: Path) -> bool:
    try:
        return stat.S_ISDIR(os.lstat(path).st_mode)
    except OSError:
        return False


class _Tree(NamedTuple):
    """An output folder as the manifest sees it."""

    own_files: set[str]
    own_folders: set[str]
    foreign: list[str]  # relative paths; folders end in "/"


def _is_tmp(rel: str) -> bool:
    return "/" not in rel and rel.startswith(_TMP_MARK)


def _scan(root: Path, m: Manifest) -> _Tree:
    """Split the tree under ``root`` into singav's own (listed and unchanged) and foreign."""
    tree = _Tree(set(), set(), [])

    def visit(rel_dir: str) -> None:
        with os.scandir(root / rel_dir if rel_dir else root) as it:
            entries = sorted(it, key=lambda e: e.name)
        for e in entries:
            rel = f"{rel_dir}/{e.name}" if rel_dir else e.name
            if rel == MANIFEST or _is_tmp(rel):
                continue
            if e.is_symlink():
                tree.foreign.append(rel)
            elif e.is_dir(follow_symlinks=False):
                if rel in m.folders:
                    tree.own_folders.add(rel)
                    visit(rel)
                else:
                    tree.foreign.append(rel + "/")
            elif e.is_file(follow_symlinks=False) and rel in m.files:
                size, digest = m.files[rel]
                if m.legacy or (e.stat(follow_symlinks=False).st_size == size
                                and _sha256(root / rel) == digest):
                    tree.own_files.add(rel)
                else:
                    tree.foreign.append(rel)
            else:
                tree.foreign.append(rel)

    if _real_dir(root):
        visit("")
    return tree


def _listing(root: Path) -> tuple[dict[str, tuple[int, str]], list[str]]:
    """Every file (size, SHA-256) and folder under a freshly written tree."""
    files: dict[str, tuple[int, str]] = {}
    folders: list[str] = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        rel_dir = "" if rel_dir == "." else rel_dir
        for d in dirnames:
            folders.append(f"{rel_dir}/{d}" if rel_dir else d)
        for f in filenames:
            rel = f"{rel_dir}/{f}" if rel_dir else f
            if rel == MANIFEST:
                continue
            p = root / rel
            files[rel] = (os.lstat(p).st_size, _sha256(p))
    return files, sorted(folders)


def _write_manifest(folder: Path, files: dict[str, tuple[int, str]], folders: list[str],
                    command: str) -> None:
    tmp = folder / f"{MANIFEST}.{os.getpid()}.tmp"
    body = {"format": FORMAT, "command": command,
            "completed": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "files": {k: {"size": s, "sha256": h} for k, (s, h) in sorted(files.items())},
            "folders": sorted(set(folders))}
    tmp.write_text(json.dumps(body, indent=1) + "\n")
    os.replace(tmp, folder / MANIFEST)


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2); ``False`` if unsupported."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0


def _pid_of_tmp(name: str) -> int | None:
    try:
        return int(name.rsplit(_TMP_MARK, 1)[1].split("-", 1)[0])
    except (IndexError, ValueError):
        return None


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class _DeferSignals:
    """Hold SIGINT/SIGTERM while the finished output is moved into place, then deliver them."""

    def __enter__(self) -> _DeferSignals:
        self.caught: list[int] = []
        self.old: dict[int, object] = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self.old[sig] = signal.signal(sig, lambda s, f: self.caught.append(s))
            except ValueError:  # not the main thread: nothing to defer
                pass
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, h in self.old.items():
            signal.signal(sig, h)  # type: ignore[arg-type]
        if self.caught:
            signal.raise_signal(self.caught[0])


def _stderr(line: str) -> None:
    print(line, file=sys.stderr)


class Output:
    """An output folder (``kind="dir"``) or file (``kind="file"``) written atomically.

    Args:
        out: the folder (or file) to produce.
        force: allow an output that holds foreign items (they are kept; only singav's own
            files are replaced; a foreign item in the way of a new one is moved aside).
        command: recorded in the lock and the manifest.
        kind: ``"dir"`` or ``"file"``.
        notify: receives each one-line notice (a foreign item moved aside, a stale lock taken
            over); default: printed to stderr.

    Raises (on entering):
        ValueError: if ``out`` is of the wrong kind, holds foreign items (without ``force``),
            has a manifest that lists paths outside it, is locked by another run, or cannot
            be written.

    Attributes:
        files: the top-level paths written (after the block).
        notices: every notice given.
    """

    def __init__(self, out: str | Path, *, force: bool = False, command: str = "singav",
                 kind: str = "dir", notify: Callable[[str], None] | None = None) -> None:
        if kind not in ("dir", "file"):
            raise ValueError(f"kind must be 'dir' or 'file', got {kind!r}")
        self.out = Path(out).absolute()
        self.shown = Path(out)
        self.force = force
        self.command = command
        self.kind = kind
        self.files: list[Path] = []
        self.notices: list[str] = []
        self._notify = notify or _stderr
        self._tmp: Path | None = None
        self._lock: RunLock | None = None
        self._inplace = False

    def _say(self, line: str) -> None:
        self.notices.append(line)
        self._notify(line)

    # ------------------------------------------------------------------ checks
    @property
    def folder(self) -> Path:
        """The folder holding the manifest: ``out`` itself, or the file's parent."""
        return self.out if self.kind == "dir" else self.out.parent

    def _manifest(self) -> Manifest:
        try:
            return load_manifest(self.folder)
        except UnsafeManifest as exc:
            raise ValueError(f"--out {self.shown}: {exc}") from None

    def _foreign(self) -> list[str]:
        """Foreign items of the output (relative paths; folders end in '/')."""
        m = self._manifest()
        if self.kind == "file":
            if not os.path.lexists(self.out):
                return []
            name = self.out.name
            if self.out.is_symlink() or not self.out.is_file() or name not in m.files:
                return [name]
            size, digest = m.files[name]
            if m.legacy or (self.out.stat().st_size == size and _sha256(self.out) == digest):
                return []
            return [name]
        return _scan(self.out, m).foreign

    def _needs_inplace(self) -> bool:
        """Whether the temporary folder must live inside ``out`` (no whole-folder swap)."""
        if self.kind == "file" or not os.path.lexists(self.out):
            return False
        if self.out.is_symlink() or os.path.ismount(self.out):
            return True
        try:
            if os.stat(self.out).st_dev != os.stat(self.out.parent).st_dev:
                return True
            cwd = Path.cwd().resolve()
        except OSError:
            return True
        real = self.out.resolve()
        if cwd == real or real in cwd.parents:
            return True  # swapping it would leave the shell in a removed folder
        return not os.access(self.out.parent, os.W_OK | os.X_OK)

    def _check(self) -> None:
        o = self.shown
        if self.kind == "dir" and os.path.lexists(self.out) and not self.out.is_dir():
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
        self._inplace = self._needs_inplace()
        home = self.out if self._inplace else self.out.parent
        if not os.access(home, os.W_OK | os.X_OK):
            raise ValueError(f"--out {o}: folder {home} is not writable")
        if self.kind == "dir" and self.out.is_dir() and not os.access(self.out, os.W_OK):
            raise ValueError(f"--out {o} is not writable")

    def _lock_path(self) -> Path:
        if os.access(self.out.parent, os.W_OK | os.X_OK) or not self.out.is_dir():
            return self.out.parent / f".{self.out.name}.singav-lock"
        return self.out / ".singav-lock"

    # ------------------------------------------------------------------ context
    def __enter__(self) -> Output:
        self._check()
        self._lock = RunLock(self._lock_path(), command=self.command,
                             what=f"--out {self.shown}", notify=self._say)
        self._lock.acquire()
        try:
            self._check()  # again under the lock: another run may have finished meanwhile
            home = self.out if self._inplace else self.out.parent
            prefix = (_TMP_MARK if self._inplace else f".{self.out.name}{_TMP_MARK}")
            self._drop_orphans(home, prefix)
            self._tmp = Path(tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-", dir=home))
            umask = os.umask(0)
            os.umask(umask)
            self._tmp.chmod(0o777 & ~umask)  # mkdtemp's 0700 would stay on the moved folder
        except BaseException:
            self._release()
            raise
        return self

    @staticmethod
    def _drop_orphans(home: Path, prefix: str) -> None:
        """Remove temporary folders of earlier runs into this output whose process is gone
        (called under the lock, so no live run into this output owns one).
        """
        for p in home.glob(f"{prefix}*"):
            pid = _pid_of_tmp(p.name)
            if pid is not None and not _pid_alive(pid) and _real_dir(p):
                shutil.rmtree(p, ignore_errors=True)

    @property
    def path(self) -> Path:
        """Where to write now: the temporary folder (``kind="dir"``) or a file inside it."""
        if self._tmp is None:
            raise RuntimeError("Output.path is only valid inside the with block")
        return self._tmp if self.kind == "dir" else self._tmp / self.out.name

    def _release(self) -> None:
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        try:
            if exc_type is None:
                with _DeferSignals():
                    self._commit()
        finally:
            if self._tmp is not None and os.path.lexists(self._tmp):
                shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None
            self._release()

    # ------------------------------------------------------------------ commit
    def _backup(self, target: Path) -> None:
        """Move a foreign item out of the way of a new one, to a name that says so."""
        stamp = time.strftime("%Y%m%d-%H%M%S")
        dest = target.with_name(f"{target.name}.bak-{stamp}")
        k = 2
        while os.path.lexists(dest):
            dest = target.with_name(f"{target.name}.bak-{stamp}-{k}")
            k += 1
        os.rename(target, dest)
        rel = os.path.relpath(target, self.folder)
        self._say(f"--out {self.shown}: your {rel} was moved aside to "
                  f"{os.path.relpath(dest, self.folder)} (singav writes that name)")

    def _commit(self) -> None:
        assert self._tmp is not None
        if self.kind == "file":
            self._commit_file()
            return
        files, folders = _listing(self._tmp)
        top = sorted({rel.split("/", 1)[0] for rel in [*files, *folders]})
        if not os.path.lexists(self.out):
            _write_manifest(self._tmp, files, folders, self.command)
            os.rename(self._tmp, self.out)
        elif not self._inplace and not _scan(self.out, self._manifest()).foreign:
            self._commit_swap(files, folders)
        else:
            self._commit_inplace(files, folders)
        self.files = [self.shown / n for n in top]

    def _commit_swap(self, files: dict[str, tuple[int, str]], folders: list[str]) -> None:
        """Swap the whole folder in one step (it held only singav's own files), then delete
        the old tree's own files; anything else found there is moved back.
        """
        assert self._tmp is not None
        old_manifest = self._manifest()
        _write_manifest(self._tmp, files, folders, self.command)
        if not _exchange(self._tmp, self.out):
            (self._tmp / MANIFEST).unlink()
            self._commit_inplace(files, folders)
            return
        old = self._tmp  # now the previous output
        tree = _scan(old, old_manifest)
        for rel in tree.own_files:
            (old / rel).unlink()
        (old / MANIFEST).unlink(missing_ok=True)
        for rel in tree.foreign:  # added after the check: the user's, moved back
            rel = rel.rstrip("/")
            target = self.out / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            if os.path.lexists(target):
                self._backup(target)
            os.rename(old / rel, target)
        for rel in sorted(tree.own_folders, key=lambda r: -r.count("/")):
            try:
                os.rmdir(old / rel)
            except OSError:
                pass
        try:
            os.rmdir(old)
        except OSError:  # pragma: no cover - something appeared during the swap: kept
            dest = self.out.with_name(f"{self.out.name}.bak-{time.strftime('%Y%m%d-%H%M%S')}")
            os.rename(old, dest)
            self._say(f"--out {self.shown}: files that appeared during the move were kept in "
                      f"{dest.name}")
        self._tmp = None  # nothing of the new output is left there

    def _commit_inplace(self, files: dict[str, tuple[int, str]], folders: list[str]) -> None:
        """Move the new files in one by one, keeping every foreign item."""
        assert self._tmp is not None
        tree = _scan(self.out, self._manifest())
        (self.out / MANIFEST).unlink(missing_ok=True)  # incomplete until the new manifest
        for rel in folders:  # parents first (sorted)
            target = self.out / rel
            if os.path.lexists(target) and not (_real_dir(target) and rel in tree.own_folders):
                self._backup(target)  # a foreign file or folder where singav makes a folder
            if not os.path.lexists(target):
                os.mkdir(target)
        for rel in sorted(files):
            target = self.out / rel
            if os.path.lexists(target) and rel not in tree.own_files:
                self._backup(target)
            os.replace(self._tmp / rel, target)
        for rel in tree.own_files - set(files):  # singav's, not produced again
            (self.out / rel).unlink(missing_ok=True)
        for rel in sorted(tree.own_folders - set(folders), key=lambda r: -r.count("/")):
            try:
                os.rmdir(self.out / rel)
            except OSError:  # holds foreign files: kept
                pass
        _write_manifest(self.out, files, folders, self.command)

    def _commit_file(self) -> None:
        assert self._tmp is not None
        src = self._tmp / self.out.name
        if not src.exists():
            return
        m = self._manifest()
        files = {} if m.legacy else {k: v for k, v in m.files.items()
                                     if os.path.lexists(self.folder / k)}
        if os.path.lexists(self.out) and self._foreign():
            self._backup(self.out)
        files[self.out.name] = (os.lstat(src).st_size, _sha256(src))
        os.replace(src, self.out)
        _write_manifest(self.folder, files, sorted(m.folders), self.command)
        self.files = [self.shown]


def summary_line(files: list[Path]) -> str:
    """``wrote FOLDER: a, b, c`` (or the one file) for the terminal."""
    if not files:
        return "wrote nothing"
    if len(files) == 1:
        return f"wrote {files[0]}"
    return f"wrote {files[0].parent}/: " + ", ".join(p.name for p in files)
