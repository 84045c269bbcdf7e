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

__all__ = ["EPS_RANGE", "LAM0_RANGE", "DampingParams", "check_damping", "default_for", "preset",
           "presets", "resolve"]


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
    """A named preset: ``"paper"`` (the paper's numbers, in m) or ``"default"`` (per robot).

    ``"default"`` needs the ``arm``: see :func:`default_for`.

    Raises:
        ValueError: for an unknown name, or ``"default"`` without an arm.
    """
    if not isinstance(name, str):
        raise ValueError(f"name must be a preset name (str), got {type(name).__name__}")
    tab = _presets()
    if name.startswith("_") or name not in tab:
        raise ValueError(f"unknown damping preset {name!r}; known: {', '.join(presets())}")
    if name == "default":
        if arm is None:
            raise ValueError('the "default" preset is per robot: pass the arm')
        return default_for(arm)
    e = tab[name]
    return DampingParams(tuple(e["eps"]), tuple(e["lam0"]), name=name)


def default_for(arm, v_nom: float | None = None, w_nom: float | None = None) -> DampingParams:
    """singav's per-robot default (the rule in ``damping.json``; docs/derivations.md).

    λ0_i = ε_i/2, and ε_i is the smallest region whose EDR reciprocal bound B_i keeps
    B1 v_nom ≤ qd1_max, B2 (L/a2) v_nom ≤ min(qd2_max, qd3_max), B3 w_nom ≤ min(qd4_max,
    qd6_max), with v_nom = 0.1 m/s, w_nom = 0.5 rad/s unless ``damping.json`` gives the robot
    its own nominal command. With λ0 = ε/2 the bound of
    :func:`~singav.reciprocals.peak_reciprocal` is B = 1/(ε (sqrt(c² + 1) - c)).
    """
    rule = _presets()["default"]
    nominal = {**rule, **rule.get("nominal_per_robot", {}).get(arm.name, {})}
    v = float(nominal["v_nom"] if v_nom is None else v_nom)
    w = float(nominal["w_nom"] if w_nom is None else w_nom)
    ratio = float(rule["lam0_over_eps"])
    if ratio != 0.5:
        raise ValueError("the default rule is derived for lam0 = eps / 2")
    c = EDR_PEAK
    g = math.sqrt(c * c + 1.0) - c  # k* = g ε
    qd = np.asarray(arm.qd_max, dtype=float)
    a2, L = arm.family.sizing(arm)
    eps = (v / (g * qd[0]), v * L / (a2 * g * min(qd[1], qd[2])), w / (g * min(qd[3], qd[5])))
    if eps[2] >= 1.0:
        raise ValueError(f"{arm.name}: wrist velocity limits too low for the default rule")
    return DampingParams(eps, tuple(ratio * e for e in eps), name="default")


def resolve(params: str | DampingParams, arm=None) -> DampingParams:
    """A :class:`DampingParams` from a preset name (with the arm for "default") or an instance."""
    if isinstance(params, DampingParams):
        return params
    if isinstance(params, str):
        return preset(params, arm)
    raise ValueError(f"params must be a preset name or DampingParams, got {type(params).__name__}")
