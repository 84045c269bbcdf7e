"""The :class:`Arm`: a serial arm, its limits, its Pinocchio model and (optionally) its family."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from singav import _validate, spatial
from singav.arms import tracking
from singav.arms.family import ArmFamily, newton_ik
from singav.exceptions import PatternError, UnreachablePose
from singav.utils.memory import check_allocation

Array = NDArray[np.float64]

#: The DH lengths once read from the arm itself, now read from its family (``arm.family.dh``).
_DH_LENGTHS = ("a1", "a2", "a3", "d3", "d4", "d6")


class Arm:
    """A serial arm of ``n_joints`` revolute joints, served by an arm family or by none.

    Joint configurations ``q`` are the joint angles (rad, shape ``(n_joints,)``); twists are
    ``[v; w]`` of the tool point in the base frame (m/s, rad/s). The family
    (:mod:`singav.arms.family`) gives the kinematics, the singular factors and the separated
    inverse; the Pinocchio :attr:`model` is built from the same URDF and serves as the
    reference and for the baselines. An arm without a family (``family=None``) takes its
    kinematics from Pinocchio and its IK from Newton's method: it runs every baseline, but has
    no singular factors and no separated inverse (:class:`~singav.PatternError`).

    Attributes:
        name: robot name.
        family: the :class:`~singav.arms.family.ArmFamily` serving the arm, or ``None``.
        n_joints: the number of joints (Pinocchio's ``nv``).
        q_min, q_max: joint position limits (rad), shape (n_joints,).
        qd_max: joint velocity limits (rad/s), shape (n_joints,); ``inf`` for a joint whose
            URDF gives none (the ``"default"`` damping then asks for them).
        urdf_path: the URDF the model was built from.
        model: Pinocchio model; ``data`` its data; ``tool_frame_id`` the tool frame's id.
        no_family_reason: for an arm without a family, why none serves it (the conditions
            each family found failing, e.g. ``"puma: 7 joints, the family serves 6"``);
            ``None`` for an arm with a family.
        locked: the URDF's joints off the arm's path locked in :attr:`model` (a gripper's
            fingers, joints below the tool frame), name → value (rad or m).
    """

    def __init__(
        self,
        name: str,
        model: pin.Model,
        tool_frame: str,
        urdf_path: Path,
        *,
        family: ArmFamily | None,
        q_min: ArrayLike | None = None,
        q_max: ArrayLike | None = None,
        qd_max: ArrayLike | None = None,
        joint_ids: tuple[int, ...] | None = None,
        tool_frame_id: int | None = None,
        no_family_reason: str | None = None,
        locked: dict[str, float] | None = None,
    ) -> None:
        if family is not None and not isinstance(family, ArmFamily):
            raise ValueError(f"{name}: family must be an ArmFamily or None, got "
                             f"{type(family).__name__}")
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
        n = self.n_joints = int(model.nv)
        if joint_ids is not None and len(joint_ids) != n:
            raise ValueError(f"{name}: {len(joint_ids)} joint ids for nv = {n} velocity DOF")
        if family is not None and n != family.n_joints:
            raise ValueError(f"{name}: the family {family.name} serves {family.n_joints}-joint "
                             f"arms, got nv = {n} velocity DOF")
        if no_family_reason is not None and not isinstance(no_family_reason, str):
            raise ValueError(f"{name}: no_family_reason must be a str or None")
        #: Why no family serves the arm (each family's failed condition), or None.
        self.no_family_reason = (None if family is not None else no_family_reason
                                 or "no family was asked (family=None)")
        #: Joints of the URDF off the arm's path locked in :attr:`model`, name → value.
        self.locked = dict(locked or {})
        self.joint_ids = joint_ids if joint_ids is not None else tuple(range(1, n + 1))
        self._iq = [model.joints[j].idx_q for j in self.joint_ids]
        self._nq = [model.joints[j].nq for j in self.joint_ids]
        # the angles are the Pinocchio configuration itself (revolute joints, in order)
        self._identity_q = (model.nq == n and self._iq == list(range(n))
                            and self._nq == [1] * n)
        lo = np.array([model.lowerPositionLimit[i] if m == 1 else -np.inf
                       for i, m in zip(self._iq, self._nq, strict=True)])
        hi = np.array([model.upperPositionLimit[i] if m == 1 else np.inf
                       for i, m in zip(self._iq, self._nq, strict=True)])
        self.q_min = lo if q_min is None else _validate.vector(q_min, n, "q_min")
        self.q_max = hi if q_max is None else _validate.vector(q_max, n, "q_max")
        if qd_max is None:
            self.qd_max = np.array([model.velocityLimit[model.joints[j].idx_v]
                                    for j in self.joint_ids], dtype=float)
        elif (isinstance(qd_max, np.ndarray) and qd_max.dtype == np.float64
              and qd_max.shape == (n,) and np.all(
                np.isposinf(qd_max) | np.isfinite(qd_max))):
            self.qd_max = np.asarray(qd_max, dtype=float).copy()  # inf: no limit given
        else:
            self.qd_max = _validate.vector(qd_max, n, "qd_max")
        if np.any(self.q_min >= self.q_max):
            raise ValueError(f"{name}: q_min must be < q_max")
        if np.any(self.qd_max <= 0):
            raise ValueError(f"{name}: qd_max must be > 0")
        if family is not None:
            family.attach(self)

    def __repr__(self) -> str:
        fam = "None" if self.family is None else repr(self.family.name)
        return f"Arm({self.name!r}, family={fam}, urdf={self.urdf_path.name})"

    @property
    def baseline_only(self) -> bool:
        """Whether no family serves the arm: every baseline runs on it, the separation not."""
        return self.family is None
    def describe(self) -> dict[str, Any]:
        """What serves the arm, as a dict: name, URDF, family and form, the nominal arm's
        parameters and the true arm's deviations from the pattern, and, for an arm off the
        pattern, the accuracy measured at load (:meth:`ArmFamily.describe`).
        """
        out: dict[str, Any] = {"name": self.name, "urdf": str(self.urdf_path),
                               "n_joints": self.n_joints}
        if self.family is None:
            out["family"] = None
            return out
        out["description"] = self.family.description
        out.update(self.family.describe(self))
        return out

    def _family(self) -> ArmFamily:
        """The arm's family; :class:`~singav.PatternError` naming why if it has none."""
        if self.family is None:
            raise PatternError(f"{self.name}: no arm family separates this arm "
                               f"({self.no_family_reason}): it has no singular factors and no "
                               "separated inverse; the baselines run on it")
        return self.family

    # ------------------------------------------------------------------ deprecated
    @property
    def dh(self) -> Any:
        """Deprecated: the PUMA DH family's table is ``arm.family.dh``."""
        warnings.warn("Arm.dh is deprecated: use arm.family.dh (PUMA DH family; "
                      "arm.family.parameters(arm) for any family)", DeprecationWarning,
                      stacklevel=2)
        return getattr(self.family, "dh", None)

    def __getattr__(self, name: str) -> Any:
        if name in _DH_LENGTHS:
            warnings.warn(f"Arm.{name} is deprecated: use arm.family.dh.{name} (PUMA DH "
                          "family)", DeprecationWarning, stacklevel=2)
            dh = getattr(self.__dict__.get("family"), "dh", None)
            if dh is None:
                raise ValueError(f"{self.__dict__.get('name')} has no DH table")
            return getattr(dh, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def wrist_blocks(self, q: ArrayLike) -> tuple[Array, Array, Array]:
        """Deprecated: ``arm.family.wrist_blocks(arm, q)`` (PUMA DH family, eqs. 10-11)."""
        warnings.warn("Arm.wrist_blocks is deprecated: use arm.family.wrist_blocks(arm, q) "
                      "(PUMA DH family)", DeprecationWarning, stacklevel=2)
        blocks = getattr(self.family, "wrist_blocks", None)
        if blocks is None:
            raise ValueError(f"{self.name}: wrist blocks need a DH table")
        return blocks(self, q)

    # ------------------------------------------------------------------ Pinocchio side
    def to_pinocchio(self, q: ArrayLike) -> Array:
        """Pinocchio configuration of the joint angles ``q`` (continuous joints → cos, sin).

        Raises:
            ValueError: for angles that are not real, finite and within ``±1e6`` rad
                (:func:`singav._validate.angles`).
        """
        q = _validate.angles(q, "q", self.n_joints)
        if self._identity_q:
            return q.copy()
        q_pin = pin.neutral(self.model)
        for k, (i, n) in enumerate(zip(self._iq, self._nq, strict=True)):
            if n == 1:
                q_pin[i] = q[k]
            else:
                q_pin[i], q_pin[i + 1] = np.cos(q[k]), np.sin(q[k])
        return q_pin

    def from_pinocchio(self, q_pin: ArrayLike) -> Array:
        """The joint angles (rad) of a Pinocchio configuration ``q_pin``."""
        q_pin = _validate.vector(q_pin, self.model.nq, "q_pin")
        out = np.empty(self.n_joints)
        for k, (i, n) in enumerate(zip(self._iq, self._nq, strict=True)):
            out[k] = q_pin[i] if n == 1 else np.arctan2(q_pin[i + 1], q_pin[i])
        return out

    def pin_fk(self, q: ArrayLike) -> pin.SE3:
        """Tool-frame placement from Pinocchio (reference for :meth:`fk`)."""
        pin.framesForwardKinematics(self.model, self.data, self.to_pinocchio(q))
        return pin.SE3(self.data.oMf[self.tool_frame_id])

    def pin_jacobian(self, q: ArrayLike) -> Array:
        """Tool-frame Jacobian from Pinocchio, ``LOCAL_WORLD_ALIGNED``, rows [v; w] (6, n)."""
        return pin.computeFrameJacobian(
            self.model, self.data, self.to_pinocchio(q), self.tool_frame_id,
            pin.LOCAL_WORLD_ALIGNED,
        )

    # ------------------------------------------------------------------ kinematics (family)
    def fk(self, q: ArrayLike) -> pin.SE3:
        """Tool frame in the base frame (eqs. 2-3 for a DH arm; Pinocchio without a family)."""
        if self.family is None:
            return self.pin_fk(q)
        return self.family.fk(self, q)

    def jacobian(self, q: ArrayLike) -> Array:
        """Geometric Jacobian (6, n) at the tool point, rows [v; w] in the base frame."""
        if self.family is None:
            return self.pin_jacobian(q)
        return self.family.jacobian(self, q)

    def factors(self, q: ArrayLike) -> Array:
        """Singular factors [k1, k2, k3] (eq. 14 for a DH arm), units ``family.factor_units``.

        Raises:
            PatternError: for an arm without a family.
        """
        return self._family().factors(self, q)

    def configuration_with_factors(self, q: ArrayLike, k1: float | None = None,
                                   k2: float | None = None, k3: float | None = None, *,
                                   rng: np.random.Generator | int | None = None,
                                   ) -> Array | None:
        """``q`` with the named factors at the given values, as the family places them
        (:meth:`~singav.arms.family.ArmFamily.configuration_with_factors`); ``None`` where a
        value is out of reach.

        Raises:
            PatternError: for an arm without a family.
        """
        return self._family().configuration_with_factors(self, q, k1, k2, k3, rng=rng)

    @staticmethod
    def euler_zyx(R: ArrayLike) -> Array:
        """Z-Y-X Euler angles (eq. 4) of a rotation matrix, rad."""
        return spatial.euler_zyx(R)

    @staticmethod
    def rotation_zyx(angles: ArrayLike) -> Array:
        """Rotation matrix of Z-Y-X Euler angles (inverse of eq. 4)."""
        return spatial.rotation_zyx(angles)

    def ik(self, pose: pin.SE3, q_ref: ArrayLike | None = None) -> Array:
        """IK solutions, shape (m, n_joints); m = 0 if unreachable.

        A DH arm gives all closed-form solutions (eq. 5); another family, or an arm without
        one, the one that Newton's method reaches from ``q_ref`` (default 0) to 1e-12, or none.
        """
        if self.family is None:
            return newton_ik(self, pose, q_ref)
        return self.family.ik(self, pose, q_ref)

    def track_ik(self, rotations: Array, positions: Array, q0: Array) -> Array:
        """Joint path (N, n_joints) following the poses (R (N, 3, 3), p (N, 3) m) from ``q0``
        (rad) on one continuous IK branch, as the family tracks it
        (:meth:`~singav.arms.family.ArmFamily.track_ik`; Newton without a family).

        Raises:
            singav.arms.tracking.TrackingFailure: at the first sample out of reach or off the
                limits on the branch.
        """
        if self.family is None:
            return tracking.track_newton(self, rotations, positions, q0)
        return self.family.track_ik(self, rotations, positions, q0)

    def within_limits(self, q: ArrayLike) -> bool:
        """Whether ``q`` lies within [q_min, q_max]."""
        q = _validate.vector(q, self.n_joints, "q")
        return bool(np.all(q >= self.q_min) and np.all(q <= self.q_max))

    def nearest_solution(self, solutions: ArrayLike, q_ref: ArrayLike) -> Array:
        """The candidate nearest ``q_ref`` within the limits, each joint shifted by 2πk.

        Raises:
            UnreachablePose: if no candidate fits the joint limits.
        """
        n = self.n_joints
        q_ref = _validate.vector(q_ref, n, "q_ref")
        sols = np.asarray(solutions, dtype=float).reshape(-1, n)
        best, best_d = None, np.inf
        for s in sols:
            shifted = q_ref + spatial.wrap(s - q_ref)  # nearest 2π image of each joint
            for j in range(n):  # fall back to the other image if outside the limits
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
                or a numpy ``Generator``, ``SeedSequence`` or ``BitGenerator``; or if the
                (n, n_joints) result would not fit in memory
                (:func:`singav.utils.memory.check_allocation`).
        """
        if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ValueError(f"n must be an integer >= 0, got {n!r}")
        if not (rng is None or isinstance(rng, (np.random.Generator, np.random.SeedSequence,
                                                np.random.BitGenerator))
                or (isinstance(rng, (int, np.integer)) and not isinstance(rng, (bool, np.bool_))
                    and rng >= 0)):
            raise ValueError(f"rng must be None, a seed >= 0 or a numpy Generator, got {rng!r}")
        check_allocation(24.0 * n * self.n_joints, f"random_configurations(n={n})",
                         "ask for fewer configurations at a time")
        gen = np.random.default_rng(rng)
        lo = np.where(np.isfinite(self.q_min), self.q_min, -np.pi)
        hi = np.where(np.isfinite(self.q_max), self.q_max, np.pi)
        return gen.uniform(lo, hi, size=(n, self.n_joints))
