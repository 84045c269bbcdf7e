"""viz._meshes: mesh files of any URDF found (relative, package:// through the URDF's parents,
ROS_PACKAGE_PATH, example-robot-data) and stand-ins for missing ones, never a crash."""

from __future__ import annotations

import warnings
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

import singav
from singav import viz
from singav.viz import _meshes

# A tetrahedron with extents (0.1, 0.2, 0.3) m: vertices at the origin and on the axes.
TETRA = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.3]])
TETRA_FACES = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
LINK_OFFSET = np.array([0.0, 0.0, 0.4])  # m: joint 2's origin in link1


def write_stl(path: Path) -> Path:
    """ASCII STL of :data:`TETRA`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["solid tetra"]
    for f in TETRA_FACES:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {v[0]} {v[1]} {v[2]}" for v in TETRA[list(f)]]
        lines += ["endloop", "endfacet"]
    path.write_text("\n".join(lines + ["endsolid tetra"]) + "\n")
    return path


def write_urdf(path: Path, mesh1: str, mesh2: str | None = None, collision1: str = "",
               scale: str = "1 1 1") -> Path:
    """Two revolute links; link1's visual is ``mesh1`` (scaled), link2's ``mesh2`` (or a box)."""
    vis2 = (f'<mesh filename="{mesh2}"/>' if mesh2 is not None
            else '<box size="0.02 0.02 0.02"/>')
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"""<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <link name="link1">
    <visual><origin xyz="0 0 0.01"/><geometry><mesh filename="{mesh1}" scale="{scale}"/>
      </geometry></visual>
    {collision1}
  </link>
  <link name="link2">
    <visual><geometry>{vis2}</geometry></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="{' '.join(map(str, LINK_OFFSET))}"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
""")
    return path


def load(urdf: Path) -> _meshes.VisualModel:
    return _meshes.load_visual_model(pin.buildModelFromUrdf(str(urdf)), urdf)


def vertices(go: pin.GeometryObject) -> np.ndarray:
    return np.asarray(go.geometry.vertices())


def test_relative_mesh_is_found_next_to_the_urdf_and_scaled(tmp_path):
    stl = write_stl(tmp_path / "desc" / "meshes" / "tetra.stl")
    urdf = write_urdf(tmp_path / "desc" / "urdf" / "two.urdf", "../meshes/tetra.stl",
                      scale="2 1 0.5")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing is missing: no warning
        vm = load(urdf)
    assert vm.missing == ()
    go = vm.geom_model.geometryObjects[0]
    assert Path(go.meshPath) == stl.resolve()
    # Pinocchio scales the loaded vertices: the scene must not scale them again
    assert np.allclose(np.ptp(vertices(go), axis=0), [0.2, 0.2, 0.15], atol=1e-12)


def test_package_mesh_found_through_the_urdf_parents(tmp_path):
    stl = write_stl(tmp_path / "ws" / "mypkg" / "meshes" / "tetra.stl")
    urdf = write_urdf(tmp_path / "ws" / "mypkg" / "robots" / "two.urdf",
                      "package://mypkg/meshes/tetra.stl")
    vm = load(urdf)
    assert vm.missing == ()
    assert Path(vm.geom_model.geometryObjects[0].meshPath) == stl.resolve()


def test_package_mesh_found_through_ros_package_path(tmp_path, monkeypatch):
    stl = write_stl(tmp_path / "elsewhere" / "share" / "fakepkg" / "meshes" / "tetra.stl")
    urdf = write_urdf(tmp_path / "robot" / "two.urdf", "package://fakepkg/meshes/tetra.stl")
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    assert _meshes.resolve_mesh("package://fakepkg/meshes/tetra.stl", urdf) is None
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"/nonexistent:{tmp_path / 'elsewhere' / 'share'}")
    assert _meshes.resolve_mesh("package://fakepkg/meshes/tetra.stl", urdf) == stl.resolve()
    vm = load(urdf)
    assert vm.missing == ()
    assert np.allclose(np.ptp(vertices(vm.geom_model.geometryObjects[0]), axis=0),
                       [0.1, 0.2, 0.3], atol=1e-12)


def test_example_robot_data_mesh_found_from_anywhere(tmp_path):
    name = "package://example-robot-data/robots/kinova_description/meshes/base.dae"
    found = _meshes.resolve_mesh(name, tmp_path / "x.urdf")  # no parent holds the package
    assert found is not None and found.is_file()
    assert found.parts[-4:] == ("robots", "kinova_description", "meshes", "base.dae")


def test_missing_mesh_falls_back_to_the_collision_primitive(tmp_path):
    urdf = write_urdf(tmp_path / "two.urdf", "meshes/nowhere.stl", collision1=(
        '<collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/>'
        "</geometry></collision>"))
    with pytest.warns(UserWarning, match="nowhere.stl") as rec:
        vm = load(urdf)
    assert len([w for w in rec if "nowhere.stl" in str(w.message)]) == 1
    assert "collision" in str(rec[0].message)
    assert vm.missing == ("meshes/nowhere.stl",)
    go = vm.geom_model.geometryObjects[0]
    assert isinstance(go.geometry, coal.Cylinder)
    assert go.geometry.radius == pytest.approx(0.03) and go.geometry.halfLength == pytest.approx(
        0.2)
    assert np.allclose(go.placement.translation, [0.0, 0.0, 0.2], atol=1e-12)


def test_missing_mesh_falls_back_to_a_cylinder_along_the_link(tmp_path):
    # link1's mesh and its collision mesh are both missing; link2 (no child) too
    urdf = write_urdf(tmp_path / "two.urdf", "package://nopkg/a.stl", mesh2="missing/b.stl",
                      collision1=('<collision><geometry><mesh filename="package://nopkg/a.stl"/>'
                                  "</geometry></collision>"))
    with pytest.warns(UserWarning) as rec:
        vm = load(urdf)
    msgs = [str(w.message) for w in rec]
    assert sum("a.stl" in m for m in msgs) == 1 and sum("b.stl" in m for m in msgs) == 1
    assert vm.missing == ("package://nopkg/a.stl", "missing/b.stl")
    cyl, box = vm.geom_model.geometryObjects
    assert isinstance(cyl.geometry, coal.Cylinder)
    length = float(np.linalg.norm(LINK_OFFSET))
    assert 2 * cyl.geometry.halfLength == pytest.approx(length, abs=1e-12)
    # from the link's frame to the child joint: centre halfway, axis (local z) along it
    assert np.allclose(cyl.placement.translation, 0.5 * LINK_OFFSET, atol=1e-12)
    assert np.allclose(cyl.placement.rotation[:, 2], LINK_OFFSET / length, atol=1e-12)
    assert isinstance(box.geometry, coal.Box)
    assert np.allclose(2 * box.geometry.halfSide, _meshes.BOX_SIDE, atol=1e-12)


def test_same_missing_mesh_warns_once(tmp_path):
    urdf = write_urdf(tmp_path / "two.urdf", "gone.stl", mesh2="gone.stl")
    with pytest.warns(UserWarning) as rec:
        vm = load(urdf)
    assert sum("gone.stl" in str(w.message) for w in rec) == 1
    assert vm.missing == ("gone.stl",)
    assert len(vm.geom_model.geometryObjects) == 2


def test_bad_input_is_refused(tmp_path):
    with pytest.raises(ValueError, match="filename"):
        _meshes.resolve_mesh("", tmp_path / "x.urdf")
    with pytest.raises(ValueError, match="urdf_path"):
        _meshes.resolved_urdf(tmp_path / "absent.urdf")
    (tmp_path / "bad.urdf").write_text("<robot><link")
    with pytest.raises(ValueError, match="urdf_path"):
        _meshes.resolved_urdf(tmp_path / "bad.urdf")
    (tmp_path / "notrobot.urdf").write_text("<sdf/>")
    with pytest.raises(ValueError, match="<robot>"):
        _meshes.resolved_urdf(tmp_path / "notrobot.urdf")


@pytest.mark.parametrize("name", ["jaco2", "ur5"])
def test_example_robot_data_meshes_all_found_as_triangle_meshes(name):
    """The Kinova and UR meshes (package:// paths into example-robot-data) are all found."""
    arm = singav.load(name)
    vm = _meshes.load_visual_model(arm.model, arm.urdf_path)
    assert vm.missing == ()
    assert len(vm.geom_model.geometryObjects) > 6
    for go in vm.geom_model.geometryObjects:
        assert Path(go.meshPath).is_file()
        mesh = _meshes.triangle_mesh(go.geometry)
        assert mesh is not None and mesh.faces.shape == (go.geometry.num_tris, 3)
        assert mesh.faces.max() < mesh.vertices.shape[0]


def test_animate_an_arm_with_a_missing_mesh(paper6r, tmp_path):
    """paper6r with link 3's visual replaced by a missing mesh: a page, one warning."""
    text = Path(paper6r.urdf_path).read_text()
    import xml.etree.ElementTree as ET

    robot = ET.fromstring(text)
    links = [ln for ln in robot.findall("link") if ln.find("visual") is not None]
    geometry = links[3].find("visual").find("geometry")
    for child in list(geometry):
        geometry.remove(child)
    ET.SubElement(geometry, "mesh", filename="package://absent_pkg/meshes/link3.dae")
    urdf = tmp_path / "paper6r_missing.urdf"
    urdf.write_text(ET.tostring(robot, encoding="unicode"))
    arm = singav.Arm("paper6r-missing", pin.buildModelFromUrdf(str(urdf)), "tool", urdf,
                     family=paper6r.family)
    t = np.linspace(0.0, 1.0, 21)
    q = np.outer(t, [0.3, -0.2, 0.4, 0.1, 0.5, 0.2]) + np.array([0, -0.3, 0.6, 0, 0.8, 0])
    with pytest.warns(UserWarning, match="link3.dae") as rec:
        html = viz.animate(arm, t, {"a": q}, fps=5)
    assert sum("link3.dae" in str(w.message) for w in rec) == 1
    assert html.lstrip().startswith("<!DOCTYPE html>")


@pytest.mark.parametrize("content", ["garbage, not a mesh\n",
                                     "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                     "endloop\nendfacet\nendsolid\n"])
def test_a_mesh_that_exists_but_cannot_be_read_is_treated_as_missing(tmp_path, content):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "broken.stl").write_text(content)
    urdf = write_urdf(tmp_path / "two.urdf", "meshes/broken.stl")
    with pytest.warns(UserWarning, match=r"mesh 'meshes/broken.stl' cannot be read \(.*\); "
                                         r"shown instead: link 'link1': a cylinder") as rec:
        vm = load(urdf)
    assert len(rec) == 1 and "From file" not in str(rec[0].message)  # no C++ text
    assert vm.missing == ("meshes/broken.stl",)
    assert isinstance(vm.geom_model.geometryObjects[0].geometry, coal.Cylinder)
    with pytest.warns(UserWarning, match="cannot be read"):
        assert viz.check_meshes(urdf) == ("meshes/broken.stl",)


def test_compare_with_an_unreadable_mesh_warns_before_the_simulation_and_writes_a_page(
        tmp_path):
    """A URDF arm whose mesh file is malformed: the warning comes before the progress bar,
    and the run writes its animation with a stand-in (it used to abort at the very end)."""
    import subprocess
    import sys
    import xml.etree.ElementTree as ET

    from singav.arms.files import urdf_dir
    from singav.experiments import scenarios

    robot = ET.fromstring((urdf_dir() / "puma560.urdf").read_text())
    link = [ln for ln in robot.findall("link") if ln.find("visual") is not None][2]
    geometry = link.find("visual").find("geometry")
    for child in list(geometry):
        geometry.remove(child)
    ET.SubElement(geometry, "mesh", filename="broken.dae")
    (tmp_path / "broken.dae").write_text("<COLLADA><broken")
    urdf = tmp_path / "puma.urdf"
    urdf.write_text(ET.tostring(robot, encoding="unicode"))
    sc = scenarios.get("puma-wrist-elbow")
    spec = tmp_path / "s.toml"
    spec.write_text(f'urdf = "{urdf}"\ntool_frame = "tool"\nx0 = {sc.x0.tolist()}\n'
                    f"xe = {sc.xe.tolist()}\ntf = 2.0\nts = 0.5\ndt = 0.001\n"
                    f"q0 = {sc.q0.tolist()}\n")
    r = subprocess.run([sys.executable, "-m", "singav.cli", "compare", "--scenario", str(spec),
                        "--out", str(tmp_path / "out"), "--solvers", "sep-edr", "--workers",
                        "1"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    warn_at = r.stderr.index("broken.dae' cannot be read")
    assert warn_at < r.stderr.index("solvers x modes")  # before the simulation
    assert (tmp_path / "out" / "animation.html").stat().st_size > 10_000
