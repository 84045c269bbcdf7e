"""The SRS family through the package: loading, detection and refusals, presets, kinematics."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import singav
from singav.arms.srs import damping, iiwa_urdf
from singav.arms.srs import kinematics as K
from singav.arms.srs.family import SRSFamily
from singav.exceptions import PatternError
from singav.reciprocals import peak_reciprocal


@pytest.fixture(scope="module")
def iiwa() -> singav.Arm:
    return singav.load("iiwa14")


def test_load_and_from_urdf_give_the_srs_family(iiwa):
    assert isinstance(iiwa.family, SRSFamily) and iiwa.n_joints == 7
    arm = singav.from_urdf(iiwa_urdf.urdf_path(), "tool0")
    assert isinstance(arm.family, SRSFamily)
    d = arm.describe()
    assert d["family"] == "srs" and d["nominal"]["d_se"] == pytest.approx(0.42, abs=1e-12)
    assert max(x["value"] for x in d["deviation"]) < 1e-15


def test_panda_stays_baseline_only_naming_the_srs_condition():
    arm = singav.load("panda")
    assert arm.family is None
    assert "srs: not an SRS arm: axes 3, 4, 5 do not meet" in arm.no_family_reason


def _moved_elbow(tmp_path, dx: float):
    """The iiwa URDF with joint 4's origin moved by dx (m) across the upper arm."""
    J = list(iiwa_urdf.JOINTS)
    xyz, *rest = J[3]
    J[3] = ((xyz[0] + dx, xyz[1], xyz[2]), *rest)
    path = tmp_path / f"iiwa_{dx:g}.urdf"
    path.write_text(iiwa_urdf.urdf_text(joints=tuple(J)))
    return path


def test_near_pattern_arm_is_refused_naming_the_condition(tmp_path):
    path = _moved_elbow(tmp_path, 1e-6)
    with pytest.raises(PatternError, match=r"axes 3, 4, 5 do not meet.*within the tolerance"
                                           r".*serves only arms within 1e-10"):
        singav.from_urdf(path, "tool0", require_family=True)
    far = _moved_elbow(tmp_path, 0.05)
    with pytest.raises(PatternError, match=r"axes 3, 4, 5 do not meet.*tolerance 0.01 m"):
        singav.from_urdf(far, "tool0", require_family=True)


def test_factors_are_the_arm_sines(iiwa):
    rng = np.random.default_rng(1)
    for q in rng.uniform(-2.0, 2.0, (50, 7)):
        k = iiwa.factors(q)
        # the iiwa's convention: θ = s q with s = (1, 1, 1, -1, 1, 1, 1)
        np.testing.assert_allclose(k, [math.sin(q[1]), math.sin(q[3]), math.sin(q[5])],
                                   atol=1e-15)


def test_kinematics_agree_with_pinocchio(iiwa):
    rng = np.random.default_rng(2)
    fk = iiwa.family.compiled_fk(iiwa)
    R, p = np.empty((3, 3)), np.empty(3)
    for q in rng.uniform(-math.pi, math.pi, (200, 7)):
        M, Mp = iiwa.fk(q), iiwa.pin_fk(q)
        assert np.abs(M.translation - Mp.translation).max() < 1e-12
        assert np.abs(M.rotation - Mp.rotation).max() < 1e-12
        assert np.abs(iiwa.jacobian(q) - iiwa.pin_jacobian(q)).max() < 1e-12
        assert fk.kernel(q, fk.constants, R, p) == 0
        assert np.array_equal(R, M.rotation) and np.array_equal(p, M.translation)


def test_ik_keeps_the_arm_angle_and_branches(iiwa):
    rng = np.random.default_rng(3)
    g = iiwa.family.geometry(iiwa)
    for q in rng.uniform(-2.0, 2.0, (100, 7)):
        sol = iiwa.family.ik(iiwa, iiwa.fk(q), q)
        assert sol.shape == (1, 7)
        err = pin.log6(iiwa.pin_fk(sol[0]).actInv(iiwa.pin_fk(q))).vector
        assert np.abs(err).max() < 1e-10
        assert abs(K.arm_angle(g, sol[0]) - K.arm_angle(g, q)) < 1e-9
    far = pin.SE3(np.eye(3), np.array([2.0, 0.0, 0.4]))
    assert iiwa.family.ik(iiwa, far).shape == (0, 7)


def test_configuration_with_factors_places_them(iiwa):
    rng = np.random.default_rng(4)
    q = rng.uniform(-1.0, 1.0, 7)
    for ks in ((0.0, None, None), (None, 1e-300, None), (None, None, -0.03), (0.1, 0.2, 0.3)):
        out = iiwa.configuration_with_factors(q, *ks)
        k = iiwa.factors(out)
        for i, v in enumerate(ks):
            if v is not None:
                assert abs(k[i] - v) <= 1e-16 * max(1.0, abs(v)) + 1e-300
    assert iiwa.configuration_with_factors(q, 1.5) is None


def test_presets(iiwa):
    paper = singav.params.preset("paper", iiwa)
    assert paper.eps == (0.05,) * 3 and paper.lam0 == (0.5,) * 3
    d = singav.params.preset("default", iiwa)
    assert d == singav.params.default_for(iiwa) and d.lam0 == tuple(0.5 * e for e in d.eps)
    # the rule of singav.arms.srs.damping: the first-level rate of each factor's joints for
    # the nominal command, over their limit, is the same for the three factors (each ε sized
    # to it), 1 without the scaling and 1/s with it, the widest region then at EPS_MAX
    g = iiwa.family.geometry(iiwa)
    B = [peak_reciprocal("edr", e, v) for e, v in zip(d.eps, d.lam0, strict=True)]
    rho_min = math.sqrt(g.d_se**2 + g.d_ew**2 + 2 * g.d_se * g.d_ew
                        * math.cos(iiwa.q_max[3]))
    qd = iiwa.qd_max
    r = [B[0] * damping.V_NOM / rho_min / qd[2],
         B[1] * g.rho_max * damping.V_NOM / (g.d_se * g.d_ew) / qd[3],
         B[2] * damping.W_NOM / min(qd[4], qd[6])]
    np.testing.assert_allclose(r, r[0], rtol=1e-12)
    assert r[0] >= 1.0 - 1e-12
    if r[0] > 1.0 + 1e-12:
        assert max(d.eps) == pytest.approx(damping.EPS_MAX, rel=1e-12)
    # arms of the other families keep the shared presets
    assert singav.params.preset("paper", singav.load("puma560")).eps == (0.0015, 0.0015, 0.05)
