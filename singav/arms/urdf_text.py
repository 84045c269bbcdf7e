"""Text of generated URDFs: plain float literals and cylinder stand-ins, byte-stable."""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

from singav.utils.private_files import cache_dir, write_private

__all__ = ["cylinder", "float_literal", "write_generated", "xyz_literal"]


def float_literal(x: float) -> str:
    """A plain float literal (no numpy repr, no -0.0), stable across platforms."""
    v = float(x)
    if abs(v) < 1e-14:  # cos(±π/2)·d and -0.0 become an exact 0
        v = 0.0
    return repr(v)


def xyz_literal(v: tuple[float, ...] | list[float]) -> str:
    """Three float literals separated by spaces (a URDF ``xyz`` or ``rpy``)."""
    return " ".join(float_literal(c) for c in v)


def cylinder(start: tuple[float, float, float] | list[float],
             end: tuple[float, float, float] | list[float], radius: float,
             colour_name: str) -> list[str]:
    """Visual + collision cylinder from ``start`` to ``end`` (link frame), or [] if degenerate."""
    d = [e - s for s, e in zip(start, end, strict=True)]
    length = math.sqrt(sum(c * c for c in d))
    if length < 1e-9:
        return []
    u = [c / length for c in d]
    # rpy that maps z onto u: Rz(yaw) Ry(pitch) applied to z = (cos y sin p, sin y sin p, cos p)
    pitch = math.acos(max(-1.0, min(1.0, u[2])))
    yaw = math.atan2(u[1], u[0]) if abs(math.sin(pitch)) > 1e-12 else 0.0
    mid = tuple((s + e) / 2 for s, e in zip(start, end, strict=True))
    geom = (f'<geometry><cylinder radius="{float_literal(radius)}" '
            f'length="{float_literal(length)}"/></geometry>')
    origin = (f'<origin xyz="{xyz_literal(mid)}" '
              f'rpy="0.0 {float_literal(pitch)} {float_literal(yaw)}"/>')
    return [
        f"    <visual>{origin}{geom}<material name=\"{colour_name}\"/></visual>",
        f"    <collision>{origin}{geom}</collision>",
    ]


def write_generated(text: str, name: str, urdf_out: str | os.PathLike | None) -> Path:
    """Write a generated URDF: to ``urdf_out`` (its folder must exist; an identical file is
    left alone), or by default to a file named by its content in the user's private cache
    folder ``from-dh`` (:mod:`singav.utils.private_files`). Returns the path.

    Raises:
        ValueError: naming ``urdf_out`` if it is not a path in an existing folder.
    """
    if urdf_out is None:
        digest = hashlib.sha256(text.encode()).hexdigest()[:16]
        return write_private(cache_dir("from-dh"), f"{name}-{digest}.urdf", text.encode())
    if not isinstance(urdf_out, str | os.PathLike):
        raise ValueError(f"urdf_out must be a str or os.PathLike, got {type(urdf_out).__name__}")
    path = Path(urdf_out)
    if not path.parent.is_dir():
        raise ValueError(f"urdf_out: no directory {path.parent}")
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)
    return path
