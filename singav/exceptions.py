"""Exception hierarchy of singav (and of the baselines that share its interface)."""

from __future__ import annotations


class SingavError(Exception):
    """Base class of every error raised on purpose by singav, baselines and viz."""


class UnreachablePose(SingavError, ValueError):
    """No joint configuration (within the limits asked for) reaches the pose."""


class PatternError(SingavError, ValueError):
    """A URDF arm does not have the PUMA pattern (z1 ⊥ z2, z2 ∥ z3, spherical wrist)."""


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
