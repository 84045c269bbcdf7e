"""pink's solve_ik as a baseline: its rates against pink's QP solved by numpy, to 1e-10.

The independent computation writes pink's cost from its documented definitions (the frame task
``½ ‖J_t Δq + α e‖²_W`` with ``e = log6(T_bt)``, ``J_t = -Jlog6(T_tb) J_b``, LM damping
``μ = lm ‖W α e‖²``; the posture task on ``q - q_target``; Tikhonov damping) with Pinocchio's
functions and solves it with np.linalg.solve; with inactive velocity limits pink's QP has that
unconstrained optimum.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import singav
from singav.baselines import PinkIK


def _reference(arm, q, tw, dt=1e-3, lm=1.0, posture_cost=1e-3, damping=1e-12, qd0=None):
    model, data = arm.model, arm.model.createData()
    pin.framesForwardKinematics(model, data, q)
    fid = arm.tool_frame_id
    T = pin.SE3(data.oMf[fid])
    xi = np.concatenate([T.rotation.T @ tw[:3], T.rotation.T @ tw[3:]])
    target = T * pin.exp6(pin.Motion(xi * dt))
    e = pin.log6(T.actInv(target)).vector
    Jb = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
    Jt = -pin.Jlog6(target.actInv(T)) @ Jb
    we = -e  # gain 1, costs 1
    n = arm.n_joints
    H = Jt.T @ Jt + lm * (we @ we) * np.eye(n)
    c = -we @ Jt
    ep = np.zeros(n) if qd0 is None else -qd0 * dt  # q - (q + q̇_0 dt)
    H += posture_cost**2 * np.eye(n)
    c += -(posture_cost * -ep) * posture_cost
    H += damping * np.eye(n)
    return -np.linalg.solve(H, c) / dt, np.linalg.cond(H)


def _agree(arm, q, v, ref, cond):
    """v equals ref to 1e-10 along the task (J v) and, in all, to the rounding of solving H:
    H's null-space eigenvalue is the posture cost² = 1e-6, so two solvers of it differ by up to
    κ(H) ε_mach (≈ 7e-10 relative on the Panda), which a 1e-10 bound cannot hold.
    """
    scale = max(1.0, float(np.abs(ref).max()))
    J = arm.pin_jacobian(q)
    assert np.abs(J @ (v - ref)).max() <= 1e-10 * scale
    assert np.abs(v - ref).max() <= max(1e-10, 10 * cond * np.finfo(float).eps) * scale


@pytest.mark.parametrize("name", ["panda", "iiwa14", "ur5"])
def test_pink_equals_its_qp_solved_by_numpy(name):
    arm = singav.load(name)
    rng = np.random.default_rng(4)
    solver = PinkIK(arm)
    with_task = PinkIK(arm, qd0=lambda q: 0.01 * np.ones(arm.n_joints))
    checked = 0
    for q in arm.random_configurations(8, 9):
        tw = 2e-3 * rng.normal(size=6)
        ref, cond = _reference(arm, q, tw)
        if np.max(np.abs(ref) / arm.qd_max) > 0.5:  # a velocity limit may act: not this test's
            continue
        _agree(arm, q, solver.joint_velocity(q, tw), ref, cond)
        _agree(arm, q, with_task.joint_velocity(q, tw),
               *_reference(arm, q, tw, qd0=0.01 * np.ones(arm.n_joints)))
        checked += 1
    assert checked >= 6


def test_pink_tracks_the_twist_and_respects_the_velocity_limits():
    """Away from singularities pink's rates give the twist to O(|ξ| dt) (its target is one step
    ahead); a large twist is cut by its VelocityLimit to the arm's limits."""
    arm = singav.load("panda")
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.5])
    tw = np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    v = PinkIK(arm).joint_velocity(q, tw)
    assert np.abs(arm.pin_jacobian(q) @ v - tw).max() < 1e-5
    big = PinkIK(arm).joint_velocity(q, 100 * tw)
    assert np.all(np.abs(big) <= arm.qd_max * (1 + 1e-6))


def test_pink_refuses_bad_parameters_and_reports_limits_as_failures():
    arm = singav.load("panda")
    with pytest.raises(ValueError, match="solver must be one of"):
        PinkIK(arm, solver="quadprog")
    with pytest.raises(ValueError, match="lm_damping must be finite and ≥ 0"):
        PinkIK(arm, lm_damping=-1.0)
    q = arm.q_max + 0.1  # outside the URDF's position limits: pink refuses it
    with pytest.raises(singav.SolverFailure, match="NotWithinConfigurationLimits"):
        PinkIK(arm).joint_velocity(q, np.zeros(6))
