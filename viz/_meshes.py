"""Visual geometry of any URDF arm: mesh files found wherever they live, stand-ins for the rest.

A URDF names its meshes as ``package://NAME/sub/path``, ``file://...``, absolute or relative
paths. :func:`resolve_mesh` looks for each one in, in order:

1. for a relative path: the URDF's own folder; for an absolute (or ``file://``) path: itself;
2. for ``package://NAME/rest``: every folder D from the URDF's folder up to the root, as
   ``D/rest`` when D is named NAME and as ``D/NAME/rest`` otherwise;
3. every folder P of ``ROS_PACKAGE_PATH`` (``os.pathsep``-separated), as ``P/NAME/rest`` and,
   when P itself is named NAME, ``P/rest``;
4. the example-robot-data install (``example_robot_data.robots_loader.getModelPath``), for
   ``package://example-robot-data/...``.

:func:`load_visual_model` rewrites the URDF with every found mesh as an absolute path and every
missing one — or one that exists but cannot be read (:func:`mesh_problem`: a malformed STL or
Collada file) — replaced, with one warning naming it and why, by the link's collision geometry
(when that is a primitive or a mesh that is found and reads) or else by a cylinder along the
link (from the link's frame to its first child joint; a box at the link's frame for a link
without a child at a distance). Pinocchio then builds the geometry model from that text: a
missing or broken mesh never aborts the scene. :func:`check_meshes` runs the same check early
(the command line calls it before any simulation).
The stand-ins are singav's own choice, not a URDF convention.
"""

from __future__ import annotations

import copy
import functools
import os
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple

import coal
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

#: Radius of a stand-in cylinder as a fraction of its length, and its bounds (m).
CYLINDER_RADIUS_RATIO = 0.12
CYLINDER_RADIUS_RANGE = (0.01, 0.05)
#: Side (m) of the stand-in box of a link without a child joint at a distance.
BOX_SIDE = 0.05
#: Child-joint offsets shorter than this (m) give a box instead of a cylinder.
MIN_LINK_LENGTH = 1e-3


class VisualModel(NamedTuple):
    """The arm's visual geometry and what had to stand in for missing meshes.

    geom_model: Pinocchio's visual :class:`pinocchio.GeometryModel` of the arm.
    missing: the mesh file names (as written in the URDF) that could not be found.
    """

    geom_model: pin.GeometryModel
    missing: tuple[str, ...]


def _example_robot_data(rest: str) -> Path | None:
    """``rest`` (path inside the example-robot-data package) in its install, or ``None``."""
    try:
        from example_robot_data.robots_loader import getModelPath
    except ImportError:
        return None
    parts = Path(rest).parts
    sub = "/".join(parts[1:]) if parts and parts[0] == "robots" else rest
    if not sub:
        return None
    try:
        return Path(getModelPath(sub)) / sub
    except OSError:
        return None


def ros_package_path() -> list[Path]:
    """The folders of the ``ROS_PACKAGE_PATH`` environment variable (empty entries dropped)."""
    return [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]


def mesh_candidates(filename: str, urdf_path: str | Path) -> list[Path]:
    """Every path where the mesh ``filename`` of the URDF at ``urdf_path`` may be, in order."""
    folder = Path(urdf_path).resolve().parent
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if not filename.startswith("package://"):
        p = Path(filename)
        return [p if p.is_absolute() else folder / p]
    name, _, rest = filename[len("package://"):].partition("/")
    out = []
    for d in (folder, *folder.parents):
        out.append(d / rest if d.name == name else d / name / rest)
    for p in ros_package_path():
        out.append(p / name / rest)
        if p.name == name:
            out.append(p / rest)
    if name == "example-robot-data":
        erd = _example_robot_data(rest)
        if erd is not None:
            out.append(erd)
    return out


def resolve_mesh(filename: str, urdf_path: str | Path) -> Path | None:
    """The existing file (absolute path) of the mesh ``filename``, or ``None`` if not found.

    Args:
        filename: the ``<mesh filename=...>`` of the URDF (``package://``, ``file://``,
            absolute or relative to the URDF's folder).
        urdf_path: the URDF file.
    """
    if not isinstance(filename, str) or not filename.strip():
        raise ValueError(f"mesh filename must be a non-empty string, got {filename!r}")
    for c in mesh_candidates(filename.strip(), urdf_path):
        if c.is_file():
            return c.resolve()
    return None


@functools.lru_cache(maxsize=512)
def _mesh_problem(path: str, mtime_ns: int) -> str | None:
    """Why the mesh file cannot be read (the loader's own message), or None if it loads."""
    try:
        coal.MeshLoader().load(path, np.ones(3))
    except (ValueError, RuntimeError) as exc:
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        reason = next((ln[len("message:"):].strip() for ln in lines
                       if ln.startswith("message:")), lines[-1] if lines else "unreadable")
        extra = [ln for ln in lines if not ln.startswith(("From file", "in function", "at line",
                                                          "message:"))]
        return "; ".join([reason, *extra])[:200]
    return None


def mesh_problem(path: str | Path) -> str | None:
    """Why an existing mesh file cannot be read (e.g. a malformed STL or Collada file), or
    ``None`` if it loads; such a mesh is treated like a missing one.
    """
    p = Path(path)
    try:
        mtime = p.stat().st_mtime_ns
    except OSError as exc:
        return exc.strerror or str(exc)
    return _mesh_problem(str(p), mtime)


def _readable(filename: str, urdf_path: Path) -> tuple[Path | None, str]:
    """(the mesh file if it is found and loads, else None; why not: "not found" or the
    loader's reason).
    """
    found = resolve_mesh(filename, urdf_path) if filename.strip() else None
    if found is None:
        return None, "not found"
    problem = mesh_problem(found)
    if problem is not None:
        return None, f"cannot be read ({problem})"
    return found, ""


def _xyz(elem: ET.Element | None) -> np.ndarray:
    if elem is None:
        return np.zeros(3)
    return np.array([float(v) for v in elem.get("xyz", "0 0 0").split()])


def _stand_in(robot: ET.Element, link: ET.Element) -> tuple[ET.Element, ET.Element]:
    """(origin, geometry) of a cylinder along ``link`` to its first child joint, or a box."""
    name = link.get("name")
    offsets = [_xyz(j.find("origin")) for j in robot.findall("joint")
               if j.find("parent") is not None and j.find("parent").get("link") == name]
    offsets = [d for d in offsets if np.linalg.norm(d) > MIN_LINK_LENGTH]
    origin, geometry = ET.Element("origin"), ET.Element("geometry")
    if not offsets:
        origin.set("xyz", "0 0 0")
        ET.SubElement(geometry, "box", size=f"{BOX_SIDE:g} {BOX_SIDE:g} {BOX_SIDE:g}")
        return origin, geometry
    d = offsets[0]
    length = float(np.linalg.norm(d))
    z = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])  # local z along the link
    rpy = pin.rpy.matrixToRpy(R)
    mid = 0.5 * d
    origin.set("xyz", " ".join(f"{v:.17g}" for v in mid))
    origin.set("rpy", " ".join(f"{v:.17g}" for v in rpy))
    lo, hi = CYLINDER_RADIUS_RANGE
    radius = min(max(CYLINDER_RADIUS_RATIO * length, lo), hi)
    ET.SubElement(geometry, "cylinder", radius=f"{radius:.6g}", length=f"{length:.17g}")
    return origin, geometry


def _usable(geometry: ET.Element | None, urdf_path: Path) -> bool:
    """Whether a ``<geometry>`` is a primitive or a mesh that is found (and make it absolute)."""
    if geometry is None or len(geometry) == 0:
        return False
    mesh = geometry.find("mesh")
    if mesh is None:
        return True
    found, _ = _readable(mesh.get("filename", ""), urdf_path)
    if found is None:
        return False
    mesh.set("filename", str(found))
    return True


def resolved_urdf(urdf_path: str | Path) -> tuple[str, tuple[str, ...]]:
    """The URDF's text with visual meshes as absolute paths and stand-ins for missing ones.

    Returns:
        (URDF text, the missing mesh file names as written in the URDF).

    Raises:
        ValueError: ``urdf_path`` is not a readable URDF file.
    """
    path = Path(urdf_path)
    if not path.is_file():
        raise ValueError(f"urdf_path {str(path)!r} is not a file")
    try:
        tree = ET.parse(path)
    except ET.ParseError as exc:
        raise ValueError(f"urdf_path {str(path)!r} is not valid XML: {exc}") from None
    robot = tree.getroot()
    if robot.tag != "robot":
        raise ValueError(f"urdf_path {str(path)!r}: root element is <{robot.tag}>, not <robot>")
    missing: list[str] = []
    reasons: dict[str, str] = {}
    notes: dict[str, list[str]] = {}
    for link in robot.findall("link"):
        for visual in link.findall("visual"):
            geometry = visual.find("geometry")
            mesh = geometry.find("mesh") if geometry is not None else None
            if mesh is None:
                continue
            filename = mesh.get("filename", "")
            found, why = _readable(filename, path)
            if found is not None:
                mesh.set("filename", str(found))
                continue
            if filename not in missing:
                missing.append(filename)
                reasons[filename] = why
            stand_in = None
            for col in link.findall("collision"):
                g = copy.deepcopy(col.find("geometry"))
                if _usable(g, path):
                    stand_in = (copy.deepcopy(col.find("origin")), g, "its collision geometry")
                    break
            if stand_in is None:
                stand_in = (*_stand_in(robot, link), "a cylinder along the link")
            origin, g, what = stand_in
            for old in visual.findall("origin") + visual.findall("geometry"):
                visual.remove(old)
            if origin is not None:
                visual.insert(0, origin)
            visual.append(g)
            notes.setdefault(filename, []).append(f"link {link.get('name')!r}: {what}")
    for filename, uses in notes.items():  # one warning per missing or unreadable mesh
        where = (f"not found (URDF {str(path)!r} and its folders, ROS_PACKAGE_PATH, "
                 "example-robot-data)" if reasons[filename] == "not found"
                 else reasons[filename])
        warnings.warn(f"mesh {filename!r} {where}; shown instead: {'; '.join(uses)}",
                      UserWarning, stacklevel=3)
    return ET.tostring(robot, encoding="unicode"), tuple(missing)


def check_meshes(urdf_path: str | Path) -> tuple[str, ...]:
    """The URDF's visual meshes that are missing or cannot be read (each warned about once, as
    :func:`load_visual_model` will replace them); call it before a long run to see them first.
    """
    return resolved_urdf(urdf_path)[1]


def load_visual_model(model: pin.Model, urdf_path: str | Path) -> VisualModel:
    """Pinocchio's visual geometry of ``model`` from its URDF, meshes resolved (see module).

    Args:
        model: the arm's Pinocchio model (built from the same URDF).
        urdf_path: the URDF file.

    Returns:
        :class:`VisualModel` (geometry model, missing mesh names). Mesh vertices are in m,
        already multiplied by the URDF's ``scale``.

    Raises:
        ValueError: the URDF cannot be read.
    """
    text, missing = resolved_urdf(urdf_path)
    gm = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
    return VisualModel(gm, missing)


def triangle_mesh(geometry) -> mg.TriangularMeshGeometry | None:
    """Meshcat's indexed triangle mesh (float32 vertices in m, uint32 faces) of a coal BVH
    model, or ``None`` for anything else (primitives go through Pinocchio's own loader).

    Binary vertices and faces are about a quarter of the Collada text Pinocchio's visualizer
    embeds, and they render fully (some Collada files lose parts in three.js's loader).
    """
    if not isinstance(geometry, coal.BVHModelBase) or geometry.num_tris == 0:
        return None
    vertices = np.asarray(geometry.vertices(), dtype=np.float32)
    faces = np.empty((geometry.num_tris, 3), dtype=np.uint32)
    for k in range(geometry.num_tris):
        tri = geometry.tri_indices(k)
        faces[k] = (tri[0], tri[1], tri[2])
    return mg.TriangularMeshGeometry(vertices, faces)
