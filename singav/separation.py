"""The paper's method: singularity separation + (exponential) damped reciprocal.

For a PUMA-pattern arm the wrist-point Jacobian is block lower-triangular (eq. 10), so the
6x6 velocity inverse splits into the arm problem (joints 1-3, frame {3}, eqs. 15-18) and the
wrist problem (joints 4-6, frame {5}, eqs. 19-21). Their only divisions are by the singular
factors k1 (shoulder), k2 (elbow) and k3 = sin θ5 (wrist), eq. (14). Inside a singular region
|k_i| ≤ ε_i each 1/k_i is replaced by a damped reciprocal ρ_i (eqs. 22-24, reconstructed):

    thd1 = ρ1 v3z
    [thd2, thd3] = ρ2/a2 [[a3, d4], [-(a2 c3 + a3), a2 s3 - d4]] [v3x', v3y']
    thd4 = ρ3 w5x,  thd5 = w5z,  thd6 = w5y - c5 thd4

Where the error lands (docs/derivations.md, sections 1 and 5), with η_i = 1 - k_i ρ_i (eq. 25):

* shoulder: only the z3 component of the linear velocity is lost (× η1);
* elbow, ``variant="paper"``: the whole in-plane (x3, y3) wrist velocity is scaled by (1 - η2);
* elbow, ``variant="direction"`` (singav's improvement): only the component along the forearm
  r3 = p_w - p3 (the one singular direction) is scaled; thd3 keeps the normal component exact;
* wrist: only the x5 component of the angular velocity is lost (× η3); thd6 compensates y5.

Joint-rate bound (derived in docs/derivations.md): with B_i = :func:`~singav.reciprocals.
peak_reciprocal` (|ρ_i| ≤ B_i for every k_i), and |v_w|, |w| the wrist-centre linear and the
angular speed, and |v'| ≤ |v_w| + |d3| |thd1|: |thd1| ≤ B1 |v_w|; |thd2| ≤ (B2/a2) L |v'|
with L = hypot(a3, d4); |thd3| ≤ (B2/a2) hypot(a2 + |a3|, a2 + d4) |v'| ("paper") or
|v'|/L + (1 + a2/L) |thd2| ("direction"); |thd4| ≤ B3 |w_r|, |thd5| ≤ |w_r|,
|thd6| ≤ (1 + B3) |w_r| with |w_r| ≤ |w| + |thd1| + |thd2| + |thd3|.
:meth:`SeparationSolver.rate_bound` evaluates it.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any, NamedTuple, NoReturn

import numpy as np
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav.arms.arm import Arm
from singav.exceptions import PatternError, SingularConfiguration, SolverFailure
from singav.jit import STEP_SIGNATURE, compiled_for
from singav.params import DampingParams, resolve
from singav.reciprocals import (
    CODES,
    DR,
    EDR,
    EXACT,
    SINGULAR_TOL,
    dr,
    edr,
    peak_reciprocal,
    reciprocal,
)
from singav.solver import CompiledStep

Array = NDArray[np.float64]

_empty = np.empty
_ndarray = np.ndarray
_new_result = tuple.__new__  # a NamedTuple from a tuple, without its Python-level __new__
_reciprocal = reciprocal.py_func  # eq. (22) in Python: one formula, no compiled call per solve
_F64 = np.dtype(np.float64)


def _check_inputs(q: Array, twist: Array, n: int = 6) -> None:
    """``ValueError`` naming the argument (and the row of a batch) unless q holds n angles within
    :data:`~singav._validate.ANGLE_MAX` and twist components within
    :data:`~singav._validate.TWIST_MAX`, all finite.
    """
    if q.ndim == 1:
        _validate.angles(q, "q", n)
        _validate.twist(twist, "twist")
    else:
        _validate.angle_batch(q, "q", n)
        _validate.twist_batch(twist, "twist")


def _task_rate(value: float, name: str = "psi_dot") -> float:
    """A finite rate (rad/s) within :data:`~singav._validate.TWIST_MAX`, or ``ValueError``."""
    v = _validate.real_number(value, name)
    if not abs(v) <= _validate.TWIST_MAX:
        raise ValueError(f"{name} must be finite and within {_validate.TWIST_MAX:g} rad/s, got "
                         f"{value!r}")
    return v


class SeparationResult(NamedTuple):
    """Result of :meth:`SeparationSolver.solve`.

    qd: joint rates (rad/s). factors: [k1 (m), k2 (m), k3]. damping: λ used per factor (unit of
    k_i; 0 outside the region). active: whether |k_i| ≤ ε_i (shoulder, elbow, wrist).
    eta: error coefficient η_i = 1 - k_i ρ_i (eq. 25; 0 outside the region).
    """

    qd: Array
    factors: Array
    damping: Array
    active: NDArray[np.bool_]
    eta: Array


class SeparationSolver:
    """Singularity separation with exact, damped (DR) or exponential damped (EDR) reciprocals.

    Args:
        arm: an :class:`~singav.Arm`; its family provides the separated inverse (the DH closed
            form in frames {3}/{5}, or the coordinate-free form of a URDF arm).
        reciprocal: "exact" (1/k: the paper's direct inverse), "dr" or "edr" (eq. 22).
        params: damping preset name or :class:`DampingParams`. The default ``"default"`` is
            singav's per-robot preset (λ0 = ε/2, ε sized from the arm's velocity limits;
            docs/defaults.md), the one to use on a real robot; ``"paper"`` is the paper's own
            numbers (λ0 = 10 ε3 at the wrist), used to reproduce its figures.
        variant: "paper" (the paper's frame-{3} elbow formula) or "direction" (elbow error
            confined to the forearm direction), as the arm's family offers them
            (``arm.family.variants``; default: the family's first, "paper" on PUMA arms,
            "direction" on UR arms, whose elbow has that form only).

        psi_dot: on arms of a redundant family (SRS arms, :attr:`~singav.arms.family.ArmFamily.
            task_coordinate`: the arm angle ψ, docs/srs.md) the commanded arm-angle rate ψ̇
            (rad/s): a number, or a function ``psi_dot(q) -> float`` of the joint angles
            (rad) called once per configuration (then batches run row by row and there is no
            compiled step). Default 0: the arm angle is held. ``None`` on the other families
            (a value is refused).
        rule: on SRS arms, a :class:`~singav.arms.srs.separation.ShoulderRule` (singav's own
            ψ̇ rule against the shoulder factor, docs/srs.md eq. 17) added to ``psi_dot``, or
            ``None`` (default: no rule).

    ``joint_velocity(q, twist)`` takes q (n,) rad (n = ``arm.n_joints``: 6, or 7 on SRS arms)
    and twist = [v; w] (6,) (m/s, rad/s; tool point, base frame) and returns joint rates (n,)
    rad/s; with q (N, n), twist (N, 6) it returns (N, n) from one compiled loop. The single
    call is compiled too (numba), so its cost is the arithmetic plus one dispatch (C-contiguous
    float64 vectors go straight to the kernel; anything else is validated and converted first).
    With ``reciprocal="exact"`` an exactly singular configuration raises
    :class:`~singav.SingularConfiguration`; input beyond the accepted magnitudes
    (:mod:`singav._validate`) raises ``ValueError``.
    """

    #: timed calls in ``singav bench``; one call's order of magnitude (µs) for scheduling.
    bench_calls = 20000
    nominal_call_us = 1.0

    def __init__(self, arm: Arm, reciprocal: str = "edr", params: str | DampingParams = "default",
                 variant: str | None = None, *,
                 psi_dot: float | Callable[[Array], float] | None = None,
                 rule: Any = None) -> None:
        if not isinstance(arm, Arm):
            raise ValueError(f"arm must be a singav.Arm, got {type(arm).__name__}")
        if not isinstance(reciprocal, str) or reciprocal not in CODES:
            raise ValueError(f"reciprocal must be one of {list(CODES)}, got {reciprocal!r}")
        if arm.family is None:
            raise PatternError(f"{arm.name}: the separation is not applicable: no arm family "
                               f"separates this arm ({arm.no_family_reason}), so it has no "
                               "separated inverse; the baselines run on it")
        variants = arm.family.variants
        variant = variants[0] if variant is None else variant
        if not isinstance(variant, str) or variant not in variants:
            raise ValueError(f"variant must be one of {list(variants)} for the "
                             f"{arm.family.name} family, got {variant!r}")
        task = arm.family.task_coordinate != ""
        if not task and (psi_dot is not None or rule is not None):
            raise ValueError(f"psi_dot and rule apply to arms with an extra task coordinate "
                             f"(SRS arms); the {arm.family.name} family has none: pass None")
        self.arm = arm
        self._family = arm.family
        self._n = arm.n_joints
        self._task = task
        self.rule = rule
        self._psi_fn: Callable[[Array], float] | None = None
        psi0 = 0.0
        if callable(psi_dot):
            self._psi_fn = psi_dot
        elif psi_dot is not None:
            psi0 = _task_rate(psi_dot)
        #: the arm-angle rate held by the solver (rad/s; SRS arms with a constant psi_dot)
        self.psi_dot = psi_dot if task else None
        self.reciprocal = reciprocal
        self.variant = variant
        self.params = resolve(params, arm)
        # the exact rates do not depend on the elbow form: one name, "sep-exact"
        self.name = f"sep-{reciprocal}" + ("-dir" if variant == "direction"
                                           and reciprocal != "exact" else "") + (
                                               "-psi" if rule is not None else "")
        self._code = CODES[reciprocal]
        self._p = self.params.as_array()
        self._scratch = np.empty((1, 6))  # diagnostics of a batch that does not return them
        self._eps_list = list(self.params.eps)
        #: the compiled separated inverse serving the solver (the family's)
        self.form = (arm.family.separated_task(arm, self._code, variant, self._p, psi0, rule)
                     if task else arm.family.separated(arm, self._code, variant, self._p))
        if self._code != EXACT:
            for msg in arm.family.damping_warnings(arm, self.params):
                warnings.warn(msg, stacklevel=2)
        self._kernel, self._batch_kernel, self._c = (self.form.single, self.form.batch,
                                                     self.form.constants)
        #: views of the diagnostics a single call leaves in the constants (k, λ)
        self._diag_views = (self._c[-6:-3], self._c[-3:])
        if self._psi_fn is not None:  # ψ̇ per configuration: set before each kernel call
            self.joint_velocity = self._joint_velocity_fn  # type: ignore[method-assign]

    def __repr__(self) -> str:
        return (f"SeparationSolver({self.arm.name!r}, reciprocal={self.reciprocal!r}, "
                f"params={self.params.name!r}, variant={self.variant!r})")

    def compiled_step(self) -> CompiledStep:
        """The compiled step that :meth:`joint_velocity` runs (the family's single-call kernel,
        ``step(q, twist, c, out) -> status``, :class:`singav.solver.CompiledStep`), for the
        compiled loops; status 1 input beyond the bounds, 2 non-finite output (the exact
        reciprocal at a singular configuration), 3 not (6,) vectors.
        """
        if self._psi_fn is not None:
            raise ValueError(f"{self.name}: a function psi_dot runs in Python; pass a number for "
                             "a compiled step")
        return CompiledStep(compiled_for(self._kernel, STEP_SIGNATURE), self._c.copy())

    def describe(self) -> dict:
        """The solver's parameters: reciprocal, variant, damping (ε, λ0 in the factors' units)."""
        out: dict[str, Any] = {"reciprocal": self.reciprocal, "variant": self.variant,
                               "damping": {"preset": self.params.name,
                                           "eps": list(self.params.eps),
                                           "lam0": list(self.params.lam0)}}
        if self._task:
            psi = self.psi_dot
            out["psi_dot"] = ("function of q" if callable(psi) else
                              0.0 if psi is None else float(psi))
            out["rule"] = None if self.rule is None else dict(self.rule._asdict())
        return out

    # ------------------------------------------------------------------ calls
    def _raise(self, status: int, q: Array, twist: Array, row: int | None = None) -> NoReturn:
        """Turn a kernel status into the error it stands for (called only when status != 0).

        The kernel's test is terse (status 1: an entry non-finite or beyond
        :data:`~singav._validate.ANGLE_MAX` / :data:`~singav._validate.TWIST_MAX`); the
        validators name the argument, the row of a batch and the entry. Status 2 (non-finite
        output from valid input) is :class:`~singav.SingularConfiguration` only for the exact
        reciprocal at a factor |k_i| < ``SINGULAR_TOL``; anything else is a
        :class:`~singav.SolverFailure`.
        """
        _check_inputs(q, twist, self._n)  # raises ValueError for the input's own faults
        if status == 1:  # pragma: no cover - the validators and the kernel test the same bounds
            raise ValueError(f"q and twist must be finite, |q_i| ≤ {_validate.ANGLE_MAX:g} rad "
                             f"and |twist_i| ≤ {_validate.TWIST_MAX:g}")
        if row is None:
            where, qi, ti = "", q, twist
        else:
            where, qi, ti = f" (row {row})", q[row], twist[row]
        if self._code == EXACT and self._family.singular_at(self.arm, qi):
            k = np.asarray(self.arm.factors(qi))
            why = "" if np.min(np.abs(k)) < SINGULAR_TOL else (
                f"; the true Jacobian's smallest pivot is below {SINGULAR_TOL:g}")
            raise SingularConfiguration(
                f"{self.arm.name}: exact reciprocal at a singular configuration{where} "
                f"q = {qi} (factors {k}){why}")
        raise SolverFailure(f"{self.name} on {self.arm.name}: non-finite joint rates{where} at "
                            f"q = {qi}, twist = {ti} (status {status})")

    def joint_velocity(self, q: ArrayLike, twist: ArrayLike) -> Array:
        """Joint rates (rad/s) for a tool twist [v; w] at q; (6,) or batched (N, 6).

        Raises:
            ValueError: for q or twist that is not real, finite, of shape (6,) or (N, 6), or
                beyond |q_i| ≤ :data:`~singav._validate.ANGLE_MAX` rad, |twist_i| ≤
                :data:`~singav._validate.TWIST_MAX` (m/s, rad/s), naming the argument, the
                row of a batch and the entry. The compiled kernel tests the bounds together
                with finiteness, so valid input costs no extra check.
            SingularConfiguration: the exact reciprocal at a factor |k_i| < 1e-12.
            SolverFailure: any other non-finite result (not expected within the bounds).
        """
        if (type(q) is _ndarray and type(twist) is _ndarray
                and q.dtype is _F64 and twist.dtype is _F64):
            # fast path: float64 arrays go straight to the kernel, which checks shape (6,) and
            # finiteness itself (status 3: not a (6,) vector, 1: not finite)
            out = _empty(self._n)
            st = self._kernel(q, twist, self._c, out)
            if st:
                if st == 3:
                    return self._general(q, twist)
                self._raise(st, q, twist)
            return out
        return self._general(q, twist)

    def _joint_velocity_fn(self, q: ArrayLike, twist: ArrayLike) -> Array:
        """:meth:`joint_velocity` with ψ̇ = psi_dot(q) (a function) set before each kernel call
        (batches row by row).
        """
        assert self._psi_fn is not None and self.form.task_at is not None
        qa = _validate.vector_or_batch(q, self._n, "q")
        tw = _validate.vector_or_batch(twist, 6, "twist")
        if qa.ndim != tw.ndim or qa.shape[:-1] != tw.shape[:-1]:
            raise ValueError(f"q {qa.shape} and twist {tw.shape} must have the same number of "
                             "rows")
        Q, TW = np.atleast_2d(qa), np.atleast_2d(tw)
        out = np.empty((Q.shape[0], self._n))
        for i in range(Q.shape[0]):
            qi, ti = np.ascontiguousarray(Q[i]), np.ascontiguousarray(TW[i])
            _check_inputs(qi, ti, self._n)
            self._c[self.form.task_at] = _task_rate(self._psi_fn(qi), "psi_dot(q)")
            st = self._kernel(qi, ti, self._c, out[i])
            if st:
                self._raise(st, qi, ti, None if qa.ndim == 1 else i)
        return out[0] if qa.ndim == 1 else out

    def _general(self, q: ArrayLike, twist: ArrayLike) -> Array:
        """Validated path: any array-like, (6,) or (N, 6)."""
        if (type(q) is _ndarray and type(twist) is _ndarray
                and q.dtype is _F64 and twist.dtype is _F64 and q.ndim == 2 and twist.ndim == 2
                and q.shape[0] == twist.shape[0] and q.shape[1] == self._n
                and twist.shape[1] == 6):
            return self._batch(q, twist, diagnostics=False)[0]  # finiteness: kernel status 1
        q = _validate.vector_or_batch(q, self._n, "q")
        twist = _validate.vector_or_batch(twist, 6, "twist")
        if q.ndim == 1 and twist.ndim == 1:
            q, twist = np.ascontiguousarray(q), np.ascontiguousarray(twist)
            out = np.empty(self._n)
            st = self._kernel(q, twist, self._c, out)
            if st:
                self._raise(st, q, twist)
            return out
        if q.shape[:-1] != twist.shape[:-1] or q.ndim != twist.ndim:
            raise ValueError(f"q {q.shape} and twist {twist.shape} must have the same shape")
        return self._batch(q, twist, diagnostics=False)[0]

    def _batch(self, Q: Array, TW: Array, diagnostics: bool = True) -> tuple[Array, Array]:
        """Rates (N, n) and diagnostics (N, 6; a (1, 6) scratch without ``diagnostics``)."""
        n = Q.shape[0]
        out = np.empty((n, self._n))
        diag = np.empty((n, 6)) if diagnostics else self._scratch
        try:
            st = self._batch_kernel(np.ascontiguousarray(Q), np.ascontiguousarray(TW), self._c,
                                    out, diag)
        except ValueError:  # a family's Python kernel refusing a row: name the row instead
            _check_inputs(Q, TW, self._n)
            raise
        if st:
            bad = np.flatnonzero(~np.all(np.isfinite(out), axis=1))
            self._raise(st, Q, TW, int(bad[0]) if len(bad) else None)
        return out, diag

    def solve(self, q: ArrayLike, twist: ArrayLike) -> SeparationResult:
        """Joint rates with diagnostics: factors, damping used, active regions, η (eq. 25).

        Accepts (6,) or (N, 6) like :meth:`joint_velocity`; fields then gain a leading N axis.
        """
        if self._psi_fn is not None:
            return self._solve_fn(q, twist)
        if (type(q) is _ndarray and type(twist) is _ndarray and q.dtype is _F64
                and twist.dtype is _F64 and q.ndim == 1 and twist.ndim == 1):
            out = _empty(self._n)
            st = self._kernel(q, twist, self._c, out)  # status 3: not (n,) and (6,) vectors
            if st == 0:
                return self._single_result(out)
            if st != 3:
                self._raise(st, q, twist)
        q = _validate.vector_or_batch(q, self._n, "q")
        twist = _validate.vector_or_batch(twist, 6, "twist")
        single = q.ndim == 1
        if q.ndim != twist.ndim or (not single and q.shape[0] != twist.shape[0]):
            raise ValueError(f"q {q.shape} and twist {twist.shape} must have the same shape")
        qd, diag = self._batch(np.atleast_2d(q), np.atleast_2d(twist))
        k, lam = diag[:, :3], diag[:, 3:]
        eps = np.array(self.params.eps)
        active = np.abs(k) <= eps if self._code != EXACT else np.zeros_like(k, dtype=bool)
        rho = {EXACT: lambda k, lam: 1.0 / k, DR: dr, EDR: edr}[self._code]
        with np.errstate(divide="ignore", invalid="ignore"):
            eta = np.where(lam > 0, 1.0 - k * rho(k, lam), 0.0)
        res = SeparationResult(qd, k, lam, active, eta)
        if single:
            return SeparationResult(*(f[0] for f in res))
        return res

    def _solve_fn(self, q: ArrayLike, twist: ArrayLike) -> SeparationResult:
        """:meth:`solve` with ψ̇ = psi_dot(q) (a function): row by row."""
        qa = _validate.vector_or_batch(q, self._n, "q")
        tw = _validate.vector_or_batch(twist, 6, "twist")
        Q, TW = np.atleast_2d(qa), np.atleast_2d(tw)
        if qa.ndim != tw.ndim or Q.shape[0] != TW.shape[0]:
            raise ValueError(f"q {qa.shape} and twist {tw.shape} must have the same number of "
                             "rows")
        rows = [self._single_result(self._joint_velocity_fn(Q[i], TW[i]))
                for i in range(Q.shape[0])]
        if qa.ndim == 1:
            return rows[0]
        return SeparationResult(*(np.array(f) for f in zip(*rows, strict=True)))

    def _single_result(self, qd: Array) -> SeparationResult:
        """The result of a single call from the diagnostics [k1, k2, k3, λ1, λ2, λ3] its kernel
        left in c[-6:] (η = 1 - k ρ, eq. 25, by :func:`singav.reciprocals.reciprocal`).
        """
        kv, lv = self._diag_views
        active, eta = np.zeros(3, dtype=bool), np.zeros(3)
        if self._code != EXACT:
            k, lam = kv.tolist(), lv.tolist()
            for i, e in enumerate(self._eps_list):
                if abs(k[i]) <= e:
                    active[i] = True
                    if lam[i] > 0.0:
                        eta[i] = 1.0 - k[i] * _reciprocal(self._code, k[i], lam[i])
        return _new_result(SeparationResult, (qd, kv.copy(), lv.copy(), active, eta))

    # ------------------------------------------------------------------ bounds
    def reciprocal_bounds(self) -> Array:
        """B_i with |ρ_i(k)| ≤ B_i for every k (1/m, 1/m, 1); inf for ``"exact"``."""
        if self._code == EXACT:
            return np.full(3, math.inf)
        return np.array([peak_reciprocal(self.reciprocal, e, lam0)
                         for e, lam0 in zip(self.params.eps, self.params.lam0, strict=True)])

    def rate_bound(self, twist: ArrayLike) -> Array:
        """Per-joint bound (rad/s) on |thd_i| for the twist [v; w], any configuration.

        The formulas of the module docstring (the arm's family evaluates them; DH arms with
        d6 = 0: v_w = v).

        Raises:
            ValueError: for a twist that is not real, finite and within
                :data:`~singav._validate.TWIST_MAX`; for the exact reciprocal or a λ0_i = 0
                (no finite B_i); where the arm's family has not derived a bound.
        """
        twist = _validate.twist(twist)  # |twist_i| ≤ TWIST_MAX keeps the bound finite
        B = self.reciprocal_bounds()
        if not np.all(np.isfinite(B)):
            why = ("the exact reciprocal 1/k is unbounded" if self._code == EXACT else
                   f"a standard damping λ0_i = 0 leaves 1/k undamped (lam0 = "
                   f"{list(self.params.lam0)})")
            raise ValueError(f"{self.name}: rate_bound has no finite value: {why}")
        if self._task:
            if self._psi_fn is not None:
                raise ValueError(f"{self.name}: rate_bound needs a constant psi_dot, not a "
                                 "function of q")
            gain = 0.0 if self.rule is None else float(self.rule.gain)
            psi = self.psi_dot
            bound = self._family.task_rate_bound(self.arm, twist, B, self.variant,
                                                 0.0 if psi is None or callable(psi)
                                                 else float(psi), gain)
        else:
            bound = self._family.rate_bound(self.arm, twist, B, self.variant)
        if not np.all(np.isfinite(bound)):  # pragma: no cover - finite by the ranges above
            raise SolverFailure(f"{self.name}: non-finite rate bound {bound}")
        return bound
