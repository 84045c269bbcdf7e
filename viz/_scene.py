"""Meshcat scene of several solvers' runs: arms, paths, singular-region markers and labels.

Scene layout (paths under the visualizer's ``/meshcat`` root)::

    singav                        translated so that the default camera's target is at the
                                  origin (the orbit controls turn about the origin)
      legend                      static text: what the marker colours mean, under the arms
      solvers/<name>              one arm per solver, translated by (0, offset, 0)
        robot/visuals/<geometry>  the URDF's visual geometry (meshes as triangle meshes)
        markers/<region>          sphere at the shoulder / elbow / wrist, colour from |k_i|/eps_i
        tool, target              small spheres at the actual and desired tool point
        trace, desired            lines: the actual tool path and the desired path
        title, region/<key>       text planes: solver name; the active singular region(s)
"""

from __future__ import annotations

import warnings

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as tf
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from singav.viz._animation import CompactAnimation
from singav.viz._camera import VIEW_ANGLES, set_camera, view_direction
from singav.viz._data import REGIONS, Array, active_regions, marker_colour, region_label
from singav.viz._layout import (
    LEGEND,
    LEGEND_NO_FACTORS,
    MARKER_RADIUS,
    SceneRun,
    label_rotation,
    layout_scene,
)
from singav.viz._meshes import triangle_mesh
from singav.viz._page import OfflineWindow

__all__ = ["OfflineWindow", "SceneRun", "build_scene", "line", "text_label"]

#: Line / tool-sphere colours of the solvers (no pure red or green: those mean the regions).
PALETTE = (0x1F77B4, 0xFF7F0E, 0x9467BD, 0x17BECF, 0x8C564B, 0xE377C2, 0x7F7F7F, 0xBCBD22)
BACKGROUND = [0.96, 0.96, 0.97]
DESIRED_COLOUR = 0x222222
#: Number of marker colour levels outside a region (orange .. green); inside is one more (red).
N_LEVELS = 7


# --------------------------------------------------------------------------- geometry helpers
class PlaneGeometry(mg.Geometry):
    """three.js PlaneGeometry: ``width`` x ``height`` (m) in the local x-y plane, facing +z."""

    def __init__(self, width: float, height: float) -> None:
        super().__init__()
        self.width, self.height = float(width), float(height)

    def lower(self, object_data):
        return {"uuid": self.uuid, "type": "PlaneGeometry", "width": self.width,
                "height": self.height, "widthSegments": 1, "heightSegments": 1}


class TextTexture(mg.Texture):
    """Meshcat's canvas text texture (type ``_text``): black text centred on a 256x256 canvas."""

    def __init__(self, text: str, font_size: int = 40, font_face: str = "sans-serif") -> None:
        super().__init__()
        self.text, self.font_size, self.font_face = text, int(font_size), font_face

    def lower(self, object_data):
        return {"uuid": self.uuid, "type": "_text", "text": self.text,
                "font_size": self.font_size, "font_face": self.font_face}


def text_label(vis: meshcat.Visualizer, text: str, size: float, facing: Array,
               font_size: int = 40) -> None:
    """A text plane of ``size`` x ``size`` (m) at ``vis``, facing ``facing`` (black text).

    The text is centred on the plane, about ``0.15 * size`` high at the default font size
    (meshcat shrinks the font of long texts to fit); the rest is transparent.
    """
    vis["text"].set_object(mg.Mesh(
        PlaneGeometry(size, size),
        mg.MeshBasicMaterial(map=TextTexture(text, font_size), transparent=True, color=0xFFFFFF,
                             depthWrite=False)))
    vis["text"].set_transform(label_rotation(facing))


def line(points: Array, colour: int) -> mg.Line:
    """A polyline through ``points`` (N, 3) (m)."""
    return mg.Line(mg.PointsGeometry(np.ascontiguousarray(points.T, dtype=np.float32)),
                   mg.LineBasicMaterial(color=colour))


class _MeshVisualizer(MeshcatVisualizer):
    """Pinocchio's MeshcatVisualizer sending meshes as binary triangle meshes (from the
    geometry Pinocchio loaded, already scaled) instead of embedding the mesh files.
    """

    def __init__(self, model, collision_model, visual_model, cache: dict) -> None:
        super().__init__(model, collision_model, visual_model)
        self._cache = cache

    def loadMeshFromFile(self, geometry_object):  # noqa: N802 (Pinocchio's name)
        key = f"{geometry_object.meshPath}|{list(geometry_object.meshScale)}"
        if key not in self._cache:
            self._cache[key] = triangle_mesh(geometry_object.geometry)
        obj = self._cache[key]
        return obj if obj is not None else super().loadMeshFromFile(geometry_object)


# --------------------------------------------------------------------------- the scene
def build_scene(vis: meshcat.Visualizer, arm, geom_model: pin.GeometryModel,
                runs: list[SceneRun], desired_frames: Array | None, desired: Array | None,
                eps: Array, warn_ratio: float, times: Array,
                camera: bool = True) -> Animation:
    """Fill ``vis`` with the static scene and return the animation of the runs.

    Everything animated is a group node (transforms, ``visible``): groups survive later
    ``set_object`` calls, so the animation binds whatever the order the browser gets commands
    in. Marker colours are therefore discrete: one sphere per colour level, one shown at a time.

    ``times`` (F,) are the frames' instants (s), not necessarily evenly spaced: keyframe i is at
    animation time ``times[i] - times[0]`` (the clip's rate is 1 frame/s, keys in s).
    """
    n_frames = len(times)
    view = view_direction(*VIEW_ANGLES)
    actives_of = {r.node: active_regions(r.frames.factors, eps)
                  for r in runs if r.frames.factors is not None}
    texts = sorted({region_label(a) for acts in actives_of.values() for a in acts}) or [""]
    legend_lines = LEGEND if actives_of else LEGEND_NO_FACTORS
    lay = layout_scene(runs, geom_model, desired, view, texts, legend=legend_lines)
    centre = lay.camera.target
    root = vis["singav"]
    root.delete()
    root.set_transform(tf.translation_matrix(-centre))

    _background(vis)
    if camera:
        set_camera(vis, lay.camera)

    anim = CompactAnimation(default_framerate=1)  # keys are animation times in s
    label_size = lay.label_size
    legend = root["legend"]
    for j, text in enumerate(legend_lines):
        text_label(legend[f"line{j}"], text, lay.legend_size, view, lay.legend_font)
        legend[f"line{j}"].set_transform(tf.translation_matrix(lay.legend_lines[j]))

    levels = [marker_colour(1.0, warn_ratio)] + [
        marker_colour(warn_ratio ** (j / (N_LEVELS - 1)) * (1 + 1e-9), warn_ratio)
        for j in range(N_LEVELS)]
    meshes: dict[str, mg.Geometry | None] = {}  # one conversion per mesh for all the arms
    for k, r in enumerate(runs):
        colour = PALETTE[k % len(PALETTE)]
        node = root["solvers"][r.node]
        node.set_transform(tf.translation_matrix([0.0, r.offset, 0.0]))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Pinocchio warns about unused collision groups
            pv = _MeshVisualizer(arm.model, None, geom_model, meshes)
            pv.initViewer(viewer=vis)
            pv.loadViewerModel(rootNodeName=f"singav/solvers/{r.node}/robot")
        names = {i: pv.getViewerNodeName(go, pin.GeometryType.VISUAL)
                 for i, go in enumerate(geom_model.geometryObjects)}
        # Every part starts at its frame-0 placement (fixed parts stay there). The page sends
        # the animation before the objects, so a static transform applied after the first
        # animation update must already hold the right value: three.js writes a track's value
        # only when it changes, never again for a constant track (a link on a fixed axis).
        for i in range(len(geom_model.geometryObjects)):
            vis[names[i]].set_transform(r.frames.geom[i][0])
        moving = [i for i, go in enumerate(geom_model.geometryObjects) if go.parentJoint != 0]
        node["trace"].set_object(line(r.frames.trace, colour))
        node["tool"].set_object(mg.Sphere(0.016), mg.MeshBasicMaterial(color=colour))
        node["tool"].set_transform(tf.translation_matrix(r.frames.tool[0]))
        if desired is not None:
            node["desired"].set_object(line(desired, DESIRED_COLOUR))
            node["target"].set_object(mg.Sphere(0.011),
                                      mg.MeshBasicMaterial(color=DESIRED_COLOUR))
            if desired_frames is not None:
                node["target"].set_transform(tf.translation_matrix(desired_frames[0]))
        text_label(node["title"], r.name, label_size, view)
        node["title"].set_transform(tf.translation_matrix(
            [0.0, 0.0, lay.label_z + lay.title_dz]))

        fac = r.frames.factors
        actives = actives_of.get(r.node)
        level, keys = None, []
        if fac is not None:
            level, keys = _markers(node, r, eps, warn_ratio, levels, actives, lay, view)
        for i in range(n_frames):
            with anim.at_frame(vis, float(times[i] - times[0])) as frame:
                for g in moving:
                    frame[names[g]].set_transform(r.frames.geom[g][i])
                base = frame[f"singav/solvers/{r.node}"]
                base["tool"].set_transform(tf.translation_matrix(r.frames.tool[i]))
                if desired_frames is not None:
                    base["target"].set_transform(tf.translation_matrix(desired_frames[i]))
                if level is not None:
                    _marker_frame(base, r, i, i == n_frames - 1, level, len(levels), actives,
                                  keys)
    return anim


def _background(vis: meshcat.Visualizer) -> None:
    """A plain background: no axes, no grid."""
    vis["/Background"].set_property("top_color", BACKGROUND)
    vis["/Background"].set_property("bottom_color", BACKGROUND)
    vis["/Axes"].set_property("visible", False)
    vis["/Grid"].set_property("visible", False)  # a plain background reads best


def _markers(node, r: SceneRun, eps: Array, warn_ratio: float, levels: list, actives,
             lay, view) -> tuple[np.ndarray, list]:
    """The marker spheres (one per colour level) and region labels of one run at frame 0.

    Returns the colour level of each marker at every frame (F, 3) and the region keys
    labelled.
    """
    ratio = np.abs(r.frames.factors) / eps
    level = np.where(ratio <= 1.0, 0, 1 + np.rint(
        np.clip(np.log(np.maximum(ratio, 1.0)) / np.log(warn_ratio), 0.0, 1.0)
        * (N_LEVELS - 1))).astype(int)
    for m, region in enumerate(REGIONS):
        node["markers"][region].set_transform(
            tf.translation_matrix(r.frames.markers[0, m]))
        for j, rgb in enumerate(levels):
            sphere = node["markers"][region][f"level{j}"]
            sphere.set_object(mg.Sphere(MARKER_RADIUS), mg.MeshBasicMaterial(
                color=_hex(rgb), transparent=True, opacity=1.0, depthTest=False))
            sphere.set_property("visible", bool(level[0, m] == j))
    keys = sorted(set(actives), key=lambda a: (len(a), [REGIONS.index(x) for x in a]))
    for key in keys:
        lab = node["region"][_key_name(key)]
        text_label(lab, region_label(key), lay.label_size, view)
        lab.set_transform(tf.translation_matrix([0.0, 0.0, lay.label_z]))
        lab.set_property("visible", key == actives[0])
    return level, keys


def _marker_frame(base, r: SceneRun, i: int, last: bool, level: np.ndarray, n_levels: int,
                  actives, keys: list) -> None:
    """Frame i of one run's markers and region labels (tracks change only where they do)."""
    for m, region in enumerate(REGIONS):
        base["markers"][region].set_transform(
            tf.translation_matrix(r.frames.markers[i, m]))
        if i == 0 or last or level[i, m] != level[i - 1, m]:  # discrete tracks
            for j in range(n_levels):
                base["markers"][region][f"level{j}"].set_property(
                    "visible", "boolean", bool(level[i, m] == j))
    if i == 0 or last or actives[i] != actives[i - 1]:
        for key in keys:
            base["region"][_key_name(key)].set_property(
                "visible", "boolean", key == actives[i])


def _hex(rgb: list[float]) -> int:
    r, g, b = (int(round(255 * min(max(c, 0.0), 1.0))) for c in rgb)
    return (r << 16) | (g << 8) | b


def _key_name(active: tuple[str, ...]) -> str:
    return "_".join(active) if active else "none"
