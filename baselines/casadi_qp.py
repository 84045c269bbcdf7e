"""Damped least squares as a QP with joint limits, solved by a CasADi ``conic`` built once."""

from __future__ import annotations

import math
import threading
from typing import TYPE_CHECKING, Any, NamedTuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from singav import _validate
from singav.baselines._base import (
    Array,
    PinocchioSolver,
    check_nonnegative,
    check_positive,
    check_twist,
    jacobian_matrix,
)
from singav.baselines._boxqp import box_qp
from singav.baselines.nullspace import QD0
from singav.exceptions import SolverFailure

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: Default damping λ (units of J): small, so that the QP tracks like J⁻¹ away from singularities.
LAMBDA = 1e-3
#: Default weight w of the posture task (units of J; with ``qd0`` only).
POSTURE_WEIGHT = 1e-2
#: Largest accepted bound violation (rad/s) of a solution the plugin reports as successful.
FEAS_TOL = 1e-6
#: Default QP plugin (see :class:`CasadiQP` for the measurement behind the choice).
PLUGIN = "daqp"
#: DAQP's default primal feasibility tolerance (``DEFAULT_PRIM_TOL`` of DAQP's constants.h),
#: used when the options do not set ``{"daqp": {"primal_tol": ...}}``.
DAQP_PRIMAL_TOL = 1e-6

_QUIET = {"print_iter": False, "print_header": False, "print_info": False}

#: Per-plugin options: quiet, and tolerances tight enough for 1e-6 agreement with DLS.
PLUGIN_OPTIONS: dict[str, dict[str, Any]] = {
    "daqp": {},
    "qpoases": {"printLevel": "none", "sparse": False},
    "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-10, "eps_rel": 1e-10,
                      "max_iter": 100000, "polishing": False}},
    "proxqp": {"proxqp": {"eps_abs": 1e-9}},
    "qrqp": dict(_QUIET),
    "ipqp": {"print_iter": False, "print_header": False, "print_info": False},
    "highs": {"highs": {"output_flag": False}},
    "piqp": {"piqp": {"verbose": False}},
}
PLUGINS = tuple(PLUGIN_OPTIONS)


class QPSolution(NamedTuple):
    """How :class:`CasadiQP` obtained its last result (:attr:`CasadiQP.last`).

    Attributes:
        x: the returned joint rates (rad/s), within the bounds exactly.
        source: ``"plugin"`` (the plugin's point, within ``feas_tol``), ``"clipped"`` (the
            plugin's point clipped to the bounds, its violation within the plugin's own
            tolerance, then refined) or ``"fallback"`` (:func:`baselines._boxqp.box_qp`).
        violation: largest bound violation (rad/s) of the plugin's point (inf if it failed).
        tolerance: largest accepted violation (rad/s) for clipping (see :class:`CasadiQP`).
        status: the plugin's return status (or the exception text).
    """

    x: Array
    source: str
    violation: float
    tolerance: float
    status: str


def daqp_tolerance(H: ArrayLike, primal_tol: float = DAQP_PRIMAL_TOL) -> Array:
    """Bound violation (rad/s) per variable that DAQP accepts with primal tolerance ``primal_tol``.

    DAQP factors ``H = RᵀR`` and works in ``u = R x + R⁻ᵀ g``; a bound ``x_i ≤ b`` becomes the
    half-space ``r_iᵀ u ≤ …`` with ``r_i`` row ``i`` of ``R⁻¹``, normalised to unit length
    (``normalize_Rinv`` in DAQP's utils.c), and is declared satisfied to ``primal_tol`` in
    that normalised form. Back in x this is a violation of up to
    ``primal_tol · ‖r_i‖ = primal_tol · sqrt((H⁻¹)_ii)``: large for an ill-conditioned H, e.g.
    ≈ 7e-4 rad/s for λ = 1e-3 at a singularity (``(H⁻¹)_ii ≤ 1/(2λ²)``). Position bounds
    (``A = I``) are normalised the same way. Returns inf where H is not positive definite.
    """
    H = np.asarray(H, dtype=np.float64)
    w, V = np.linalg.eigh(H)
    if not w[0] > 0.0:
        return np.full(H.shape[0], np.inf)
    return primal_tol * np.sqrt((V * V) @ (1.0 / w))


def qp_matrices(J: ArrayLike, twist: ArrayLike, lambda_: float, qd0: Array | None = None,
                posture_weight: float = 0.0) -> tuple[Array, Array]:
    """``(H, g)`` of ``½ q̇ᵀ H q̇ + gᵀ q̇`` equal, up to a constant, to
    ``‖J q̇ - ẋ‖² + λ² ‖q̇‖² + w² ‖q̇ - q̇_0‖²`` (the last term, the posture task, only with
    ``qd0``; w = ``posture_weight``).

    ``H = 2 (JᵀJ + (λ² + w²) I)``, ``g = -2 (Jᵀ ẋ + w² q̇_0)``.

    Raises:
        ValueError: for a J or twist that is not finite, or so large that JᵀJ or Jᵀẋ
            overflows (no arm's Jacobian comes near: its entries are lengths in m and 1).
    """
    J = jacobian_matrix(J)
    twist = check_twist(twist)
    n = J.shape[1]
    w2 = posture_weight**2 if qd0 is not None else 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        H = 2.0 * (J.T @ J + (lambda_**2 + w2) * np.eye(n))
        g = -2.0 * (J.T @ twist)
        if qd0 is not None:
            g = g - 2.0 * w2 * qd0
    if not (np.all(np.isfinite(H)) and np.all(np.isfinite(g))):
        raise ValueError(f"J (largest |entry| {np.max(np.abs(J)):.3g}) and twist (largest "
                         f"|component| {np.max(np.abs(twist)):.3g}) overflow JᵀJ or Jᵀẋ: no "
                         "QP can be formed")
    return H, g


class CasadiQP(PinocchioSolver):
    """Damped least squares with joint-velocity (and position) limits as a QP.

    ``min_q̇ ‖J q̇ - ẋ‖² + λ² ‖q̇‖²`` subject to ``|q̇_i| ≤ arm.qd_max[i]`` (simple bounds) and,
    if ``dt`` is given, ``q_min ≤ q + q̇ dt ≤ q_max`` (linear constraint ``A = I``, bounds
    ``(q_min - q)/dt ≤ q̇ ≤ (q_max - q)/dt``). With inactive limits this is constant-λ DLS.

    Posture task (redundant arms, ``qd0``): the cost gains ``w² ‖q̇ - q̇_0‖²`` (w =
    ``posture_weight``, default 1e-2, units of J), so that with inactive limits
    ``q̇ = (JᵀJ + (λ² + w²) I)⁻¹ (Jᵀ ẋ + w² q̇_0)``: in the null space of J the rates are
    ``w²/(λ² + w²) N q̇_0`` (99 % of the task with the defaults), along the task directions the
    posture term acts as a damping λ² + w² (1.01e-4 with the defaults: the QP's tracking changes
    by that much). A soft secondary task (a weighted cost, as in QP-based IK), not a strict
    projection.

    The solver is built once (``casadi.conic`` with fixed dense sparsity: H n x n, A n x n
    identity or empty without ``dt``) and called per step through a buffer (:meth:`_buffer`).
    Its status is checked on every call (``stats()["success"]``); a failure or infeasibility raises
    :class:`singav.SolverFailure` — no stale or partial result is returned.

    Reference: the DLS objective of Nakamura & Hanafusa (1986) / Wampler (1986) with the bound
    constraints of QP-based resolved-rate control (e.g. Kanoun, Lamiraux & Wieber, IEEE T-RO
    27(4), 2011); solvers from CasADi (Andersson et al., Math. Prog. Comp. 11, 2019).

    Plugin: default ``"daqp"`` (dual active-set, Arnström, Bemporad & Axehill, IEEE TAC 2022).
    Measured with ``singav qp-plugins -n 1000`` (1000 random configurations per arm,
    2-core AMD EPYC): the bare conic call takes ≈ 25 µs median and a full
    :meth:`joint_velocity` ≈ 150 µs with ``casadi.DM`` arguments (most of it their conversion;
    less through the buffer now used, see ``singav bench``); it agrees
    with constant-λ DLS to 1e-13 (σ_6 ≥ 0.08) and 3e-10 (all configurations) with inactive
    limits, and never failed. ``qrqp`` and ``ipqp`` are as fast but ``qrqp`` reported success on
    points violating the bounds (caught by the feasibility check below, ~10 % of calls with
    active limits) and ``ipqp`` loses accuracy on ill-conditioned J (3e-1); ``qpoases``,
    ``osqp``, ``piqp`` take ≈ 40-50 µs and are accurate only to 1e-6-1e-5; ``proxqp`` fails on
    ill-conditioned J (err 0.5) and ``highs`` is inaccurate throughout with these options. The
    table is in ``docs/baselines.md``. ``hpipm`` segfaults on this problem (project design
    notes) and is not offered.

    Every returned solution is checked independently and lies within the bounds exactly
    (singav's own safeguard, not part of the cited methods):

    1. a reported success violating the bounds by at most ``feas_tol`` is returned clipped to
       them (``source = "plugin"``);
    2. a larger violation that is still within the plugin's own tolerance is clipped as well
       (``"clipped"``). For DAQP that tolerance is ``feas_tol + primal_tol · sqrt((H⁻¹)_ii)``
       per joint (:func:`daqp_tolerance`): DAQP checks its bounds after normalising them in
       the Cholesky coordinates of H, so near a singularity (H ≈ 2λ² I in the singular
       direction) it accepts violations of 1e-6 … 5e-4 rad/s, as found at 2-9 of 102,900
       near-singular puma560 inputs (``singav qp-search``; regression cases in
       ``tests/test_baselines_qp.py``). Clipping moves the point by at most that tolerance,
       but the rest of DAQP's point is off by as much (up to 4e-4 rad/s measured), which
       would show as jitter near singularities; so the clipped point is then refined to the
       exact optimum by :func:`baselines._boxqp.box_qp` (1-3 active-set steps from there; the
       clipped point itself is returned if that does not converge). Other plugins:
       ``feas_tol`` only;
    3. otherwise (a larger violation, a failed status, a non-finite point or an exception),
       the fallback solves the same QP exactly with :func:`baselines._boxqp.box_qp` (primal
       active set on the box, feasible iterates; needs λ > 0), started from the plugin's
       clipped point (``"fallback"``);
    4. only if the bounds themselves are contradictory (with ``dt``: a position limit farther
       than ``qd_max · dt``, so no rate is feasible) or the fallback does not converge, it
       raises :class:`singav.SolverFailure`. A feasible request never aborts.

    :attr:`last` records how the last result was obtained (:class:`QPSolution`). With
    ``fallback=False`` steps 3-4 raise :class:`singav.SolverFailure` instead (the plugin's
    own reliability, as measured by ``singav qp-plugins`` and ``singav qp-search``).

    Args:
        arm: the arm (its ``qd_max`` (rad/s), ``q_min``, ``q_max`` (rad) are the limits).
        lambda_: damping λ (units of J, ≥ 0); default 1e-3. With λ = 0 the Hessian is singular
            at a singularity; keep λ > 0 there.
        dt: time step (s, > 0) for the position limits; ``None`` (default) imposes none.
        plugin: one of :data:`PLUGINS`; default ``"daqp"``.
        options: extra plugin options merged over :data:`PLUGIN_OPTIONS` [plugin].
        feas_tol: bound violation (rad/s, > 0) of a reported success accepted from any
            plugin (then clipped); default 1e-6.
        fallback: solve with :func:`baselines._boxqp.box_qp` when the plugin fails (default
            True); False raises :class:`singav.SolverFailure` instead.
        qd0: the posture task's joint velocity q̇_0 (rad/s, (n,)) or a function of q;
            default none (no posture term).
        posture_weight: w, the posture task's weight (units of J, ≥ 0); default 1e-2.
    """

    name = "qp"
    PARAMS = ("lambda_", "dt", "plugin", "feas_tol")
    NULL_SPACE = True
    bench_calls = 2000
    nominal_call_us = 36.0

    def __init__(self, arm: Arm, *, lambda_: float = LAMBDA, dt: float | None = None,
                 plugin: str = PLUGIN, options: dict[str, Any] | None = None,
                 feas_tol: float = FEAS_TOL, fallback: bool = True, qd0: QD0 = None,
                 posture_weight: float = POSTURE_WEIGHT) -> None:
        super().__init__(arm, qd0=qd0)
        self.posture_weight = check_nonnegative(posture_weight, "posture_weight")
        self.feas_tol = check_positive(feas_tol, "feas_tol")
        if not isinstance(fallback, bool):
            raise ValueError(f"fallback must be True or False, got {fallback!r}")
        self.fallback = fallback
        #: How the last result was obtained (None before the first call).
        self.last: QPSolution | None = None
        self.lambda_ = check_nonnegative(lambda_, "lambda_")
        self.dt = None if dt is None else check_positive(dt, "dt")
        if plugin not in PLUGIN_OPTIONS:
            raise ValueError(f"unknown QP plugin {plugin!r}; known: {', '.join(PLUGINS)}")
        if not ca.has_conic(plugin):  # pragma: no cover - all ship with the casadi wheels
            raise ValueError(f"QP plugin {plugin!r} is not available in this casadi build")
        self.plugin = plugin
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options must be a dict, got {type(options).__name__}")
        opts: dict[str, Any] = {"error_on_fail": False, **PLUGIN_OPTIONS[plugin],
                                **(options or {})}
        #: DAQP's primal tolerance (see :func:`daqp_tolerance`); None for other plugins.
        self._primal_tol = (float(opts.get("daqp", {}).get("primal_tol", DAQP_PRIMAL_TOL))
                            if plugin == "daqp" else None)
        n = self.n
        a_sp = ca.Sparsity.diag(n) if self.dt is not None else ca.Sparsity(0, n)
        self._solver = ca.conic("singav_qp", plugin, {"h": ca.Sparsity.dense(n, n), "a": a_sp},
                                opts)
        self._lbx = ca.DM(-np.asarray(arm.qd_max, dtype=float))
        self._ubx = ca.DM(np.asarray(arm.qd_max, dtype=float))
        self._a = ca.DM.eye(n) if self.dt is not None else ca.DM(0, n)
        self._fast = self._buffer(self._solver)
        # the buffer, the CasADi function's memory and ``last`` are this solver's own: one
        # call at a time (threads sharing the solver wait; each gets its own correct result)
        self._mutex = threading.Lock()

    def describe(self) -> dict[str, Any]:
        """The parameters (:meth:`PinocchioSolver.describe`), with the posture task's weight
        when there is one.
        """
        out = super().describe()
        if self.qd0 is not None:
            out["posture_weight"] = self.posture_weight
        return out

    def _buffer(self, solver: ca.Function) -> tuple[Any, ...]:
        """Zero-copy call of ``solver`` (``Function.buffer``): numpy arrays bound once.

        Converting H and g to ``casadi.DM`` on every call cost ≈ 30 µs of the ≈ 85 µs of a
        keyword call; through the buffer casadi reads the arguments in place from arrays that
        each call overwrites (the column-major nonzeros of the dense H: the same numbers), so
        the solver sees bit-identical input. Returns (solver, buffer, eval, inputs by name,
        outputs, x).
        """
        buf, ev = solver.buffer()
        fixed = {"a": np.asarray(self._a.nonzeros(), dtype=float),
                 "lbx": np.asarray(self._lbx.nonzeros(), dtype=float),
                 "ubx": np.asarray(self._ubx.nonzeros(), dtype=float)}
        args = {}
        for i in range(solver.n_in()):
            name = solver.name_in(i)
            args[name] = fixed.get(name, np.zeros(solver.nnz_in(i)))
            # casadi's stubs give the C signature (pointer, size); Python passes a buffer
            buf.set_arg(i, memoryview(args[name]))  # type: ignore[call-arg, arg-type]
        res = [np.zeros(solver.nnz_out(i)) for i in range(solver.n_out())]
        for i, r in enumerate(res):
            buf.set_res(i, memoryview(r))  # type: ignore[call-arg, arg-type]
        return solver, buf, ev, args, res, res[solver.index_out("x")]

    def solve_jacobian(self, J: ArrayLike, twist: ArrayLike, q: ArrayLike | None = None,
                       ) -> Array:
        """Joint rates (rad/s) for the twist (m/s, rad/s) with the given 6 x n Jacobian.

        ``q`` (rad) is needed only when the solver has a ``dt`` (position limits) or a posture
        task that is a function of q.
        """
        J = self.check_jacobian(J)
        if q is not None:
            q = _validate.vector(q, self.n, "q")
        H, g = qp_matrices(J, twist, self.lambda_, self.secondary(q), self.posture_weight)
        if self.dt is None:
            return self._call(H, g, None, None)
        if q is None:
            raise ValueError("q is required when the QP has position limits (dt given)")
        lba = (self.arm.q_min - q) / self.dt
        uba = (self.arm.q_max - q) / self.dt
        return self._call(H, g, lba, uba)

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        return self.solve_jacobian(J, twist, q)

    def conic(self, H: ca.DM, g: ca.DM) -> dict[str, ca.DM]:
        """The bare plugin call on prebuilt ``casadi.DM`` arguments H (n x n), g (n,) with the
        velocity bounds and no position bounds: no conversion, no check of the result.

        For timing the plugin alone (``singav qp-plugins``); :meth:`joint_velocity` is the
        checked solver.
        """
        empty = ca.DM(0, 1)
        return self._solver(h=H, g=g, a=self._a, lbx=self._lbx, ubx=self._ubx, lba=empty,
                            uba=empty)

    def _call(self, H: Array, g: Array, lba: Array | None, uba: Array | None) -> Array:
        """Solve with H, g (and the position bounds lba, uba if ``dt``); checked result.

        Calls the conic through its buffer (:meth:`_buffer`), or with ``casadi.DM`` keyword
        arguments if :attr:`_solver` was replaced; then the checks of the class docstring.
        Thread-safe: calls from several threads on one solver are serialised by a lock (the
        buffer and the plugin's memory are shared).
        """
        with self._mutex:
            return self._call_locked(H, g, lba, uba)

    def _call_locked(self, H: Array, g: Array, lba: Array | None, uba: Array | None) -> Array:
        lo = -self.arm.qd_max if lba is None else np.maximum(-self.arm.qd_max, lba)
        hi = self.arm.qd_max if uba is None else np.minimum(self.arm.qd_max, uba)
        if np.any(lo > hi):
            j = int(np.flatnonzero(lo > hi)[0])
            raise SolverFailure(
                f"QP infeasible: joint {j + 1} needs a rate in [{lo[j]:.6g}, {hi[j]:.6g}] rad/s "
                "(position limit beyond reach within dt at the velocity limit)")
        solver, buf, ev, args, _, xbuf = self._fast
        try:
            if solver is self._solver:
                args["h"][:] = H.ravel(order="F")
                args["g"][:] = g
                if lba is not None:
                    args["lba"][:] = lba
                    args["uba"][:] = uba
                ev()
                stats = buf.stats()
                x = xbuf.copy()
            else:
                empty = ca.DM(0, 1)
                out = self._solver(h=ca.DM(H), g=ca.DM(g), a=self._a, lbx=self._lbx,
                                   ubx=self._ubx, lba=empty if lba is None else ca.DM(lba),
                                   uba=empty if uba is None else ca.DM(uba))
                stats = self._solver.stats()
                x = np.asarray(out["x"], dtype=np.float64).reshape(self.n)
            ok = bool(stats.get("success", False))
            status = str(stats.get("return_status", "unknown status"))
        except RuntimeError as exc:  # casadi raises on ill-posed input
            x, ok, status = np.full(self.n, np.nan), False, str(exc)
        finite = all(map(math.isfinite, x.tolist()))  # faster than numpy for 6 entries
        worst = max((lo - x).tolist() + (x - hi).tolist()) if finite else math.inf
        if ok and worst <= self.feas_tol:
            return self._done(x if worst <= 0.0 else np.clip(x, lo, hi), "plugin", worst,
                              self.feas_tol, status)
        tol = self.feas_tol
        if ok and finite and self._primal_tol is not None:  # only computed when needed
            tol_i = self.feas_tol + daqp_tolerance(H, self._primal_tol)
            if np.all(np.maximum(lo - x, x - hi) <= tol_i):
                x = np.clip(x, lo, hi)
                res = box_qp(H, g, lo, hi, x0=x)  # refine: DAQP's point is off by ~tol_i
                return self._done(res.x if res.converged else x, "clipped", worst,
                                  float(np.max(tol_i)), status)
            tol = float(np.max(tol_i))
        why = (f"reported success but violates the bounds by {worst:.3g} rad/s" if ok and finite
               else f"returned non-finite rates {x}" if ok else f"failed: {status}")
        if not self.fallback:
            raise SolverFailure(f"QP ({self.plugin}) {why}")
        res = box_qp(H, g, lo, hi, x0=np.clip(x, lo, hi) if finite else None)
        if not res.converged:
            raise SolverFailure(f"QP ({self.plugin}) {why}, and the box-QP fallback did not "
                                f"converge (KKT residual {res.kkt:.3g} after {res.iterations} "
                                "iterations)")
        return self._done(res.x, "fallback", worst, tol, status)

    def _done(self, x: Array, source: str, worst: float, tol: float, status: str) -> Array:
        self.last = QPSolution(x, source, worst, tol, status)
        return x
