"""Single-call time and flop count of the UR-pattern kernel (singav's extension).

Run: PYTHONPATH=. python scripts/measure_ur.py

* time of one ``separated_ur_cf`` call from Python (UR5, arrays preallocated, geometry given)
  against one ``singav._kernels.separated_dh`` call on paper6r, in the same run;
* operations of one ``ur_cf_rates`` evaluated in pure Python with counting floats (the
  counting stand-ins of :mod:`singav.bench`), outside every region (exact) and with all three
  factors damped (EDR), checked to equal the compiled result bit for bit.
"""

from __future__ import annotations

import math
import timeit
from pathlib import Path

import example_robot_data as erd
import numpy as np
import pinocchio as pin

import singav
from singav import _formulas, _kernels, bench
from singav._formulas import EDR, EXACT
from singav._kernels import dh_constants, separated_dh
from singav.arms import _ur_kernels
from singav.arms._ur_kernels import separated_ur_cf
from singav.arms.ur_geometry import check_ur_model
from singav.pattern import axes_and_points, from_urdf

PAPER = np.array([0.0015, 0.0005, 0.0015, 0.0005, 0.05, 0.5])
UR5 = dict(a2=-0.425, a3=-0.39225, d5=0.09465)


def ur5_geometry(q):
    model = erd.load("ur5").model
    ur = check_ur_model(model, "tool0")
    data = model.createData()
    Z, P = axes_and_points(model, data, q, ur.joint_ids)
    pin.updateFramePlacements(model, data)
    pw = data.oMi[ur.joint_ids[4]].act(ur.wrist_local)
    return Z, P, pw, data.oMf[ur.frame_id].translation.copy()


def inside_q(frac=0.5):
    """UR5 configuration with k_i = frac ε_i (UR DH: k3 = s5, k2 = a3 s3, k1 = A c2 + B s2)."""
    a2, a3, d5 = UR5["a2"], UR5["a3"], UR5["d5"]
    q = np.array([0.3, 0.0, 0.0, 0.4, 0.0, -0.2])
    q[4] = math.asin(frac * PAPER[4])
    q[2] = math.asin(frac * PAPER[2] / a3)
    s3, c3 = math.sin(q[2]), math.cos(q[2])
    s34, c34 = math.sin(q[2] + q[3]), math.cos(q[2] + q[3])
    A, B = a2 + a3 * c3 + d5 * s34, -a3 * s3 + d5 * c34
    q[1] = math.atan2(B, A) + math.acos(frac * PAPER[0] / math.hypot(A, B))
    return q


def best_ns(f, number=20000, repeat=15):
    return min(timeit.repeat(f, number=number, repeat=repeat)) / number * 1e9


def count(kernel_name, compiled, args):
    """Operations of one kernel call in pure Python (as singav.bench.count_step does).

    ``args``: the kernel's arguments; float arrays become counting floats, ``out`` and ``diag``
    (the two arrays named so at the end) receive the results.
    """
    from numba.core.registry import CPUDispatcher

    saved = []
    for mod in (_ur_kernels, _kernels, _formulas):
        for name, obj in list(vars(mod).items()):
            if isinstance(obj, CPUDispatcher):
                saved.append((mod, name, obj))
                setattr(mod, name, obj.py_func)
        saved.append((mod, "math", mod.math))
        mod.math = bench._CountingMath()
    bench._TALLY.ops = {}
    try:
        cf = np.vectorize(bench.CountingFloat, otypes=[object])
        out = np.empty(6, dtype=object)
        diag = np.empty(6, dtype=object)
        conv = [cf(a) if isinstance(a, np.ndarray) else a for a in args]
        mod = _ur_kernels if hasattr(_ur_kernels, kernel_name) else _kernels
        st = getattr(mod, kernel_name)(*conv, out, diag)
        ops = dict(bench._TALLY.ops)
    finally:
        for mod, name, obj in saved:
            setattr(mod, name, obj)
    ref, rd = np.empty(6), np.empty(6)
    compiled(*args, ref, rd)
    flops = sum(ops.get(k, 0) for k in ("add", "sub", "mul", "div", "sqrt"))
    return st, flops, ops, np.array_equal(out.astype(float), ref), diag[:3].astype(float)


def main() -> None:
    tw = np.array([0.05, -0.1, 0.08, 0.2, -0.3, 0.1])
    out, diag = np.empty(6), np.empty(6)
    print("flops (+ - * / sqrt) of one ur_cf_rates:")
    for label, q, kind in (("outside, exact", np.array([0.3, -1.0, 1.2, 0.4, 0.9, -0.2]), EXACT),
                           ("all three damped, EDR", inside_q(), EDR)):
        Z, P, pw, pe = ur5_geometry(q)
        st, flops, ops, same, k = count("ur_cf_rates", separated_ur_cf,
                                        (Z, P, pw, pe, tw, PAPER, kind))
        print(f"  UR cf, {label:22}: status {st}, {flops} flops, ops {ops}, "
              f"k/eps {k / PAPER[0::2]}, equals compiled: {same}")
    puma = from_urdf(Path(__file__).resolve().parents[1] / "urdf" / "puma560.urdf", "tool",
                     qd_max=np.ones(6))
    Zp, Pp, pwp, pep = puma.geometry(np.array([0.3, -0.5, 0.7, 0.4, 0.9, -0.2]))
    st, flops, ops, same, k = count("separated_cf", _kernels.separated_cf,
                                    (Zp, Pp, pwp, pep, puma.pattern.a2, tw, PAPER, EXACT, 0))
    print(f"  PUMA cf (puma560 URDF), outside, exact: status {st}, {flops} flops, ops {ops}, "
          f"equals compiled: {same}")

    arm = singav.load("paper6r")
    d = arm.dh
    c = dh_constants([d.a1, d.a2, d.a3, d.d3, d.d4, d.d6], PAPER, EDR, 0)
    qdh = np.array([0.3, -0.5, 0.7, 0.4, 0.9, -0.2])
    Z, P, pw, pe = ur5_geometry(np.array([0.3, -1.0, 1.2, 0.4, 0.9, -0.2]))
    separated_ur_cf(Z, P, pw, pe, tw, PAPER, EDR, out, diag)  # compiled before timing
    separated_dh(qdh, tw, c, out)
    print("single call from Python, preallocated arrays (best of 15 x 20000), ns:")
    for _ in range(3):
        t_ur = best_ns(lambda: separated_ur_cf(Z, P, pw, pe, tw, PAPER, EDR, out, diag))
        t_dh = best_ns(lambda: separated_dh(qdh, tw, c, out))
        print(f"  separated_ur_cf (UR5, EDR, outside): {t_ur:7.0f}   "
              f"separated_dh (paper6r, EDR): {t_dh:7.0f}   ratio {t_ur / t_dh:.2f}")
    t_geo = best_ns(lambda: ur5_geometry_fast(), number=2000)
    print(f"  geometry (Z, P, p_w, p_e) from Pinocchio per call, not included above: {t_geo:.0f}")


_CACHE = {}


def ur5_geometry_fast():
    if not _CACHE:
        model = erd.load("ur5").model
        ur = check_ur_model(model, "tool0")
        _CACHE.update(model=model, data=model.createData(), ur=ur,
                      q=np.array([0.3, -1.0, 1.2, 0.4, 0.9, -0.2]))
    m, dt, ur, q = _CACHE["model"], _CACHE["data"], _CACHE["ur"], _CACHE["q"]
    return axes_and_points(m, dt, q, ur.joint_ids)


if __name__ == "__main__":
    main()
