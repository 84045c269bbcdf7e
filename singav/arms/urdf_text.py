"""Text of generated URDFs: plain float literals and cylinder stand-ins, byte-stable."""

from __future__ import annotations

import math

__all__ = ["cylinder", "float_literal", "xyz_literal"]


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
