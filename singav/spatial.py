"""Rotations, Z-Y-X Euler angles (eq. 4) and angle wrapping, shared by every arm family.

Conventions (``docs/conventions.md``): units rad; orientation coordinates are Z-Y-X Euler
angles, R = Rz(alpha) Ry(beta) Rx(gamma) (eq. 4 of the paper).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate

Array = NDArray[np.float64]

#: Largest accepted deviation ``max |RᵀR - I|`` (and ``|det R - 1|``) of a rotation given to the
#: inverse kinematics. Products of float64 rotations stay orthonormal to ~1e-15 per factor;
#: the closed-form inverse kinematics (eq. 5) reads individual entries of R, so a matrix
#: further off would give angles whose FK misses the requested rotation by about as much, or
#: 8 "solutions" of a matrix that is no rotation at all. singav's own bound.
ROTATION_TOL = 1e-9


def rot_x(t: float) -> Array:
    """Rotation about x by ``t`` rad."""
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(t: float) -> Array:
    """Rotation about y by ``t`` rad."""
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(t: float) -> Array:
    """Rotation about z by ``t`` rad."""
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_zyx(angles: ArrayLike) -> Array:
    """Inverse of eq. (4): R = Rz(alpha) Ry(beta) Rx(gamma) from ``(alpha, beta, gamma)`` (rad)."""
    a, b, g = _validate.angles(angles, "angles", 3)
    return rot_z(a) @ rot_y(b) @ rot_x(g)


def euler_zyx(R: ArrayLike) -> Array:
    """Eq. (4): Z-Y-X Euler angles ``(alpha, beta, gamma)`` (rad) of a rotation matrix.

    beta ∈ [-π/2, π/2]; at beta = ±π/2 (gimbal lock) gamma is set to 0.
    """
    R = _validate.matrix(R, (3, 3), "R")
    cb = math.hypot(R[0, 0], R[1, 0])
    b = math.atan2(-R[2, 0], cb)
    if cb < 1e-12:
        return np.array([math.atan2(-R[0, 1], R[1, 1]), b, 0.0])
    return np.array([math.atan2(R[1, 0], R[0, 0]), b, math.atan2(R[2, 1], R[2, 2])])


def euler_rate_matrix(angles: ArrayLike) -> Array:
    """E(alpha, beta, gamma) with w = E (d alpha, d beta, d gamma) for Z-Y-X angles (rad)."""
    a, b, _ = _validate.angles(angles, "angles", 3)
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    return np.array([[0.0, -sa, ca * cb], [0.0, ca, sa * cb], [1.0, 0.0, -sb]])


def check_rotations(R: ArrayLike, name: str = "R") -> Array:
    """``R`` as a float64 array of shape (..., 3, 3) of proper rotations (to :data:`ROTATION_TOL`).

    Raises:
        ValueError: naming ``name`` (and the pose index of a batch) if ``R`` is not real and
            finite, not 3x3, or a matrix is not orthonormal with det +1.
    """
    a = _validate.real_array(R, name, "(3, 3) or (N, 3, 3)")
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3) or (N, 3, 3), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    m = a.reshape(-1, 3, 3)
    ortho = np.max(np.abs(np.einsum("nji,njk->nik", m, m) - np.eye(3)), axis=(1, 2))
    det = np.linalg.det(m)
    bad = np.flatnonzero(~((ortho <= ROTATION_TOL) & (np.abs(det - 1.0) <= ROTATION_TOL)))
    if bad.size:
        i = int(bad[0])
        where = f"{name}[{i}]" if a.ndim == 3 else name
        raise ValueError(f"{where} is not a rotation: max |RᵀR - I| = {ortho[i]:.3g}, "
                         f"det R = {det[i]:.15g} (tolerance {ROTATION_TOL:g})")
    return a


def wrap(q: ArrayLike) -> Array:
    """Wrap angles to (-π, π]."""
    q = np.asarray(q, dtype=np.float64)
    return np.pi - np.mod(np.pi - q, 2.0 * np.pi)
