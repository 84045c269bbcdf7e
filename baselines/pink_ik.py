"""pink's differential IK as a baseline: the library itself (``pin-pink``), not a re-implementation.

pink (S. Caron et al., https://github.com/stephane-caron/pink, Apache-2.0) solves differential
inverse kinematics on a Pinocchio model as a weighted QP over the configuration displacement
Δq of one step dt: each task contributes ``½ ‖J_task Δq + α e_task‖²_W`` (its error e, its
Jacobian, gain α, cost weights W, and its Levenberg–Marquardt damping
``μ = lm_damping ‖W α e‖²`` times I), a Tikhonov term ``damping · I`` is added to the Hessian,
limits become inequalities, and :func:`pink.solve_ik` returns ``v = Δq / dt``.

:class:`PinkIK` calls it as its author intends for a frame target: a ``FrameTask`` on the
tool frame whose target is the pose the commanded twist reaches in one step,
``T_target = T_tool exp6(ξ dt)`` with ξ the twist as a body twist of the tool frame
(``[Rᵀ v; Rᵀ w]``), so the task error is ``ξ dt`` and pink's step tracks the twist; a
``PostureTask``; its ``VelocityLimit`` from the arm's velocity limits; the QP solver ``daqp``
(or ``proxqp``) through ``qpsolvers``. pink is an optional dependency (the test extras): the
registry offers ``pink`` where it is installed (:func:`available`).
"""

from __future__ import annotations

import importlib.util
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from singav.baselines._base import Array, PinocchioSolver, check_nonnegative, check_positive
from singav.baselines.nullspace import QD0
from singav.exceptions import SolverFailure

if TYPE_CHECKING:
    from singav.arms.arm import Arm

#: The QP solvers of qpsolvers that pink's documentation names for its IK, tried in this order.
SOLVERS = ("daqp", "proxqp")
#: Defaults: the costs and damping of pink's own arm examples (frame task position and
#: orientation costs 1, Levenberg–Marquardt damping 1; posture cost 1e-3; pink's default
#: Tikhonov damping 1e-12) and the control period (s).
POSITION_COST, ORIENTATION_COST, LM_DAMPING = 1.0, 1.0, 1.0
POSTURE_COST, DAMPING, DT = 1e-3, 1e-12, 1e-3


def available() -> bool:
    """Whether pink (``pin-pink``) and one of :data:`SOLVERS` are installed."""
    if importlib.util.find_spec("pink") is None or importlib.util.find_spec("qpsolvers") is None:
        return False
    import qpsolvers

    return any(s in qpsolvers.available_solvers for s in SOLVERS)


class PinkIK(PinocchioSolver):
    """pink's ``solve_ik``: a frame task tracking the twist, a posture task, velocity limits.

    Per call at q with the twist ``[v; w]`` (m/s, rad/s; tool point, base frame):

    1. ``pink.Configuration(model, data, q)``; ``FrameTask(tool_frame, position_cost,
       orientation_cost, lm_damping)`` with target ``T_tool exp6(ξ dt)``, ξ = ``[Rᵀv; Rᵀw]``
       (the body twist), so that its error is ξ dt;
    2. ``PostureTask(cost=posture_cost)`` with target q itself (a regularisation towards no
       motion, as the solver keeps no state), or, with the null-space task ``qd0``,
       ``q + q̇_0(q) dt`` (the posture task then asks for q̇_0: a soft secondary task, weighted
       by the posture cost);
    3. ``pink.solve_ik(configuration, tasks, dt, solver, damping=damping, limits=[VelocityLimit
       (model, arm.qd_max)])`` (joints without a finite limit are unbounded; position limits are
       not imposed, as for the other solvers; pink itself refuses a configuration outside the
       URDF's position limits, ``NotWithinConfigurationLimits``, which is reported as a
       :class:`~singav.SolverFailure`).

    With inactive limits the result is ``v = -H⁻¹ c / dt`` for pink's Hessian
    ``H = Σ (W J_t)ᵀ(W J_t) + μ_t I + damping I`` and vector ``c`` (its ``build_ik``); the frame
    task's Jacobian is ``-Jlog6(T_tb) J_b`` (J_b the tool Jacobian in the tool frame), so the
    step reaches the target pose to first order and v equals a damped ``J⁺ẋ`` up to O(|ξ| dt).
    Units: costs in pink's [cost] per m and rad, dampings in [cost]², dt s.

    Args:
        arm: the arm.
        dt: the step (s, > 0) of the target and of pink's velocity limits; default 1e-3.
        solver: a QP solver of qpsolvers that pink supports: ``"daqp"`` (default) or
            ``"proxqp"``.
        position_cost, orientation_cost: the frame task's costs (≥ 0); default 1.
        lm_damping: the frame task's Levenberg–Marquardt damping (≥ 0); default 1.
        posture_cost: the posture task's cost (≥ 0); default 1e-3.
        damping: pink's Tikhonov damping (≥ 0); default 1e-12 (pink's default).
        qd0: the null-space task q̇_0 (rad/s, (n,)) or a function of q, as the posture
            task's target q + q̇_0 dt; default none.

    Raises:
        ValueError: for bad parameters, or if pink or the QP solver is not installed.
    """

    name = "pink"
    PARAMS = ("dt", "solver", "position_cost", "orientation_cost", "lm_damping",
              "posture_cost", "damping")
    NULL_SPACE = True
    bench_calls = 1000
    nominal_call_us = 250.0

    def __init__(self, arm: Arm, *, dt: float = DT, solver: str = SOLVERS[0],
                 position_cost: float = POSITION_COST, orientation_cost: float = ORIENTATION_COST,
                 lm_damping: float = LM_DAMPING, posture_cost: float = POSTURE_COST,
                 damping: float = DAMPING, qd0: QD0 = None) -> None:
        super().__init__(arm, qd0=qd0)
        if not available():
            raise ValueError("the pink baseline needs pin-pink and daqp or proxsuite "
                             "(pip install 'singav[test]')")
        import pink
        from pink.limits import VelocityLimit
        from pink.tasks import FrameTask, PostureTask

        if solver not in SOLVERS:
            raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
        self.solver = solver
        self.dt = check_positive(dt, "dt")
        self.position_cost = check_nonnegative(position_cost, "position_cost")
        self.orientation_cost = check_nonnegative(orientation_cost, "orientation_cost")
        self.lm_damping = check_nonnegative(lm_damping, "lm_damping")
        self.posture_cost = check_nonnegative(posture_cost, "posture_cost")
        self.damping = check_nonnegative(damping, "damping")
        self._pink = pink
        self._data = arm.model.createData()
        self._frame = FrameTask(arm.tool_frame, position_cost=self.position_cost,
                                orientation_cost=self.orientation_cost,
                                lm_damping=self.lm_damping)
        self._posture = PostureTask(cost=self.posture_cost)
        limit = np.where(np.isfinite(arm.qd_max), arm.qd_max, 1e30)  # pink: ≥ 1e20 unlimited
        self._limits = [VelocityLimit(arm.model, limit)]

    def tasks(self, q: Array, twist: Array) -> tuple[Any, Any, Any]:
        """Pink's configuration at q (rad) and the two tasks with their targets for the twist."""
        q_pin = self.arm.to_pinocchio(q)
        conf = self._pink.Configuration(self.arm.model, self._data, q_pin, copy_data=False)
        T = conf.get_transform_frame_to_world(self.arm.tool_frame)
        xi = np.concatenate([T.rotation.T @ twist[:3], T.rotation.T @ twist[3:]])
        self._frame.set_target(T * pin.exp6(pin.Motion(xi * self.dt)))
        x0 = self.secondary(q)
        target = q_pin if x0 is None else pin.integrate(self.arm.model, q_pin, x0 * self.dt)
        self._posture.set_target(target)
        return conf, self._frame, self._posture

    def _solve(self, J: Array, twist: Array, q: Array | None) -> Array:
        if q is None:
            raise ValueError("PinkIK needs q (pink reads the kinematics itself): use "
                             "joint_velocity(q, twist)")
        conf, frame, post = self.tasks(q, twist)
        try:
            v = self._pink.solve_ik(conf, [frame, post], self.dt, solver=self.solver,
                                    damping=self.damping, limits=self._limits)
        except self._pink.exceptions.PinkError as exc:
            raise SolverFailure(f"pink: {type(exc).__name__}: {exc}") from None
        return np.asarray(v, dtype=np.float64)
