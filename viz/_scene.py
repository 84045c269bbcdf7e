"""Meshcat scene of several solvers' runs: arms, paths, singular-region markers and labels.

Scene layout (paths under the visualizer's ``/meshcat`` root)::

    singav                        translated so that the default camera's target is at the
                                  origin (the orbit controls turn about the origin)
      legend                      static text: what the marker colours mean, under the arms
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
from singav.viz._data import REGIONS, Array, RunFrames, active_regions, marker_colour, region_label

#: Line / tool-sphere colours of the solvers (no pure red or green: those mean the regions).
PALETTE = (0x1F77B4, 0xFF7F0E, 0x9467BD, 0x17BECF, 0x8C564B, 0xE377C2, 0x7F7F7F, 0xBCBD22)
BACKGROUND = [0.96, 0.96, 0.97]
DESIRED_COLOUR = 0x222222
MARKER_RADIUS = 0.026  # m
#: Number of marker colour levels outside a region (orange .. green); inside is one more (red).
N_LEVELS = 7
#: Default camera: azimuth from +x towards +y and elevation (deg) of a three-quarter view from
#: the front, and its vertical field of view (deg; narrow enough to keep perspective mild).
VIEW_ANGLES = (22.0, 16.0)
CAMERA_FOV = 24.0
#: Width / height of the narrowest viewport the default camera is fitted for (wider ones show
#: more room at the sides).
CAMERA_ASPECT = 4.0 / 3.0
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


# --------------------------------------------------------------------------- the scene
@dataclass
class SceneRun:
    """One solver's data for the scene."""

    name: str  # as given by the caller (label text)
    node: str  # meshcat-safe node name
    offset: float  # y offset of its arm (m)
    frames: RunFrames


# --------------------------------------------------------------------------- framing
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
    above the x-y plane (deg)."""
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
                 aspect: float = CAMERA_ASPECT) -> Layout:
    """Place labels above the arms and the legend below them, then fit the camera."""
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
    legend_font = fitted_font_size(LEGEND)
    line_dz = 1.5 * _ASCENT * legend_font / 256 * legend_size
    x_front = float(allp[:, 0].max())
    across = allp @ r_img  # centred across the image under the arms
    y_mid = (0.5 * (across.min() + across.max()) - x_front * r_img[0]) / r_img[1]
    top = _ASCENT * legend_font / 256 * legend_size
    base = np.array([x_front, y_mid, 0.0])
    z0 = (float(np.min(allp @ u_img)) - 2.5 * clear - top - base @ u_img) / u_img[2]
    lines = [np.array([x_front, y_mid, z0 - j * line_dz / u_img[2]]) for j in range(len(LEGEND))]
    pts = [allp]
    for r in runs:
        centre = np.array([0.0, r.offset, label_z])
        for s in region_texts:
            pts.append(text_corners(centre, label_size, s, d))
        pts.append(text_corners(centre + [0, 0, title_dz], label_size, r.name, d))
    for c, s in zip(lines, LEGEND, strict=True):
        pts.append(text_corners(c, legend_size, s, d, legend_font))
    pts = np.vstack(pts)
    return Layout(label_size, label_z, title_dz, legend_size, lines, legend_font,
                  fit_camera(pts, d, fov, aspect), pts)


def build_scene(vis: meshcat.Visualizer, arm, geom_model: pin.GeometryModel,
                runs: list[SceneRun], desired_frames: Array | None, desired: Array | None,
                epsilon: Array, warn_ratio: float, fps: float, n_frames: int,
                camera: bool = True) -> Animation:
    """Fill ``vis`` with the static scene and return the animation of the runs.

    Everything animated is a group node (transforms, ``visible``): groups survive later
    ``set_object`` calls, so the animation binds whatever the order the browser gets commands
    in. Marker colours are therefore discrete: one sphere per colour level, one shown at a time.
    """
    view = view_direction(*VIEW_ANGLES)
    actives_of = {r.node: active_regions(r.frames.factors, epsilon)
                  for r in runs if r.frames.factors is not None}
    texts = sorted({region_label(a) for acts in actives_of.values() for a in acts}) or [""]
    lay = layout_scene(runs, geom_model, desired, view, texts)
    centre = lay.camera.target
    root = vis["singav"]
    root.delete()
    root.set_transform(tf.translation_matrix(-centre))

    vis["/Background"].set_property("top_color", BACKGROUND)
    vis["/Background"].set_property("bottom_color", BACKGROUND)
    vis["/Axes"].set_property("visible", False)
    vis["/Grid"].set_property("visible", False)  # a plain background reads best
    if camera:
        set_camera(vis, lay.camera)

    anim = Animation(default_framerate=fps)
    label_size = lay.label_size
    legend = root["legend"]
    for j, text in enumerate(LEGEND):
        text_label(legend[f"line{j}"], text, lay.legend_size, view, lay.legend_font)
        legend[f"line{j}"].set_transform(tf.translation_matrix(lay.legend_lines[j]))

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
        node["title"].set_transform(tf.translation_matrix(
            [0.0, 0.0, lay.label_z + lay.title_dz]))

        fac = r.frames.factors
        actives = actives_of.get(r.node)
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
                lab.set_transform(tf.translation_matrix([0.0, 0.0, lay.label_z]))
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
