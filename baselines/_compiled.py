"""Compiled baselines on the Jacobian: a thin SVD and the SVD-based methods, single call and batch.

The numpy functions of each baseline module (:func:`singav.baselines.dls.dls_rates`,
:func:`~singav.baselines.sdls.sdls_step`, :func:`~singav.baselines.jparse.jparse_matrix`, ...)
stay the reference; this module computes the same formulas in numba kernels on a 6 x n
Jacobian ``J`` (rows ``[v; w]``, m/rad and rad/rad; n ≥ 6 joints).

* ``_svd`` — the thin SVD ``J = U diag(s) Vᵀ`` (U 6x6, s (6,) descending, V n x 6) by
  one-sided Jacobi rotations (M. R. Hestenes, "Inversion of matrices by biorthogonalization
  and related results", J. SIAM 6(1), 1958) on the rows of J, i.e. the columns of Jᵀ: rotate
  pairs of rows until every pair is orthogonal to working precision,
  ``|b_pᵀb_q| ≤ n ε_mach ‖b_p‖‖b_q‖``; then ``s_i = ‖b_i‖``, ``v_i = b_i/s_i``, and U is the
  product of the rotations. Jacobi is accurate for small singular values (J. Demmel,
  K. Veselić, "Jacobi's method is more accurate than QR", SIAM J. Matrix Anal. Appl. 13(4),
  1992) and deterministic. J is first scaled by a power of two (exact) so that its largest
  entry is in [0.5, 1): no square over- or underflows. A row whose squared norm falls below
  :data:`TINY` (after the scaling) counts as zero: its σ is 0 exactly and its ``v_i``
  completes V to an orthonormal set.
* one formula per method, run on the SVD — ``_direct``, ``_dls``, ``_selective``, ``_sdls``,
  ``_jparse``, ``_pinv`` — each the one compiled implementation of its reference function,
  and one kernel per method, ``<method>_kernel(Js, TW, c, OUT, ST)``: Js (N, 6, n)
  Jacobians, TW (N, 6) twists, OUT (N, n) rates, ST (N,) each row's status (the loop
  ``_rows``). A single call is the same kernel on a batch of one row (views, no copy), so
  single call and batch agree bit for bit.

Each kernel returns a status instead of raising, the first failing row's (each row's in ST):
:data:`OK` 0; :data:`BAD_INPUT` 1, J or the twist not finite or ``|twist_i| > TWIST_MAX``;
:data:`SINGULAR` 2, the direct inverse at ``σ_6 < rcond σ_1``; :data:`BAD_SHAPE` 3;
:data:`NO_CONVERGENCE` 4, the SVD not converged in :data:`MAX_SWEEPS` sweeps (never seen);
:data:`NONFINITE` 5, non-finite rates (an overflow). Rows with a status 1-4 get NaN rates.
:class:`Kernel` is the Python side: it validates, calls, and turns a status into the exception
the reference code raises.

Constants: one array ``c`` (:data:`C_SIZE`) per solver: ``c[0:6]`` receives the singular values
of the last row (scratch), ``c[6:10]`` holds the method's parameters (:data:`PARAMS`).

Compilation (numba, ``cache=True``) is lazy and per method: a kernel is compiled, or loaded
from numba's cache, the first time a :class:`Kernel` of its method runs (:func:`compiled`),
for one explicit signature with arrays of any layout (C- or Fortran-ordered input and views
share it; no second specialization is ever compiled). ``_svd`` is a separate compiled function
shared by every method's kernel; the formulas and the loop are inlined into each kernel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit, types
from numba.core.dispatcher import Dispatcher
from numpy.typing import ArrayLike, NDArray

from singav import _validate
from singav._validate import ANGLE_MAX, TWIST_MAX
from singav.arms.chain import CHAIN, chain_jacobian_into, chain_jacobian_with
from singav.exceptions import SingularConfiguration, SolverFailure
from singav.jit import STEP_SIGNATURE, compiled_for
from singav.kernels_common import within6
from singav.solver import HALTED, CompiledStep

Array = NDArray[np.float64]

OK, BAD_INPUT, SINGULAR, BAD_SHAPE, NO_CONVERGENCE, NONFINITE = 0, 1, 2, 3, 4, 5
#: Machine epsilon of float64. The Jacobi rotations stop at |b_pᵀb_q| ≤ n EPS ‖b_p‖‖b_q‖ for
#: rows of n entries: n ε_mach bounds the rounding of the n-term product itself, so a smaller
#: threshold is not always reachable (a rotation by an angle below the rounding of the rows
#: changes nothing, and the sweeps would repeat it; seen at ε_mach on 1 of 1500 6x7
#: Jacobians).
EPS = float(np.finfo(np.float64).eps)
#: Sweep cap of the Jacobi iteration (Jacobians of the shipped arms, 6x6 and 6x7: 4-15 sweeps,
#: 6-7 on average).
MAX_SWEEPS = 60
#: Squared row norm, of J scaled to max |J_ij| in [0.5, 1), below which a row counts as zero
#: (its σ_i < 1e-145 max |J_ij|, far below the rounding ε_mach σ_1 of every other σ).
TINY = 1e-290
#: Layout of the constants: c[SIGMA:SIGMA + 6] the singular values of the last Jacobian,
#: c[P:P + 4] the method's parameters (:data:`PARAMS`).
SIGMA, P, C_SIZE = 0, 6, 10
#: Parameters of each method, in their order in c[P:].
PARAMS: dict[str, tuple[str, ...]] = {
    "direct": ("rcond",),
    "dls": ("lambda_max", "eps"),
    "selective": ("lambda_max", "eps", "variant"),  # variant 0 per_value, 1 smallest
    "sdls": ("gamma_max", "dt", "rank_tol"),
    "jparse": ("gamma", "gain_position", "gain_angular"),
    "pinv": (),
}
#: Values of ``backend`` of the baseline classes: the compiled kernels or the numpy reference.
BACKENDS = ("compiled", "reference")


def check_backend(backend: str) -> str:
    """``backend`` if it is one of :data:`BACKENDS`, else ``ValueError``."""
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return backend


# ----------------------------------------------------------------------------- SVD
@njit(cache=True, error_model="numpy")
def _svd(J, U, s, V, B):
    """Thin SVD of J (6, n) into U (6, 6), s (6,) descending and V (n, 6); B (6, n) scratch.

    One-sided Jacobi on the rows of J (the module docstring). Returns OK or NO_CONVERGENCE.
    The same operations for every n; a 6 x 6 J runs them with n = 6 known to the compiler
    (loops of constant length, unrolled: about 20 % faster, bit for bit the same).
    """
    if J.shape[1] == 6:
        return _svd_n(J, U, s, V, B, 6)
    return _svd_n(J, U, s, V, B, J.shape[1])


@njit(cache=True, inline="always", error_model="numpy")
def _svd_n(J, U, s, V, B, n):  # noqa: C901 - one compiled loop nest (Jacobi sweeps), kept whole
    """:func:`_svd` with the number of columns n of J given."""
    amax = 0.0
    for i in range(6):
        for k in range(n):
            amax = max(amax, abs(J[i, k]))
    scale = math.ldexp(1.0, -math.frexp(amax)[1]) if amax > 0.0 else 1.0
    for i in range(6):
        for k in range(n):
            B[i, k] = J[i, k] * scale
        for k in range(6):
            U[i, k] = 1.0 if i == k else 0.0
    tol = n * EPS
    converged = False
    for _ in range(MAX_SWEEPS):
        rotated = False
        for p in range(5):
            for q in range(p + 1, 6):
                a, b, g = 0.0, 0.0, 0.0
                for k in range(n):
                    x, y = B[p, k], B[q, k]
                    a += x * x
                    b += y * y
                    g += x * y
                if a < TINY or b < TINY or abs(g) <= tol * math.sqrt(a) * math.sqrt(b):
                    continue
                rotated = True
                # the rotation that makes rows p and q orthogonal: tan θ = t, the smaller root
                # of t² + 2ζt - 1 = 0 (|θ| ≤ π/4)
                zeta = (b - a) / (2.0 * g)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                for k in range(n):
                    x, y = B[p, k], B[q, k]
                    B[p, k] = cs * x - sn * y
                    B[q, k] = sn * x + cs * y
                for k in range(6):
                    x, y = U[k, p], U[k, q]
                    U[k, p] = cs * x - sn * y
                    U[k, q] = sn * x + cs * y
        if not rotated:
            converged = True
            break
    if not converged:
        return NO_CONVERGENCE
    for i in range(6):
        a = 0.0
        for k in range(n):
            a += B[i, k] * B[i, k]
        s[i] = math.sqrt(a)
    for i in range(6):  # selection sort, descending (ties keep their order)
        m = i
        for j in range(i + 1, 6):
            if s[j] > s[m]:
                m = j
        if m != i:
            s[i], s[m] = s[m], s[i]
            for k in range(n):
                B[i, k], B[m, k] = B[m, k], B[i, k]
            for k in range(6):
                U[k, i], U[k, m] = U[k, m], U[k, i]
    for i in range(6):
        if s[i] * s[i] >= TINY:
            for k in range(n):
                V[k, i] = B[i, k] / s[i]
            s[i] = s[i] / scale
        else:
            s[i] = 0.0
            _complete(V, i)
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _complete(V, i):
    """V[:, i] := a unit vector orthogonal to V[:, :i] (orthonormal columns, i < n).

    The unit vector e_k least in the span of V[:, :i] (smallest Σ_j V[k, j]², so that its
    projection out of the span has squared norm ≥ (n - i)/n), projected out twice, normalised.
    """
    n = V.shape[0]
    best, least = 0, math.inf
    for k in range(n):
        w = 0.0
        for j in range(i):
            w += V[k, j] * V[k, j]
        if w < least:
            best, least = k, w
    for k in range(n):
        V[k, i] = 1.0 if k == best else 0.0
    for _ in range(2):
        for j in range(i):
            d = 0.0
            for k in range(n):
                d += V[k, j] * V[k, i]
            for k in range(n):
                V[k, i] -= d * V[k, j]
    nv = 0.0
    for k in range(n):
        nv += V[k, i] * V[k, i]
    nv = math.sqrt(nv)
    for k in range(n):
        V[k, i] /= nv


@njit(cache=True, inline="always")
def _scratch(n):
    """The work arrays of a row, views of one allocation: U (6, 6), s (6,), V (n, 6), B (6, n),
    g (6,) gains, w (n,) one joint vector.
    """
    W = np.empty(48 + 13 * n)
    U = W[0:36].reshape((6, 6))
    s = W[36:42]
    V = W[42:42 + 6 * n].reshape((n, 6))
    B = W[42 + 6 * n:42 + 12 * n].reshape((6, n))
    g = W[42 + 12 * n:48 + 12 * n]
    w = W[48 + 12 * n:48 + 13 * n]
    return U, s, V, B, g, w


@njit(cache=True, error_model="numpy")
def svd_single(J, U, s, V):
    """The thin SVD of J (6, n ≥ 6, finite) into U (6, 6), s (6,), V (n, 6); returns a status."""
    n = J.shape[1]
    if J.shape[0] != 6 or n < 6 or U.shape != (6, 6) or s.shape[0] != 6 or V.shape != (n, 6):
        return BAD_SHAPE
    for i in range(6):
        for k in range(n):
            if not math.isfinite(J[i, k]):
                return BAD_INPUT
    _, _, _, B, _, _ = _scratch(n)
    return _svd(J, U, s, V, B)


# ----------------------------------------------------------------------------- shared pieces
@njit(cache=True, inline="always")
def _inputs_ok(J, tw):
    """J finite and every |tw_i| ≤ TWIST_MAX (False for NaN)."""
    ok = True
    for i in range(6):
        ok = ok and abs(tw[i]) <= TWIST_MAX
        for k in range(J.shape[1]):
            ok = ok and math.isfinite(J[i, k])
    return ok


@njit(cache=True, inline="always")
def _finite_status(out):
    for k in range(out.shape[0]):
        if not math.isfinite(out[k]):
            return NONFINITE
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _filtered(U, g, V, tw, out):
    """Out := Σ_i g_i v_i (u_iᵀ tw), the rates of a filtered SVD inverse."""
    n = V.shape[0]
    for k in range(n):
        out[k] = 0.0
    for i in range(6):
        y = 0.0
        for k in range(6):
            y += U[k, i] * tw[k]
        z = g[i] * y
        for k in range(n):
            out[k] += V[k, i] * z


@njit(cache=True, inline="always", error_model="numpy")
def _schedule(sigma, epsilon, lambda_max):
    """λ² = (1 - (σ/ε)²) λ_max² for σ < ε, else 0 (the reference ``damping_schedule``)."""
    ratio = sigma / epsilon
    return (1.0 - ratio * ratio) * (lambda_max * lambda_max) if sigma < epsilon else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _gain(sigma, lam2):
    """σ/(σ² + λ²), 0 where both vanish (the reference ``damped_gains``)."""
    den = sigma * sigma + lam2
    return sigma / den if den > 0.0 else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _clamp_max_abs(w, d):
    """W scaled by d / max|w_k| if that maximum exceeds d (the reference ``clamp_max_abs``)."""
    m = 0.0
    for k in range(w.shape[0]):
        m = max(m, abs(w[k]))
    if m > d:
        f = d / m
        for k in range(w.shape[0]):
            w[k] = w[k] * f


# ----------------------------------------------------------------------------- the methods
# Each formula runs after the SVD of J (U, s, V) and writes the rates into out; g (6,) and
# w (n,) are scratch, B (6, n) too (free after the SVD). Returns a status.
@njit(cache=True, inline="always", error_model="numpy")
def _direct(J, tw, c, out, U, s, V, B, g, w):
    """Direct inverse ``V Σ⁻¹ Uᵀ ẋ`` (J⁻¹ẋ for n = 6, the minimum-norm J⁺ẋ for n > 6),
    SINGULAR where ``not σ_6 ≥ rcond σ_1`` or σ_1 = 0 (reference ``direct_rates``);
    c[P] = rcond.
    """
    if not s[5] >= c[P] * s[0] or s[0] == 0.0:
        return SINGULAR
    for i in range(6):
        g[i] = 1.0 / s[i]
    _filtered(U, g, V, tw, out)
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _dls(J, tw, c, out, U, s, V, B, g, w):
    """DLS ``Σ σ_i/(σ_i² + λ²) v_i u_iᵀ ẋ``, λ² from σ_6 (reference ``dls_rates``);
    c[P] = λ_max, c[P+1] = ε.
    """
    lam2 = _schedule(s[5], c[P + 1], c[P])
    for i in range(6):
        g[i] = _gain(s[i], lam2)
    _filtered(U, g, V, tw, out)
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _selective(J, tw, c, out, U, s, V, B, g, w):
    """Selective damping, λ_i² per singular value (c[P+2] = 0) or the σ_6-based λ² on every
    σ_i < ε (c[P+2] = 1) (reference ``selective_rates``); c[P] = λ_max, c[P+1] = ε.
    """
    lmax, eps = c[P], c[P + 1]
    smallest = _schedule(s[5], eps, lmax)
    for i in range(6):
        if c[P + 2] == 0.0:
            lam2 = _schedule(s[i], eps, lmax)
        else:
            lam2 = smallest if s[i] < eps else 0.0
        g[i] = _gain(s[i], lam2)
    _filtered(U, g, V, tw, out)
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _sdls(J, tw, c, out, U, s, V, B, g, w):
    """SDLS (reference ``sdls_step`` on ``e = ẋ dt``, divided by dt); c[P] = γ_max (rad),
    c[P+1] = dt (s), c[P+2] = the rank tolerance (σ_i ≤ tol σ_1 skipped).

    ``α_i = u_iᵀe``, ``N_i = ‖u_i[:3]‖ + ‖u_i[3:]‖``, ``ρ_j = ‖J[:3, j]‖ + ‖J[3:, j]‖``,
    ``M_i = σ_i⁻¹ Σ_j |v_{j,i}| ρ_j``, ``γ_i = min(1, N_i/M_i) γ_max``,
    ``Δθ = ClampMaxAbs(Σ_i ClampMaxAbs(σ_i⁻¹ α_i v_i, γ_i), γ_max)``. BAD_INPUT where some
    ``|e_k| > TWIST_MAX`` (the reference refuses e). g holds e, B[0] holds ρ.
    """
    n = J.shape[1]
    gamma_max, dt = c[P], c[P + 1]
    for k in range(6):
        g[k] = tw[k] * dt
        if not abs(g[k]) <= TWIST_MAX:
            return BAD_INPUT
    rho = B[0]
    for j in range(n):
        rho[j] = (math.sqrt(J[0, j] * J[0, j] + J[1, j] * J[1, j] + J[2, j] * J[2, j])
                  + math.sqrt(J[3, j] * J[3, j] + J[4, j] * J[4, j] + J[5, j] * J[5, j]))
    for k in range(n):
        out[k] = 0.0
    for i in range(6):
        if not s[i] > c[P + 2] * s[0]:
            continue  # σ_i = 0 to rounding: SDLS sums only over σ_i ≠ 0
        N = (math.sqrt(U[0, i] * U[0, i] + U[1, i] * U[1, i] + U[2, i] * U[2, i])
             + math.sqrt(U[3, i] * U[3, i] + U[4, i] * U[4, i] + U[5, i] * U[5, i]))
        M = 0.0
        for j in range(n):
            M += abs(V[j, i]) * rho[j]
        M = M / s[i]
        gamma_i = min(1.0, N / M) * gamma_max
        alpha = 0.0
        for k in range(6):
            alpha += U[k, i] * g[k]
        a = alpha / s[i]
        for k in range(n):
            w[k] = a * V[k, i]
        _clamp_max_abs(w, gamma_i)
        for k in range(n):
            out[k] += w[k]
    _clamp_max_abs(out, gamma_max)
    for k in range(n):
        out[k] = out[k] / dt
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _jparse(J, tw, c, out, U, s, V, B, g, w):
    """J-PARSE ``Σ_{σ_i > γσ_1} v_i u_iᵀẋ/σ_i + Σ_{σ_i ≤ γσ_1} σ_i/(γσ_1)² v_i u_iᵀ K ẋ``,
    K = diag(k_p I3, k_w I3) (reference ``jparse_matrix``); c[P] = γ, c[P+1] = k_p,
    c[P+2] = k_w. Zero rates for J = 0.
    """
    n = J.shape[1]
    for k in range(n):
        out[k] = 0.0
    if s[0] == 0.0:
        return OK
    thr = c[P] * s[0]
    for i in range(6):
        y = 0.0
        if s[i] > thr:
            for k in range(6):
                y += U[k, i] * tw[k]
            z = y / s[i]
        else:
            for k in range(6):
                y += U[k, i] * ((c[P + 1] if k < 3 else c[P + 2]) * tw[k])
            z = (s[i] / thr) / thr * y
        for k in range(n):
            out[k] += V[k, i] * z
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _pinv(J, tw, c, out, U, s, V, B, g, w):
    """Undamped pseudo-inverse ``V Σ⁺ Uᵀ ẋ``, zero singular values dropped (reference
    ``pinv_rates`` of the Servo scaling).
    """
    for i in range(6):
        g[i] = 1.0 / s[i] if s[i] > 0.0 else 0.0
    _filtered(U, g, V, tw, out)
    return OK


# ----------------------------------------------------------------------------- the kernels
@njit(cache=True, inline="always", error_model="numpy")
def _row(formula, J, tw, c, out, U, s, V, B, g, w):
    """One row of every kernel: the input test, ``_svd``, then ``formula``; NaN rates for a
    status 1-4. Returns the row's status.
    """
    st = _svd(J, U, s, V, B) if _inputs_ok(J, tw) else BAD_INPUT
    if st == OK:
        st = formula(J, tw, c, out, U, s, V, B, g, w)
    if st == OK:
        st = _finite_status(out)
    elif st != NONFINITE:
        out[:] = math.nan
    return st


@njit(cache=True, inline="always", error_model="numpy")
def _rows(formula, Js, TW, c, OUT, ST):
    """The loop of every kernel: ``_row`` per row; ST[i] each row's status,
    c[SIGMA:SIGMA + 6] the singular values of the last SVD (NaN if none ran). Returns the
    first failing status (or OK).
    """
    N, n = Js.shape[0], Js.shape[2]
    if (Js.shape[1] != 6 or n < 6 or TW.shape[0] != N or TW.shape[1] != 6 or OUT.shape[0] != N
            or OUT.shape[1] != n or ST.shape[0] != N or c.shape[0] < C_SIZE):
        return BAD_SHAPE
    U, s, V, B, g, w = _scratch(n)
    s[:] = math.nan
    first = OK
    for i in range(N):
        st = _row(formula, Js[i], TW[i], c, OUT[i], U, s, V, B, g, w)
        ST[i] = st
        if first == OK:
            first = st
    for i in range(6):
        c[SIGMA + i] = s[i]
    return first


@njit(cache=True, error_model="numpy")
def direct_kernel(Js, TW, c, OUT, ST):
    """Direct inverse on every row (``_direct``)."""
    return _rows(_direct, Js, TW, c, OUT, ST)


@njit(cache=True, error_model="numpy")
def dls_kernel(Js, TW, c, OUT, ST):
    """DLS on every row (``_dls``)."""
    return _rows(_dls, Js, TW, c, OUT, ST)


@njit(cache=True, error_model="numpy")
def selective_kernel(Js, TW, c, OUT, ST):
    """Selective damping on every row (``_selective``)."""
    return _rows(_selective, Js, TW, c, OUT, ST)


@njit(cache=True, error_model="numpy")
def sdls_kernel(Js, TW, c, OUT, ST):
    """SDLS on every row (``_sdls``)."""
    return _rows(_sdls, Js, TW, c, OUT, ST)


@njit(cache=True, error_model="numpy")
def jparse_kernel(Js, TW, c, OUT, ST):
    """J-PARSE on every row (``_jparse``)."""
    return _rows(_jparse, Js, TW, c, OUT, ST)


@njit(cache=True, error_model="numpy")
def pinv_kernel(Js, TW, c, OUT, ST):
    """Undamped pseudo-inverse on every row (``_pinv``)."""
    return _rows(_pinv, Js, TW, c, OUT, ST)


# ----------------------------------------------------------------------------- steps on the arm
#: A step's constants: c[0:C_SIZE] the method's (:data:`SIGMA`, :data:`P`), then the arm's chain
#: array (:data:`singav.arms.chain.CHAIN`) from c[CHAIN_AT]; :data:`STEP_SIZE` entries in all.
CHAIN_AT = C_SIZE
STEP_SIZE = C_SIZE + CHAIN.size


@njit(cache=True, inline="always")
def _step_scratch():
    """The work arrays of a step, views of one allocation: J (6, 6), the chain's geometry
    Z, P (6, 3), pw, pe (3,), then those of ``_scratch(6)`` (U, s, V, B, g, w).
    """
    W = np.empty(120 + 126)
    J = W[0:36].reshape((6, 6))
    Z = W[36:54].reshape((6, 3))
    P = W[54:72].reshape((6, 3))
    U = W[78:114].reshape((6, 6))
    s = W[114:120]
    V = W[120:156].reshape((6, 6))
    B = W[156:192].reshape((6, 6))
    return J, Z, P, W[72:75], W[75:78], U, s, V, B, W[192:198], W[198:204]


@njit(cache=True, inline="always", error_model="numpy")
def _arm_jacobian(q, tw, c, out, J, Zs, Ps, pw, pe):
    """The shape and input tests of a step, then J (6, 6) := the arm's Jacobian at q (the
    compiled chain, :func:`singav.arms.chain.chain_jacobian_with`; Zs, Ps, pw, pe scratch).
    Returns OK or the status.
    """
    if q.shape[0] != 6 or tw.shape[0] != 6 or out.shape[0] != 6 or c.shape[0] < STEP_SIZE:
        return BAD_SHAPE
    if not (within6(q, ANGLE_MAX) and within6(tw, TWIST_MAX)):
        out[:] = math.nan
        return BAD_INPUT
    chain_jacobian_with(q, c[CHAIN_AT:STEP_SIZE], J, Zs, Ps, pw, pe)
    return OK


@njit(cache=True, inline="always", error_model="numpy")
def _step(formula, q, tw, c, out):
    """A solver step on the arm: its Jacobian at q (:func:`_arm_jacobian`), then ``_row``;
    c[SIGMA:SIGMA + 6] the singular values (NaN if no SVD ran). q (6,) rad, tw (6,) [v; w]
    (m/s, rad/s), out (6,) the rates (rad/s). Returns the status.
    """
    J, Zs, Ps, pw, pe, U, s, V, B, g, w = _step_scratch()
    st = _arm_jacobian(q, tw, c, out, J, Zs, Ps, pw, pe)
    if st != OK:
        return st
    m = c[:C_SIZE]
    s[:] = math.nan
    st = _row(formula, J, tw, m, out, U, s, V, B, g, w)
    for i in range(6):
        m[SIGMA + i] = s[i]
    return st


@njit(cache=True, error_model="numpy")
def direct_step(q, twist, c, out):
    """The direct inverse's step on the arm (``_direct``)."""
    return _step(_direct, q, twist, c, out)


@njit(cache=True, error_model="numpy")
def dls_step(q, twist, c, out):
    """DLS's step on the arm (``_dls``)."""
    return _step(_dls, q, twist, c, out)


@njit(cache=True, error_model="numpy")
def selective_step(q, twist, c, out):
    """Selective damping's step on the arm (``_selective``)."""
    return _step(_selective, q, twist, c, out)


@njit(cache=True, error_model="numpy")
def sdls_step(q, twist, c, out):
    """SDLS's step on the arm (``_sdls``)."""
    return _step(_sdls, q, twist, c, out)


@njit(cache=True, error_model="numpy")
def jparse_step(q, twist, c, out):
    """J-PARSE's step on the arm (``_jparse``)."""
    return _step(_jparse, q, twist, c, out)


def servo_scale(kappa: float, towards: bool, kappa_low: float, kappa_hard: float,
                leaving_multiplier: float) -> float:
    """MoveIt's velocity scale (dimensionless, in [0, 1]) for condition number ``kappa``.

    ``κ ≤ κ_low``: 1. ``κ_low < κ < κ_hard``: ``1 - (κ - κ_low)/(κ_up - κ_low)`` with
    ``κ_up = κ_hard`` when moving towards the singularity, and
    ``κ_up = κ_low + (κ_hard - κ_low) · leaving_multiplier`` when moving away (so the factor
    falls more slowly). ``κ ≥ κ_hard``: 0 (halt) in either direction, as in MoveIt. Plain
    Python (:func:`singav.baselines.servo.servo_scale`), compiled from this source for
    :func:`servo_step`.
    """
    if kappa <= kappa_low:
        return 1.0
    if kappa >= kappa_hard:
        return 0.0
    upper = kappa_hard if towards else kappa_low + (kappa_hard - kappa_low) * leaving_multiplier
    return 1.0 - (kappa - kappa_low) / (upper - kappa_low)


_servo_scale = njit(cache=True)(servo_scale)


@njit(cache=True, inline="always")
def _condition(s):
    """κ = σ_1/σ_6 of descending singular values (inf if σ_6 is 0 or NaN)."""
    return s[0] / s[5] if s[5] > 0.0 else math.inf


@njit(cache=True, error_model="numpy")
def _towards(q, tw, c, U, s, V, g, kappa):
    """MoveIt's direction probe: step ``step_scale u_6`` through J⁺ (u_6 with its entry of
    largest magnitude positive, as :meth:`singav.baselines.ServoScaling.moving_towards`),
    compare κ at ``q + J⁺ δx`` with ``kappa``, fix the sign of u_6, then ``u_6 · ẋ > 0``. Returns
    (status, towards); status NONFINITE if the probe's Jacobian is not finite.
    """
    d = np.empty(6)
    dq = np.empty(6)
    big = 0  # u_6 with its entry of largest magnitude positive (the SVD's sign is arbitrary)
    for k in range(1, 6):
        if abs(U[k, 5]) > abs(U[big, 5]):
            big = k
    u = 1.0 if U[big, 5] >= 0.0 else -1.0
    for k in range(6):
        d[k] = c[P + 3] * (u * U[k, 5])
        g[k] = 1.0 / s[k] if s[k] > 0.0 else 0.0
    _filtered(U, g, V, d, dq)
    for k in range(6):
        dq[k] = q[k] + dq[k]
    J2 = np.empty((6, 6))
    chain_jacobian_into(dq, c[CHAIN_AT:STEP_SIZE], J2)
    U2, s2, V2, B2, _, _ = _scratch(6)
    if not _inputs_ok(J2, tw) or _svd(J2, U2, s2, V2, B2) != OK:
        return NONFINITE, True
    if _condition(s2) <= kappa:
        u = -u
    y = 0.0
    for k in range(6):
        y += (u * U[k, 5]) * tw[k]
    return OK, y > 0.0


@njit(cache=True, error_model="numpy")
def servo_step(q, twist, c, out):
    """MoveIt Servo's step on the arm: ``scale · J⁺ ẋ`` with κ and the scale of
    :func:`servo_scale` (direction probe :func:`_towards` for κ_low < κ < κ_hard); zero rates
    and status :data:`HALTED` where the scale is 0 (κ ≥ κ_hard). c[P:P + 4] = κ_low, κ_hard,
    leaving multiplier, probe step (m or rad).
    """
    J, Zs, Ps, pw, pe, U, s, V, B, g, w = _step_scratch()
    st = _arm_jacobian(q, twist, c, out, J, Zs, Ps, pw, pe)
    if st != OK:
        return st
    m = c[:C_SIZE]
    s[:] = math.nan
    st = _row(_pinv, J, twist, m, out, U, s, V, B, g, w)
    for i in range(6):
        m[SIGMA + i] = s[i]
    kappa = _condition(s)
    kl, kh = m[P], m[P + 1]
    towards = True
    if kl < kappa < kh:  # the direction matters only strictly inside the band
        pst, towards = _towards(q, twist, c, U, s, V, g, kappa)
        if pst != OK:
            out[:] = math.nan
            return pst
    scale = _servo_scale(kappa, towards, kl, kh, m[P + 2])
    if scale == 0.0:
        out[:] = 0.0
        return HALTED
    if st != OK:
        return st
    for k in range(6):
        out[k] = scale * out[k]
    return OK


_KERNELS = {"direct": direct_kernel, "dls": dls_kernel, "selective": selective_kernel,
            "sdls": sdls_kernel, "jparse": jparse_kernel, "pinv": pinv_kernel}
_IN2, _IN3 = (types.Array(types.float64, d, "A", readonly=True) for d in (2, 3))
_BATCH = types.int64(_IN3, _IN2, types.float64[:], types.float64[:, :], types.int64[:])
#: The one signature each kernel is compiled for: arrays of any layout, the inputs (J, twists)
#: read-only, so that writeable and read-only inputs share it.
_SIGNATURES: dict[Any, Any] = {
    svd_single: types.int64(_IN2, types.float64[:, ::1], types.float64[::1],
                            types.float64[:, ::1]),
    **{k: _BATCH for k in _KERNELS.values()}}


def compiled(kernel: Dispatcher) -> Dispatcher:
    """``kernel`` compiled (or loaded from the cache) for its one signature, compiling frozen.

    Called the first time a kernel runs, so that nothing is compiled before a compiled
    baseline (or :func:`svd`) is used.
    """
    if not kernel.overloads:
        kernel.compile(_SIGNATURES[kernel])
        kernel.disable_compile()
    return kernel


# ----------------------------------------------------------------------------- Python side
def _jacobian(J: ArrayLike, name: str = "J") -> Array:
    """``J`` as a finite float64 (6, n ≥ 6) array, else ``ValueError`` naming ``name``."""
    a = _validate.real_array(J, name, "(6, n) with n >= 6")
    if a.ndim != 2 or a.shape[0] != 6 or a.shape[1] < 6:
        raise ValueError(f"{name} must have shape (6, n) with n >= 6, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def _jacobians(Js: ArrayLike, name: str = "Js") -> Array:
    """``Js`` as a finite float64 (N, 6, n ≥ 6) array, else ``ValueError`` naming the row."""
    a = _validate.real_array(Js, name, "(N, 6, n) with n >= 6")
    if a.ndim != 3 or a.shape[1] != 6 or a.shape[2] < 6:
        raise ValueError(f"{name} must have shape (N, 6, n) with n >= 6, got {a.shape}")
    if not np.all(np.isfinite(a)):
        row = int(np.flatnonzero(~np.all(np.isfinite(a), axis=(1, 2)))[0])
        raise ValueError(f"{name}[{row}] must be finite")
    return a


def svd(J: ArrayLike) -> tuple[Array, Array, Array]:
    """The compiled thin SVD ``J = U diag(s) Vᵀ`` of a 6 x n Jacobian (n ≥ 6).

    Args:
        J: (6, n) Jacobian, rows [v; w] (m/rad, rad/rad), finite.

    Returns:
        ``(U, s, V)``: U (6, 6) orthogonal, s (6,) ≥ 0 descending (units of J), V (n, 6) with
        orthonormal columns.

    Raises:
        ValueError: if ``J`` is not a finite (6, n ≥ 6) array.
        SolverFailure: if the Jacobi iteration did not converge (never seen).
    """
    J = _jacobian(J)
    U, s, V = np.empty((6, 6)), np.empty(6), np.empty((J.shape[1], 6))
    st = compiled(svd_single)(J, U, s, V)
    if st != OK:
        raise SolverFailure(f"compiled SVD failed (status {st})")
    return U, s, V


class Kernel:
    """One compiled method bound to its parameters: single call and batch.

    Args:
        method: one of :data:`PARAMS` (``direct``, ``dls``, ``selective``, ``sdls``,
            ``jparse``, ``pinv``).
        params: the method's parameters in the order of :data:`PARAMS` (units as in the
            baseline classes; the classes validate them).
        name: the solver name used in error messages (default: ``method``).

    Attributes:
        method, params, name: as given (``params`` a tuple of floats).
    """

    def __init__(self, method: str, params: Sequence[float] = (), name: str | None = None
                 ) -> None:
        if method not in PARAMS:
            raise ValueError(f"method must be one of {tuple(PARAMS)}, got {method!r}")
        if len(params) != len(PARAMS[method]):
            raise ValueError(f"{method} takes the parameters {PARAMS[method]}, got {params!r}")
        self.method = method
        self.params = tuple(float(p) for p in params)
        self.name = method if name is None else name
        self._c = np.zeros(C_SIZE)
        self._c[P:P + len(self.params)] = self.params
        self._st = np.zeros(1, dtype=np.int64)
        self._call = self._first_call

    @property
    def sigma(self) -> Array:
        """The singular values (units of J) of the last Jacobian this kernel solved for."""
        return self._c[SIGMA:SIGMA + 6].copy()

    def _first_call(self, Js: Array, TW: Array, c: Array, OUT: Array,
                    ST: NDArray[np.int64]) -> int:
        self._call = compiled(_KERNELS[self.method])
        return self._call(Js, TW, c, OUT, ST)

    def call(self, J: Array, twist: Array) -> tuple[int, Array]:
        """``(status, rates)`` for a validated float64 ``J`` (6, n) and ``twist`` (6,): the
        kernel on a batch of one row, without raising (see :meth:`check`).
        """
        n = J.shape[1]
        out = np.empty((1, n))
        return self._call(J.reshape(1, 6, n), twist.reshape(1, 6), self._c, out, self._st), out[0]

    def solve(self, J: Array, twist: Array) -> Array:
        """Joint rates (rad/s, (n,)) for a validated float64 ``J`` (6, n) and ``twist`` (6,).

        The fast path of the baseline classes (their inputs are validated before).

        Raises:
            ValueError, SingularConfiguration, SolverFailure: as :meth:`rates`.
        """
        n = J.shape[1]
        out = np.empty((1, n))
        st = self._call(J.reshape(1, 6, n), twist.reshape(1, 6), self._c, out, self._st)
        if st != OK:
            self.check(st, twist, out[0])
        return out[0]

    def rates(self, J: ArrayLike, twist: ArrayLike) -> Array:
        """Joint rates (rad/s, (n,)) for the twist ``[v; w]`` (m/s, rad/s) with Jacobian ``J``.

        Raises:
            ValueError: if ``J`` is not a finite (6, n ≥ 6) array or ``twist`` not a finite
                (6,) one within :data:`singav._validate.TWIST_MAX`, naming the argument.
            SingularConfiguration: the direct inverse at ``σ_6 < rcond σ_1`` (the message of
                :func:`singav.baselines.direct.direct_rates`).
            SolverFailure: non-finite rates, or an SVD that did not converge.
        """
        return self.solve(_jacobian(J), _validate.twist(twist, "twist"))

    def batch_status(self, Js: ArrayLike, TW: ArrayLike) -> tuple[Array, NDArray[np.int64]]:
        """Rates (N, n) and each row's status (N,) for Jacobians (N, 6, n) and twists (N, 6);
        rows with a status 1-4 have NaN rates. ``ValueError`` for bad input, naming it.
        """
        Js = _jacobians(Js)
        TW = _validate.twist_batch(TW, "TW")
        if TW.shape[0] != Js.shape[0]:
            raise ValueError(f"TW must have {Js.shape[0]} rows (one per Jacobian), got "
                             f"{TW.shape[0]}")
        OUT = np.empty((Js.shape[0], Js.shape[2]))
        ST = np.zeros(Js.shape[0], dtype=np.int64)
        self._call(Js, TW, self._c, OUT, ST)
        return OUT, ST

    def batch(self, Js: ArrayLike, TW: ArrayLike) -> Array:
        """Rates (rad/s, (N, n)) for Jacobians (N, 6, n) and twists (N, 6), row by row.

        Raises:
            ValueError: for bad input, naming it (``Js[i]``, ``TW[i]``).
            SingularConfiguration, SolverFailure: for the first failing row, naming it.
        """
        OUT, ST = self.batch_status(Js, TW)
        bad = np.flatnonzero(ST)
        if bad.size:
            i = int(bad[0])
            try:  # the row again as a single call, for its message
                self.solve(_jacobians(Js)[i], np.asarray(TW, dtype=np.float64)[i])
            except (ValueError, SingularConfiguration, SolverFailure) as exc:
                raise type(exc)(f"Js[{i}]: {exc}") from None
        return OUT

    def check(self, st: int, twist: Array, out: Array) -> None:
        """Raise the exception of the reference code for the status ``st`` of a single call
        with ``twist`` that gave the rates ``out`` (nothing for OK).
        """
        raise_for(st, self.method, self.params, self.name, self._c, twist, out)


def raise_for(st: int, method: str, params: tuple[float, ...], name: str, c: Array,
              twist: Array, out: Array) -> None:
    """Raise the exception of the reference code for the status ``st`` of a single call of
    ``method`` with ``params`` (c the constants after the call, holding the singular values)
    with ``twist`` that gave the rates ``out`` (nothing for OK and HALTED).
    """
    if st == OK or st == HALTED:
        return
    s = c[SIGMA:SIGMA + 6]
    if st == SINGULAR:
        ratio = s[-1] / s[0] if s[0] else 0.0
        raise SingularConfiguration(
            f"Jacobian is singular: σ_min/σ_max = {ratio:.3g} < {params[0]:g}")
    if st == BAD_INPUT:
        if method == "sdls":  # the reference refuses the step e = ẋ dt by name
            _validate.twist(twist * params[1], "twist")
        raise ValueError(f"J and twist must be finite, with |twist_i| <= {TWIST_MAX:g}")
    if st == NONFINITE:
        raise SolverFailure(f"{name} returned non-finite or malformed joint rates {out}")
    if st == NO_CONVERGENCE:
        raise SolverFailure(f"{name}: the compiled SVD did not converge in "
                            f"{MAX_SWEEPS} sweeps")
    raise ValueError(f"{name}: J, twist and rates of inconsistent shapes")


_STEPS = {"direct": direct_step, "dls": dls_step, "selective": selective_step,
          "sdls": sdls_step, "jparse": jparse_step, "servo": servo_step}
#: The parameters of each step (its method's; Servo's: its thresholds and probe step).
STEP_PARAMS: dict[str, tuple[str, ...]] = {
    **{m: PARAMS[m] for m in ("direct", "dls", "selective", "sdls", "jparse")},
    "servo": ("kappa_low", "kappa_hard", "leaving_multiplier", "step_scale"),
}
_F64 = np.dtype(np.float64)


class Step:
    """One compiled baseline step on one arm: ``step(q, twist, c, out) -> status``.

    The step computes the arm's Jacobian at q from the compiled chain (the arm's
    :func:`singav.arms.compiled.compiled_kinematics`), its thin SVD and the method's formula,
    all in one compiled call; the baseline's ``joint_velocity`` and the compiled loops run the
    same kernel.

    Args:
        method: one of :data:`STEP_PARAMS`.
        params: the method's parameters in that order (the classes validate them).
        chain: the arm's chain array (:data:`singav.arms.chain.CHAIN` layout).
        name: the solver name used in error messages.

    Attributes:
        method, params, name: as given (``params`` a tuple of floats).
        constants: the constant array (layout :data:`STEP_SIZE`: the method's constants, then
            the chain from :data:`CHAIN_AT`).
    """

    def __init__(self, method: str, params: Sequence[float], chain: Array, name: str) -> None:
        if method not in STEP_PARAMS:
            raise ValueError(f"method must be one of {tuple(STEP_PARAMS)}, got {method!r}")
        if len(params) != len(STEP_PARAMS[method]):
            raise ValueError(f"{method} takes the parameters {STEP_PARAMS[method]}, "
                             f"got {params!r}")
        self.method = method
        self.params = tuple(float(p) for p in params)
        self.name = name
        c = np.zeros(STEP_SIZE)
        c[P:P + len(self.params)] = self.params
        c[CHAIN_AT:STEP_SIZE] = chain[:CHAIN.size]
        self.constants = c
        self._kernel: Any = None

    @property
    def kernel(self) -> Dispatcher:
        """The step kernel, compiled (or loaded from the cache) for
        :data:`singav.jit.STEP_SIGNATURE` at the first use.
        """
        if self._kernel is None:
            self._kernel = compiled_for(_STEPS[self.method], STEP_SIGNATURE)
        return self._kernel

    @property
    def sigma(self) -> Array:
        """The singular values (units of J) of the last Jacobian of a call."""
        return self.constants[SIGMA:SIGMA + 6].copy()

    def compiled(self) -> CompiledStep:
        """The step for the compiled loops (a copy of the constants)."""
        return CompiledStep(self.kernel, self.constants.copy())

    def run(self, q: Array, twist: Array) -> tuple[int, Array]:
        """``(status, rates)`` for a C-contiguous float64 q (6,) and twist (6,), without
        raising.
        """
        out = np.empty(6)
        return self.kernel(q, twist, self.constants, out), out

    def joint_velocity(self, q: ArrayLike, twist: ArrayLike) -> Array:
        """Joint rates (rad/s, (6,)) at q (rad) for the twist (m/s, rad/s); raises as the
        reference code (:func:`raise_for`; ``ValueError`` for bad input, naming it).
        """
        if not (type(q) is np.ndarray and type(twist) is np.ndarray and q.dtype is _F64
                and twist.dtype is _F64 and q.flags.c_contiguous and twist.flags.c_contiguous
                and q.shape == (6,) and twist.shape == (6,)):
            q = np.ascontiguousarray(_validate.angles(q, "q"))
            twist = np.ascontiguousarray(_validate.twist(twist, "twist"))
        out = np.empty(6)
        st = self.kernel(q, twist, self.constants, out)
        if st != OK:
            if st == BAD_INPUT:  # name the argument at fault
                _validate.angles(q, "q")
                _validate.twist(twist, "twist")
            raise_for(st, self.method, self.params, self.name, self.constants, twist, out)
        return out


def kernel_for(owner: object, method: str, params: tuple[float, ...], name: str) -> Kernel:
    """The :class:`Kernel` of a solver object, rebuilt when its parameters (or name) changed.

    Kept in ``owner.__dict__`` (one per solver), so a parameter set after construction is not
    ignored by the compiled path.
    """
    k = owner.__dict__.get("_compiled_kernel")
    if k is None or k.params != params or k.name != name:
        k = owner.__dict__["_compiled_kernel"] = Kernel(method, params, name)
    return k
