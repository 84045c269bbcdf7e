"""The closed loop and the run along a path as compiled loops: one kernel per mode for every
arm and every solver with a compiled step.

The arm's forward kinematics and the solver's step come in as first-class functions
(:data:`singav.jit.FK`, :data:`singav.jit.STEP`: called through their addresses), so one
compiled (and cached) loop serves every combination, and the loops cross no layer: the arm's
family gives its FK (:meth:`~singav.arms.family.ArmFamily.compiled_fk`), the solver its step
(:func:`singav.solver.compiled_step_of`).

:func:`closed_loop_kernel` is :func:`singav.experiments.simulate.closed_loop`'s Python loop
step for step: the FK, the pose error (:mod:`singav.pose_error`, rounded as numpy and
Pinocchio round it), the measured pose with the pre-drawn noise, the command, the solver step
(timed with :func:`singav.jit.clock_ns`), the velocity limiting and the Euler step, stopping
where the Python loop stops; so both give the same run bit for bit. :func:`along_path_kernel`
runs the step at every sample of a path. Cost per step is constant; memory is the arrays
passed in (linear in the number of samples).

Result codes (``res[1]``, with ``res[0]`` the sample where the run stopped, ``n`` if it did
not, and ``res[2]`` the step's status): :data:`DONE`, :data:`DIVERGED` (the pose error beyond
the limits), :data:`STEP_STATUS` (the step returned a nonzero status: the caller asks the
solver why), :data:`NONFINITE` (the step returned non-finite rates with status 0).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from singav.jit import FK, STEP, clock_ns
from singav.pose_error import log3, matmul3, matmul3_bt, norm3

DONE, DIVERGED, STEP_STATUS, NONFINITE = 0, 1, 2, 3
#: Layout of the closed loop's settings array.
DT, KP, KO, LIMIT, DIV_P, DIV_O, SETTINGS = 0, 1, 2, 3, 4, 5, 6

_V = types.float64[::1]
_M = types.float64[:, ::1]
_T = types.float64[:, :, ::1]
#: The one signature each loop is compiled for.
CLOSED_LOOP_SIGNATURE = types.void(FK, STEP, _V, _V, _V, _M, _T, _M, _M, _T, _V, _V, _M, _M,
                                   _V, _V, types.boolean[::1], _V, _V, types.int64[::1])
ALONG_PATH_SIGNATURE = types.void(STEP, _V, _M, _M, _M, types.int64[::1], _V)


@njit(cache=True)
def _finite6(x):
    return (math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2])
            and math.isfinite(x[3]) and math.isfinite(x[4]) and math.isfinite(x[5]))


@njit(cache=True, inline="always")
def _command(fk, cf, q, i, ref_p, ref_R, ref_tw, noise_p, noise_E, s, R, p, M, M2, w, cmd, EP, EO):
    """The pose error at sample i (EP[i] m, EO[i] rad) and the command cmd (6,) from the
    (measured) pose; returns False where the error is beyond the divergence limits.
    """
    fk(q, cf, R, p)
    e0, e1, e2 = ref_p[i, 0] - p[0], ref_p[i, 1] - p[1], ref_p[i, 2] - p[2]
    matmul3_bt(ref_R[i], R, M)
    log3(M, w)
    ep = norm3(e0, e1, e2)
    eo = norm3(w[0], w[1], w[2])
    EP[i] = ep
    EO[i] = eo
    if ep > s[DIV_P] or eo > s[DIV_O]:
        return False
    if noise_p.shape[0] > 0:  # the measured pose: p + n_p, exp3(n_o) R
        e0 = ref_p[i, 0] - (p[0] + noise_p[i, 0])
        e1 = ref_p[i, 1] - (p[1] + noise_p[i, 1])
        e2 = ref_p[i, 2] - (p[2] + noise_p[i, 2])
        matmul3(noise_E[i], R, M)
        matmul3_bt(ref_R[i], M, M2)
        log3(M2, w)
    kp, ko = s[KP], s[KO]
    cmd[0], cmd[1], cmd[2] = ref_tw[i, 0] + kp * e0, ref_tw[i, 1] + kp * e1, ref_tw[i, 2] + kp * e2
    cmd[3] = ref_tw[i, 3] + ko * w[0]
    cmd[4] = ref_tw[i, 4] + ko * w[1]
    cmd[5] = ref_tw[i, 5] + ko * w[2]
    return True


@njit(cache=True)
def closed_loop_kernel(fk, step, cf, cs, q0, ref_p, ref_R, ref_tw, noise_p, noise_E, s, qd_max,
                       Q, QD, EP, EO, LIM, STEP_NS, cmd, res):
    """Resolved-rate control from q0 along the sampled reference (module docstring).

    Args:
        fk: the arm's FK (:data:`singav.jit.FK`).
        step: the solver's step (:data:`singav.jit.STEP`).
        cf: the constants of ``fk``.
        cs: the constants of ``step``.
        q0: (6,) start (rad).
        ref_p: (n, 3) reference positions (m).
        ref_R: (n, 3, 3) reference rotations.
        ref_tw: (n, 6) reference twists (m/s, rad/s).
        noise_p: (n, 3) position noise (m), or (0, 3) for none.
        noise_E: (n, 3, 3) the noise rotations exp3(n_o), or (0, 3, 3).
        s: the settings [dt (s), K_p, K_o (1/s), limit (0/1), divergence position (m) and
            orientation (rad)] (layout :data:`SETTINGS`).
        qd_max: (6,) velocity limits (rad/s).
        Q: (n, 6) configurations (rad), filled up to the stop (the caller's NaN after it).
        QD: (n, 6) applied rates (rad/s), filled before the stop.
        EP: (n,) position errors (m).
        EO: (n,) orientation errors (rad).
        LIM: (n,) whether the limit scaled the step.
        STEP_NS: (n,) the step times (ns).
        cmd: (6,) the command of the last step (the failing one's at a stop).
        res: (3,) the result (module docstring).
    """
    n = Q.shape[0]
    q = q0.copy()
    R, M, M2 = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    p, w, qd = np.empty(3), np.empty(3), np.empty(6)
    dt = s[DT]
    res[0], res[1], res[2] = n, DONE, 0
    for i in range(n):
        for k in range(6):
            Q[i, k] = q[k]
        if not _command(fk, cf, q, i, ref_p, ref_R, ref_tw, noise_p, noise_E, s, R, p, M, M2,
                        w, cmd, EP, EO):
            res[0], res[1] = i, DIVERGED
            return
        t0 = clock_ns()
        st = step(q, cmd, cs, qd)
        t1 = clock_ns()
        if st != 0:
            res[0], res[1], res[2] = i, STEP_STATUS, st
            return
        STEP_NS[i] = t1 - t0
        if not _finite6(qd):
            res[0], res[1] = i, NONFINITE
            return
        if s[LIMIT] != 0.0:
            r = abs(qd[0]) / qd_max[0]
            for k in range(1, 6):
                r = max(r, abs(qd[k]) / qd_max[k])
            if r > 1.0:
                for k in range(6):
                    qd[k] = qd[k] / r
                LIM[i] = True
        for k in range(6):
            QD[i, k] = qd[k]
            q[k] = q[k] + qd[k] * dt


@njit(cache=True)
def along_path_kernel(step, cs, Q, TW, QD, ST, STEP_NS):
    """The step at every sample: QD[i] the rates at Q[i] for TW[i] (rad/s; NaN where the status
    is not 0), ST[i] the status (-1: status 0 with non-finite rates), STEP_NS[i] the step's
    time (ns).
    """
    qd = np.empty(6)
    for i in range(Q.shape[0]):
        t0 = clock_ns()
        st = step(Q[i], TW[i], cs, qd)
        t1 = clock_ns()
        STEP_NS[i] = t1 - t0
        if st == 0 and not _finite6(qd):
            st = -1
        ST[i] = st
        for k in range(6):
            QD[i, k] = qd[k] if st == 0 else math.nan
