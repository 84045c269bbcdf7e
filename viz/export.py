"""``viz.animate``: a self-contained Meshcat HTML page of several solvers' runs."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import meshcat
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from singav._deprecation import renamed_attribute, renamed_keyword
from singav.params import PAPER_EPS
from singav.viz import _data
from singav.viz._frames import FramePlan, plan_frames
from singav.viz._meshes import load_visual_model
from singav.viz._page import OfflineWindow
from singav.viz._scene import SceneRun, build_scene

#: Upper bound on the page size (bytes); the frame rate is lowered to stay below it.
MAX_HTML_BYTES = 19_000_000
#: Lowest coarse frame rate (1/s) the page size control goes down to.
MIN_FPS = 1.0


def visual_model(arm) -> pin.GeometryModel:
    """The arm's visual geometry from its URDF (``arm.urdf_path``), meshes found wherever they
    live (URDF folder and parents, ``ROS_PACKAGE_PATH``, example-robot-data) and stand-ins for
    missing ones, with a warning naming each (see :mod:`viz._meshes`).
    """
    return load_visual_model(arm.model, arm.urdf_path).geom_model


class Inputs(NamedTuple):
    """Checked inputs of an animation and what does not depend on the frame rate.

    t: (N,) s. runs: {name: (N, 6) rad}. desired: (N, 3) m or None. eps: (3,) m, m, 1.
    spacing: m or None. warn_ratio: > 1. geom_model: the arm's visual geometry.
    factors: {name: (N, 3) [k1 (m), k2 (m), k3] at every sample, or None}.
    """

    t: np.ndarray
    runs: dict[str, np.ndarray]
    desired: np.ndarray | None
    eps: np.ndarray
    spacing: float | None
    warn_ratio: float
    geom_model: pin.GeometryModel
    factors: dict[str, np.ndarray | None]


class Prepared(NamedTuple):
    """Everything the scene shows at one choice of frames (see :func:`prepare`)."""

    geom_model: pin.GeometryModel
    runs: list[SceneRun]
    desired_frames: np.ndarray | None
    desired: np.ndarray | None
    eps: np.ndarray
    plan: FramePlan


def check_inputs(arm, t: ArrayLike, runs: Mapping[str, ArrayLike], desired: ArrayLike | None,
                 eps: ArrayLike, spacing: float | None, warn_ratio: float) -> Inputs:
    """Check the inputs (ValueError naming the bad one), load the geometry, compute the
    factors at every sample.
    """
    t = _data.check_times(t)
    qs = _data.check_runs(runs, len(t), getattr(arm, "n_joints", 6))
    desired = _data.check_desired(desired, len(t))
    # an arm without a family has no factors: its one threshold (σ6) or the three the command
    # line passes are accepted, and not used
    served = getattr(arm, "family", True) is not None
    eps = _data.check_eps(eps, 3 if served or np.size(eps) == 3 else 1)
    warn_ratio = _data.check_positive(warn_ratio, "warn_ratio")
    if warn_ratio <= 1.0:
        raise ValueError(f"warn_ratio must be > 1, got {warn_ratio!r}")
    if spacing is not None:
        spacing = float(spacing)
        if not np.isfinite(spacing) or spacing < 0.0:
            raise ValueError(f"spacing must be finite and >= 0 (m), got {spacing!r}")
    factors = {n: _data.sample_factors(arm, q) for n, q in qs.items()}
    return Inputs(t, qs, desired, eps, spacing, warn_ratio, visual_model(arm), factors)


def prepare(arm, inputs: Inputs, fps: float) -> Prepared:
    """Choose the frames (:func:`viz._frames.plan_frames` at coarse rate ``fps``) and evaluate
    everything the scene shows at them.
    """
    fps = _data.check_positive(fps, "fps")
    t, qs, desired, gm = inputs.t, inputs.runs, inputs.desired, inputs.geom_model
    plan = plan_frames(t, inputs.factors, inputs.eps, fps)
    ts = plan.times
    names = list(qs)
    nodes = _data.node_names(names)
    frames = [_data.run_frames(arm, gm, qs[n], _data.resample(t, qs[n], ts)) for n in names]
    spacing = inputs.spacing
    if spacing is None:  # side by side: the y extent of the motion plus a margin
        ys = np.concatenate([np.concatenate([f.markers[:, :, 1].ravel(), f.trace[:, 1]])
                             for f in frames])
        if desired is not None:
            ys = np.concatenate([ys, desired[:, 1]])
        spacing = max(float(np.ptp(ys)) + 0.45, 0.8)
    offsets = (np.arange(len(names)) - 0.5 * (len(names) - 1)) * spacing
    scene_runs = [SceneRun(n, nd, float(o), f)
                  for n, nd, o, f in zip(names, nodes, offsets, frames, strict=True)]
    desired_frames = _data.resample(t, desired, ts) if desired is not None else None
    return Prepared(gm, scene_runs, desired_frames, desired, inputs.eps, plan)


def populate(vis: meshcat.Visualizer, arm, inputs: Inputs, fps: float, play: bool,
             repetitions: int) -> FramePlan:
    """Build the scene and its animation in ``vis``; returns the frames shown."""
    p = prepare(arm, inputs, fps)
    anim = build_scene(vis, arm, p.geom_model, p.runs, p.desired_frames, p.desired, p.eps,
                       inputs.warn_ratio, p.plan.times)
    vis.set_animation(anim, play=play, repetitions=repetitions)
    return p.plan


def animate(
    arm,
    t: ArrayLike,
    runs: Mapping[str, ArrayLike],
    *,
    desired: ArrayLike | None = None,
    eps: ArrayLike | None = None,
    out: str | Path | None = None,
    fps: float = 30.0,
    spacing: float | None = None,
    warn_ratio: float = 10.0,
    play: bool = True,
    repetitions: int = 1,
    epsilon: ArrayLike | None = None,
) -> str | Path:
    """Write a self-contained Meshcat page animating the runs of several solvers.

    One arm per solver stands side by side along y (``spacing`` apart), drawn from the URDF's
    visual geometry (meshes or primitives; a mesh not found is replaced by a stand-in with a
    warning, see :func:`visual_model`); each shows its tool trace (a line in the solver's
    colour), the desired path (dark line) with the desired point moving along it, spheres at the
    shoulder (joint 2), elbow (joint 3) and wrist centre (joint 5) whose colour tells how close
    the arm is to each singular region: pure red inside (|k_i| <= eps_i), orange just outside,
    through yellow, to green at |k_i| >= warn_ratio * eps_i (log scale). A label over each arm
    names the active region(s). The page needs no server: open it from disk in a browser.
    The animation plays once when the page opens (Meshcat's "Animations" panel replays,
    pauses and scrubs it); animation time = t - t[0].

    Args:
        arm: a :class:`singav.Arm` (its ``model``, ``urdf_path``, ``factors``).
        t: (N,) sample times (s), strictly increasing.
        runs: {solver name: Q (N, 6) joint angles (rad)}, the closed-loop runs along one path.
        desired: (N, 3) desired tool positions (m) in the base frame, or ``None``.
        eps: region thresholds (eps1 [m], eps2 [m], eps3 [1]) for [k1, k2, k3]: pass those of
            the damping that produced the runs; default (``None``) the arm's ``default``
            preset's, the damping of ``SeparationSolver(arm)`` (:func:`viz._data.default_eps`).
        out: file to write (parent directories are created); ``None`` returns the HTML text.
        fps: coarse frame rate (frames/s of animation time) outside the singular regions;
            inside each region visited, frames at 4x this rate, at least 12 per visit (see
            :mod:`viz._frames`); t is resampled linearly. It is lowered (with a warning) if the
            page would exceed ~19 MB.
        spacing: distance (m) between neighbouring arms along y; ``None`` picks one from the
            motion's y extent; 0 overlays the arms (not recommended: they hide each other).
        warn_ratio: |k_i| / eps_i (> 1) from which a marker is fully green.
        play: start the animation when the page opens.
        repetitions: how many times it plays.
        epsilon: the deprecated spelling of ``eps``.

    Returns:
        The path written (``out`` given) or the page's HTML text (``out=None``).

    Raises:
        ValueError: bad shapes, t not strictly increasing, NaN/inf, bad eps/fps/spacing.
    """
    eps = renamed_keyword(eps, epsilon, "epsilon", "eps", "animate")
    if eps is None:
        eps = _data.default_eps(arm)
    fps = _data.check_positive(fps, "fps")
    inputs = check_inputs(arm, t, runs, desired, eps, spacing, warn_ratio)
    while True:
        vis = meshcat.Visualizer(window=OfflineWindow())
        populate(vis, arm, inputs, fps, play, repetitions)
        html = vis.static_html()
        size = len(html.encode("utf-8"))
        if size <= MAX_HTML_BYTES or fps <= MIN_FPS:
            break
        new_fps = max(MIN_FPS, fps * 0.9 * MAX_HTML_BYTES / size)
        warnings.warn(f"animation page would be {size / 1e6:.1f} MB at {fps:g} fps; "
                      f"using {new_fps:.3g} fps outside the singular regions", stacklevel=2)
        fps = new_fps
    if out is None:
        return html
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(html, encoding="utf-8")
    return path


def __getattr__(name: str) -> Any:
    return renamed_attribute(__name__, name,
                             {"PAPER_EPSILON": ("singav.params.PAPER_EPS", PAPER_EPS)})
