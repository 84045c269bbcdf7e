"""Arms and arm families: the one place where arms are defined, detected and loaded.

* :mod:`~singav.arms.family` — the :class:`ArmFamily` interface;
* :mod:`~singav.arms.puma` — the PUMA family (DH closed form and coordinate-free form);
* :mod:`~singav.arms.arm` — :class:`Arm`, an arm with its limits, Pinocchio model and family;
* :mod:`~singav.arms.catalogue` / :mod:`~singav.arms.robots` — the built-in robots;
* :mod:`~singav.arms.from_urdf` — an arm from a URDF, its family detected;
* :mod:`~singav.arms.from_dh` — an arm from a user's own modified-DH table;
* :mod:`~singav.arms.urdf_gen` — the generated URDFs of the built-in DH robots.
"""

from singav.arms.arm import Arm
from singav.arms.catalogue import load, robots
from singav.arms.family import ArmFamily, SeparatedForm, Sizing
from singav.arms.from_dh import from_dh
from singav.arms.from_urdf import URDF_FAMILIES, from_urdf
from singav.arms.puma import PumaCoordinateFree, PumaDH

__all__ = [
    "URDF_FAMILIES",
    "Arm",
    "ArmFamily",
    "PumaCoordinateFree",
    "PumaDH",
    "SeparatedForm",
    "Sizing",
    "from_dh",
    "from_urdf",
    "load",
    "robots",
]
