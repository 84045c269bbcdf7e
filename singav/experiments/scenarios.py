"""Named test paths: the paper's section 4.1 line (reconstructed) and scenarios it lacks.

Each scenario is a straight line in the eq. (4) pose coordinates x = (alpha, beta, gamma, Px,
Py, Pz) (rad, m) from ``x0`` to ``xe`` with the trapezoidal time scaling (tf, ts), sampled at
``dt``, and the initial joint configuration ``q0`` of the IK branch it is tracked on. The poses
are data (``singav/data/scenarios.json``), each with its provenance: the paper's x0, xe are
lost, so every pose here is *reconstructed* by the construction described in the entry's
``construction`` field (``docs/scenarios.md``) and reproduced by
:func:`singav.experiments.reconstruct.reconstruct`.

Reproduce the stored poses (prints JSON; ``--write`` updates the data file)::

    singav scenarios --reconstruct [NAME ...] [--write]

(:mod:`singav.experiments.reconstruct`); random lines through singular configurations are in
:mod:`singav.experiments.random_lines`.
"""

from __future__ import annotations

import json
import math
import re
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
import tomllib
from numpy.typing import ArrayLike, NDArray

from singav import _validate, spatial
from singav.arms.arm import Arm
from singav.arms.catalogue import load, robots
from singav.arms.from_urdf import from_urdf
from singav.exceptions import UnreachablePose
from singav.experiments.teleop import stream_trajectory
from singav.experiments.trajectory import (
    StraightLine,
    Trajectory,
    track_ik,
    trapezoid,
)

Array = NDArray[np.float64]

_DATA = "scenarios.json"


class Scenario(NamedTuple):
    """A straight-line test path (see the module docstring). Units: rad, m, s.

    Attributes:
        name: the scenario's name.
        robot: a :func:`singav.load` name (a :class:`FileScenario` may name the arm of its
            URDF instead).
        x0, xe: the start and end poses (6,) in eq. (4) coordinates (rad, m).
        tf, ts, dt: duration, acceleration time and sampling step (s).
        q0: (6,) the start of the tracked IK branch (rad).
        description: one line on what the path does.
        provenance: where the poses come from: ``"reconstructed: ..."`` for every stored
            scenario (the paper's poses are lost; ``tests/experiments/test_scenarios.py``
            checks it), ``"generated: ..."`` for random lines
            (:mod:`singav.experiments.random_lines`), ``"user file: PATH"`` for a scenario
            file (:func:`load_file`).
        expected: the properties the path was built to have.
        construction: how it was built (a file scenario: its source, URDF and tool frame).
        stream: ``None`` for a straight line; for a teleoperation stream
            (:mod:`singav.experiments.teleop`) its keyframes ``{"knots_s": [...], "twists":
            [[v; w], ...]}``, integrated from the tool pose at q0 (x0 and xe are then the
            stream's first and last poses).
    """

    name: str
    robot: str
    x0: Array
    xe: Array
    tf: float
    ts: float
    dt: float
    q0: Array
    description: str
    provenance: str
    expected: dict[str, Any]
    construction: dict[str, Any]
    stream: dict[str, Any] | None = None

    def line(self) -> StraightLine:
        """The pose line (evaluate it at any time with ``.at(t)``).

        Raises:
            ValueError: for a teleoperation stream, which is no straight line (use
                :meth:`path`).
        """
        if self.stream is not None:
            raise ValueError(f"scenario {self.name!r} is a teleoperation stream, not a line: "
                             "use path() or trajectory()")
        return StraightLine(self.x0, self.xe, self.tf, self.ts)

    def path(self) -> StraightLine | Trajectory:
        """What the closed loop follows: the line, or the sampled stream."""
        return self.line() if self.stream is None else self.trajectory()

    def trajectory(self, dt: float | None = None) -> Trajectory:
        """The path sampled every ``dt`` (default: the scenario's own dt; a stream only at its
        own).
        """
        if self.stream is None:
            return self.line().sample(self.dt if dt is None else dt)
        if dt is not None and abs(dt - self.dt) > 1e-12:
            raise ValueError(f"a stream is sampled at its own dt = {self.dt} s")
        return _stream(self)

    def available(self) -> bool:
        """Whether singav can load the scenario's robot."""
        return self.robot in robots()

    def arm(self) -> Arm:
        """The scenario's robot (:func:`singav.load`)."""
        return load(self.robot)

    def track(self, arm: Arm | None = None, dt: float | None = None) -> tuple[Trajectory, Array]:
        """(trajectory, joint path) on the scenario's IK branch (:func:`track_ik` from q0)."""
        arm = self.arm() if arm is None else arm
        traj = self.trajectory(dt)
        return traj, track_ik(arm, traj, self.q0)


@cache
def _table() -> dict[str, Any]:
    return json.loads(resources.files("singav.data").joinpath(_DATA).read_text())


def _from_entry(name: str, e: dict[str, Any]) -> Scenario:
    return Scenario(name, e["robot"], np.array(e["x0"], float), np.array(e["xe"], float),
                    float(e["tf"]), float(e["ts"]), float(e["dt"]), np.array(e["q0"], float),
                    e["description"], e["provenance"], dict(e.get("expected", {})),
                    dict(e.get("construction", {})), e.get("stream"))


def _stream(sc: Scenario) -> Trajectory:
    """The sampled pose path of a stream scenario, from the tool pose at its q0."""
    assert sc.stream is not None
    start = sc.arm().fk(sc.q0)
    return stream_trajectory(start, sc.stream["knots_s"], sc.stream["twists"], sc.dt)


def names() -> list[str]:
    """Names of the stored scenarios."""
    return [k for k in _table() if not k.startswith("_")]


def get(name: str) -> Scenario:
    """The stored scenario ``name``.

    Raises:
        ValueError: for an unknown name, listing the known ones.
    """
    tab = _table()
    if name.startswith("_") or name not in tab:
        raise ValueError(f"unknown scenario {name!r}; known scenarios: {', '.join(names())}")
    return _from_entry(name, tab[name])



# --------------------------------------------------------------------------- scenario files
#: Keys of a scenario file (:func:`load_file`); ``robot`` or ``urdf`` + ``tool_frame``.
FILE_KEYS = {"name", "robot", "urdf", "tool_frame", "x0", "xe", "tf", "ts", "dt", "q0",
             "description"}


class FileScenario(Scenario):
    """A scenario read from a file (:func:`load_file`); its arm may come from a URDF, named in
    ``construction["urdf"]`` with the tool frame ``construction["tool_frame"]``.
    """

    __slots__ = ()

    def available(self) -> bool:
        """Whether singav can load the scenario's robot (or its URDF exists)."""
        if "urdf" in self.construction:
            return Path(self.construction["urdf"]).is_file()
        return super().available()

    def arm(self) -> Arm:
        """The scenario's robot: :func:`singav.load` or :func:`singav.from_urdf`."""
        if "urdf" in self.construction:
            return from_urdf(self.construction["urdf"], self.construction["tool_frame"],
                             name=self.robot)
        return super().arm()


def _vector6(path: Path, data: dict[str, Any], key: str) -> Array:
    v = data[key]
    ok = isinstance(v, list) and len(v) == 6 and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    try:
        arr = np.array([_validate.real_number(x, key) for x in v]) if ok else np.zeros(0)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if not ok or not np.all(np.isfinite(arr)):
        raise ValueError(f"{path}: {key!r} must be a list of 6 finite numbers, got "
                         f"{_short(v)}")
    return arr


def _short(v: object) -> str:
    """``repr(v)`` cut to 80 characters (a hostile file may hold anything)."""
    try:
        r = repr(v)
    except (ValueError, RecursionError):
        return f"<{type(v).__name__}>"
    return r if len(r) <= 80 else r[:77] + "..."


def _positive(path: Path, data: dict[str, Any], key: str) -> float:
    v = data[key]
    try:
        x = _validate.real_number(v, key) if isinstance(v, (int, float)) else math.nan
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if isinstance(v, bool) or not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{path}: {key!r} must be a finite number > 0 (s), got {_short(v)}")
    return x


def load_file(path: str | Path) -> Scenario:
    """A scenario from a JSON or TOML file (singav's own format, not the paper's).

    Keys: ``robot`` (a :func:`singav.load` name) or ``urdf`` (a path, relative to the file's
    folder) with ``tool_frame``; ``x0``, ``xe`` the start and end poses (alpha, beta, gamma
    Z-Y-X Euler angles in rad, Px, Py, Pz in m; eq. (4)); ``tf``, ``ts`` the trapezoid's
    duration and acceleration time (s), ``dt`` the sampling step (s, tf / dt an integer);
    optionally ``q0`` (6 joint angles, rad) the start of the tracked IK branch (default: the IK
    solution at x0 nearest q = 0), ``name`` (default: the file's stem) and ``description``.

    Raises:
        ValueError: naming the file and the key for a missing, unknown or invalid key, an
            unknown robot, a missing URDF, an x0 out of reach or a q0 that does not reach x0.
    """
    path = Path(path)
    data = _read_table(path)
    robot, construction = _file_arm(path, data)
    x0, xe = _vector6(path, data, "x0"), _vector6(path, data, "xe")
    tf, ts, dt = (_positive(path, data, k) for k in ("tf", "ts", "dt"))
    try:
        line = StraightLine(x0, xe, tf, ts)
        line.times(dt)
    except ValueError as exc:
        raise ValueError(f"{path}: 'tf', 'ts', 'dt': {exc}") from None
    sc = FileScenario(data.get("name", path.stem), robot, x0, xe, tf, ts, dt, np.zeros(6),
                      data.get("description", f"scenario file {path.name}"),
                      f"user file: {path}", {}, construction)
    return sc._replace(q0=_file_q0(path, data, sc.arm(), line, robot))


#: Largest scenario file read (bytes) and deepest nesting of brackets in it.
MAX_FILE_BYTES = 1 << 20
MAX_NESTING = 16


def _nesting(raw: bytes) -> int:
    """Deepest nesting of ``[``/``{`` outside strings (a bound before any parser recurses)."""
    depth = deepest = 0
    quote = None
    escaped = False
    for ch in raw.decode("utf-8", "replace"):
        if quote:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    return deepest


def _read_table(path: Path) -> dict[str, Any]:
    """The keys of a scenario file, checked for what :func:`load_file` needs of them."""
    if path.suffix not in (".json", ".toml"):
        raise ValueError(f"scenario file {path} must end in .json or .toml")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ValueError(f"scenario file {path} has {size} bytes, more than the "
                             f"{MAX_FILE_BYTES} a scenario needs")
        raw = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"scenario file {path} cannot be read: {exc.strerror or exc}") from None
    if _nesting(raw) > MAX_NESTING:
        raise ValueError(f"{path}: nested more than {MAX_NESTING} levels deep; a scenario file "
                         "is a flat table of keys")
    try:
        data = tomllib.loads(raw.decode()) if path.suffix == ".toml" else json.loads(raw)
    except (ValueError, UnicodeDecodeError, RecursionError) as exc:
        raise ValueError(f"{path}: not valid {path.suffix[1:].upper()}: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: must hold a table of keys, got {type(data).__name__}")
    unknown = sorted(set(data) - FILE_KEYS)
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {unknown}; known: {', '.join(sorted(FILE_KEYS))}")
    missing = [k for k in ("x0", "xe", "tf", "ts", "dt") if k not in data]
    if missing:
        raise ValueError(f"{path}: missing key(s) {missing}")
    for k in ("name", "robot", "urdf", "tool_frame", "description"):
        if k in data and not (isinstance(data[k], str) and data[k]):
            raise ValueError(f"{path}: {k!r} must be a non-empty string, got {data[k]!r}")
    if "name" in data and not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", data["name"]):
        raise ValueError(f"{path}: 'name' must be letters, digits, '.', '_' or '-' (it names "
                         f"the output folder), got {data['name']!r}")
    return data


def _file_arm(path: Path, data: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """(robot name, construction) of a scenario file: a named robot, or a URDF + tool frame."""
    if ("robot" in data) == ("urdf" in data):
        raise ValueError(f"{path}: give either 'robot' (a name) or 'urdf' (+ 'tool_frame')")
    construction: dict[str, Any] = {"source": str(path)}
    if "urdf" in data:
        if "tool_frame" not in data:
            raise ValueError(f"{path}: 'urdf' needs 'tool_frame' (the tool frame's name)")
        urdf = (path.parent / data["urdf"]).resolve()
        if not urdf.is_file():
            raise ValueError(f"{path}: 'urdf' {data['urdf']!r}: no file at {urdf}")
        construction.update(urdf=str(urdf), tool_frame=data["tool_frame"])
        return _urdf_robot_name(urdf), construction
    if "tool_frame" in data:
        raise ValueError(f"{path}: 'tool_frame' goes with 'urdf', not 'robot'")
    robot = data["robot"]
    if robot not in robots():
        raise ValueError(f"{path}: 'robot' {robot!r} unknown; known: {', '.join(robots())}")
    return robot, construction


def _urdf_robot_name(urdf: Path) -> str:
    """The robot's own name in a URDF (its ``<robot name=...>``, as :func:`singav.from_urdf`
    names the arm), else the file's stem; not the scenario's name.
    """
    try:
        for _, elem in ElementTree.iterparse(urdf, events=("start",)):
            return elem.get("name") or urdf.stem  # the root element
    except (ElementTree.ParseError, OSError):
        pass  # from_urdf names the fault when the arm is built
    return urdf.stem


def _file_q0(path: Path, data: dict[str, Any], arm: Arm, line: StraightLine,
             robot: str) -> Array:
    """The start of the tracked IK branch: the file's ``q0`` (checked to reach x0), else the
    IK solution at x0 nearest q = 0 within the limits.
    """
    pose = line.at(0.0).pose(0)
    if "q0" in data:
        q0 = _vector6(path, data, "q0")
        err = pin.log6(arm.fk(q0).actInv(pose)).vector
        if not np.all(np.abs(err) <= 1e-6):
            raise ValueError(f"{path}: 'q0' does not reach x0 (pose error "
                             f"{np.abs(err).max():.2e} m or rad > 1e-6)")
        return q0
    cands = arm.ik(pose)
    if len(cands) == 0:
        raise ValueError(f"{path}: 'x0' is out of reach of {robot}")
    try:
        return arm.nearest_solution(cands, np.zeros(6))
    except UnreachablePose as exc:
        raise ValueError(f"{path}: 'x0': no IK solution within the joint limits ({exc})"
                         ) from None


# --------------------------------------------------------------------------- shared helpers
def s_at(t: float, tf: float, ts: float) -> float:
    """Path parameter s ∈ [0, 1] of the trapezoid at time ``t`` (s)."""
    return float(trapezoid(np.array([t]), tf, ts).s[0])


def branch_start(arm: Arm, line: StraightLine, dt: float, t_star: float,
                q_star: ArrayLike) -> Array | None:
    """The IK solution at x0 whose tracked branch passes through ``q_star`` (joints 2, 3 and
    th1 mod π) at ``t_star``; ``None`` if none does. Prefers th5 > 0 at the start.
    """
    traj = line.sample(dt)
    i = int(np.argmin(np.abs(traj.t - t_star)))
    cands = arm.ik(traj.pose(0))
    cands = sorted(cands, key=lambda c: -c[4])
    for c in cands:
        try:
            c = arm.nearest_solution(c[None, :], np.zeros(6))
            Q = track_ik(arm, traj, c)
        except UnreachablePose:
            continue
        dq = spatial.wrap(Q[i, :3] - np.asarray(q_star)[:3])
        dq[0] = min(abs(dq[0]), abs(spatial.wrap(dq[0] + math.pi)))
        if np.max(np.abs(dq)) < 0.05:
            return c
    return None


def t_of_s(s: float, tf: float, ts: float) -> float:
    """Inverse of the trapezoid s(t)."""
    v = 1.0 / (tf - ts)
    a = v / ts
    if s < 0.5 * a * ts * ts:
        return math.sqrt(2.0 * s / a)
    if s > 1.0 - 0.5 * a * ts * ts:
        return tf - math.sqrt(2.0 * (1.0 - s) / a)
    return s / v + 0.5 * ts


def arm_q123(arm: Arm, positions: Array, q_ref: Array) -> Array:
    """Joints 1-3 (rad) reaching the wrist-centre ``positions`` (N, 3) (m) on the arm branch
    continuing ``q_ref`` (d6 = 0: the orientation does not move the wrist centre).
    """
    out = np.empty((len(positions), 3))
    prev = np.asarray(q_ref, float)[:3]
    for i, p in enumerate(positions):
        sols = arm.ik(pin.SE3(np.eye(3), p))
        if len(sols) == 0:
            raise UnreachablePose(f"{arm.name}: wrist centre {p} out of reach")
        prev = min(sols, key=lambda s: float(np.linalg.norm(spatial.wrap(s[:3] - prev))))[:3]
        out[i] = prev
    return out


def wrist_miss_axis(arm: Arm, line: StraightLine, s_star: float, q123: Array,
                     h: float = 1e-4) -> Array:
    """Unit axis (base frame) about which tilting the pose at s* moves z6 off z4 at right
    angles to their relative motion (singav's construction of a near miss, not the paper's).

    At a wrist-singular pose z6 = ±z4; along the line z6 turns with the path's angular velocity
    w_l = E(e) de/ds and z4 with the arm's w_3 = dq1/ds z1 + (dq2 + dq3)/ds z2 (per unit s).
    Their relative motion at s* is m = (w_l - w_3) × z4 (⊥ z4); a rotation of δ about m/|m|
    moves z6 by δ along ±z4 × m, perpendicular to both, so |z4 × z6| ≈ δ at its minimum s*.
    """
    x = line.x_at_s(np.array([s_star - h, s_star + h]))
    q_minus, q_plus = arm_q123(arm, x[:, 3:], q123)
    dq = (q_plus - q_minus) / (2.0 * h)
    Z = arm.jacobian(np.r_[q123, 0.0, 0.0, 0.0])[3:]  # the joint axes (angular rows)
    w3 = dq[0] * Z[:, 0] + (dq[1] + dq[2]) * Z[:, 1]
    e = line.x_at_s(s_star)[:3]
    wl = spatial.euler_rate_matrix(e) @ (line.xe[:3] - line.x0[:3])
    m = np.cross(wl - w3, Z[:, 3])
    n = float(np.linalg.norm(m))
    if n == 0.0:
        raise ValueError("the line does not move z6 relative to z4 at s*: no miss direction")
    return m / n


def tilted_line(line: StraightLine, s_star: float, axis: Array, delta: float) -> StraightLine:
    """``line`` with its Euler-angle part moved so that at s* it passes exp(δ axis) R(e(s*))
    (same Euler direction, same positions).
    """
    d = line.xe[:3] - line.x0[:3]
    R = spatial.rotation_zyx(line.x_at_s(s_star)[:3])
    e = spatial.euler_zyx(pin.exp3(delta * np.asarray(axis, float)) @ R)
    e = line.x_at_s(s_star)[:3] + spatial.wrap(e - line.x_at_s(s_star)[:3])
    return StraightLine(np.r_[e - s_star * d, line.x0[3:]],
                        np.r_[e + (1.0 - s_star) * d, line.xe[3:]], line.tf, line.ts)
