"""Arms and arm families: the one place where arms are defined, detected and loaded.

Generic (every family):

* :mod:`~singav.arms.family` — the :class:`ArmFamily` interface and its defaults;
* :mod:`~singav.arms.arm` — :class:`Arm`, an arm with its limits, Pinocchio model and family
  (or none);
* :mod:`~singav.arms.catalogue` — the built-in robots by name;
* :mod:`~singav.arms.from_urdf` — an arm from a URDF, its family detected
  (:data:`URDF_FAMILIES`, the family registry);
* :mod:`~singav.arms.urdf_check`, :mod:`~singav.arms.chain`, :mod:`~singav.arms.geometry` —
  the URDF checks, the compiled serial chain (fold and verify), axes and tolerances;
* :mod:`~singav.arms.tolerance`, :mod:`~singav.arms.correction`,
  :mod:`~singav.arms.true_family` — an arm off its pattern within the tolerance: its
  deviations, the nominal separation on its true Jacobian (compiled), its family form;
* :mod:`~singav.arms.dh_table`, :mod:`~singav.arms.from_dh` — vendor DH tables as printed
  and ``singav.from_dh``;
* :mod:`~singav.arms.singular`, :mod:`~singav.arms.tracking` — bisection onto singular
  surfaces and Newton IK tracking, the defaults of every family.

One folder per family: :mod:`singav.arms.puma` (the paper's PUMA pattern) and
:mod:`singav.arms.ur` (the UR pattern, singav's extension).
"""

from singav.arms.arm import Arm
from singav.arms.catalogue import RobotURDF, load, robot_urdf, robots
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
    "RobotURDF",
    "SeparatedForm",
    "Sizing",
    "from_dh",
    "robot_urdf",
    "from_urdf",
    "load",
    "robots",
]
