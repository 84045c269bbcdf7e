"""The default camera: fitted to a set of points along a viewing direction, set in meshcat."""

from __future__ import annotations

from dataclasses import dataclass

import meshcat
import numpy as np
from numpy.typing import ArrayLike

from singav.viz._data import Array

#: Default camera: azimuth from +x towards +y and elevation (deg) of a three-quarter view from
#: the front, and its vertical field of view (deg; narrow enough to keep perspective mild).
VIEW_ANGLES = (22.0, 16.0)
CAMERA_FOV = 24.0
#: Width / height of the narrowest viewport the default camera is fitted for (wider ones show
#: more room at the sides).
CAMERA_ASPECT = 4.0 / 3.0


@dataclass
class Camera:
    """A perspective camera looking along ``-direction`` at ``target`` from ``distance``."""

    target: Array
    direction: Array  # unit vector from the target towards the camera
    distance: float
    fov: float  # vertical field of view (deg)
    aspect: float  # width / height

    @property
    def basis(self) -> tuple[Array, Array, Array]:
        """Unit vectors (right, up, direction) of the image."""
        d = self.direction
        right = np.cross(-d, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        return right, np.cross(right, -d), d


def view_direction(azimuth: float, elevation: float) -> Array:
    """Unit vector from the scene towards the camera: azimuth from +x towards +y, elevation
    above the x-y plane (deg).
    """
    a, e = np.radians(azimuth), np.radians(elevation)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def fit_camera(points: Array, direction: ArrayLike, fov: float = CAMERA_FOV,
               aspect: float = CAMERA_ASPECT, margin: float = 0.1) -> Camera:
    """The camera along ``direction`` closest to ``points`` that keeps them all in view.

    ``margin`` is the fraction of the half-view left free on each side; the target is moved
    so that the points' image is centred.
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    p = np.asarray(points, dtype=float)
    cam = Camera(0.5 * (p.min(axis=0) + p.max(axis=0)), d, 1.0, float(fov), float(aspect))
    tan_v = np.tan(np.radians(fov) / 2) * (1.0 - margin)
    tan_h = tan_v * aspect
    r, u, _ = cam.basis
    for _ in range(6):
        q = p - cam.target
        along, x, y = q @ d, q @ r, q @ u
        cam.distance = float(max(np.max(along + np.abs(x) / tan_h),
                                 np.max(along + np.abs(y) / tan_v), 1e-3))
        depth = cam.distance - along
        sx, sy = x / depth, y / depth
        shift = 0.5 * (sx.max() + sx.min()) * r + 0.5 * (sy.max() + sy.min()) * u
        if np.linalg.norm(shift) < 1e-4:
            break
        cam.target = cam.target + cam.distance * shift
    return cam



def set_camera(vis: meshcat.Visualizer, cam: Camera) -> None:
    """Place meshcat's default camera as ``cam``, with the scene already shifted so that
    ``cam.target`` is at the origin (the orbit controls turn about the origin).

    Meshcat's camera is ``/Cameras/default/rotated/<object>`` under a y-up ``rotated`` frame
    (x, y, z of the scene are x, z, -y there); it looks at the origin.
    """
    pos = cam.distance * cam.direction
    vis["/Cameras/default"].set_transform(np.eye(4))
    obj = vis["/Cameras/default/rotated/<object>"]
    obj.set_property("position", [float(pos[0]), float(pos[2]), float(-pos[1])])
    obj.set_property("fov", float(cam.fov))
    obj.set_property("near", float(max(0.01, 0.02 * cam.distance)))
    obj.set_property("far", float(max(100.0, 10.0 * cam.distance)))
