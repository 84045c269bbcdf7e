"""``singav robots``: the known arms, their joints, family or baseline-only and why; details."""

from __future__ import annotations

import argparse
import textwrap

#: Width of the listing (columns).
WIDTH = 100


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav robots``."""
    p.add_argument("--details", action="store_true",
                   help="also each arm's file, parameters, limits and singular factors at --q")
    p.add_argument("--q", type=float, nargs=6, metavar="RAD",
                   default=[0.3, -0.8, 0.6, 0.4, 0.7, -0.2],
                   help="with --details: joint configuration (rad) of the six-joint arms at "
                   "which to print k1, k2, k3")


def listing(arms: list) -> list[str]:
    """One line per arm (name, joints, family or ``baseline only``, locked joints), the reason
    of a baseline-only arm wrapped below it; every line at most :data:`WIDTH` columns.
    """
    lines = [f"{'robot':8s} {'DOF':>3s}  family / separation"]
    for arm in arms:
        fam = arm.family.name if arm.family is not None else "baseline only"
        locked = f"; locked: {', '.join(arm.locked)}" if arm.locked else ""
        lines += textwrap.wrap(f"{arm.name:8s} {arm.n_joints:3d}  {fam}{locked}", WIDTH,
                               subsequent_indent=" " * 15)
        if arm.family is None:
            lines += textwrap.wrap(f"reason: {arm.no_family_reason}", WIDTH,
                                   initial_indent=" " * 15, subsequent_indent=" " * 17)
    return lines


def _details(arm, q) -> None:
    import numpy as np

    desc = arm.family.description if arm.family is not None else "baseline only"
    print(f"{arm.name}: {arm.urdf_path} ({desc})")
    table = arm.family.parameters(arm) if arm.family is not None else {}
    if table:
        print(f"  {arm.family.parameters_label}: "
              + " ".join(f"{k}={v}" for k, v in table.items()))
    print("  q_min (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_min)))
    print("  q_max (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_max)))
    print("  qd_max (rad/s): " + " ".join(f"{v:5.2f}" for v in arm.qd_max))
    if arm.family is None:
        print("  no singular factors (no family separates it); its measure is sigma6 of J")
        return
    k = arm.factors(q)
    print(f"  at q = {np.array2string(q, precision=3)} rad: k1 = {k[0]:+.4f} m, "
          f"k2 = {k[1]:+.4f} m, k3 = {k[2]:+.4f}")


def run(args: argparse.Namespace) -> int:
    """Print the listing of every robot; with ``--details``, each one's model, limits and
    factors at ``--q``.
    """
    import numpy as np

    import singav

    arms = [singav.load(name) for name in singav.robots()]
    print("\n".join(listing(arms)))
    if args.details:
        q = np.array(args.q)
        for arm in arms:
            _details(arm, q)
    return 0
