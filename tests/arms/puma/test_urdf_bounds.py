"""rate_bound() of URDF PUMA-pattern arms (the coordinate-free bound,
singav.arms.puma.bounds.cf_rate_bound; true arms: singav.arms.correction.ul_rate_bound),
checked on and near every singular surface and their intersections, as the DH and UR bounds
are: the damped rates are finite and within the bound, for both elbow variants, the paper
preset and a wide one."""

from __future__ import annotations

import itertools
import warnings
import zlib

import numpy as np
import pytest
from helpers import ARM, ROS_I, real_arm_cases, vendor_urdf, write_urdf

import singav

PAPER = singav.params.preset("paper")
WIDE = singav.DampingParams((0.03, 0.03, 0.2), (0.015, 0.015, 0.1), name="wide")
SUBSETS = [s for n in (1, 2, 3) for s in itertools.combinations((0, 1, 2), n)]
TARGETS = np.array([0.0, 1e-13, -1e-13, 0.5, -0.5, 1.0, -1.0, 1.2, -1.2])


def _tilted(tmp_path) -> singav.Arm:
    """Axis 4 tilted 0.2 rad off the normal to axis 3: no DH table, the chain kernel."""
    joints = [j if j[0] != "j4" else ("j4", "l3", "l4", "0.02 0.43 0",
                                      "-1.3707963267948966 0 0") for j in ARM]
    return singav.from_urdf(write_urdf(tmp_path, joints=joints), "tool")


@pytest.fixture(scope="module", params=["jaco2", "kuka", "staubli", "tilted", "doosan_true"])
def urdf_arm(request, tmp_path_factory) -> singav.Arm:
    folder = tmp_path_factory.mktemp("bounds")
    if request.param == "jaco2":
        return singav.load("jaco2")
    if request.param == "tilted":
        return _tilted(folder)
    if request.param == "doosan_true":
        text, tool, _, _ = real_arm_cases()["doosan_m1013"]
    else:
        name = {"kuka": "kuka_kr6_r900", "staubli": "staubli_tx2_60"}[request.param]
        text, tool = vendor_urdf(name, *ROS_I[name]), "tool0"
    path = folder / f"{request.param}.urdf"
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return singav.from_urdf(path, tool)


def _placed(arm: singav.Arm, rng, which, eps, n):
    """n configurations with the factors of ``which`` placed at ±{0, 1e-13, ε/2, ε, 1.2 ε}."""
    out = []
    for _ in range(200 * n):
        targets = {i: (t if abs(t) < 1e-12 else t * eps[i])
                   for i, t in zip(which, rng.choice(TARGETS, len(which)), strict=True)}
        q = arm.configuration_with_factors(arm.random_configurations(1, rng)[0],
                                           **{f"k{i + 1}": t for i, t in targets.items()},
                                           rng=rng)
        if q is not None:
            out.append(q)
            if len(out) == n:
                break
    return out


@pytest.mark.parametrize("which", SUBSETS, ids=lambda w: "+".join(f"k{i + 1}" for i in w))
def test_damped_rates_within_the_bound_on_and_near_every_surface(urdf_arm, which):
    arm = urdf_arm
    rng = np.random.default_rng(zlib.crc32(f"{arm.name}{which}".encode()))
    for params in (PAPER, WIDE):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # narrow regions on the true arm
            solvers = [singav.SeparationSolver(arm, r, params, variant=v)
                       for r in ("dr", "edr") for v in arm.family.variants]
        configs = _placed(arm, rng, which, params.eps, 4)
        assert len(configs) == 4
        for q in configs:
            tw = rng.standard_normal(6)
            for s in solvers:
                qd = s.joint_velocity(q, tw)
                assert np.all(np.isfinite(qd))
                assert np.all(np.abs(qd) <= s.rate_bound(tw) * (1 + 1e-12)), qd / s.rate_bound(tw)


def test_the_bound_is_the_dh_bound_on_a_dh_arm():
    """paper6r's URDF read back (identified DH table, d6 = 0): the coordinate-free bound equals
    the DH arm's bound of the docs (section 4) for the direction variant, and is at most it for
    the paper variant (a2 + L ≤ hypot(a2 + |a3|, a2 + d4))."""
    dh, urdf = singav.load("paper6r"), singav.from_urdf(singav.load("paper6r").urdf_path, "tool")
    tw = np.array([0.1, -0.2, 0.05, 0.3, 0.1, -0.2])
    for v in ("direction", "paper"):
        a = singav.SeparationSolver(dh, "edr", "paper", variant=v).rate_bound(tw)
        b = singav.SeparationSolver(urdf, "edr", "paper", variant=v).rate_bound(tw)
        if v == "direction":
            np.testing.assert_allclose(b, a, rtol=1e-9)
        else:
            assert np.all(b <= a * (1 + 1e-12)) and b[2] < a[2]
