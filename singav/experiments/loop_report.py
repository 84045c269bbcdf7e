"""A short verdict on closed-loop runs of several solvers: position and orientation error, peak
joint rate against the velocity limit, and which solver wins which (singav's own summary for
the examples and notebooks; ``singav compare`` writes the full tables).

A solver wins a measure when its value is the smallest among the runs that tracked to the end
(runs within 0.1 % of each other tie; a halted, refused or failed run wins nothing and says
so): the largest position error (m), the largest orientation error (rad), and the peak share of
the velocity limit, max over joints i and time of |q̇_i| / q̇_max,i.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from singav import _validate
from singav.experiments.simulate import LoopRun

#: Values within this relative difference of the smallest (or :data:`TIE_ATOL`) tie.
TIE_RTOL = 1e-3
#: Absolute tie tolerance (m, rad, or share of the limit): differences at rounding level.
TIE_ATOL = 1e-12
#: The measures a solver can win, in report order: (key, words).
MEASURES = (("pos_err_max", "position"), ("ori_err_max", "orientation"),
            ("peak_share", "peak rate vs limit"))


class LoopScore(NamedTuple):
    """The measures of one closed-loop run (:func:`score`).

    Attributes:
        name: the solver's name.
        pos_err_max: largest position error (m) before the stop (NaN for a twist callback).
        ori_err_max: largest orientation error (rad) before the stop (NaN for a callback).
        peak_rate: largest |q̇_i| (rad/s) applied.
        peak_joint: the joint (1-based) of ``peak_share``.
        peak_share: max over joints and time of |q̇_i| / q̇_max,i (1: at the limit).
        outcome: the run's outcome ("tracked", "halted", "refused", "failed") and time.
    """

    name: str
    pos_err_max: float
    ori_err_max: float
    peak_rate: float
    peak_joint: int
    peak_share: float
    outcome: str


def score(run: LoopRun, qd_max: ArrayLike) -> LoopScore:
    """The :class:`LoopScore` of ``run`` against the velocity limits ``qd_max`` (rad/s, > 0).

    Raises:
        ValueError: for limits of the wrong length or not > 0.
    """
    qd_max = _validate.vector(qd_max, run.QD.shape[1], "qd_max")
    if not np.all(qd_max > 0.0):
        raise ValueError(f"qd_max must be > 0, got {qd_max}")
    n = run.n_ok
    qd = np.abs(run.QD[:n])
    share = qd.max(axis=0, initial=0.0) / qd_max
    j = int(np.argmax(share))

    def peak(x: np.ndarray) -> float:
        x = x[:n]
        return float(np.max(x)) if x.size and np.all(np.isfinite(x)) else float("nan")

    stop = run.stopped_at
    outcome = run.outcome if stop is None else f"{run.outcome} at {stop:.3f} s"
    return LoopScore(run.name, peak(run.pos_err), peak(run.ori_err),
                     float(qd.max(initial=0.0)), j + 1, float(share[j]), outcome)


def winners(scores: list[LoopScore]) -> dict[str, list[str]]:
    """For each measure of :data:`MEASURES`, the names of the tracked runs with the smallest
    value: every run within :data:`TIE_RTOL` relative (or :data:`TIE_ATOL` absolute) of it, in
    run order; empty if no tracked run has a finite value.
    """
    ok = [s for s in scores if s.outcome == "tracked"]
    out: dict[str, list[str]] = {}
    for key, _ in MEASURES:
        vals = [(float(getattr(s, key)), s.name) for s in ok if np.isfinite(getattr(s, key))]
        best = min((v for v, _ in vals), default=float("nan"))
        out[key] = [n for v, n in vals if v - best <= TIE_ATOL + TIE_RTOL * abs(best)]
    return out


def report(runs: Mapping[str, LoopRun], qd_max: ArrayLike) -> str:
    """Lines for the terminal: one per run (errors in mm and deg, peak rate and its share of
    the limit), then which solver wins which measure.
    """
    scores = [score(r, qd_max)._replace(name=n) for n, r in runs.items()]
    width = max(len(s.name) for s in scores)
    lines = [f"{s.name:{width}s}  max error {s.pos_err_max * 1e3:.4g} mm, "
             f"{np.degrees(s.ori_err_max):.4g} deg; peak |qd| {s.peak_rate:.3g} rad/s, "
             f"{s.peak_share:.0%} of joint {s.peak_joint}'s limit; {s.outcome}"
             for s in scores]
    won = winners(scores)
    lines.append("smallest: " + "; ".join(f"{words} {' = '.join(won[key]) or '-'}"
                                          for key, words in MEASURES))
    return "\n".join(lines)
