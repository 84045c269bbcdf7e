"""Compiled integration of the dynamic plant (:mod:`singav.experiments.plant`, step 3): the
articulated-body algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, table 7.1)
for a serial chain of revolute joints in numba, and the semi-implicit Euler substeps with the
end stops around it; the same numbers as Pinocchio's ``aba`` to rounding (checked in the
tests), without Python's overhead around each call.

Spatial vectors are [linear; angular] as in Pinocchio. The chain's constants (:func:`chain`):
for joint i (0-based, parent i - 1, the base for 0) the placement of its frame in its parent's
at zero angle (rotation PR[i], translation PP[i] m), its unit axis AX[i] in its own frame, its
body's mass MASS[i] (kg), centre of mass COM[i] (m) and rotational inertia about it IC[i]
(kg m²), its armature ARM[i] (kg m²); the gravity G (m/s², base frame).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: Pinocchio's revolute joints about a frame axis, and their axes.
_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0),
         "JointModelRZ": (0.0, 0.0, 1.0)}


class Chain(NamedTuple):
    """The constants of a serial revolute chain (module docstring)."""

    PR: Array
    PP: Array
    AX: Array
    MASS: Array
    COM: Array
    IC: Array
    ARM: Array
    G: Array


def chain(model: Any, joint_ids: tuple[int, ...]) -> Chain | None:
    """The constants of the Pinocchio ``model``'s joints ``joint_ids``, or None unless they form
    a serial chain (each the child of the one before, the first of the base) of revolute joints
    about a frame axis or an unaligned axis (one angle each).
    """
    n = len(joint_ids)
    out = Chain(np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n),
                np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros(n),
                np.array(model.gravity.linear, dtype=float))
    for i, j in enumerate(joint_ids):
        jm = model.joints[j]
        if model.parents[j] != (joint_ids[i - 1] if i else 0) or jm.nq != 1 or jm.nv != 1:
            return None
        kind = jm.shortname()
        if kind in _AXES:
            out.AX[i] = _AXES[kind]
        elif kind == "JointModelRevoluteUnaligned":
            out.AX[i] = np.asarray(jm.extract().axis, dtype=float)
        else:
            return None
        M = model.jointPlacements[j]
        out.PR[i], out.PP[i] = M.rotation, M.translation
        inertia = model.inertias[j]
        out.MASS[i], out.COM[i], out.IC[i] = inertia.mass, inertia.lever, inertia.inertia
        out.ARM[i] = model.armature[jm.idx_v]
    return out


@njit(cache=True)
def _rotation(axis, angle, R):
    """R = exp(angle [axis]×) (Rodrigues) for a unit ``axis``."""
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    x, y, z = axis[0], axis[1], axis[2]
    R[0, 0], R[0, 1], R[0, 2] = c + x * x * t, x * y * t - z * s, x * z * t + y * s
    R[1, 0], R[1, 1], R[1, 2] = y * x * t + z * s, c + y * y * t, y * z * t - x * s
    R[2, 0], R[2, 1], R[2, 2] = z * x * t - y * s, z * y * t + x * s, c + z * z * t


@njit(cache=True)
def _transform(PRi, PPi, AXi, qi, Rj, X):
    """X (6x6): the motion transform from a joint's parent frame into its frame at angle qi
    (v_c = Rᵀ v_p - Rᵀ [p]× w_p, w_c = Rᵀ w_p); Xᵀ maps forces from the frame to the parent.
    """
    _rotation(AXi, qi, Rj)
    p0, p1, p2 = PPi[0], PPi[1], PPi[2]
    for a in range(3):  # row a of Rᵀ: column a of R = PR Rj
        r0 = PRi[0, 0] * Rj[0, a] + PRi[0, 1] * Rj[1, a] + PRi[0, 2] * Rj[2, a]
        r1 = PRi[1, 0] * Rj[0, a] + PRi[1, 1] * Rj[1, a] + PRi[1, 2] * Rj[2, a]
        r2 = PRi[2, 0] * Rj[0, a] + PRi[2, 1] * Rj[1, a] + PRi[2, 2] * Rj[2, a]
        X[a, 0], X[a, 1], X[a, 2] = r0, r1, r2
        X[a + 3, 3], X[a + 3, 4], X[a + 3, 5] = r0, r1, r2
        X[a + 3, 0] = X[a + 3, 1] = X[a + 3, 2] = 0.0
        # row a of -Rᵀ [p]×: p × r, r the row a of Rᵀ
        X[a, 3] = r2 * p1 - r1 * p2
        X[a, 4] = r0 * p2 - r2 * p0
        X[a, 5] = r1 * p0 - r0 * p1


@njit(cache=True)
def _spatial_inertia(m, c, Ic, out):
    """The 6x6 spatial inertia of a body of mass m, centre of mass c and inertia Ic about it."""
    cx = np.empty((3, 3))
    cx[0, 0], cx[0, 1], cx[0, 2] = 0.0, -c[2], c[1]
    cx[1, 0], cx[1, 1], cx[1, 2] = c[2], 0.0, -c[0]
    cx[2, 0], cx[2, 1], cx[2, 2] = -c[1], c[0], 0.0
    for a in range(3):
        for b in range(3):
            out[a, b] = m if a == b else 0.0
            out[a, b + 3] = -m * cx[a, b]
            out[a + 3, b] = m * cx[a, b]
            cc = cx[a, 0] * cx[0, b] + cx[a, 1] * cx[1, b] + cx[a, 2] * cx[2, b]
            out[a + 3, b + 3] = Ic[a, b] - m * cc


@njit(cache=True)
def _cross_motion(v, m, out):
    """The cross product v × m of spatial motions [lin; ang]."""
    out[0] = v[4] * m[2] - v[5] * m[1] + v[1] * m[5] - v[2] * m[4]
    out[1] = v[5] * m[0] - v[3] * m[2] + v[2] * m[3] - v[0] * m[5]
    out[2] = v[3] * m[1] - v[4] * m[0] + v[0] * m[4] - v[1] * m[3]
    out[3] = v[4] * m[5] - v[5] * m[4]
    out[4] = v[5] * m[3] - v[3] * m[5]
    out[5] = v[3] * m[4] - v[4] * m[3]


@njit(cache=True)
def _cross_force(v, f, out):
    """The cross product v ×* f of a spatial motion v and a force f [lin; ang]."""
    out[0] = v[4] * f[2] - v[5] * f[1]
    out[1] = v[5] * f[0] - v[3] * f[2]
    out[2] = v[3] * f[1] - v[4] * f[0]
    out[3] = v[4] * f[5] - v[5] * f[4] + v[1] * f[2] - v[2] * f[1]
    out[4] = v[5] * f[3] - v[3] * f[5] + v[2] * f[0] - v[0] * f[2]
    out[5] = v[3] * f[4] - v[4] * f[3] + v[0] * f[1] - v[1] * f[0]


@njit(cache=True)
def _mv(M, v, out):
    for a in range(6):
        acc = 0.0
        for b in range(6):
            acc += M[a, b] * v[b]
        out[a] = acc


@njit(cache=True)
def _mtv(M, v, out):
    for a in range(6):
        acc = 0.0
        for b in range(6):
            acc += M[b, a] * v[b]
        out[a] = acc


@njit(cache=True)
def workspace(n):
    """The work arrays of :func:`aba_into` for ``n`` joints."""
    return (np.empty((n, 6, 6)), np.zeros((n, 6)), np.empty((n, 6)), np.empty((n, 6)),
            np.empty((n, 6, 6)), np.empty((n, 6)), np.empty((n, 6)), np.empty(n), np.empty(n),
            np.empty((6, 6)), np.empty(6), np.empty(6), np.empty((3, 3)))


@njit(cache=True)
def _add_congruence(X, Ia, T, out):
    """Add Xᵀ Ia X to ``out`` (6x6; T a work array)."""
    for a in range(6):
        for b in range(6):
            acc = 0.0
            for c in range(6):
                acc += Ia[a, c] * X[c, b]
            T[a, b] = acc
    for a in range(6):
        for b in range(6):
            acc = 0.0
            for c in range(6):
                acc += X[c, a] * T[c, b]
            out[a, b] += acc


@njit(cache=True)
def _velocities(PR, PP, AX, MASS, COM, IC, q, qd, ws):
    """Pass 1: the transforms, velocities, bias accelerations and bias forces."""
    X, S, V, C, IA, PA, U, D, u, T, v6, w6, R = ws
    for i in range(q.shape[0]):
        _transform(PR[i], PP[i], AX[i], q[i], R, X[i])
        S[i, 3], S[i, 4], S[i, 5] = AX[i, 0], AX[i, 1], AX[i, 2]
        if i:
            _mv(X[i], V[i - 1], v6)
        else:
            v6[:] = 0.0
        for k in range(6):
            V[i, k] = v6[k] + S[i, k] * qd[i]
            w6[k] = S[i, k] * qd[i]
        _cross_motion(V[i], w6, C[i])
        _spatial_inertia(MASS[i], COM[i], IC[i], IA[i])
        _mv(IA[i], V[i], v6)
        _cross_force(V[i], v6, PA[i])


@njit(cache=True)
def _articulated(ARM, tau, ws):
    """Pass 2: the articulated inertias and bias forces, from the tip to the base."""
    X, S, V, C, IA, PA, U, D, u, T, v6, w6, R = ws
    for i in range(tau.shape[0] - 1, -1, -1):
        _mv(IA[i], S[i], U[i])
        d = ARM[i]
        sp = 0.0
        for k in range(6):
            d += S[i, k] * U[i, k]
            sp += S[i, k] * PA[i, k]
        D[i] = d
        u[i] = tau[i] - sp
        if i == 0:
            break
        for a in range(6):
            for b in range(6):
                IA[i, a, b] -= U[i, a] * U[i, b] / d
        _mv(IA[i], C[i], v6)
        for k in range(6):
            v6[k] += PA[i, k] + U[i, k] * (u[i] / d)
        _mtv(X[i], v6, w6)
        for k in range(6):
            PA[i - 1, k] += w6[k]
        _add_congruence(X[i], IA[i], T, IA[i - 1])


@njit(cache=True)
def aba_into(PR, PP, AX, MASS, COM, IC, ARM, G, q, qd, tau, qdd, ws):
    """Forward dynamics of the chain into ``qdd`` (rad/s²): M(q)⁻¹ (τ - h(q, q̇)), M with the
    armature on its diagonal (the three passes of the articulated-body algorithm), with the
    work arrays ``ws`` (:func:`workspace`).
    """
    _velocities(PR, PP, AX, MASS, COM, IC, q, qd, ws)
    _articulated(ARM, tau, ws)
    X, S, V, C, IA, PA, U, D, u, T, v6, w6, R = ws
    for k in range(3):  # pass 3: accelerations, the base's the gravity's opposite
        w6[k] = -G[k]
        w6[k + 3] = 0.0
    for i in range(q.shape[0]):
        _mv(X[i], w6, v6)
        acc = 0.0
        for k in range(6):
            v6[k] += C[i, k]
            acc += U[i, k] * v6[k]
        qdd[i] = (u[i] - acc) / D[i]
        for k in range(6):
            w6[k] = v6[k] + S[i, k] * qdd[i]


@njit(cache=True)
def aba(PR, PP, AX, MASS, COM, IC, ARM, G, q, qd, tau, qdd):
    """:func:`aba_into` with its own work arrays."""
    aba_into(PR, PP, AX, MASS, COM, IC, ARM, G, q, qd, tau, qdd, workspace(q.shape[0]))


@njit(cache=True)
def integrate(PR, PP, AX, MASS, COM, IC, ARM, G, q, qd, tau, h, substeps, q_min, q_max,
              peak):
    """``substeps`` semi-implicit Euler steps of h (s) with ``tau`` (N m) held: q̈ = ABA,
    q̇ += h q̈, q += h q̇, a joint past its limit put back there with its rate towards it
    zeroed; q, q̇ updated in place, peak[i] the largest |q̈_i| (rad/s²). Returns the number of
    end stops.
    """
    n = q.shape[0]
    qdd = np.empty(n)
    ws = workspace(n)
    stops = 0
    for i in range(n):
        peak[i] = 0.0
    for _ in range(substeps):
        aba_into(PR, PP, AX, MASS, COM, IC, ARM, G, q, qd, tau, qdd, ws)
        for i in range(n):
            peak[i] = max(peak[i], abs(qdd[i]))
            qd[i] = qd[i] + h * qdd[i]
            q[i] = q[i] + h * qd[i]
            if q[i] > q_max[i]:
                q[i] = q_max[i]
                qd[i] = min(qd[i], 0.0)
                stops += 1
            elif q[i] < q_min[i]:
                q[i] = q_min[i]
                qd[i] = max(qd[i], 0.0)
                stops += 1
    return stops
