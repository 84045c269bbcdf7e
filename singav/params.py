"""Damping parameters (ε_i, λ0_i) of the three singular factors, and named presets.

**Reconstructed** values: the paper gives λ0 = 0.5, ε2 = 1.5, ε3 = 0.05 (positions in mm); see
``singav/data/damping.json`` for how each preset was read and why.
"""

from __future__ import annotations

import json
import math
import weakref
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

from singav.reciprocals import CODES, EDR_PEAK, EPS_RANGE, LAM0_RANGE, check_damping

__all__ = ["COVERAGE_SAMPLES", "COVERAGE_SEED", "EPS_RANGE", "LAM0_RANGE", "PAPER_EPS",
           "DampingParams", "check_damping", "default_for", "joint_sample", "preset", "presets",
           "region_coverage", "resolve"]

#: Size and seed of the joint-space sample on which the default rule measures how much of the
#: arm its regions cover (:func:`joint_sample`).
COVERAGE_SAMPLES = 4096
COVERAGE_SEED = 0

#: Per arm: (key of its limits and unscaled regions, the default rule's coverage scale).
_SCALES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class DampingParams:
    """Singular-region half-widths ``eps`` and standard dampings ``lam0`` for (k1, k2, k3).

    Units: k1, k2 in m, k3 = sin θ5 dimensionless; ``eps[i]`` and ``lam0[i]`` in the unit of k_i.

    Accepted ranges (singav's own, see :data:`EPS_RANGE`): ``1e-12 ≤ ε_i ≤ 1e3`` and
    ``λ0_i = 0`` or ``1e-12 ≤ λ0_i ≤ 1e3``; within them every reciprocal and rate bound is
    finite.

    Raises:
        ValueError: unless eps and lam0 hold three values each within the accepted ranges,
            naming the index and factor.
    """

    eps: tuple[float, float, float]
    lam0: tuple[float, float, float]
    name: str = "custom"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a str, got {type(self.name).__name__}")
        if isinstance(self.eps, (str, bytes)) or isinstance(self.lam0, (str, bytes)):
            raise ValueError("eps and lam0 must be sequences of three numbers (k1, k2, k3), "
                             "not strings")
        try:
            eps, lam0 = tuple(self.eps), tuple(self.lam0)
        except TypeError:
            raise ValueError("eps and lam0 must be sequences of three numbers (k1, k2, k3)"
                             ) from None
        if len(eps) != 3 or len(lam0) != 3:
            raise ValueError("eps and lam0 need three values each (k1, k2, k3)")
        pairs = [check_damping(e, v, f"[{i}], k{i + 1}")
                 for i, (e, v) in enumerate(zip(eps, lam0, strict=True))]
        object.__setattr__(self, "eps", tuple(e for e, _ in pairs))
        object.__setattr__(self, "lam0", tuple(v for _, v in pairs))

    def as_array(self) -> np.ndarray:
        """[ε1, λ0_1, ε2, λ0_2, ε3, λ0_3] as passed to the compiled kernels."""
        return np.array([self.eps[0], self.lam0[0], self.eps[1], self.lam0[1],
                         self.eps[2], self.lam0[2]])


@cache
def _presets() -> dict:
    return json.loads(resources.files("singav.data").joinpath("damping.json").read_text())


def presets() -> list[str]:
    """Names of the damping presets ("paper", "default")."""
    return [k for k in _presets() if not k.startswith("_")]


def preset(name: str, arm=None) -> DampingParams:
    """A named preset: ``"paper"`` (the paper's numbers, in m) or ``"default"`` (computed
    from the arm's velocity limits and geometry).

    ``"default"`` needs the ``arm``: see :func:`default_for`. A family whose factors need
    their own sizing gives its own presets of these names
    (:meth:`~singav.arms.family.ArmFamily.damping_preset`; SRS arms:
    :mod:`singav.arms.srs.damping`).

    Raises:
        ValueError: for an unknown name, or ``"default"`` without an arm.
    """
    if not isinstance(name, str):
        raise ValueError(f"name must be a preset name (str), got {type(name).__name__}")
    tab = _presets()
    if name.startswith("_") or name not in tab:
        raise ValueError(f"unknown damping preset {name!r}; known: {', '.join(presets())}")
    family = getattr(arm, "family", None)
    own = None if family is None else family.damping_preset(arm, name)
    if own is not None:  # a family whose factors need their own sizing (SRS arms)
        return own
    if name == "default":
        if arm is None:
            raise ValueError('the "default" preset is computed from an arm: pass the arm')
        return default_for(arm)
    e = tab[name]
    return DampingParams(tuple(e["eps"]), tuple(e["lam0"]), name=name)


def _finite_limits(arm, joints: tuple[int, ...]) -> np.ndarray:
    """The arm's velocity limits (rad/s), refused with the joint named where one is missing."""
    qd = np.asarray(arm.qd_max, dtype=float)
    for j in joints:
        if not (math.isfinite(qd[j]) and qd[j] > 0):
            raise ValueError(
                f"{arm.name}: joint {j + 1} has no velocity limit (qd_max[{j}] = {qd[j]}; the "
                "URDF gives none, or 0): the \"default\" damping is sized from the limits of "
                "joints 1-4 and 6. Pass the limits (singav.from_urdf(path, tool, qd_max=[...]) "
                "in rad/s) or the damping itself (params=DampingParams(eps=(ε1, ε2, ε3), "
                "lam0=(λ1, λ2, λ3)))")
    return qd


def joint_sample(arm, n: int = COVERAGE_SAMPLES, seed: int = COVERAGE_SEED) -> np.ndarray:
    """A seeded uniform sample (n, 6) rad of the arm's joint space within its position limits.

    A joint whose range is wider than one turn (or unlimited) is sampled over one turn from its
    lower limit (or over [-π, π]): the singular factors are 2π-periodic in every joint.
    """
    lo, hi = np.asarray(arm.q_min, dtype=float), np.asarray(arm.q_max, dtype=float)
    lo = np.where(np.isfinite(lo), lo, -math.pi)
    hi = np.minimum(np.where(np.isfinite(hi), hi, math.pi), lo + 2.0 * math.pi)
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, len(lo)))


def region_coverage(arm, eps, n: int = COVERAGE_SAMPLES, seed: int = COVERAGE_SEED) -> float:
    """Share (0-1) of a uniform sample of the joint space (:func:`joint_sample`) inside the
    union of the singular regions |k_i| ≤ ε_i (ε in the factors' units, k1, k2 m, k3 = sin θ5).
    """
    ratio = _distance_ratios(arm, n, seed, tuple(float(e) for e in eps))
    return float(np.mean(ratio <= 1.0))


def _distance_ratios(arm, n: int, seed: int, eps: tuple[float, ...]) -> np.ndarray:
    """min_i |k_i| / ε_i at every sample of :func:`joint_sample` (sample inside the union of the
    regions scaled by s exactly where this is ≤ s).
    """
    Q = np.ascontiguousarray(joint_sample(arm, n, seed))
    if arm.n_joints != 6:  # a seven-joint family (SRS): its factors one configuration at a time
        K = np.array([arm.factors(q) for q in Q])
        return np.min(np.abs(K[:, :3]) / np.asarray(eps), axis=1)
    family = arm.family  # its separated inverse's batch kernel: the factors in its diagnostics
    form = family.separated(arm, CODES["edr"], family.variants[0], preset("paper").as_array())
    out, diag = np.empty_like(Q), np.empty_like(Q)
    form.batch(Q, np.zeros_like(Q), form.constants, out, diag)
    return np.min(np.abs(diag[:, :3]) / np.asarray(eps), axis=1)


def default_for(arm, v_nom: float | None = None, w_nom: float | None = None) -> DampingParams:
    """Singav's own default damping of an arm, from its velocity limits and geometry (not the
    paper's; the rule in ``damping.json``, docs/derivations.md section 6, docs/defaults.md).

    λ0_i = ε_i/2, and ε_i is the smallest region whose EDR reciprocal bound B_i keeps
    B1 v ≤ qd1_max, B2 (L/a2) v ≤ min(qd2_max, qd3_max), B3 w ≤ min(qd4_max, qd6_max) for a
    nominal tool command (v, w) (m/s, rad/s); a2, L from the family's
    :meth:`~singav.arms.family.ArmFamily.sizing`. With λ0 = ε/2 the bound of
    :func:`~singav.reciprocals.peak_reciprocal` is B = 1/(ε g), g = sqrt(c² + 1) - c.

    The nominal command is (v_nom, w_nom) = (0.1 m/s, 0.5 rad/s), scaled down where the regions
    it needs would cover too much of the arm: if their union covers more than ``coverage``
    (0.22) of a seeded uniform sample of the joint space within limits (:func:`joint_sample`,
    4096 configurations, seed 0), both components are multiplied by the s < 1 at which the
    union covers exactly that share (ε1, ε2, ε3 all scale by s). 0.22 on this sample keeps the
    union ≤ 25 % on any other sample of its size (3 standard errors: 2 %). The scale is never
    below ``min_command_scale`` (0.3: a command of 0.03 m/s, 0.15 rad/s, what the benchmark's
    near-miss lines ask of the wrist centre), so that a slow arm stays within its velocity
    limits on them at the price of wider regions (docs/defaults.md: the Jaco2); and never above
    the one that makes ε3 = ``eps3_max`` (0.5, |θ5| ≤ 30°: a wrist too slow even for the floor
    command). Given ``v_nom``/``w_nom`` are used as they are, without that scaling.

    A family with its own rule (:meth:`~singav.arms.family.ArmFamily.damping_preset`, SRS
    arms) gives it instead (the nominal command then is the family's).

    Args:
        arm: the :class:`~singav.Arm`.
        v_nom: nominal linear speed (m/s), > 0; default the rule's (scaled).
        w_nom: nominal angular speed (rad/s), > 0; default the rule's (scaled).

    Raises:
        ValueError: a velocity limit of joints 1-4 or 6 is missing (inf) or not > 0, naming the
            joint and how to pass limits or parameters; a given command that needs ε3 ≥ 1.
    """
    from singav import _validate

    own = arm.family.damping_preset(arm, "default") if arm.family is not None else None
    if own is not None:  # the family's own rule (SRS arms: singav.arms.srs.damping)
        return own
    rule = _presets()["default"]
    ratio = float(rule["lam0_over_eps"])
    if ratio != 0.5:
        raise ValueError("the default rule is derived for lam0 = eps / 2")
    scaled = v_nom is None and w_nom is None
    v = float(rule["v_nom"]) if v_nom is None else _validate.positive(v_nom, "v_nom")
    w = float(rule["w_nom"]) if w_nom is None else _validate.positive(w_nom, "w_nom")
    c = EDR_PEAK
    g = math.sqrt(c * c + 1.0) - c  # k* = g ε
    qd = _finite_limits(arm, (0, 1, 2, 3, 5))
    a2, L = arm.family.sizing(arm)
    eps = (v / (g * qd[0]), v * L / (a2 * g * min(qd[1], qd[2])), w / (g * min(qd[3], qd[5])))
    if scaled:
        s = min(max(_coverage_scale(arm, eps, float(rule["coverage"])),
                    float(rule["min_command_scale"])), float(rule["eps3_max"]) / eps[2])
        eps = (s * eps[0], s * eps[1], s * eps[2])
    if eps[2] >= 1.0:
        raise ValueError(f"{arm.name}: w_nom = {w:g} rad/s needs a wrist region eps3 = "
                         f"{eps[2]:.3g} ≥ 1 with the wrist limits min(qd4, qd6) = "
                         f"{min(qd[3], qd[5]):.3g} rad/s; pass a smaller w_nom")
    return DampingParams(eps, tuple(ratio * e for e in eps), name="default")


def _coverage_scale(arm, eps: tuple[float, float, float], coverage: float) -> float:
    """The factor s ≤ 1 by which ``eps`` shrinks so that the union of the regions covers at
    most ``coverage`` of :func:`joint_sample` (1 where it already does); cached per arm and
    limits.
    """
    key = (np.asarray(arm.q_min, dtype=float).tobytes(), np.asarray(arm.q_max, dtype=float)
           .tobytes(), eps, coverage)
    cached = _SCALES.get(arm)
    if cached is not None and cached[0] == key:
        return cached[1]
    ratio = np.sort(_distance_ratios(arm, COVERAGE_SAMPLES, COVERAGE_SEED, eps))
    m = int(math.floor(coverage * len(ratio)))  # samples allowed inside
    s = 1.0 if m >= len(ratio) or ratio[m] > 1.0 else float(ratio[m]) * (1.0 - 1e-9)
    try:
        _SCALES[arm] = (key, s)
    except TypeError:  # an arm that cannot be weakly referenced: not cached
        pass
    return s


def resolve(params: str | DampingParams, arm=None) -> DampingParams:
    """A :class:`DampingParams` from a preset name (with the arm for "default") or an instance."""
    if isinstance(params, DampingParams):
        return params
    if isinstance(params, str):
        return preset(params, arm)
    raise ValueError(f"params must be a preset name or DampingParams, got {type(params).__name__}")


#: Singular-region half-widths (ε1, ε2 in m, ε3) of the ``"paper"`` preset: the regions the
#: figures and the animations shade (the one constant of the paper preset's regions).
PAPER_EPS: tuple[float, float, float] = preset("paper").eps
