"""Damping parameters (ε_i, λ0_i) of the three singular factors, and named presets.

**Reconstructed** values: the paper gives λ0 = 0.5, ε2 = 1.5, ε3 = 0.05 (positions in mm); see
``singav/data/damping.json`` for how each preset was read and why.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

from singav.reciprocals import EDR_PEAK, EPS_RANGE, LAM0_RANGE, check_damping

__all__ = ["EPS_RANGE", "LAM0_RANGE", "PAPER_EPS", "DampingParams", "check_damping",
           "default_for", "preset", "presets", "resolve"]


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


def default_for(arm, v_nom: float | None = None, w_nom: float | None = None) -> DampingParams:
    """Singav's own default damping of an arm, from its velocity limits and geometry (not the
    paper's; the rule in ``damping.json``, docs/derivations.md section 6).

    λ0_i = ε_i/2, and ε_i is the smallest region whose EDR reciprocal bound B_i keeps
    B1 v ≤ qd1_max, B2 (L/a2) v ≤ min(qd2_max, qd3_max), B3 w ≤ min(qd4_max, qd6_max) for a
    nominal tool command (v, w) (m/s, rad/s); a2, L from the family's
    :meth:`~singav.arms.family.ArmFamily.sizing`. With λ0 = ε/2 the bound of
    :func:`~singav.reciprocals.peak_reciprocal` is B = 1/(ε g), g = sqrt(c² + 1) - c.

    The nominal command is (v_nom, w_nom) = (0.1 m/s, 0.5 rad/s), scaled down for slow arms to
    what their wrist allows: if it would need a wrist region ε3 wider than ``eps3_max`` = 0.5
    (|sin θ5| ≤ 0.5, i.e. |θ5| ≤ 30°), both components are multiplied by s = eps3_max / ε3, so
    that ε3 = eps3_max (and ε1, ε2 scale by s too). Given ``v_nom``/``w_nom`` are used as they
    are, without that scaling.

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
    cap = float(rule["eps3_max"])
    if scaled and eps[2] > cap:
        s = cap / eps[2]
        eps = (s * eps[0], s * eps[1], cap)
    if eps[2] >= 1.0:
        raise ValueError(f"{arm.name}: w_nom = {w:g} rad/s needs a wrist region eps3 = "
                         f"{eps[2]:.3g} ≥ 1 with the wrist limits min(qd4, qd6) = "
                         f"{min(qd[3], qd[5]):.3g} rad/s; pass a smaller w_nom")
    return DampingParams(eps, tuple(ratio * e for e in eps), name="default")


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
