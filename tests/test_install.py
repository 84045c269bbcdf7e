"""A built wheel installs singav with its subpackages under one name: ``singav.baselines`` and
``singav.viz`` import from outside the checkout, and no top-level ``baselines`` or ``viz``."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "singav", "baselines", "viz", "urdf")

CHECK = r"""
import importlib.util, sys
import singav, singav.baselines, singav.viz
assert singav.__file__.startswith(sys.argv[1]), singav.__file__
assert singav.baselines.__file__.startswith(sys.argv[1]), singav.baselines.__file__
assert importlib.util.find_spec("baselines") is None
assert importlib.util.find_spec("viz") is None
arm = singav.load("puma560")
assert str(arm.urdf_path).startswith(sys.argv[1]), arm.urdf_path
print("ok", len(singav.solvers(arm)))
"""


def test_wheel_installs_everything_under_singav(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    for name in SOURCES:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(p, src / name)
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(dist), str(src)], check=True, capture_output=True)
    (wheel,) = dist.glob("singav-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert {n.split("/")[0] for n in names} == {"singav", wheel.name.split("-py")[0]
                                                + ".dist-info"}
    for need in ("singav/baselines/dls.py", "singav/viz/export.py", "singav/_urdf/puma560.urdf",
                 "singav/data/robots.json", "singav/py.typed", "singav/cli/__init__.py"):
        assert need in names
    # every package of the source tree is in the wheel (pyproject.toml lists each one)
    for init in sorted((ROOT / "singav").rglob("__init__.py")):
        if "__pycache__" not in init.parts:
            assert init.relative_to(ROOT).as_posix() in names, init
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True, capture_output=True)
    run = subprocess.run([sys.executable, "-c", CHECK, str(target)], cwd=tmp_path,
                         env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"},
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("ok 12")
