"""Benchmark paths of the fronts study (``singav pareto``): short seeded paths around each event.

singav's own benchmark, not the paper's. Per arm and per singularity kind (shoulder k1, elbow
k2, wrist k3) the paths are built around one seeded singular configuration q* (random within
the joint limits, the other factors clear of zero; the same construction as ``singav stats``,
:mod:`singav.experiments.random_lines`):

* ``through``: a line through q* (:func:`~singav.experiments.paths.line_through`; the elbow's
  ends there, at the stretched elbow);
* ``miss-…``: near misses, min |k| = δ for δ in :data:`MISSES` (units of the factor: m for k1
  and k2, 1 for k3), each validated on the tracked path (every sample: the measured min |k|
  not below δ and above it by no more than :data:`MISS_RTOL` or the 1 ms sampling explains,
  :func:`miss_ok`; at δ = 1e-4 the wrist turns by about π within a few samples, and the
  sampled reference may switch between the two wrist branches of the same pose there);
* ``leaving``: a line that starts on q* (t* = 0; the elbow's: the through line reversed);

plus, per arm, ``unreachable`` (the elbow's through line continued 25 % beyond the stretched
elbow: the target leaves the workspace; closed loop only) and ``teleop`` (a twist stream,
:mod:`singav.experiments.teleop`: the wrist line's twist at keyframes every 0.1 s with seeded
operator jitter). Paths last :data:`TF` s at 1 kHz (:data:`~singav.experiments.trajectory.DT`).
Measurement noise (:data:`NOISE`) is the closed-loop variant of the near misses.

The paths are data: each is a :class:`~singav.experiments.scenarios.Scenario` (poses, timing,
start configuration, a stream's keyframes), stored for the default seed in
``singav/data/pareto_paths.json`` and rebuilt by :func:`build_paths` (``python -m
singav.experiments.bench_paths --write`` rewrites the file); :func:`paths` returns the stored
ones for their seed and builds the others.

Singular windows (the same for every method): the samples of a path with |k_j| ≤
:data:`WINDOW` (units of the factor) for the path's factor j.
"""

from __future__ import annotations

import json
import math
import sys
from functools import cache
from importlib import resources
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav.arms.arm import Arm
from singav.arms.catalogue import load
from singav.exceptions import UnreachablePose
from singav.experiments.paths import line_through
from singav.experiments.random_lines import _singular_q
from singav.experiments.scenarios import Scenario
from singav.experiments.trajectory import DT, StraightLine, Trajectory

Array = NDArray[np.float64]

#: The singularity kinds, in the order of the factors k1, k2, k3.
KINDS = ("shoulder", "elbow", "wrist")
#: Near-miss distances (units of the factor: m for k1, k2; 1 for k3 = sin θ5).
MISSES = (1e-2, 1e-3, 1e-4)
#: Duration and acceleration time (s) of every line.
TF, TS = 2.0, 0.5
#: Half-width of the singular windows (units of the factor), the same for every method.
WINDOW = 0.05
#: Measurement noise of the noisy closed-loop variants: position (m), orientation (rad).
NOISE = (2e-5, 2e-4)
#: Allowed relative deviation of the measured min |k| from the wanted δ.
MISS_RTOL = 0.1
#: How far (share of the line) the unreachable target goes beyond the stretched elbow.
BEYOND = 0.25
#: Keyframe spacing (s) and relative jitter of the teleoperation stream.
KNOT_DT, JITTER = 0.1, 0.1
#: The arms of the default study.
ARMS = ("paper6r", "puma560", "jaco2", "ur5")
#: The default seed (the stored paths).
SEED = 0
_DATA = "pareto_paths.json"
_ATTEMPTS = 60


class BenchPath(NamedTuple):
    """One benchmark path.

    Attributes:
        name: e.g. ``"wrist-miss-1e-03"``, ``"elbow-through"``, ``"unreachable"``.
        kind: ``"shoulder"``, ``"elbow"``, ``"wrist"``, ``"unreachable"`` or ``"teleop"``.
        label: ``"through"``, ``"miss"``, ``"leaving"``, ``"unreachable"`` or ``"teleop"``.
        factor: index j of the factor of the event (0, 1, 2 for k1, k2, k3).
        miss: the wanted min |k_j| (units of the factor; 0 for through and leaving).
        scenario: poses, timing and start configuration (``scenario.path()``, ``.q0``).
        measured_miss: min |k_j| over the samples of the tracked path (None: no tracked path).
        noisy: whether the closed loop also runs with measurement noise (:data:`NOISE`).
    """

    name: str
    kind: str
    label: str
    factor: int
    miss: float
    scenario: Scenario
    measured_miss: float | None
    noisy: bool


class Tracked(NamedTuple):
    """A benchmark path with its reference: the sampled trajectory, the IK joint path Q (N, 6)
    rad, the factors K (N, 3), the window mask (N,), the Jacobians J (N, 6, 6) (None for the
    unreachable path, which has no joint path beyond the workspace).
    """

    path: BenchPath
    traj: Trajectory | None
    Q: Array | None
    K: Array | None
    window: NDArray[np.bool_] | None
    J: Array | None


def _scenario(arm: Arm, name: str, line: StraightLine, q0: Array, what: str, seed: int,
              stream: dict[str, Any] | None = None) -> Scenario:
    return Scenario(f"pareto-{arm.name}-{name}", arm.name, line.x0, line.xe, line.tf, line.ts,
                    DT, np.asarray(q0, float), what,
                    f"generated: singav.experiments.bench_paths.build_paths(seed={seed})", {},
                    {}, stream)


def _track(arm: Arm, sc: Scenario) -> tuple[Trajectory, Array, Array]:
    traj, Q = sc.track(arm)
    K = np.array([arm.factors(q) for q in Q])
    return traj, Q, K


def _valid(arm: Arm, sc: Scenario, j: int, miss: float | None) -> float | None:
    """The measured min |k_j| of the tracked path if it is valid (trackable within the joint
    limits, a near miss's sampled minimum :func:`miss_ok`), else None.
    """
    try:
        _, Q, K = _track(arm, sc)
    except (UnreachablePose, ValueError):
        return None
    if not (np.all(Q >= arm.q_min) and np.all(Q <= arm.q_max)):
        return None
    got = float(np.abs(K[:, j]).min())
    if miss is not None and miss > 0.0 and not miss_ok(K[:, j], miss):
        return None
    return got


def miss_ok(k: Array, miss: float) -> bool:
    """Whether the sampled factor ``k`` (N,) has the wanted minimum |k| = ``miss``: not below
    it (to 1e-3 relative), and above it by no more than :data:`MISS_RTOL` or than sampling
    explains (the minimum between two samples: hypot(miss, half the factor's change over the
    samples next to the sampled minimum)).
    """
    a = np.abs(k)
    i = int(np.argmin(a))
    step = max(abs(float(a[min(i + 1, len(a) - 1)] - a[i])), abs(float(a[i] - a[max(i - 1, 0)])))
    hi = max(miss * (1.0 + MISS_RTOL), math.hypot(miss, step) * (1.0 + 1e-3))
    return bool(miss * (1.0 - 1e-3) <= a[i] <= hi)


def _kind_paths(arm: Arm, kind: str, rng: np.random.Generator, seed: int) -> list[BenchPath]:
    """Through, near misses and leaving around one singular configuration of ``kind``."""
    j = KINDS.index(kind)
    for _ in range(_ATTEMPTS):
        try:
            qs = _singular_q(arm, kind, rng)
        except RuntimeError:
            break
        out: list[BenchPath] = []
        try:
            for miss in (0.0, *MISSES):
                sl = line_through(arm, qs, miss=miss, tf=TF, ts=TS)
                label = "through" if miss == 0.0 else "miss"
                name = f"{kind}-through" if miss == 0.0 else f"{kind}-miss-{miss:.0e}"
                sc = _scenario(arm, name, sl.line, sl.q0, f"{label} {kind} (delta {miss:g})",
                               seed)
                got = _valid(arm, sc, j, miss)
                if got is None:
                    raise ValueError(name)
                out.append(BenchPath(name, kind, label, j, miss, sc, got, miss == MISSES[1]))
            out.append(_leaving(arm, qs, kind, out[0], seed))
        except (ValueError, UnreachablePose):
            continue
        return out
    raise ValueError(f"{arm.name}: no valid {kind} benchmark paths in {_ATTEMPTS} attempts")


def _leaving(arm: Arm, qs: Array, kind: str, through: BenchPath, seed: int) -> BenchPath:
    """The path that starts on the singular configuration ``qs``."""
    j = KINDS.index(kind)
    if kind == "elbow":  # the through line ends at q*: run it backwards
        ln = through.scenario.line()
        line, q0 = StraightLine(ln.xe, ln.x0, ln.tf, ln.ts), qs
    else:
        sl = line_through(arm, qs, tf=TF, ts=TS, t_star=0.0)
        line, q0 = sl.line, sl.q0
    sc = _scenario(arm, f"{kind}-leaving", line, q0, f"leaving a {kind} singular configuration",
                   seed)
    got = _valid(arm, sc, j, 0.0)
    if got is None:
        raise ValueError(f"{kind}-leaving")
    return BenchPath(f"{kind}-leaving", kind, "leaving", j, 0.0, sc, got, False)


def _unreachable(arm: Arm, elbow_through: BenchPath, seed: int) -> BenchPath:
    """The elbow's through line continued :data:`BEYOND` past the stretched elbow."""
    ln = elbow_through.scenario.line()
    line = StraightLine(ln.x0, ln.x0 + (1.0 + BEYOND) * (ln.xe - ln.x0), ln.tf, ln.ts)
    sc = _scenario(arm, "unreachable", line, elbow_through.scenario.q0,
                   f"target {BEYOND:.0%} beyond the stretched elbow", seed)
    return BenchPath("unreachable", "unreachable", "unreachable", 1, 0.0, sc, None, False)


def _teleop(arm: Arm, wrist_through: BenchPath, rng: np.random.Generator,
            seed: int) -> BenchPath:
    """A twist stream: the wrist line's twist at keyframes, with seeded jitter."""
    ln = wrist_through.scenario.line()
    knots = np.arange(0.0, TF + KNOT_DT / 2, KNOT_DT)
    base = ln.at(knots).twist
    scale = np.abs(base).max(axis=0)
    for _ in range(_ATTEMPTS):
        tw = base + JITTER * scale * rng.standard_normal(base.shape)
        tw[0] = 0.0  # the stream starts at rest
        stream = {"knots_s": knots.tolist(), "twists": tw.tolist()}
        sc = _scenario(arm, "teleop", ln, wrist_through.scenario.q0,
                       "teleoperation stream near the wrist singularity", seed, stream)
        got = _valid(arm, sc, 2, None)
        if got is not None:
            return BenchPath("teleop", "teleop", "teleop", 2, 0.0, sc, got, True)
    raise ValueError(f"{arm.name}: no trackable teleoperation stream in {_ATTEMPTS} draws")


def build_paths(arm: Arm, seed: int = SEED) -> list[BenchPath]:
    """Every benchmark path of ``arm`` for ``seed`` (module docstring); deterministic.

    Raises:
        ValueError: if a kind has no valid paths within the joint limits (named).
    """
    out: list[BenchPath] = []
    for i, kind in enumerate(KINDS):
        out += _kind_paths(arm, kind, np.random.default_rng([seed, i]), seed)
    by_name = {p.name: p for p in out}
    out.append(_unreachable(arm, by_name["elbow-through"], seed))
    out.append(_teleop(arm, by_name["wrist-through"], np.random.default_rng([seed, 3]), seed))
    return out


def _to_json(p: BenchPath) -> dict[str, Any]:
    sc = p.scenario
    return {"name": p.name, "kind": p.kind, "label": p.label, "factor": p.factor,
            "miss": p.miss, "measured_miss": p.measured_miss, "noisy": p.noisy,
            "x0": sc.x0.tolist(), "xe": sc.xe.tolist(), "tf": sc.tf, "ts": sc.ts,
            "q0": sc.q0.tolist(), "description": sc.description, "provenance": sc.provenance,
            "stream": sc.stream}


def _from_json(robot: str, e: dict[str, Any]) -> BenchPath:
    sc = Scenario(f"pareto-{robot}-{e['name']}", robot, np.array(e["x0"]), np.array(e["xe"]),
                  float(e["tf"]), float(e["ts"]), DT, np.array(e["q0"]), e["description"],
                  e["provenance"], {}, {}, e["stream"])
    return BenchPath(e["name"], e["kind"], e["label"], int(e["factor"]), float(e["miss"]), sc,
                     e["measured_miss"], bool(e["noisy"]))


@cache
def _stored() -> dict[str, Any]:
    return json.loads(resources.files("singav.data").joinpath(_DATA).read_text())


def paths(robot: str, seed: int = SEED) -> list[BenchPath]:
    """The benchmark paths of ``robot`` for ``seed``: the stored ones for the stored seed,
    else built (:func:`build_paths`, seconds to a minute per arm).
    """
    data = _stored()
    if seed == data["seed"] and robot in data["arms"]:
        return [_from_json(robot, e) for e in data["arms"][robot]]
    return build_paths(load(robot), seed)


def track(arm: Arm, p: BenchPath) -> Tracked:
    """The reference of ``p`` on ``arm``: trajectory, IK joint path, factors, window and
    Jacobians (all None for the unreachable path).
    """
    if p.label == "unreachable":
        return Tracked(p, None, None, None, None, None)
    traj, Q, K = _track(arm, p.scenario)
    J = np.array([arm.jacobian(q) for q in Q])
    return Tracked(p, traj, Q, K, np.abs(K[:, p.factor]) <= WINDOW, J)


@cache
def tracked(robot: str, seed: int, name: str) -> Tracked:
    """The reference (:func:`track`) of the path ``name`` of ``robot`` for ``seed``, computed
    once per process (the tracking is deterministic; ``tracked.cache_clear()`` recomputes).

    Raises:
        ValueError: for an unknown path name.
    """
    for p in paths(robot, seed):
        if p.name == name:
            return track(load(robot), p)
    raise ValueError(f"{robot}: no benchmark path {name!r}")


def _main(argv: list[str]) -> int:  # pragma: no cover - maintenance entry point
    data = {"seed": SEED, "window": WINDOW, "misses": list(MISSES), "tf": TF, "ts": TS,
            "arms": {r: [_to_json(p) for p in build_paths(load(r), SEED)] for r in ARMS}}
    text = json.dumps(data, indent=1) + "\n"
    if "--write" in argv:
        target = resources.files("singav.data").joinpath(_DATA)
        with resources.as_file(target) as f:
            f.write_text(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_main(sys.argv[1:]))


__all__ = ["ARMS", "KINDS", "MISSES", "NOISE", "WINDOW", "BenchPath", "Tracked", "build_paths",
           "paths", "track", "tracked"]
