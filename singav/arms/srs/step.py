"""The SRS separated inverse in the shape of every family's compiled step (singav's own).

**singav's own extension, not the paper's** (docs/srs.md). :func:`singav.arms.srs.kernels.
srs_rates` takes the arm-angle rate ψ̇ as an argument and leaves nine diagnostics; the family
interface (:class:`singav.arms.family.SeparatedForm`) calls ``single(q, twist, c, out)`` and
``batch(Q, TWIST, c, OUT, DIAG)`` and reads six diagnostics [k_shoulder, k_elbow, k_wrist,
λ_s, λ_e, λ_w] from ``c[-6:]``. The kernels here hold ψ̇ (rad/s) in the constant array and
call the SRS kernels unchanged, so their rates equal :func:`~singav.arms.srs.kernels.srs_rates`
bit for bit.

Constant array (:func:`step_constants`): c[0:C_SIZE] the SRS constants
(:func:`~singav.arms.srs.kernels.srs_constants`, whose last nine entries receive the SRS
diagnostics), c[PSI] = ψ̇ (rad/s), then the six diagnostics of the family interface.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from singav.arms.srs.kernels import C_SIZE, DIAG, srs_rates, srs_rates_batch
from singav.arms.srs.kinematics import fk_into

#: The index of ψ̇ (rad/s) in the step's constant array.
PSI = C_SIZE
#: Size of the step's constant array (the last six entries: the interface's diagnostics).
STEP_SIZE = C_SIZE + 7


@njit(cache=True, inline="always")
def _six(src, dst):
    """[k_s, k_e, k_w, λ_s, λ_e, λ_w] from the nine SRS diagnostics (k_ref, λ_ref, ψ̇ dropped)."""
    dst[0], dst[1], dst[2] = src[0], src[1], src[2]
    dst[3], dst[4], dst[5] = src[4], src[5], src[6]


@njit(cache=True, error_model="numpy")
def srs_step(q, tw, c, out):
    """Joint rates (rad/s, (7,)) for the tool twist tw = [v; w] (6,) and the ψ̇ held in
    c[PSI]; statuses as :func:`~singav.arms.srs.kernels.srs_rates` (3: wrong shapes).
    """
    if c.shape[0] != STEP_SIZE:
        return 3
    st = srs_rates(q, tw, c[PSI], c[:C_SIZE], out)
    _six(c[DIAG:C_SIZE], c[STEP_SIZE - 6:])
    return st


@njit(cache=True, error_model="numpy")
def srs_step_batch(Q, TW, c, OUT, DIAGS):
    """Row-wise :func:`srs_step` on Q (N, 7), TW (N, 6), OUT (N, 7); DIAGS (N, 6) receives the
    diagnostics per row, or (1, 6) as scratch. Returns the first failing row's status (or 0).
    """
    n = Q.shape[0]
    if (c.shape[0] != STEP_SIZE or DIAGS.ndim != 2 or DIAGS.shape[1] != 6
            or (DIAGS.shape[0] != n and DIAGS.shape[0] != 1)):
        return 3
    full = DIAGS.shape[0] == n and n > 1
    psi = np.full(n, c[PSI])
    d9 = np.empty((n if full else 1, 9))
    st = srs_rates_batch(Q, TW, psi, c[:C_SIZE], OUT, d9)
    if full:
        for i in range(n):
            _six(d9[i], DIAGS[i])
    elif n > 0:
        _six(d9[0], DIAGS[0])
    return st


@njit(cache=True)
def srs_fk_step(q, c, R, p):
    """The tool frame (R (3, 3), p (3,) m) at q (rad) (:func:`~singav.arms.srs.kinematics.
    fk_into`) in the family interface's FK shape; returns 0.
    """
    fk_into(q, c, R, p)
    return 0


def step_constants(srs_c: np.ndarray, psi_dot: float) -> np.ndarray:
    """The step's constant array from the SRS constants and ψ̇ (rad/s)."""
    c = np.zeros(STEP_SIZE)
    c[:C_SIZE] = srs_c
    c[PSI] = psi_dot
    return c
