"""``singav robots``: the known arms (or one URDF), their joints, family or baseline-only and
why; details: nominal vs true, limits, factors at a pose.
"""

from __future__ import annotations

import argparse
import textwrap
from pathlib import Path
from typing import Any

#: Width of the listing (columns).
WIDTH = 100
#: The pose (rad) of ``--details`` without ``--q``, brought within each arm's limits
#: (:func:`pose_within_limits`).
DEFAULT_Q = (0.3, -0.8, 0.6, 0.4, 0.7, -0.2)
#: Fraction of a joint's range kept free at each end when a default angle is brought inside.
LIMIT_MARGIN = 0.1


def pose_within_limits(q, q_min, q_max):
    """``q`` (rad) within the joint limits [q_min, q_max]: each angle outside them shifted by
    whole turns into them if that lands inside, else clipped to the range less
    :data:`LIMIT_MARGIN` of it at each end. Returns (q, the 0-based indices changed).
    """
    import numpy as np

    q = np.array(q, dtype=float)
    changed = []
    for i, (lo, hi) in enumerate(zip(q_min, q_max, strict=True)):
        if lo <= q[i] <= hi:
            continue
        changed.append(i)
        turned = q[i] + 2.0 * np.pi * np.ceil((lo - q[i]) / (2.0 * np.pi))
        if lo <= turned <= hi:
            q[i] = turned
        else:
            m = LIMIT_MARGIN * (hi - lo)
            q[i] = float(np.clip(q[i], lo + m, hi - m))
    return q, changed


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav robots``."""
    p.add_argument("--details", action="store_true",
                   help="also each arm's file, parameters, limits and singular factors at --q")
    p.add_argument("--q", type=float, nargs=6, metavar="RAD", default=None,
                   help="with --details: joint configuration (rad) of the six-joint arms at "
                   "which to print k1, k2, k3 (default: (0.3, -0.8, 0.6, 0.4, 0.7, -0.2) "
                   "brought within each arm's joint limits; seven-joint arms: joint 7 at 0)")
    p.add_argument("--urdf", default=None, metavar="PATH",
                   help="describe the arm of this URDF instead (with --tool)")
    p.add_argument("--tool", default=None, metavar="FRAME", help="tool frame of the --urdf arm")
    p.add_argument("--tolerance", type=float, default=None, metavar="RAD_M",
                   help="accepted deviation from the pattern for --urdf (rad and m; default "
                        "0.01)")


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


def describe_lines(d: dict[str, Any]) -> list[str]:
    """Indented lines of an :meth:`singav.Arm.describe` dict: form, nominal arm, deviations,
    accuracy measured at load.
    """
    out = [f"  form: {d.get('form', 'no family')} (kernel {d.get('kernel', '-')})"]
    if d.get("nominal"):
        out.append("  nominal: " + " ".join(f"{k}={v:.6g}" for k, v in d["nominal"].items()))
    for dev in d.get("deviation", []):
        tol = f" (tolerance {dev['tolerance']:g})" if "tolerance" in dev else ""
        out.append(f"  true vs nominal: {dev['condition']} off by {dev['value']:.3g} "
                   f"{dev['unit']}{tol}")
    if "factor_deviation" in d:
        out.append("  factor deviation: " + ", ".join(
            f"{k} {v:.3g}" for k, v in d["factor_deviation"].items()))
    if "accuracy" in d:
        a = d["accuracy"]
        out.append(f"  accuracy at load ({a['configurations']} configurations, cond(J) ≤ "
                   f"{a['max_cond']:.3g}): exact vs np.linalg.solve {a['exact_vs_solve']:.2g} "
                   f"relative; the nominal arm alone {a['nominal_vs_solve']:.2g}")
    return out


def _details(arm, q) -> None:
    import numpy as np

    desc = arm.family.description if arm.family is not None else "baseline only"
    print("\n".join(textwrap.wrap(f"{arm.name}: {desc}", WIDTH, subsequent_indent="    ")))
    print(f"  file: {Path(arm.urdf_path).resolve()}")
    table = arm.family.parameters(arm) if arm.family is not None else {}
    if table:
        print(f"  {arm.family.parameters_label}: "
              + " ".join(f"{k}={v}" for k, v in table.items()))
    for line in describe_lines(arm.describe()) if arm.family is not None else []:
        if not line.startswith("  nominal:"):
            print(line)
    print("  q_min (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_min)))
    print("  q_max (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_max)))
    print("  qd_max (rad/s): " + " ".join(f"{v:5.2f}" for v in arm.qd_max))
    if arm.family is None:
        print("  no singular factors (no family separates it); its measure is sigma6 of J")
        return
    if q is not None and arm.n_joints != len(q):  # a seven-joint family: joint 7 at 0
        q = np.r_[q, np.zeros(arm.n_joints - len(q))][:arm.n_joints]
    if q is None:
        q0 = np.r_[DEFAULT_Q, np.zeros(arm.n_joints - len(DEFAULT_Q))][:arm.n_joints]
        q, changed = pose_within_limits(q0, arm.q_min, arm.q_max)
        where = (f" (the default pose with joint(s) {', '.join(str(i + 1) for i in changed)} "
                 "brought within the limits)" if changed else "")
    else:
        outside = np.flatnonzero((q < arm.q_min) | (q > arm.q_max))
        where = (f" (outside the joint limits at joint(s) "
                 f"{', '.join(str(i + 1) for i in outside)})" if outside.size else "")
    k = arm.factors(q)
    u = [f" {x}" if x != "1" else "" for x in arm.family.factor_units]
    print("\n".join(textwrap.wrap(f"at q = {np.array2string(q, precision=3)} rad{where}:",
                                   WIDTH, initial_indent="  ", subsequent_indent="    ")))
    print(f"    k1 = {k[0]:+.4f}{u[0]}, k2 = {k[1]:+.4f}{u[1]}, k3 = {k[2]:+.4f}{u[2]}")


def run(args: argparse.Namespace) -> int:
    """Print the listing of every robot; with ``--details``, each one's model, limits, nominal
    vs true arm and factors at ``--q``; with ``--urdf PATH --tool FRAME``, the details of that
    arm alone.
    """
    import numpy as np

    import singav

    if (args.urdf is None) != (args.tool is None):
        raise ValueError("--urdf PATH and --tool FRAME go together")
    q = None if args.q is None else np.array(args.q)
    if args.urdf is not None:
        _details(singav.from_urdf(args.urdf, args.tool, tolerance=args.tolerance), q)
        return 0
    arms = [singav.load(name) for name in singav.robots()]
    print("\n".join(listing(arms)))
    if args.details:
        for arm in arms:
            _details(arm, q)
    return 0
