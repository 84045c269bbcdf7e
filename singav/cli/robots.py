"""``singav robots``: the known arms (or one URDF), nominal vs true, factors at a pose."""

from __future__ import annotations

import argparse
from typing import Any


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``singav robots``."""
    p.add_argument("--q", type=float, nargs=6, metavar="RAD",
                   default=[0.3, -0.8, 0.6, 0.4, 0.7, -0.2],
                   help="joint configuration (rad) at which to print k1, k2, k3")
    p.add_argument("--urdf", default=None, metavar="PATH",
                   help="describe the arm of this URDF instead (with --tool)")
    p.add_argument("--tool", default=None, metavar="FRAME", help="tool frame of the --urdf arm")
    p.add_argument("--tolerance", type=float, default=None, metavar="RAD_M",
                   help="accepted deviation from the pattern for --urdf (rad and m; default "
                        "0.01)")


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


def run(args: argparse.Namespace) -> int:
    """Print each robot's model, limits, nominal vs true and factors at ``--q``."""
    import numpy as np

    import singav

    if (args.urdf is None) != (args.tool is None):
        raise ValueError("--urdf PATH and --tool FRAME go together")
    q = np.array(args.q)
    if args.urdf is not None:
        arms = [singav.from_urdf(args.urdf, args.tool, tolerance=args.tolerance)]
    else:
        arms = [singav.load(name) for name in singav.robots()]
    for arm in arms:
        print(f"{arm.name}: {arm.urdf_path} ({arm.family.description})")
        table = arm.family.parameters(arm)
        if table:
            print(f"  {arm.family.parameters_label}: "
                  + " ".join(f"{k}={v}" for k, v in table.items()))
        for line in describe_lines(arm.describe()):
            if not line.startswith("  nominal:"):
                print(line)
        print("  q_min (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_min)))
        print("  q_max (deg): " + " ".join(f"{v:7.1f}" for v in np.degrees(arm.q_max)))
        print("  qd_max (rad/s): " + " ".join(f"{v:5.2f}" for v in arm.qd_max))
        k = arm.factors(q)
        print(f"  at q = {np.array2string(q, precision=3)} rad: k1 = {k[0]:+.4f} m, "
              f"k2 = {k[1]:+.4f} m, k3 = {k[2]:+.4f}")
    return 0
