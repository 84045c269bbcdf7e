"""The :class:`Arm`: a 6-DOF arm, its limits, its Pinocchio model and its family."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate, kinematics
from singav.arms.family import ArmFamily
from singav.exceptions import UnreachablePose
from singav.kinematics import DH

Array = NDArray[np.float64]


class Arm:
    """A 6-DOF arm of one arm family (:mod:`singav.arms.family`).

    Joint configurations ``q`` are the six joint angles (rad); twists are ``[v; w]`` of the tool
    point in the base frame (m/s, rad/s). The family gives the kinematics, the singular factors
    and the separated inverse; the Pinocchio :attr:`model` is built from the same URDF and serves
    as the reference and for the baselines.

    Attributes:
        name: robot name.
        family: the :class:`~singav.arms.family.ArmFamily` serving the arm.
        dh: the family's modified-DH lengths (m) if it has a DH table, else ``None``.
        q_min, q_max: joint position limits (rad), shape (6,).
        qd_max: joint velocity limits (rad/s), shape (6,); ``inf`` for a joint whose URDF
            gives none (the ``"default"`` damping then asks for them).
        urdf_path: the URDF the model was built from.
        model: Pinocchio model; ``data`` its data; ``tool_frame_id`` the tool frame's id.
    """

    def __init__(
        self,
        name: str,
        model: pin.Model,
        tool_frame: str,
        urdf_path: Path,
        *,
        family: ArmFamily,
        q_min: ArrayLike | None = None,
        q_max: ArrayLike | None = None,
        qd_max: ArrayLike | None = None,
        joint_ids: tuple[int, ...] | None = None,
        tool_frame_id: int | None = None,
    ) -> None:
        if not isinstance(family, ArmFamily):
            raise ValueError(f"{name}: family must be an ArmFamily, got {type(family).__name__}")
        self.name = name
        self.family = family
        self.model = model
        self.data = model.createData()
        self.urdf_path = Path(urdf_path)
        if not model.existFrame(tool_frame):
            raise ValueError(f"{urdf_path}: no frame named {tool_frame!r}")
        self.tool_frame = tool_frame
        self.tool_frame_id = (model.getFrameId(tool_frame) if tool_frame_id is None
                              else int(tool_frame_id))
        if model.frames[self.tool_frame_id].name != tool_frame:
            raise ValueError(f"{name}: tool_frame_id {tool_frame_id} is not the frame "
                             f"{tool_frame!r}")
        if model.nv != 6:
            raise ValueError(f"{name}: expected 6 velocity DOF, got nv = {model.nv}")
        self.joint_ids = joint_ids if joint_ids is not None else tuple(range(1, 7))
        self._iq = [model.joints[j].idx_q for j in self.joint_ids]
        self._nq = [model.joints[j].nq for j in self.joint_ids]
        # the six angles are the Pinocchio configuration itself (revolute joints, in order)
        self._identity_q = model.nq == 6 and self._iq == list(range(6)) and self._nq == [1] * 6
        lo = np.array([model.lowerPositionLimit[i] if n == 1 else -np.inf
                       for i, n in zip(self._iq, self._nq, strict=True)])
        hi = np.array([model.upperPositionLimit[i] if n == 1 else np.inf
                       for i, n in zip(self._iq, self._nq, strict=True)])
        self.q_min = lo if q_min is None else _validate.vector(q_min, 6, "q_min")
        self.q_max = hi if q_max is None else _validate.vector(q_max, 6, "q_max")
        if qd_max is None:
            self.qd_max = np.array([model.velocityLimit[model.joints[j].idx_v]
                                    for j in self.joint_ids], dtype=float)
        elif (isinstance(qd_max, np.ndarray) and qd_max.dtype == np.float64
              and qd_max.shape == (6,) and np.all(
                np.isposinf(qd_max) | np.isfinite(qd_max))):
            self.qd_max = np.asarray(qd_max, dtype=float).copy()  # inf: no limit given
        else:
            self.qd_max = _validate.vector(qd_max, 6, "qd_max")
        if np.any(self.q_min >= self.q_max):
            raise ValueError(f"{name}: q_min must be < q_max")
        if np.any(self.qd_max <= 0):
            raise ValueError(f"{name}: qd_max must be > 0")
        family.attach(self)

    @property
    def dh(self) -> DH | None:
        """The family's modified-DH lengths (m), or ``None`` for a family without a DH table."""
        return getattr(self.family, "dh", None)

    # DH lengths (m); ValueError for arms whose family has no DH table
    def _dh(self) -> DH:
        if self.dh is None:
            raise ValueError(f"{self.name} has no DH table (family {self.family.name})")
        return self.dh

    a1 = property(lambda self: self._dh().a1, doc="a1 (m)")
    a2 = property(lambda self: self._dh().a2, doc="a2 (m)")
    a3 = property(lambda self: self._dh().a3, doc="a3 (m)")
    d3 = property(lambda self: self._dh().d3, doc="d3 (m)")
    d4 = property(lambda self: self._dh().d4, doc="d4 (m)")
    d6 = property(lambda self: self._dh().d6, doc="d6 (m)")

    def __repr__(self) -> str:
        return (f"Arm({self.name!r}, family={self.family.name!r}, dh={self.dh}, "
                f"urdf={self.urdf_path.name})")

    # ------------------------------------------------------------------ Pinocchio side
    def to_pinocchio(self, q: ArrayLike) -> Array:
        """Pinocchio configuration of the six joint angles ``q`` (continuous joints → cos, sin).

        Raises:
            ValueError: for angles that are not real, finite and within ``±1e6`` rad
                (:func:`singav._validate.angles`), as in :mod:`singav.kinematics`.
        """
        q = _validate.angles(q, "q")
        if self._identity_q:
            return q.copy()
        qp = pin.neutral(self.model)
        for k, (i, n) in enumerate(zip(self._iq, self._nq, strict=True)):
            if n == 1:
                qp[i] = q[k]
            else:
                qp[i], qp[i + 1] = np.cos(q[k]), np.sin(q[k])
        return qp

    def from_pinocchio(self, qp: ArrayLike) -> Array:
        """The six joint angles (rad) of a Pinocchio configuration."""
        qp = _validate.vector(qp, self.model.nq, "qp")
        out = np.empty(6)
        for k, (i, n) in enumerate(zip(self._iq, self._nq, strict=True)):
            out[k] = qp[i] if n == 1 else np.arctan2(qp[i + 1], qp[i])
        return out

    def pin_fk(self, q: ArrayLike) -> pin.SE3:
        """Tool-frame placement from Pinocchio (reference for :meth:`fk`)."""
        pin.framesForwardKinematics(self.model, self.data, self.to_pinocchio(q))
        return pin.SE3(self.data.oMf[self.tool_frame_id])

    def pin_jacobian(self, q: ArrayLike) -> Array:
        """Tool-frame Jacobian from Pinocchio, ``LOCAL_WORLD_ALIGNED``, rows [v; w] (6x6)."""
        return pin.computeFrameJacobian(
            self.model, self.data, self.to_pinocchio(q), self.tool_frame_id,
            pin.LOCAL_WORLD_ALIGNED,
        )

    # ------------------------------------------------------------------ kinematics (family)
    def fk(self, q: ArrayLike) -> pin.SE3:
        """Tool frame in the base frame (eqs. 2-3 for a DH arm)."""
        return self.family.fk(self, q)

    def jacobian(self, q: ArrayLike) -> Array:
        """Geometric Jacobian (6x6) at the tool point, rows [v; w] in the base frame."""
        return self.family.jacobian(self, q)

    def wrist_blocks(self, q: ArrayLike) -> tuple[Array, Array, Array]:
        """Blocks (J11, J21, J22) of the wrist-point Jacobian (eqs. 10-11; DH arms)."""
        blocks = getattr(self.family, "wrist_blocks", None)
        if blocks is None:
            raise ValueError(f"{self.name}: wrist blocks need a DH table (family "
                             f"{self.family.name})")
        return blocks(self, q)

    def factors(self, q: ArrayLike) -> Array:
        """Singular factors [k1, k2, k3] (eq. 14 for a DH arm), units ``family.factor_units``."""
        return self.family.factors(self, q)

    @staticmethod
    def euler_zyx(R: ArrayLike) -> Array:
        """Z-Y-X Euler angles (eq. 4) of a rotation matrix, rad."""
        return kinematics.euler_zyx(R)

    @staticmethod
    def rotation_zyx(angles: ArrayLike) -> Array:
        """Rotation matrix of Z-Y-X Euler angles (inverse of eq. 4)."""
        return kinematics.rotation_zyx(angles)

    def ik(self, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
        """IK solutions, shape (n, 6); n = 0 if unreachable.

        A DH arm gives all closed-form solutions (eq. 5); another family the one that Newton's
        method reaches from ``q_ref`` (default 0) to 1e-12, or none.
        """
        return self.family.ik(self, pose, q_ref)

    def within_limits(self, q: ArrayLike) -> bool:
        """Whether ``q`` lies within [q_min, q_max]."""
        q = _validate.vector(q, 6, "q")
        return bool(np.all(q >= self.q_min) and np.all(q <= self.q_max))

    def nearest_solution(self, solutions: ArrayLike, q_ref: ArrayLike) -> Array:
        """The candidate nearest ``q_ref`` within the limits, each joint shifted by 2πk.

        Raises:
            UnreachablePose: if no candidate fits the joint limits.
        """
        q_ref = _validate.vector(q_ref, 6, "q_ref")
        sols = np.asarray(solutions, dtype=float).reshape(-1, 6)
        best, best_d = None, np.inf
        for s in sols:
            shifted = q_ref + kinematics.wrap(s - q_ref)  # nearest 2π image of each joint
            for j in range(6):  # fall back to the other image if outside the limits
                for k in (0.0, 2 * np.pi, -2 * np.pi):
                    v = shifted[j] + k
                    if self.q_min[j] <= v <= self.q_max[j]:
                        shifted[j] = v
                        break
            if not self.within_limits(shifted):
                continue
            d = float(np.linalg.norm(shifted - q_ref))
            if d < best_d:
                best, best_d = shifted, d
        if best is None:
            raise UnreachablePose(f"{self.name}: no IK solution within the joint limits")
        return best

    def ik_nearest(self, pose: pin.SE3, q_ref: ArrayLike) -> Array:
        """The IK solution nearest ``q_ref`` (rad) within the joint limits."""
        sols = self.ik(pose, q_ref)
        if len(sols) == 0:
            raise UnreachablePose(f"{self.name}: pose out of reach")
        return self.nearest_solution(sols, q_ref)

    def random_configurations(self, n: int, rng: np.random.Generator | int | None = None,
                              ) -> Array:
        """``n`` configurations uniform within the joint limits (±π for unlimited joints).

        Raises:
            ValueError: unless ``n`` is an integer ≥ 0 and ``rng`` is None, an integer seed ≥ 0
                or a numpy ``Generator``, ``SeedSequence`` or ``BitGenerator``.
        """
        if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ValueError(f"n must be an integer >= 0, got {n!r}")
        if not (rng is None or isinstance(rng, (np.random.Generator, np.random.SeedSequence,
                                                np.random.BitGenerator))
                or (isinstance(rng, (int, np.integer)) and not isinstance(rng, (bool, np.bool_))
                    and rng >= 0)):
            raise ValueError(f"rng must be None, a seed >= 0 or a numpy Generator, got {rng!r}")
        rng = np.random.default_rng(rng)
        lo = np.where(np.isfinite(self.q_min), self.q_min, -np.pi)
        hi = np.where(np.isfinite(self.q_max), self.q_max, np.pi)
        return rng.uniform(lo, hi, size=(n, 6))
