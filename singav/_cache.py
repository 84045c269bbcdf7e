"""Where numba caches singav's kernels: a folder keyed on a hash of every kernel module's source.

numba keys a cached kernel on its own source file only, so a kernel that inlines a helper of
another file (``singav._trig.sincos``, the row helpers of :mod:`singav.kernels_common`, the
reciprocals) would be loaded stale from the cache after that helper changed. singav's kernels
are therefore cached under ``numba-<hash>``, where the hash covers the source of every module of
singav (and of its baselines) that uses numba: any edit of any of them gives a fresh folder,
and every kernel is compiled again from the current sources. The folder is

* ``$NUMBA_CACHE_DIR/singav-numba-<hash>/…`` when ``NUMBA_CACHE_DIR`` is set;
* else ``__pycache__/numba-<hash>/`` beside each source file (a checkout, an editable install);
* else, where that is not writable, ``singav-numba-<hash>/…`` in the user's cache directory.

:func:`install` puts the locator first in numba's list (``import singav`` does it before any
kernel is defined); functions of other packages are cached as numba does it. A user-given
``NUMBA_CACHE_LOCATOR_CLASSES`` is respected (numba then ignores this locator).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
from functools import cache
from pathlib import Path
from typing import Any

from numba.core import caching, config
from numba.misc.appdirs import AppDirs

#: The marker of a module that uses numba (its source is part of the hash).
_MARK = b"numba"


@cache
def roots() -> tuple[Path, ...]:
    """The source folders of singav's kernels: the package and its baselines (installed as
    ``singav.baselines``, a folder of its own in a checkout).
    """
    out = [Path(__file__).resolve().parent]
    spec = importlib.util.find_spec("singav.baselines")
    if spec is not None and spec.origin:
        out.append(Path(spec.origin).resolve().parent)
    return tuple(dict.fromkeys(out))


@cache
def source_hash() -> str:
    """SHA-256 (16 hex digits) of the paths and sources of every singav module using numba."""
    h = hashlib.sha256()
    for root in roots():
        for path in sorted(root.rglob("*.py")):
            data = path.read_bytes()
            if _MARK in data:
                h.update(str(path.relative_to(root)).encode() + b"\0" + data + b"\0")
    return h.hexdigest()[:16]


def _inside(path: Path) -> bool:
    return any(path == r or r in path.parents for r in roots())


class KernelCacheLocator(caching.InTreeCacheLocator):
    """numba's cache locator for singav's kernels (module docstring)."""

    def __init__(self, py_func: Any, py_file: str) -> None:
        super().__init__(py_func, py_file)
        tag = f"numba-{source_hash()}"
        user_dir = getattr(config, "CACHE_DIR", "")  # NUMBA_CACHE_DIR
        if user_dir:
            self._cache_path = os.path.join(user_dir, f"singav-{tag}",
                                            self.get_suitable_cache_subpath(py_file))
        else:
            self._cache_path = os.path.join(os.path.dirname(py_file), "__pycache__", tag)

    def get_source_stamp(self) -> Any:
        """The file's own stamp (numba's) and the hash of every kernel source."""
        return super().get_source_stamp(), source_hash()

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> KernelCacheLocator | None:
        """The locator of a function of singav, or ``None`` for other functions."""
        if not os.path.exists(py_file) or not _inside(Path(py_file).resolve()):
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:  # a read-only install: the user's cache directory
            user = AppDirs(appname="numba", appauthor=False).user_cache_dir
            self._cache_path = os.path.join(user, f"singav-numba-{source_hash()}",
                                            self.get_suitable_cache_subpath(py_file))
            try:
                self.ensure_cache_path()
            except OSError:
                return None
        return self


def install() -> None:
    """Put :class:`KernelCacheLocator` first in numba's locators (once)."""
    classes = caching.CacheImpl._locator_classes
    if KernelCacheLocator not in classes:
        classes.insert(0, KernelCacheLocator)


install()
