"""Meshcat scene of several solvers' runs: arms, paths, singular-region markers and labels.

Scene layout (paths under the visualizer's ``/meshcat`` root)::

    singav                        translated so that the content's bounding box centre is at the
                                  origin (the orbit controls turn about the origin)
      legend                      static text: what the marker colours mean
      solvers/<name>              one arm per solver, translated by (0, offset, 0)
        robot/visuals/<geometry>  the URDF's visual geometry (Pinocchio's MeshcatVisualizer)
        markers/<region>          sphere at the shoulder / elbow / wrist, colour from |k_i|/eps_i
        tool, target              small spheres at the actual and desired tool point
        trace, desired            lines: the actual tool path and the desired path
        title, region/<key>       text planes: solver name; the active singular region(s)
"""

from __future__ import annotations

import base64
import os
import warnings
from dataclasses import dataclass

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as tf
import numpy as np
import pinocchio as pin
import umsgpack
from meshcat.animation import Animation
from meshcat.servers.tree import SceneTree, find_node, walk
from numpy.typing import ArrayLike
from pinocchio.visualize import MeshcatVisualizer

from ._data import (
    REGIONS,
    Array,
    RunFrames,
    active_regions,
    marker_colour,
    region_label,
)

#: Line / tool-sphere colours of the solvers (no pure red or green: those mean the regions).
PALETTE = (0x1F77B4, 0xFF7F0E, 0x9467BD, 0x17BECF, 0x8C564B, 0xE377C2, 0x7F7F7F, 0xBCBD22)
BACKGROUND = [0.96, 0.96, 0.97]
DESIRED_COLOUR = 0x222222
MARKER_RADIUS = 0.026  # m
#: Number of marker colour levels outside a region (orange .. green); inside is one more (red).
N_LEVELS = 7
#: From the scene towards the default camera (front, a little to the side, from above).
VIEW_DIRECTION = (1.0, 0.18, 0.5)
LEGEND = ("spheres: shoulder, elbow, wrist", "red: inside |k_i| <= eps_i",
          "orange .. green: farther out", "dark line: desired path")


# --------------------------------------------------------------------------- offline window
class OfflineWindow:
    """Stands in for ``meshcat.visualizer.ViewerWindow`` without any server or socket.

    It keeps the scene tree the way meshcat's ZMQ server does (set_object replaces an object and
    its properties, set_property appends, delete prunes) and produces the same self-contained
    page from :meth:`get_scene`, so ``meshcat.Visualizer(window=OfflineWindow()).static_html()``
    works with nothing running.
    """

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.web_url = ""
        self.zmq_url = ""
        self.server_proc = None

    def send(self, command) -> None:
        data = command.lower()
        cmd = data["type"]
        path = [p for p in data["path"].split("/") if p]
        blob = umsgpack.packb(data)
        if cmd == "set_transform":
            find_node(self.tree, path).transform = blob
        elif cmd == "set_object":
            node = find_node(self.tree, path)
            node.object = blob
            node.properties = []
        elif cmd == "set_property":
            find_node(self.tree, path).properties.append(blob)
        elif cmd == "set_animation":
            find_node(self.tree, path).animation = blob
        elif cmd == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
        else:
            raise ValueError(f"unsupported meshcat command {cmd!r} for a static scene")

    def get_scene(self) -> str:
        commands = []
        for node in walk(self.tree):
            blobs = ([node.object] if node.object is not None else []) + list(node.properties)
            blobs += [b for b in (node.transform, node.animation) if b is not None]
            commands.extend(_js_command(b) for b in blobs)
        js = os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist", "main.min.js")
        with open(js, encoding="utf-8") as f:
            main_js = f.read()
        return _PAGE.format(mainminjs=main_js, commands="".join(commands))

    def close(self) -> None:
        pass


def _js_command(blob: bytes) -> str:
    return ("fetch(\"data:application/octet-binary;base64,{}\")"
            ".then(res => res.arrayBuffer())"
            ".then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
            ).format(base64.b64encode(blob).decode("ascii"))


# Same page as meshcat's server's get_scene; commands are applied in order (fetch of data: URLs
# resolves in order of creation in Chromium and Firefox).
_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset=utf-8><title>singav: singular-region animation</title></head>
<body>
<div id="meshcat-pane"></div>
<script>
{mainminjs}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
<style>
body {{margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
<script id="embedded-json"></script>
</body>
</html>
"""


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


def label_rotation(direction: Array) -> Array:
    """Rotation (4x4) of a text plane facing ``direction``, text upright (along +z)."""
    n = np.asarray(direction, dtype=float)
    n = n / np.linalg.norm(n)
    up = np.array([0.0, 0.0, 1.0]) - n[2] * n
    up /= np.linalg.norm(up)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = np.cross(up, n), up, n
    return T


def text_label(vis: meshcat.Visualizer, text: str, size: float, facing: Array) -> None:
    """A text plane of ``size`` x ``size`` (m) at ``vis``, facing ``facing`` (black text).

    The text is centred on the plane, about ``0.15 * size`` high; the rest is transparent.
    """
    vis["text"].set_object(mg.Mesh(
        PlaneGeometry(size, size),
        mg.MeshBasicMaterial(map=TextTexture(text), transparent=True, color=0xFFFFFF,
                             depthWrite=False)))
    vis["text"].set_transform(label_rotation(facing))


def line(points: Array, colour: int) -> mg.Line:
    """A polyline through ``points`` (N, 3) (m)."""
    return mg.Line(mg.PointsGeometry(np.ascontiguousarray(points.T, dtype=np.float32)),
                   mg.LineBasicMaterial(color=colour))


# --------------------------------------------------------------------------- the scene
@dataclass
class SceneRun:
    """One solver's data for the scene."""

    name: str  # as given by the caller (label text)
    node: str  # meshcat-safe node name
    offset: float  # y offset of its arm (m)
    frames: RunFrames


def content_bounds(runs: list[SceneRun], desired: Array | None, label_height: float
                   ) -> tuple[Array, Array]:
    """Axis-aligned bounds (lo, hi) (m) of joints, paths and labels of all arms."""
    pts = []
    for r in runs:
        off = np.array([0.0, r.offset, 0.0])
        pts += [r.frames.markers.reshape(-1, 3) + off, r.frames.tool + off,
                r.frames.trace + off, np.array([[0.0, r.offset, 0.0]])]
        pts += [g[:, :3, 3] + off for g in r.frames.geom.values()]
        if desired is not None:
            pts.append(desired + off)
    p = np.vstack(pts)
    lo, hi = p.min(axis=0), p.max(axis=0)
    lo = lo - 0.06
    hi = hi + np.array([0.06, 0.06, 0.06 + label_height])
    return lo, hi


def build_scene(vis: meshcat.Visualizer, arm, geom_model: pin.GeometryModel,
                runs: list[SceneRun], desired_frames: Array | None, desired: Array | None,
                epsilon: Array, warn_ratio: float, fps: float, n_frames: int,
                camera: bool = True) -> Animation:
    """Fill ``vis`` with the static scene and return the animation of the runs.

    Everything animated is a group node (transforms, ``visible``): groups survive later
    ``set_object`` calls, so the animation binds whatever the order the browser gets commands
    in. Marker colours are therefore discrete: one sphere per colour level, one shown at a time.
    """
    reach = max(float(np.ptp(np.vstack([r.frames.trace for r in runs]), axis=0).max()), 0.3)
    label_size = 0.6 * max(reach, 0.5)
    lo, hi = content_bounds(runs, desired, 0.25 * label_size)
    lo[2] -= 0.6 * label_size  # room for the legend under the arms
    centre = 0.5 * (lo + hi)
    root = vis["singav"]
    root.delete()
    root.set_transform(tf.translation_matrix(-centre))

    vis["/Background"].set_property("top_color", BACKGROUND)
    vis["/Background"].set_property("bottom_color", BACKGROUND)
    vis["/Axes"].set_property("visible", False)
    vis["/Grid"].set_property("visible", False)  # a plain background reads best
    view = np.asarray(VIEW_DIRECTION)
    if camera:
        set_camera(vis, lo - centre, hi - centre, view)

    anim = Animation(default_framerate=fps)
    z_title = hi[2] - 0.18 * label_size
    z_region = z_title - 0.12 * label_size
    z_legend = lo[2] + 0.5 * label_size
    legend = root["legend"]
    y_mid = 0.5 * (runs[0].offset + runs[-1].offset)
    for j, text in enumerate(LEGEND):
        text_label(legend[f"line{j}"], text, 0.9 * label_size, view)
        legend[f"line{j}"].set_transform(tf.translation_matrix(
            [0.0, y_mid, z_legend - 0.14 * label_size * j]))

    levels = [marker_colour(1.0, warn_ratio)] + [
        marker_colour(warn_ratio ** (j / (N_LEVELS - 1)) * (1 + 1e-9), warn_ratio)
        for j in range(N_LEVELS)]
    for k, r in enumerate(runs):
        colour = PALETTE[k % len(PALETTE)]
        node = root["solvers"][r.node]
        node.set_transform(tf.translation_matrix([0.0, r.offset, 0.0]))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Pinocchio warns about unused collision groups
            pv = MeshcatVisualizer(arm.model, None, geom_model)
            pv.initViewer(viewer=vis)
            pv.loadViewerModel(rootNodeName=f"singav/solvers/{r.node}/robot")
        names = {i: pv.getViewerNodeName(go, pin.GeometryType.VISUAL)
                 for i, go in enumerate(geom_model.geometryObjects)}
        for i, go in enumerate(geom_model.geometryObjects):  # fixed parts: placed once
            if go.parentJoint == 0:
                vis[names[i]].set_transform(r.frames.geom[i][0])
        moving = [i for i, go in enumerate(geom_model.geometryObjects) if go.parentJoint != 0]
        node["trace"].set_object(line(r.frames.trace, colour))
        node["tool"].set_object(mg.Sphere(0.016), mg.MeshBasicMaterial(color=colour))
        if desired is not None:
            node["desired"].set_object(line(desired, DESIRED_COLOUR))
            node["target"].set_object(mg.Sphere(0.011),
                                      mg.MeshBasicMaterial(color=DESIRED_COLOUR))
        text_label(node["title"], r.name, label_size, view)
        node["title"].set_transform(tf.translation_matrix([0.0, 0.0, z_title]))

        fac = r.frames.factors
        actives = active_regions(fac, epsilon) if fac is not None else None
        level = None
        if fac is not None:
            ratio = np.abs(fac) / epsilon
            level = np.where(ratio <= 1.0, 0, 1 + np.rint(
                np.clip(np.log(np.maximum(ratio, 1.0)) / np.log(warn_ratio), 0.0, 1.0)
                * (N_LEVELS - 1))).astype(int)
            for m, region in enumerate(REGIONS):
                for j, rgb in enumerate(levels):
                    sphere = node["markers"][region][f"level{j}"]
                    sphere.set_object(mg.Sphere(MARKER_RADIUS), mg.MeshBasicMaterial(
                        color=_hex(rgb), transparent=True, opacity=1.0, depthTest=False))
                    sphere.set_property("visible", bool(level[0, m] == j))
            keys = sorted(set(actives), key=lambda a: (len(a), [REGIONS.index(x) for x in a]))
            for key in keys:
                lab = node["region"][_key_name(key)]
                text_label(lab, region_label(key), label_size, view)
                lab.set_transform(tf.translation_matrix([0.0, 0.0, z_region]))
                lab.set_property("visible", key == actives[0])

        for i in range(n_frames):
            with anim.at_frame(vis, i) as frame:
                for g in moving:
                    frame[names[g]].set_transform(r.frames.geom[g][i])
                base = frame[f"singav/solvers/{r.node}"]
                base["tool"].set_transform(tf.translation_matrix(r.frames.tool[i]))
                if desired_frames is not None:
                    base["target"].set_transform(tf.translation_matrix(desired_frames[i]))
                if fac is None:
                    continue
                last = i == n_frames - 1
                for m, region in enumerate(REGIONS):
                    base["markers"][region].set_transform(
                        tf.translation_matrix(r.frames.markers[i, m]))
                    if i == 0 or last or level[i, m] != level[i - 1, m]:  # discrete tracks
                        for j in range(len(levels)):
                            base["markers"][region][f"level{j}"].set_property(
                                "visible", "boolean", bool(level[i, m] == j))
                if i == 0 or last or actives[i] != actives[i - 1]:
                    for key in keys:
                        base["region"][_key_name(key)].set_property(
                            "visible", "boolean", key == actives[i])
    return anim


def _hex(rgb: list[float]) -> int:
    r, g, b = (int(round(255 * min(max(c, 0.0), 1.0))) for c in rgb)
    return (r << 16) | (g << 8) | b


def _key_name(active: tuple[str, ...]) -> str:
    return "_".join(active) if active else "none"


def set_camera(vis: meshcat.Visualizer, lo: Array, hi: Array,
               direction: ArrayLike = VIEW_DIRECTION, aspect: float = 1.5) -> None:
    """Aim the default camera at the origin so that the box [lo, hi] (m) fits the view.

    Meshcat's camera is ``/Cameras/default/rotated/<object>`` under a y-up ``rotated`` frame;
    its orbit controls turn about the origin. ``aspect`` is the viewport width / height assumed.
    """
    d = np.asarray(direction, dtype=float)
    d /= np.linalg.norm(d)
    half = 0.5 * (hi - lo)
    tan_v = np.tan(np.radians(75.0) / 2)  # meshcat's default camera: vertical fov 75 deg
    dist = max(half[2] / tan_v, half[1] / (aspect * tan_v)) + half[0]
    pos = 0.98 * dist * d
    vis["/Cameras/default"].set_transform(np.eye(4))
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(pos[0]), float(pos[2]), float(-pos[1])])
