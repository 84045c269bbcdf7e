"""numba's cache of singav's kernels follows the sources they inline (:mod:`singav._cache`).

A kernel that inlines a helper of another file is cached by numba under its own file only;
after the helper changes, such a kernel would be loaded stale. singav keys its cache folder on
a hash of every kernel module's source: editing a constant in an inlined helper (here the
damping schedule of :mod:`singav.reciprocals`, inlined into the row reciprocal of
:mod:`singav.kernels_common`, itself called by the DH kernel of the PUMA family) changes the
kernel's result in the next process, with the same ``NUMBA_CACHE_DIR``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from singav import _cache, reciprocals
from singav.kernels_common import damped_reciprocal

ROOT = Path(__file__).resolve().parents[1]
_SCRIPT = r"""
import json
import numpy as np
import singav
s = singav.SeparationSolver(singav.load("paper6r"), "edr", params="paper")
q = np.array([0.3, -0.8, 0.6, 0.4, 0.01, -0.2])  # k3 = sin 0.01: inside the wrist region
print(json.dumps({"file": singav.__file__, "hash": singav._cache.source_hash(),
                  "rates": s.joint_velocity(q, np.array([0.0, 0, 0, 0.1, 0.2, 0.3])).tolist()}))
"""


def _run(tree: Path, cache: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree), "NUMBA_CACHE_DIR": str(cache)}
    r = subprocess.run([sys.executable, "-c", _SCRIPT], env=env, capture_output=True,
                       text=True, timeout=300, check=False, cwd=tree)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_editing_an_inlined_helper_recompiles_the_kernels_that_inline_it(tmp_path):
    # the helper is inlined into a kernel of another file: numba alone would keep it stale
    assert reciprocals.damping.targetoptions.get("inline") == "always"
    assert reciprocals.damping.py_func.__code__.co_filename != \
        damped_reciprocal.py_func.__code__.co_filename
    tree, cache = tmp_path / "tree", tmp_path / "cache"
    shutil.copytree(ROOT / "singav", tree / "singav",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "urdf", tree / "urdf")
    first = _run(tree, cache)
    assert first["file"].startswith(str(tree))
    helper = tree / "singav" / "reciprocals.py"
    text = helper.read_text()
    assert text.count("return lam0 * (1.0 - r * r)") == 1
    helper.write_text(text.replace("return lam0 * (1.0 - r * r)",
                                   "return lam0 * (1.0 - 0.5 * r * r)"))
    second = _run(tree, cache)
    assert second["hash"] != first["hash"]
    assert second["rates"] != first["rates"]  # recompiled from the edited helper
    assert _run(tree, cache) == second  # and cached so: the next process loads the same
    folders = sorted(p.name for p in cache.iterdir())
    assert folders == sorted(f"singav-numba-{h}" for h in (first["hash"], second["hash"]))


def test_the_hash_covers_every_kernel_module():
    roots = _cache.roots()
    assert roots[0] == ROOT / "singav"
    h = _cache.source_hash()
    assert len(h) == 16 and int(h, 16) >= 0
    assert any(str(root).endswith("baselines") for root in roots)
