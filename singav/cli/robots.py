"""``singav robots``: the known arms, their tables and their singular factors at a pose."""

from __future__ import annotations

import argparse


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav robots``."""
    p.add_argument("--q", type=float, nargs=6, metavar="RAD",
                   default=[0.3, -0.8, 0.6, 0.4, 0.7, -0.2],
                   help="joint configuration (rad) at which to print k1, k2, k3")


def run(args: argparse.Namespace) -> int:
    """Print each robot's model, limits and factors at ``--q``."""
    import numpy as np

    import singav

    q = np.array(args.q)
    for name in singav.robots():
        arm = singav.load(name)
        print(f"{name}: {arm.urdf_path} ({arm.family.description})")
        table = arm.family.parameters(arm)
        if table:
            print(f"  {arm.family.parameters_label}: "
                  + " ".join(f"{k}={v}" for k, v in table.items()))
        print("  q_min (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_min)))
        print("  q_max (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_max)))
        print("  qd_max (rad/s): " + " ".join(f"{v:5.2f}" for v in arm.qd_max))
        k = arm.factors(q)
        print(f"  at q = {np.array2string(q, precision=3)} rad: k1 = {k[0]:+.4f} m, "
              f"k2 = {k[1]:+.4f} m, k3 = {k[2]:+.4f}")
    return 0
