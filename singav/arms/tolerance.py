"""How far a URDF arm may deviate from its family's pattern, and the deviations measured.

An arm read from a file is the *true* arm: its axes are perpendicular, parallel or meeting only
as far as the file's numbers are (π/2 written 1.5708, a calibrated table). The *nominal* arm is
the nearest arm of the family, with those relations exact. Each family measures the true arm's
deviation from its pattern, one :class:`Deviation` per condition (angles in rad, distances in
m, the worst over the configurations checked), and accepts the arm when every deviation lies
within the :class:`Tolerance` the user gives ``singav.from_urdf(..., tolerance=...)``.

* Deviations up to :data:`EXACT` (rad and m: π/2 rounded to twelve digits, as
  example-robot-data writes it) count as none: the nominal arm's kernel serves the arm, as
  before (relative errors of order the deviation times cond(J)).
* Larger deviations within the tolerance: the family serves the true arm itself, with the
  nominal arm's separation applied to the true Jacobian (docs/derivations.md, section 8).
* Beyond the tolerance: refused, naming the largest deviation and the parameter to change.

:data:`DEFAULT_TOLERANCE` (0.01 rad, 0.01 m) accepts factory calibrations (deltas of order
1e-3 rad and 1 mm on the DH parameters) with a margin of ten.
"""

from __future__ import annotations

from numbers import Real
from typing import NamedTuple

from singav import _validate
from singav.exceptions import PatternError


class Tolerance(NamedTuple):
    """The largest deviation from a family's pattern an arm may have and still be accepted.

    Attributes:
        angle: rad, for the perpendicular and parallel axes of the pattern.
        distance: m, for the axes that meet.
    """

    angle: float
    distance: float


#: The default of ``singav.from_urdf(..., tolerance=...)``: accepts factory calibrations.
DEFAULT_TOLERANCE = Tolerance(0.01, 0.01)
#: Deviations up to these (rad, m) count as none: the nominal kernel serves the arm.
EXACT = Tolerance(1e-10, 1e-10)


def tolerance(value: float | tuple[float, float] | Tolerance | None) -> Tolerance:
    """A :class:`Tolerance` from ``None`` (the default), one number (rad and m alike) or a pair
    (angle rad, distance m).

    Raises:
        ValueError: naming ``tolerance`` unless the values are finite and > 0.
    """
    if value is None:
        return DEFAULT_TOLERANCE
    if isinstance(value, Real) and not isinstance(value, bool):
        v = _validate.positive(value, "tolerance")
        return Tolerance(v, v)
    if isinstance(value, tuple | list) and len(value) == 2:
        return Tolerance(_validate.positive(value[0], "tolerance (angle, rad)"),
                         _validate.positive(value[1], "tolerance (distance, m)"))
    raise ValueError("tolerance must be a number (rad and m) or a pair (angle rad, distance m),"
                     f" got {value!r}")


class Deviation(NamedTuple):
    """One condition of a pattern and by how much the arm misses it.

    Attributes:
        condition: what should hold, e.g. ``"z2 ∥ z3"``.
        value: the worst miss over the configurations checked (rad or m).
        unit: ``"rad"`` or ``"m"``.
    """

    condition: str
    value: float
    unit: str

    def limit(self, tol: Tolerance) -> float:
        """The tolerance in this deviation's unit."""
        return tol.angle if self.unit == "rad" else tol.distance

    def __str__(self) -> str:
        return f"{self.condition} off by {self.value:.3g} {self.unit}"


def largest(deviations: list[Deviation], tol: Tolerance) -> Deviation | None:
    """The deviation nearest to (or furthest beyond) its tolerance, or None if there is none."""
    if not deviations:
        return None
    return max(deviations, key=lambda d: d.value / d.limit(tol))


def exact(deviations: list[Deviation]) -> bool:
    """Whether every deviation is within :data:`EXACT` (the nominal kernel serves the arm)."""
    return all(d.value <= d.limit(EXACT) for d in deviations)


def refuse_beyond(deviations: list[Deviation], tol: Tolerance, family: str) -> None:
    """Raise a :class:`~singav.PatternError` naming the largest deviation if it exceeds the
    tolerance, and the parameter that accepts it.
    """
    worst = largest(deviations, tol)
    if worst is None or worst.value <= worst.limit(tol):
        return
    raise PatternError(
        f"not a {family}-pattern arm: {worst.condition} fails by {worst.value:.3g} {worst.unit}"
        f" (tolerance {worst.limit(tol):g} {worst.unit}; singav.from_urdf(..., tolerance=...) "
        "accepts a larger deviation)")
