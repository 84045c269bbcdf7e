"""Layout of the scene: bounding points of the arms, label and legend placement, camera fit."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from singav.viz._camera import CAMERA_ASPECT, CAMERA_FOV, Camera, fit_camera
from singav.viz._data import Array, RunFrames

MARKER_RADIUS = 0.026  # m
LEGEND = ("spheres: shoulder, elbow, wrist", "red: inside |k_i| <= eps_i",
          "orange .. green: farther out", "dark line: desired path")
#: The legend of runs without singular factors (an arm no family separates).
LEGEND_NO_FACTORS = ("sphere: the tool point", "dark line: desired path")


@dataclass
class SceneRun:
    """One solver's data for the scene."""

    name: str  # as given by the caller (label text)
    node: str  # meshcat-safe node name
    offset: float  # y offset of its arm (m)
    frames: RunFrames



def label_rotation(direction: Array) -> Array:
    """Rotation (4x4) of a text plane facing ``direction``, text upright (along +z)."""
    n = np.asarray(direction, dtype=float)
    n = n / np.linalg.norm(n)
    up = np.array([0.0, 0.0, 1.0]) - n[2] * n
    up /= np.linalg.norm(up)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = np.cross(up, n), up, n
    return T



def _local_boxes(geom_model: pin.GeometryModel) -> list[Array]:
    """Per geometry object, the 8 corners (8, 4) (homogeneous) of its local bounding box."""
    boxes = []
    for go in geom_model.geometryObjects:
        try:
            go.geometry.computeLocalAABB()
            lo = np.asarray(go.geometry.aabb_local.min_, dtype=float)
            hi = np.asarray(go.geometry.aabb_local.max_, dtype=float)
            if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
                raise ValueError
        except (AttributeError, RuntimeError, ValueError):
            lo, hi = np.full(3, -0.05), np.full(3, 0.05)
        corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        boxes.append(corners)
    return boxes


def arm_points(run: SceneRun, geom_model: pin.GeometryModel, desired: Array | None) -> Array:
    """Points (M, 3) (m, scene frame) bounding everything one arm shows over the animation.

    The corners of every visual geometry's bounding box at every frame (placements from
    Pinocchio's forward kinematics), the markers (padded by their radius), the tool and
    desired points and both paths, shifted by the arm's offset.
    """
    pts = []
    for i, corners in enumerate(_local_boxes(geom_model)):
        g = run.frames.geom.get(i)
        if g is not None:
            pts.append(np.einsum("fij,cj->fci", g[:, :3, :], corners).reshape(-1, 3))
    pad = MARKER_RADIUS * np.vstack([np.eye(3), -np.eye(3)])
    pts.append((run.frames.markers.reshape(-1, 1, 3) + pad).reshape(-1, 3))
    pts += [run.frames.tool, run.frames.trace]
    if desired is not None:
        pts.append(desired)
    return np.vstack(pts) + np.array([0.0, run.offset, 0.0])


#: Font metrics of the canvas text (em): mean glyph width (generous), ascent, descent.
_EM_WIDTH, _ASCENT, _DESCENT = 0.6, 0.8, 0.25


def fitted_font_size(texts: tuple[str, ...] | list[str], font_size: int = 40) -> int:
    """Largest font size (px, <= ``font_size``) at which every text fits the 256 px canvas."""
    longest = max(len(s) for s in texts)
    return max(8, min(font_size, int(256 / (_EM_WIDTH * max(longest, 1)))))


def text_extent(text: str, font_size: int = 40) -> tuple[float, float, float]:
    """(half width, bottom, top) of a label's text in units of its plane's size.

    Meshcat draws the text centred, baseline at the middle of a 256 px canvas, shrinking the
    font until it fits the canvas width.
    """
    fs = min(font_size, 256 / (_EM_WIDTH * max(len(text), 1)))
    half = min(1.0, _EM_WIDTH * fs * len(text) / 256) / 2
    return half, -_DESCENT * fs / 256, _ASCENT * fs / 256


def text_corners(centre: Array, size: float, text: str, view: Array,
                 font_size: int = 40) -> Array:
    """World corners (4, 3) of the text of a label of ``size`` at ``centre`` facing ``view``."""
    half, bottom, top = text_extent(text, font_size)
    R = label_rotation(view)[:3, :3]
    return np.array([np.asarray(centre) + size * (R[:, 0] * sx + R[:, 1] * sy)
                     for sx in (-half, half) for sy in (bottom, top)])


@dataclass
class Layout:
    """Where the labels and the legend go, and the camera that frames it all (scene frame)."""

    label_size: float
    label_z: float  # height of the region labels' centres; the titles are above them
    title_dz: float
    legend_size: float
    legend_lines: list[Array]  # centre of each legend line
    legend_font: int
    camera: Camera
    points: Array  # everything drawn: arms, paths, label and legend text corners


def layout_scene(runs: list[SceneRun], geom_model: pin.GeometryModel, desired: Array | None,
                 direction: ArrayLike, region_texts: list[str], fov: float = CAMERA_FOV,
                 aspect: float = CAMERA_ASPECT, legend: tuple[str, ...] = LEGEND) -> Layout:
    """Place labels above the arms and the legend (its lines ``legend``) below them, then fit
    the camera.
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    arms = [arm_points(r, geom_model, desired) for r in runs]
    allp = np.vstack(arms)
    ext = np.ptp(allp, axis=0)
    size = max(max(float(np.ptp(p, axis=0).max()) for p in arms), 0.3)  # largest arm
    label_size = 0.45 * size
    r_img, u_img = Camera(np.zeros(3), d, 1.0, fov, aspect).basis[:2]
    if len(runs) > 1:  # neighbouring labels must not overlap in the image
        gap = min(abs(b.offset - a.offset) for a, b in zip(runs, runs[1:], strict=False))
        if gap > 0:
            label_size = min(label_size, 0.95 * gap * abs(r_img[1]))
    clear = 0.04 * label_size  # image-plane clearance (m) between text and arms
    # labels: a common row whose lowest text clears the top of every arm in the image
    bottom = min(text_extent(s)[1] for s in region_texts) * label_size  # < 0
    label_z = max((float(np.max(p @ u_img)) + clear - bottom - r.offset * u_img[1]) / u_img[2]
                  for p, r in zip(arms, runs, strict=True))
    title_dz = 0.14 * label_size
    # legend: in front of everything, centred under the arms, its text below them in the image
    legend_size = min(2.0 * label_size, max(float(ext[1]), label_size))
    legend_font = fitted_font_size(legend)
    line_dz = 1.5 * _ASCENT * legend_font / 256 * legend_size
    x_front = float(allp[:, 0].max())
    across = allp @ r_img  # centred across the image under the arms
    y_mid = (0.5 * (across.min() + across.max()) - x_front * r_img[0]) / r_img[1]
    top = _ASCENT * legend_font / 256 * legend_size
    base = np.array([x_front, y_mid, 0.0])
    z0 = (float(np.min(allp @ u_img)) - 2.5 * clear - top - base @ u_img) / u_img[2]
    lines = [np.array([x_front, y_mid, z0 - j * line_dz / u_img[2]]) for j in range(len(legend))]
    pts = [allp]
    for r in runs:
        centre = np.array([0.0, r.offset, label_z])
        for s in region_texts:
            pts.append(text_corners(centre, label_size, s, d))
        pts.append(text_corners(centre + [0, 0, title_dz], label_size, r.name, d))
    for c, s in zip(lines, legend, strict=True):
        pts.append(text_corners(c, legend_size, s, d, legend_font))
    pts = np.vstack(pts)
    return Layout(label_size, label_z, title_dz, legend_size, lines, legend_font,
                  fit_camera(pts, d, fov, aspect), pts)
