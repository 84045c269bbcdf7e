"""Which instants the animation shows: coarse outside the singular regions, fine inside them.

A page holds one keyframe per animated node and frame, so a long run at a uniform frame rate
either grows past the page budget or, at the low rate that fits, steps over a short region
(|k_i| <= eps_i) altogether. The frames are therefore (singav's own scheme, not the paper's):

* coarse: ``t[0] + j / fps`` up to ``t[-1]`` and ``t[-1]`` itself;
* inside every visit of a region (a maximal run of consecutive samples of one solver's run with
  |k_i| <= eps_i): samples at about ``REGION_FPS_FACTOR * fps``, at least
  ``MIN_REGION_FRAMES`` of them (every sample if the visit has fewer), always including the
  first and last samples inside;
* the samples just before entering and just after leaving, so that the markers turn red and the
  region label switches at the sampled border, not at the next coarse frame.

The frames are instants of the runs' own samples (inside) or linear interpolations between
samples (coarse), in s, strictly increasing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from singav.viz._data import REGIONS, Array, frame_times

#: Frames inside a region: this many times the coarse frame rate ...
REGION_FPS_FACTOR = 4.0
#: ... and at least this many frames per visit (or every sample of a shorter visit).
MIN_REGION_FRAMES = 12


class RegionVisit(NamedTuple):
    """One maximal stretch of samples of one run inside one singular region.

    run: the solver's name. region: "shoulder", "elbow" or "wrist" (factor k1, k2, k3).
    first, last: indices of its first and last samples (inclusive) into ``t``.
    t_in, t_out: their times (s).
    """

    run: str
    region: str
    first: int
    last: int
    t_in: float
    t_out: float


class FramePlan(NamedTuple):
    """Animation frames and the region visits they were chosen for.

    times: (F,) frame times (s), strictly increasing, from t[0] to t[-1].
    visits: every region visit of every run.
    """

    times: Array
    visits: list[RegionVisit]


def region_visits(t: Array, factors: Mapping[str, Array | None], eps: Array
                  ) -> list[RegionVisit]:
    """Every maximal stretch of samples with |k_i| <= eps_i, per run and region.

    Args:
        t: (N,) sample times (s).
        factors: {solver name: (N, 3) factors [k1 (m), k2 (m), k3] at the samples, or None}.
        eps: (3,) thresholds (m, m, 1).
    """
    out: list[RegionVisit] = []
    for name, k in factors.items():
        if k is None:
            continue
        inside = np.abs(k) <= eps
        for i, region in enumerate(REGIONS):
            d = np.diff(np.concatenate([[0], inside[:, i].astype(np.int8), [0]]))
            for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True):
                out.append(RegionVisit(name, region, int(a), int(b), float(t[a]), float(t[b])))
    return out


def visit_samples(t: Array, visit: RegionVisit, fps: float,
                  min_frames: int = MIN_REGION_FRAMES) -> Array:
    """Indices of the samples shown inside ``visit`` (see module), increasing."""
    n = visit.last - visit.first + 1
    want = max(min_frames, math.ceil((visit.t_out - visit.t_in) * REGION_FPS_FACTOR * fps) + 1)
    if want >= n:
        return np.arange(visit.first, visit.last + 1)
    return np.unique(np.rint(np.linspace(visit.first, visit.last, want)).astype(int))


def plan_frames(t: Array, factors: Mapping[str, Array | None], eps: Array, fps: float,
                min_frames: int = MIN_REGION_FRAMES) -> FramePlan:
    """The animation frames (see module) for runs sampled at ``t`` with these factors.

    Args:
        t: (N,) sample times (s), strictly increasing.
        factors: {solver name: (N, 3) factors at the samples, or None (no regions shown)}.
        eps: (3,) thresholds (m, m, 1).
        fps: coarse frame rate (1/s of animation time), > 0.
        min_frames: fewest frames inside a visit (every sample of a shorter one), >= 2.

    Raises:
        ValueError: ``fps`` not finite and > 0, ``min_frames`` < 2, factors of the wrong shape.
    """
    if not math.isfinite(fps) or fps <= 0.0:
        raise ValueError(f"fps must be finite and > 0, got {fps!r}")
    if isinstance(min_frames, bool) or not isinstance(min_frames, int) or min_frames < 2:
        raise ValueError(f"min_frames must be an int >= 2, got {min_frames!r}")
    for name, k in factors.items():
        if k is not None and np.shape(k) != (len(t), 3):
            raise ValueError(f"factors[{name!r}] must have shape ({len(t)}, 3), "
                             f"got {np.shape(k)}")
    visits = region_visits(t, factors, eps)
    idx = [visit_samples(t, v, fps, min_frames) for v in visits]
    idx += [np.array([i for i in (v.first - 1, v.last + 1) if 0 <= i < len(t)], dtype=int)
            for v in visits]
    fine = t[np.unique(np.concatenate(idx))] if idx else np.empty(0)
    coarse = frame_times(t, fps)
    # a coarse frame closer than 1/4 sample step to a sample frame would only add a keyframe
    gap = 0.25 * float(np.min(np.diff(t)))
    if fine.size:
        j = np.clip(np.searchsorted(fine, coarse), 1, fine.size) - 1
        near = np.minimum(np.abs(coarse - fine[j]),
                          np.abs(coarse - fine[np.minimum(j + 1, fine.size - 1)]))
        coarse = coarse[(near > gap) | (coarse == t[0]) | (coarse == t[-1])]
    times = np.union1d(coarse, fine)
    keep = np.concatenate([[True], np.diff(times) > 1e-12 * max(1.0, abs(float(t[-1])))])
    return FramePlan(times[keep], visits)
