"""Exception hierarchy of singav (and of the baselines that share its interface)."""

from __future__ import annotations


class SingavError(Exception):
    """Base class of every error raised on purpose by singav, baselines and viz."""


class UnreachablePose(SingavError, ValueError):
    """No joint configuration (within the limits asked for) reaches the pose."""


class PatternError(SingavError, ValueError):
    """An arm fits no arm family's pattern (or has no family), naming the condition that fails.

    Raised by the detection of each family (:data:`singav.arms.from_urdf.URDF_FAMILIES`: the
    PUMA pattern z1 ⊥ z2, z2 ∥ z3 and a spherical wrist; the UR pattern, axes 2, 3, 4
    parallel and axes 5, 6 meeting) and by what needs a family on an arm without one (its
    singular factors, :class:`~singav.SeparationSolver`).
    """


class SingularConfiguration(SingavError, ArithmeticError):
    """The Jacobian is exactly singular and the solver does not damp."""


class SolverFailure(SingavError, RuntimeError):
    """A numerical solver (e.g. the CasADi QP) failed or reported infeasibility."""


__all__ = [
    "PatternError",
    "SingavError",
    "SingularConfiguration",
    "SolverFailure",
    "UnreachablePose",
]
