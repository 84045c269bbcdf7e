"""The one numeric validator: every real number type in, a finite float64 or a ValueError out."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

import singav
from singav import _validate


@pytest.mark.parametrize("x, expected", [
    (3, 3.0), (10**15, 1e15), (Fraction(1, 4), 0.25), (Decimal("0.5"), 0.5),
    (np.float32(0.5), 0.5), (np.int64(-7), -7.0), (np.array(2.5), 2.5), (1e300, 1e300),
])
def test_real_numbers_of_every_type_become_floats(x, expected):
    v = _validate.real_number(x, "x")
    assert type(v) is float and v == expected


@pytest.mark.parametrize("x, match", [
    (10**400, "integer of about 401 digits is beyond the float64 range"),
    (-(10**5000), "= -an integer of about 5001 digits is beyond the float64 range"),
    (Fraction(10**400, 3), "beyond the float64 range"), (Decimal("1e400"), "beyond the float64"),
    (1 + 2j, "real number"), (True, "real number"), ("1.0", "real number"),
    (np.array([1.0, 2.0]), "array of shape"), (None, "real number"),
], ids=lambda v: type(v).__name__)
def test_anything_else_is_a_value_error_naming_the_argument(x, match):
    with pytest.raises(ValueError, match=rf"^x .*{match}|^x must be .*{match}"):
        _validate.real_number(x, "x")


@pytest.mark.parametrize("bad", [[10**400, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 2**1100],
                                 [0, 0, 0, 0, 0, 1j]], ids=["int-400-digits", "2**1100", "complex"])
def test_huge_python_ints_in_a_vector_are_a_value_error_from_every_solver(bad):
    arm = singav.load("paper6r")
    for solver in singav.solvers(arm, ["sep-edr", "dls", "direct"]).values():
        for q, tw in ((bad, [0.1] * 6), ([0.1] * 6, bad)):
            with pytest.raises(ValueError, match=r"^(q|twist) must be (a )?real"):
                solver.joint_velocity(q, tw)
