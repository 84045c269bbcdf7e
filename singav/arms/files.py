"""Where singav's own robot files are: the shipped URDFs."""

from __future__ import annotations

from pathlib import Path

__all__ = ["urdf_dir"]


def urdf_dir() -> Path:
    """Directory of the shipped URDFs: the repository's ``urdf/`` (source checkout or editable
    install) or the installed copy ``singav/_urdf``.
    """
    pkg = Path(__file__).resolve().parents[1]  # singav/
    repo = pkg.parent / "urdf"
    if (repo / "paper6r.urdf").exists():
        return repo
    return pkg / "_urdf"
