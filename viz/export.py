"""``viz.animate``: a self-contained Meshcat HTML page of several solvers' runs."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from pathlib import Path

import meshcat
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from singav.viz import _data
from singav.viz._scene import OfflineWindow, SceneRun, build_scene

from singav.params import preset

#: Paper thresholds (k1 [m], k2 [m], k3 = sin(theta5) [1]), from the "paper" damping preset.
PAPER_EPSILON = preset("paper").eps
#: Upper bound on the page size (bytes); the frame rate is lowered to stay below it.
MAX_HTML_BYTES = 19_000_000


def visual_model(arm) -> pin.GeometryModel:
    """The arm's visual geometry, loaded from its URDF (``arm.urdf_path``)."""
    return pin.buildGeomFromUrdf(arm.model, str(arm.urdf_path), pin.GeometryType.VISUAL)


def prepare(arm, t: ArrayLike, runs: Mapping[str, ArrayLike], desired: ArrayLike | None,
            epsilon: ArrayLike, fps: float, spacing: float | None, warn_ratio: float):
    """Check the inputs and evaluate everything the scene shows.

    Returns (geometry model, scene runs, desired positions at the frames or None, desired,
    epsilon, frame times).
    """
    t = _data.check_times(t)
    qs = _data.check_runs(runs, len(t))
    desired = _data.check_desired(desired, len(t))
    epsilon = _data.check_epsilon(epsilon)
    fps = _data.check_positive(fps, "fps")
    warn_ratio = _data.check_positive(warn_ratio, "warn_ratio")
    if warn_ratio <= 1.0:
        raise ValueError(f"warn_ratio must be > 1, got {warn_ratio!r}")
    if spacing is not None:
        spacing = float(spacing)
        if not np.isfinite(spacing) or spacing < 0.0:
            raise ValueError(f"spacing must be finite and >= 0 (m), got {spacing!r}")
    ts = _data.frame_times(t, fps)
    gm = visual_model(arm)
    names = list(qs)
    nodes = _data.node_names(names)
    frames = [_data.run_frames(arm, gm, qs[n], _data.resample(t, qs[n], ts)) for n in names]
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
    return gm, scene_runs, desired_frames, desired, epsilon, ts


def populate(vis: meshcat.Visualizer, arm, t, runs, desired, epsilon, fps, spacing,
             warn_ratio, play: bool, repetitions: int) -> np.ndarray:
    """Build the scene and its animation in ``vis``; returns the frame times (s)."""
    gm, scene_runs, desired_frames, desired, eps, ts = prepare(
        arm, t, runs, desired, epsilon, fps, spacing, warn_ratio)
    anim = build_scene(vis, arm, gm, scene_runs, desired_frames, desired, eps, warn_ratio,
                       fps, len(ts))
    vis.set_animation(anim, play=play, repetitions=repetitions)
    return ts


def animate(
    arm,
    t: ArrayLike,
    runs: Mapping[str, ArrayLike],
    *,
    desired: ArrayLike | None = None,
    epsilon: ArrayLike = PAPER_EPSILON,
    out: str | Path | None = None,
    fps: float = 30.0,
    spacing: float | None = None,
    warn_ratio: float = 10.0,
    play: bool = True,
    repetitions: int = 1,
) -> str | Path:
    """Write a self-contained Meshcat page animating the runs of several solvers.

    One arm per solver stands side by side along y (``spacing`` apart), drawn from the URDF's
    primitive visual geometry; each shows its tool trace (a line in the solver's colour), the
    desired path (dark line) with the desired point moving along it, and spheres at the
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
        epsilon: region thresholds (eps1 [m], eps2 [m], eps3 [1]) for [k1, k2, k3].
        out: file to write (parent directories are created); ``None`` returns the HTML text.
        fps: animation frame rate (frames/s of animation time); t is resampled linearly. It is
            lowered (with a warning) if the page would exceed ~19 MB.
        spacing: distance (m) between neighbouring arms along y; ``None`` picks one from the
            motion's y extent; 0 overlays the arms (not recommended: they hide each other).
        warn_ratio: |k_i| / eps_i (> 1) from which a marker is fully green.
        play: start the animation when the page opens.
        repetitions: how many times it plays.

    Returns:
        The path written (``out`` given) or the page's HTML text (``out=None``).

    Raises:
        ValueError: bad shapes, t not strictly increasing, NaN/inf, bad epsilon/fps/spacing.
    """
    fps = _data.check_positive(fps, "fps")
    while True:
        vis = meshcat.Visualizer(window=OfflineWindow())
        populate(vis, arm, t, runs, desired, epsilon, fps, spacing, warn_ratio, play,
                 repetitions)
        html = vis.static_html()
        size = len(html.encode("utf-8"))
        if size <= MAX_HTML_BYTES or fps <= 1.0:
            break
        new_fps = max(1.0, fps * 0.9 * MAX_HTML_BYTES / size)
        warnings.warn(f"animation page would be {size / 1e6:.1f} MB at {fps:g} fps; "
                      f"using {new_fps:.3g} fps", stacklevel=2)
        fps = new_fps
    if out is None:
        return html
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(html, encoding="utf-8")
    return path
