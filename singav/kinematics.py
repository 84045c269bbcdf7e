"""Public re-export of the PUMA closed-form kinematics and the spatial helpers.

The closed forms of the paper's arm (eqs. 1-14: :class:`DH`, :func:`fk`, :func:`jacobian`,
:func:`factors`, :func:`with_factors`, :func:`ik`, ...) live in the PUMA family,
:mod:`singav.arms.puma.kinematics`; the rotations, Euler angles (eq. 4), :func:`wrap` and
:func:`check_rotations` shared by every family live in :mod:`singav.spatial`. This module keeps
the names importable from ``singav.kinematics``.
"""

from singav.arms.puma.kinematics import (
    DH,
    DH_ALPHA,
    dh_frames,
    factors,
    fk,
    ik,
    ik_candidates,
    jacobian,
    joint_axes,
    r03,
    with_factors,
    wrist_blocks,
    wrist_position,
)
from singav.spatial import (
    ROTATION_TOL,
    check_rotations,
    euler_rate_matrix,
    euler_zyx,
    rot_x,
    rot_y,
    rot_z,
    rotation_zyx,
    wrap,
)

__all__ = [
    "DH",
    "DH_ALPHA",
    "ROTATION_TOL",
    "check_rotations",
    "dh_frames",
    "euler_rate_matrix",
    "euler_zyx",
    "factors",
    "fk",
    "ik",
    "ik_candidates",
    "jacobian",
    "joint_axes",
    "r03",
    "rot_x",
    "rot_y",
    "rot_z",
    "rotation_zyx",
    "with_factors",
    "wrap",
    "wrist_blocks",
    "wrist_position",
]
