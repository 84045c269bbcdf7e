"""The SRS separated inverse as an object: reciprocal, damping per factor, the ψ̇ rule.

**singav's own extension, not the paper's** (docs/srs.md). :class:`SRSSeparation` holds the
constants of :func:`singav.arms.srs.kernels.srs_rates` for one arm and one reciprocal and gives
the joint rates q̇ (7,) for a tool twist [v; w] (tool point, URDF root, m/s and rad/s; Pinocchio's
LOCAL_WORLD_ALIGNED) and an arm-angle rate ψ̇ (rad/s), singly or for N rows; the diagnostics;
the reciprocal bounds, the joint-rate bound and the error directions. It takes the arm's
:class:`~singav.arms.srs.pattern.SRSGeometry` directly (no :class:`singav.Arm`).
"""

from __future__ import annotations

import math
from typing import NamedTuple, NoReturn

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.srs import bounds, kinematics
from singav.arms.srs.kernels import C_SIZE, DIAG, srs_constants, srs_rates, srs_rates_batch
from singav.arms.srs.pattern import SRSGeometry
from singav.exceptions import SingularConfiguration, SolverFailure
from singav.reciprocals import (
    DR,
    EDR,
    EXACT,
    SINGULAR_TOL,
    check_damping,
    dr,
    edr,
    peak_reciprocal,
)

Array = NDArray[np.float64]

KINDS = {"exact": EXACT, "dr": DR, "edr": EDR}
#: The factors, in the order of every (4,) array of this package.
FACTORS = ("shoulder", "elbow", "wrist", "reference")
_ndarray = np.ndarray
_F64 = np.dtype(np.float64)
_empty = np.empty


class SRSDamping(NamedTuple):
    """Region half-widths ε and standard dampings λ0 of the four factors (all sines: unit 1).

    Order: shoulder (sin θ2), elbow (sin θ4), wrist (sin θ6), reference (|u × z0|). Each pair
    must pass :func:`singav.reciprocals.check_damping` (λ0 = 0: that factor undamped).
    """

    eps: tuple[float, float, float, float]
    lam0: tuple[float, float, float, float]

    def as_array(self) -> Array:
        """[ε_s, λ0_s, ε_e, λ0_e, ε_w, λ0_w, ε_r, λ0_r]: the kernel's layout."""
        out = np.empty(8)
        for i, (e, v) in enumerate(zip(self.eps, self.lam0, strict=True)):
            out[2 * i], out[2 * i + 1] = check_damping(e, v, FACTORS[i])
        return out


#: singav's placeholder damping (ε = 0.1, λ0 = ε/2 for each factor, as the default presets'
#: λ0 = ε/2) of this core object. Not sized from the arm's velocity limits: the family's
#: "default" preset is (:mod:`singav.arms.srs.damping`, through ``singav.SeparationSolver``).
DEFAULT_DAMPING = SRSDamping((0.1, 0.1, 0.1, 0.1), (0.05, 0.05, 0.05, 0.05))


class ShoulderRule(NamedTuple):
    """The ψ̇ rule of eq. (17) (singav's own): inside |k_shoulder| ≤ region, ψ̇ gains
    σ gain (1 - (k_shoulder/region)²) |v_W|/|W - S|, moving ψ towards larger |sin θ2|.

    Attributes:
        gain: K (1, > 0): the added arm-angle rate per unit angular rate of the wrist point
            about S at the centre of the region.
        region: ε_ψ (1, in (0, 1]).
    """

    gain: float
    region: float


def rule_parameters(rule: ShoulderRule | None) -> tuple[float, float]:
    """(gain, region) of a :class:`ShoulderRule` for the kernels' constants, (0, 0) without
    one.

    Raises:
        ValueError: for anything but a ShoulderRule or None, a gain that is not > 0 or a
            region outside (0, 1], naming the field.
    """
    if rule is None:
        return 0.0, 0.0
    if not isinstance(rule, ShoulderRule):
        raise ValueError(f"rule must be a ShoulderRule or None, got {rule!r}")
    gain = _validate.positive(rule.gain, "rule.gain")
    region = _validate.positive(rule.region, "rule.region")
    if region > 1.0:
        raise ValueError(f"rule.region must lie in (0, 1], got {rule.region!r}")
    return gain, region


class SRSResult(NamedTuple):
    """Result of :meth:`SRSSeparation.solve` (fields gain a leading N axis for a batch).

    qd: joint rates (rad/s). factors: [k_s, k_e, k_w, k_ref] (1). damping: λ per factor (1;
    0 outside the region). active: |k_i| ≤ ε_i. eta: η_i = 1 - k_i ρ_i (0 outside).
    psi_dot: the arm-angle rate used (rad/s; the command plus the rule's term).
    """

    qd: Array
    factors: Array
    damping: Array
    active: NDArray[np.bool_]
    eta: Array
    psi_dot: Array


class SRSSeparation:
    """Separated joint rates of an SRS arm with exact, DR or EDR reciprocals (singav's own).

    Args:
        geometry: the arm's :class:`~singav.arms.srs.pattern.SRSGeometry`.
        reciprocal: "exact", "dr" or "edr" (the paper's eq. 22, per factor).
        damping: :class:`SRSDamping` (ignored by "exact").
        rule: a :class:`ShoulderRule`, or None (ψ̇ as commanded).

    ``joint_velocity(q, twist, psi_dot)``: q (7,) rad, twist (6,), ψ̇ a float → q̇ (7,); or
    q (N, 7), twist (N, 6), ψ̇ a float or (N,) → (N, 7) from one compiled loop.
    """

    def __init__(self, geometry: SRSGeometry, reciprocal: str = "edr",
                 damping: SRSDamping = DEFAULT_DAMPING, rule: ShoulderRule | None = None) -> None:
        if not isinstance(geometry, SRSGeometry):
            raise ValueError(f"geometry must be an SRSGeometry, got {type(geometry).__name__}")
        if not isinstance(reciprocal, str) or reciprocal not in KINDS:
            raise ValueError(f"reciprocal must be one of {list(KINDS)}, got {reciprocal!r}")
        if not isinstance(damping, SRSDamping):
            raise ValueError(f"damping must be an SRSDamping, got {type(damping).__name__}")
        gain, region = rule_parameters(rule)
        self.geometry = geometry
        self.reciprocal = reciprocal
        self.damping = damping
        self.rule = rule
        self._kind = KINDS[reciprocal]
        self._p = damping.as_array()
        self.constants = srs_constants(geometry.constants, self._p, self._kind, gain, region)
        self.single, self.batch = srs_rates, srs_rates_batch
        self._scratch = np.empty((1, 9))

    def __repr__(self) -> str:
        return f"SRSSeparation(reciprocal={self.reciprocal!r}, rule={self.rule!r})"

    # ------------------------------------------------------------------ calls
    def joint_velocity(self, q: ArrayLike, twist: ArrayLike, psi_dot=0.0) -> Array:
        """Joint rates (rad/s) for the tool twist [v; w] and the arm-angle rate ψ̇ at q.

        Raises:
            ValueError: bad shapes or values, naming the argument (and the row of a batch).
            SingularConfiguration: an undamped factor (the exact reciprocal, or λ0 = 0) at
                |k| < 1e-12, named.
            SolverFailure: any other non-finite result (not expected within the bounds).
        """
        if (type(q) is _ndarray and type(twist) is _ndarray and type(psi_dot) is float
                and q.dtype is _F64 and twist.dtype is _F64):
            out = _empty(7)
            st = self.single(q, twist, psi_dot, self.constants, out)
            if st:
                if st == 3:
                    return self._general(q, twist, psi_dot)
                self._raise(st, q, twist, psi_dot)
            return out
        return self._general(q, twist, psi_dot)

    def _general(self, q: ArrayLike, twist: ArrayLike, psi_dot) -> Array:
        q = _validate.real_array(q, "q", "(7,) or (N, 7)")
        if q.ndim == 1:
            q = np.ascontiguousarray(_validate.angles(q, "q", 7))
            tw = np.ascontiguousarray(_validate.twist(twist))
            psi = self._psi(psi_dot)
            out = np.empty(7)
            st = self.single(q, tw, psi, self.constants, out)
            if st:
                self._raise(st, q, tw, psi)
            return out
        return self._batch(q, twist, psi_dot, diagnostics=False)[0]

    @staticmethod
    def _psi(psi_dot) -> float:
        psi = _validate.real_number(psi_dot, "psi_dot")
        if not abs(psi) <= _validate.TWIST_MAX:
            raise ValueError(f"psi_dot must be finite and within {_validate.TWIST_MAX:g} "
                             f"rad/s, got {psi_dot!r}")
        return psi

    def _batch(self, Q: ArrayLike, TW: ArrayLike, PSI, diagnostics: bool = True,
               ) -> tuple[Array, Array, Array]:
        Q = np.ascontiguousarray(_validate.angle_batch(Q, "q", 7))
        TW = np.ascontiguousarray(_validate.twist_batch(TW, "twist"))
        n = Q.shape[0]
        if TW.shape[0] != n:
            raise ValueError(f"q {Q.shape} and twist {TW.shape} must have the same number of "
                             f"rows")
        P = _validate.real_array(PSI, "psi_dot", "() or (N,)")
        if P.ndim == 0:
            P = np.full(n, self._psi(float(P)))
        elif P.shape != (n,):
            raise ValueError(f"psi_dot must be a number or have shape ({n},), got {P.shape}")
        elif not np.all(np.abs(P) <= _validate.TWIST_MAX):
            row = int(np.flatnonzero(~(np.abs(P) <= _validate.TWIST_MAX))[0])
            raise ValueError(f"psi_dot[{row}] must be finite and within "
                             f"{_validate.TWIST_MAX:g} rad/s, got {P[row]!r}")
        P = np.ascontiguousarray(P, dtype=float)
        out = np.empty((n, 7))
        diag = np.empty((n, 9)) if diagnostics else self._scratch
        st = self.batch(Q, TW, P, self.constants, out, diag)
        if st:
            bad = np.flatnonzero(~np.all(np.isfinite(out), axis=1))
            r = int(bad[0]) if len(bad) else 0
            self._raise(st, Q[r], TW[r], float(P[r]), f" (row {r})")
        return out, diag, P

    def _raise(self, status: int, q: Array, twist: Array, psi: float, where: str = "",
               ) -> NoReturn:
        """The error a kernel status stands for (status ≠ 0)."""
        _validate.angles(q, "q", 7)
        _validate.twist(twist)
        self._psi(psi)
        if status == 3:  # pragma: no cover - the validated arrays have the right shapes
            raise ValueError("q must have shape (7,) and twist (6,)")
        k = kinematics.factors(self.geometry, q)
        lam0 = self.damping.lam0
        hit = [FACTORS[i] for i in range(4) if abs(k[i]) < SINGULAR_TOL
               and (self._kind == EXACT or lam0[i] == 0.0)]
        if hit:
            raise SingularConfiguration(
                f"SRS separation ({self.reciprocal}): undamped {' and '.join(hit)} factor at a "
                f"singular configuration{where} q = {q} (factors [shoulder, elbow, wrist, "
                f"reference] = {k})")
        raise SolverFailure(f"SRS separation ({self.reciprocal}): non-finite joint rates{where} "
                            f"at q = {q}, twist = {twist}, psi_dot = {psi} (status {status})")

    def solve(self, q: ArrayLike, twist: ArrayLike, psi_dot=0.0) -> SRSResult:
        """Joint rates with the diagnostics (:class:`SRSResult`); (7,) or (N, 7) like
        :meth:`joint_velocity`.
        """
        Q = _validate.real_array(q, "q", "(7,) or (N, 7)")
        single = Q.ndim == 1
        if single:
            Q = Q[None, :]
            TW = _validate.real_array(twist, "twist", "(6,)")[None, :]
            P = np.array([self._psi(psi_dot)])
        else:
            TW, P = np.asarray(twist), np.asarray(psi_dot)
        qd, diag, P = self._batch(Q, TW, P)
        k, lam = diag[:, :4], diag[:, 4:8]
        eps = np.array(self.damping.eps)
        active = (np.abs(k) <= eps) if self._kind != EXACT else np.zeros_like(k, dtype=bool)
        rho = {EXACT: lambda k, lam: 1.0 / k, DR: dr, EDR: edr}[self._kind]
        with np.errstate(divide="ignore", invalid="ignore"):
            eta = np.where(lam > 0, 1.0 - k * rho(k, lam), 0.0)
        res = SRSResult(qd, k, lam, active, eta, diag[:, 8].copy())
        if single:
            return SRSResult(*(f[0] for f in res))
        return res

    def factors(self, q: ArrayLike) -> Array:
        """[k_shoulder, k_elbow, k_wrist, k_ref] at q, evaluated by the kernel (equal to the
        diagnostics of :meth:`solve` bit for bit).
        """
        q = np.ascontiguousarray(_validate.angles(q, "q", 7))
        c = self.constants.copy()
        srs_rates(q, np.zeros(6), 0.0, c, np.empty(7))
        return c[DIAG:DIAG + 4].copy()

    # ------------------------------------------------------------------ bounds
    def reciprocal_bounds(self) -> Array:
        """B_i ≥ |ρ_i(k)| for every k (1), order :data:`FACTORS`; inf for "exact"."""
        if self._kind == EXACT:
            return np.full(4, math.inf)
        return np.array([peak_reciprocal(self.reciprocal, e, v)
                         for e, v in zip(self.damping.eps, self.damping.lam0, strict=True)])

    def rate_bound(self, twist: ArrayLike, psi_dot: float = 0.0,
                   rho_min: float | None = None) -> Array:
        """Per-joint bound (rad/s) on |q̇_i| at every configuration with |W - S| ≥ rho_min
        (:func:`singav.arms.srs.bounds.rate_bound`, eq. 19).

        Raises:
            ValueError: bad input; the exact reciprocal or a λ0_i = 0 (no finite bound).
        """
        B = self.reciprocal_bounds()
        if not np.all(np.isfinite(B)):
            raise ValueError(f"SRS separation ({self.reciprocal}): rate_bound has no finite "
                             f"value: an undamped factor's reciprocal 1/k is unbounded")
        gain = 0.0 if self.rule is None else float(self.rule.gain)
        out = bounds.rate_bound(self.geometry, twist, psi_dot, B, rho_min, gain)
        if not np.all(np.isfinite(out)):  # pragma: no cover - finite by the ranges
            raise SolverFailure(f"non-finite rate bound {out}")
        return out

    def error_directions(self, q: ArrayLike) -> Array:
        """The rows d_s, d_e, d_w, d_r (4, 7) of :func:`singav.arms.srs.bounds.
        error_directions` (task [v; w; ψ̇], tool point, URDF root).
        """
        return bounds.error_directions(self.geometry, q)


__all__ = ["C_SIZE", "DEFAULT_DAMPING", "FACTORS", "SRSDamping", "SRSResult", "SRSSeparation",
           "ShoulderRule"]
