"""Damping presets of SRS arms (singav's own, not the paper's): "paper"-style and "default".

All three factors of an SRS arm (k_shoulder = sin θ2, k_elbow = sin θ4, k_wrist = sin θ6) are
sines, of the unit of the paper's wrist factor k3 = sin θ5; the reference factor k_ref =
|u × z0| of the arm angle is damped with the shoulder's pair (it divides the same shoulder
rates, eq. 11 of docs/srs.md), so a :class:`~singav.DampingParams` of three pairs sizes all four.

* ``"paper"``: the paper's wrist numbers (ε3 = 0.05, λ0 = 0.5; its section 4.1, read as in
  ``singav/data/damping.json``) for each of the three sine factors: the paper gives none for an
  SRS arm, so this is singav's reading, for runs "with the paper's numbers".
* ``"default"``: the rule of the other families' default (docs/derivations.md, section 6),
  on the SRS rates (docs/srs.md, eqs. 10-14): λ0 = ε/2 and ε the smallest region whose EDR
  bound B = 1/(g ε) (g = sqrt(c² + 1) - c, c = :data:`~singav.reciprocals.EDR_PEAK`) keeps the
  first-level rates within the arm's velocity limits for the nominal command (v, w) = (0.1 m/s,
  0.5 rad/s):

      shoulder:  B_s v/ρ_min ≤ qd3_max          (θ̇3 = ρ(sin θ2) ω_x, |ω| ≤ v/ρ_min)
      elbow:     B_e ρ_max v/(d_se d_ew) ≤ qd4_max   (θ̇4, eq. 10)
      wrist:     B_w w ≤ min(qd5_max, qd7_max)   (θ̇7 = ρ(sin θ6) w5_x, θ̇5 = w5_z - c6 θ̇7)

  with ρ_min the smallest |W - S| within the joint-4 limits
  (:func:`~singav.arms.srs.bounds.rho_min_for`) and ρ_max = d_se + d_ew. A command that needs a
  region wider than :data:`EPS_MAX` is scaled down (both v and w) until the widest region is
  :data:`EPS_MAX`, as the other families' wrist cap (eps3_max = 0.5).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from singav.arms.srs import bounds
from singav.params import DampingParams
from singav.reciprocals import EDR_PEAK

if TYPE_CHECKING:
    from singav.arms.arm import Arm
    from singav.arms.srs.pattern import SRSGeometry

#: The paper's wrist pair (ε, λ0) (its section 4.1), used for each sine factor by "paper".
PAPER_PAIR = (0.05, 0.5)
#: The nominal command of the default rule (m/s, rad/s), as the other families'.
V_NOM, W_NOM = 0.1, 0.5
#: The widest region of the default rule (|sin θ| ≤ 0.5, |θ| ≤ 30°).
EPS_MAX = 0.5


def paper_preset() -> DampingParams:
    """The "paper"-style preset: :data:`PAPER_PAIR` for shoulder, elbow and wrist."""
    e, v = PAPER_PAIR
    return DampingParams((e, e, e), (v, v, v), name="paper")


def default_preset(arm: Arm, geom: SRSGeometry) -> DampingParams:
    """The "default" preset of an SRS arm from its velocity limits (module docstring).

    Raises:
        ValueError: a velocity limit of joints 3, 4, 5 or 7 missing (inf) or not > 0, naming
            the joint.
    """
    qd = np.asarray(arm.qd_max, dtype=float)
    for j in (2, 3, 4, 6):
        if not (math.isfinite(qd[j]) and qd[j] > 0):
            raise ValueError(
                f"{arm.name}: joint {j + 1} has no velocity limit (qd_max[{j}] = {qd[j]}): the "
                "\"default\" damping of an SRS arm is sized from the limits of joints 3, 4, 5 "
                "and 7; pass the limits (singav.from_urdf(..., qd_max=[...]) in rad/s) or a "
                "DampingParams")
    g = math.sqrt(EDR_PEAK * EDR_PEAK + 1.0) - EDR_PEAK
    rho_min = bounds.rho_min_for(geom, min(math.pi, float(max(abs(arm.q_min[3]),
                                                              abs(arm.q_max[3])))))
    eps = [V_NOM / (g * rho_min * qd[2]),
           V_NOM * geom.rho_max / (g * geom.d_se * geom.d_ew * qd[3]),
           W_NOM / (g * min(qd[4], qd[6]))]
    widest = max(eps)
    if widest > EPS_MAX:
        eps = [e * EPS_MAX / widest for e in eps]
    return DampingParams(tuple(eps), tuple(0.5 * e for e in eps), name="default")
