"""``singav urdf``: regenerate the shipped URDFs from their DH tables, or check them."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav urdf``."""
    p.add_argument("--out", type=Path, default=None, help="output directory (default: urdf/)")
    p.add_argument("--check", action="store_true", help="only check the files are up to date")


def run(args: argparse.Namespace) -> int:
    """Write (or compare) ``paper6r.urdf`` and ``puma560.urdf``; 1 if ``--check`` differs."""
    from singav.arms.files import urdf_dir
    from singav.arms.puma.robots import DH_ROBOTS
    from singav.arms.puma.urdf_gen import generate

    out = args.out or urdf_dir()
    bad = 0
    for name in DH_ROBOTS:
        text = generate(name)
        path = out / f"{name}.urdf"
        if args.check:
            same = path.exists() and path.read_text() == text
            print(f"{path}: {'up to date' if same else 'DIFFERS'}")
            bad += not same
        else:
            out.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print(f"wrote {path}")
    return 1 if bad else 0
