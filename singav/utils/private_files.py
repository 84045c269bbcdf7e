"""Files singav writes outside an output folder: only into a folder no other user controls.

singav writes such files (e.g. the URDF that :func:`singav.from_dh` generates for viewers) into
a per-user cache folder, ``$SINGAV_CACHE_DIR`` or ``$XDG_CACHE_HOME/singav`` or
``~/.cache/singav``, created with mode 0700. Before each use the folder is checked: a real
folder (not a symlink), owned by the current user, writable by nobody else. If it fails the
check (or cannot be created, e.g. a read-only home), a fresh private folder from
:func:`tempfile.mkdtemp` (mode 0700, unpredictable name) serves this process instead. A file is
written to a temporary name in that folder (``O_CREAT | O_EXCL | O_NOFOLLOW``) and renamed over
the final name, so a symlink planted at the final name is replaced, never written through.
"""

from __future__ import annotations

import atexit
import os
import shutil
import stat
import tempfile
from pathlib import Path

__all__ = ["cache_dir", "private_folder_ok", "write_private"]

_fallback: Path | None = None


def private_folder_ok(folder: Path) -> bool:
    """Whether ``folder`` is a real folder owned by this user and writable by no one else."""
    try:
        st = os.lstat(folder)
    except OSError:
        return False
    return (stat.S_ISDIR(st.st_mode) and st.st_uid == os.geteuid()
            and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH))


def _default_root() -> Path:
    env = os.environ.get("SINGAV_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".cache"
    return base / "singav"


def _process_fallback() -> Path:
    global _fallback
    if _fallback is None or not private_folder_ok(_fallback):
        _fallback = Path(tempfile.mkdtemp(prefix="singav-"))
        atexit.register(shutil.rmtree, _fallback, ignore_errors=True)
    return _fallback


def cache_dir(sub: str = "") -> Path:
    """This user's private cache folder (or its subfolder ``sub``), checked as described
    above; a fresh private temporary folder of this process if the cache fails the check.
    """
    root = _default_root()
    chain = [root, root / sub] if sub else [root]
    for folder in chain:
        try:
            folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        except OSError:
            return _process_fallback()
        if not private_folder_ok(folder):
            return _process_fallback()
    return chain[-1]


def write_private(folder: Path, name: str, data: bytes) -> Path:
    """Write ``data`` to ``folder/name`` (a folder from :func:`cache_dir`) without following
    a symlink or letting another user swap the file: a new file with an unpredictable name,
    then an atomic rename over ``name``. Returns the path. An identical file is left alone.
    """
    if "/" in name or name in ("", ".", ".."):
        raise ValueError(f"name must be a plain file name, got {name!r}")
    if not private_folder_ok(folder):
        raise ValueError(f"{folder} is not a private folder of this user")
    path = folder / name
    try:
        st = os.lstat(path)
        if stat.S_ISREG(st.st_mode) and st.st_uid == os.geteuid() and st.st_size == len(data):
            fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
            with os.fdopen(fd, "rb") as f:
                if f.read() == data:
                    return path
    except OSError:
        pass
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", dir=folder)  # O_EXCL, mode 0600
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
