"""Compiled serial-chain kinematics and PUMA separated inverse (singav.arms.chain).

The arms: singav's urdf/puma560.urdf as shipped and re-expressed in rotated link frames (joint
axes along x or y, negative axes, non-identity rpy on every joint origin, a rotated and shifted
base, continuous joints, a tool offset along or across the flange), and example-robot-data's
Kinova Jaco2. References: Pinocchio on the same file, and for the shipped puma560 the DH closed
form :func:`singav.arms.puma._kernels.separated_dh`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from helpers import rotated_puma_cases

import singav
from singav.arms.catalogue import JACO2_TOOL, jaco2_urdf_path
from singav.arms.chain import (
    CHAIN,
    chain_fk,
    chain_from_model,
    chain_geometry_py,
    chain_jacobian,
    to_pinocchio,
    verify_chain,
)
from singav.arms.files import urdf_dir
from singav.arms.puma._chain import (
    PUMA_CHAIN,
    chain_constants,
    separated_chain_puma,
    separated_chain_puma_batch,
)
from singav.arms.puma._kernels import DIRECTION, PAPER, dh_constants, separated_dh
from singav.arms.puma.pattern import check_pattern
from singav.arms.urdf_check import serial_chain
from singav.exceptions import PatternError
from singav.reciprocals import DR, EDR, EXACT, SINGULAR_TOL

P_TEST = np.array([0.04, 0.02, 0.04, 0.02, 0.1, 0.05])  # [ε1, λ0_1, ε2, λ0_2, ε3, λ0_3]
MODES = [(k, v) for k in (EXACT, DR, EDR) for v in (PAPER, DIRECTION)]


class Loaded:
    """An arm from a URDF: its checked chain, Pinocchio model and PUMA a2."""

    def __init__(self, path, tool: str) -> None:
        self.sc = serial_chain(path, tool)
        self.model = self.sc.model
        self.data = self.model.createData()
        self.chain = chain_from_model(self.model, self.sc.joint_ids, self.sc.tool_frame_id)
        verify_chain(self.chain, self.model)
        self.a2 = check_pattern(self.model, self.sc.joint_ids).a2
        self._c = {}  # constants per (kind, variant), built once (the pattern check is at build)
        self._c_factors = chain_constants(self.chain, self.a2, P_TEST, EDR, PAPER)

    def pin_fk(self, q):
        pin.framesForwardKinematics(self.model, self.data, to_pinocchio(self.chain, self.model, q))
        return self.data.oMf[self.sc.tool_frame_id]

    def pin_jacobian(self, q):
        J = pin.computeFrameJacobian(self.model, self.data,
                                     to_pinocchio(self.chain, self.model, q),
                                     self.sc.tool_frame_id, pin.LOCAL_WORLD_ALIGNED)
        return J[:, [self.model.joints[j].idx_v for j in self.sc.joint_ids]]

    def constants(self, kind: int, variant: int) -> np.ndarray:
        """A fresh copy (its diagnostics entries are written by each single call)."""
        if (kind, variant) not in self._c:
            self._c[kind, variant] = chain_constants(self.chain, self.a2, P_TEST, kind, variant)
        return self._c[kind, variant].copy()

    def factors(self, q) -> np.ndarray:
        c = self._c_factors
        separated_chain_puma(q, np.zeros(6), c, np.empty(6))
        return c[-6:-3].copy()


ARMS = ["puma560", "axes_x", "mixed", "oblique", "jaco2"]


@pytest.fixture(scope="module", params=ARMS)
def arm(request, tmp_path_factory) -> Loaded:
    name = request.param
    if name == "puma560":
        return Loaded(urdf_dir() / "puma560.urdf", "tool")
    if name == "jaco2":
        return Loaded(jaco2_urdf_path(), JACO2_TOOL)
    path = tmp_path_factory.mktemp("urdf") / f"{name}.urdf"
    path.write_text(rotated_puma_cases()[name])
    return Loaded(path, "tool")


def _well_conditioned(arm: Loaded, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """Random q with |k1|, |k2| ≥ 0.05 m and |k3| ≥ 0.2 (far from every singular region)."""
    out = []
    while len(out) < n:
        q = rng.uniform(-np.pi, np.pi, 6)
        k = np.abs(arm.factors(q))
        if k[0] >= 0.05 and k[1] >= 0.05 and k[2] >= 0.2:
            out.append(q)
    return out


def _singular(arm: Loaded, q: np.ndarray, which: int) -> np.ndarray:
    """q with factor ``which`` (0: k1 via q2, 1: k2 via q3, 2: k3 via q5) at zero (bisection)."""
    j = (1, 2, 4)[which]

    def k(t):
        qq = q.copy()
        qq[j] = t
        return arm.factors(qq)[which], qq

    grid = np.linspace(-np.pi, np.pi, 73)
    vals = [k(t)[0] for t in grid]
    i = next(i for i in range(72) if vals[i] * vals[i + 1] <= 0.0)
    lo, hi = grid[i], grid[i + 1]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if k(lo)[0] * k(mid)[0] <= 0.0:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-16:
            break
    return k(0.5 * (lo + hi))[1]


# ----------------------------------------------------------------------------- kinematics
def test_case_variety():
    """The rotated URDFs really have axes along x / y, negative axes and continuous joints."""
    texts = rotated_puma_cases()
    root = ET.fromstring(texts["axes_x"])
    axes = [np.array([float(v) for v in e.find("axis").get("xyz").split()])
            for e in root.findall("joint") if e.get("type") != "fixed"]
    np.testing.assert_allclose(axes, [[1.0, 0.0, 0.0]] * 6, atol=1e-15)
    root = ET.fromstring(texts["mixed"])
    axes = [np.array([float(v) for v in e.find("axis").get("xyz").split()])
            for e in root.findall("joint") if e.get("type") != "fixed"]
    assert min(a.min() for a in axes) == pytest.approx(-1.0)  # negative axes
    assert sum(e.get("type") == "continuous" for e in root.findall("joint")) == 2
    rpys = [np.array([float(v) for v in e.find("origin").get("rpy").split()])
            for e in root.findall("joint")]
    assert all(np.any(np.abs(r) > 1e-3) for r in rpys[1:])  # non-identity rpy on joint origins


def test_fk_and_jacobian_equal_pinocchio(arm):
    rng = np.random.default_rng(1)
    for q in [np.zeros(6)] + list(rng.uniform(-np.pi, np.pi, (20, 6))):
        R, p = chain_fk(q, arm.chain.data)
        ref = arm.pin_fk(q)
        np.testing.assert_allclose(R, ref.rotation, rtol=0, atol=1e-12)
        np.testing.assert_allclose(p, ref.translation, rtol=0, atol=1e-12)
        np.testing.assert_allclose(chain_jacobian(q, arm.chain.data), arm.pin_jacobian(q),
                                   rtol=0, atol=1e-12)


def test_geometry_axes_points_match_pinocchio(arm):
    """Z, P of the chain are Pinocchio's joint axes and origins; pw is on axes 4-6."""
    rng = np.random.default_rng(2)
    for q in rng.uniform(-np.pi, np.pi, (5, 6)):
        Z, P, pw, pe = chain_geometry_py(q, arm.chain.data)
        pin.computeJointJacobians(arm.model, arm.data, to_pinocchio(arm.chain, arm.model, q))
        for k, j in enumerate(arm.sc.joint_ids):
            np.testing.assert_allclose(Z[k], arm.data.J[3:, arm.model.joints[j].idx_v],
                                       atol=1e-12)
            np.testing.assert_allclose(P[k], arm.data.oMi[j].translation, atol=1e-12)
            if k >= 3:
                r = pw - P[k]
                assert np.linalg.norm(r - (r @ Z[k]) * Z[k]) < 1e-9
        np.testing.assert_allclose(pe, arm.pin_fk(q).translation, atol=1e-12)


def test_tool_across_the_flange_uses_joint_6(tmp_path):
    """With the tool off axis 6 the kernel takes the q6 branch, and q6 moves the tool point."""
    path = tmp_path / "mixed.urdf"
    path.write_text(rotated_puma_cases()["mixed"])
    a = Loaded(path, "tool")
    assert a.constants(EXACT, PAPER)[PUMA_CHAIN.on_axis] == 0.0
    b = Loaded(urdf_dir() / "puma560.urdf", "tool")
    assert b.constants(EXACT, PAPER)[PUMA_CHAIN.on_axis] == 1.0


# ----------------------------------------------------------------------------- separated rates
@pytest.mark.parametrize("variant", [PAPER, DIRECTION])
def test_exact_mode_equals_the_inverse_jacobian(arm, variant):
    """Exact reciprocals: the rates solve J qd = twist (J from Pinocchio), to 1e-10 relative.

    The rotated pumas reach ~1e-14; the Jaco2 ~2e-11 (its URDF writes π/2 as 1.57079632679,
    4.9e-12 rad short, so z2 ∥ z3 and the wrist axes hold only to ~5e-12).
    """
    rng = np.random.default_rng(3)
    c = arm.constants(EXACT, variant)
    tol = 1e-10
    for q in _well_conditioned(arm, rng, 30):
        tw = rng.normal(size=6)
        out = np.empty(6)
        assert separated_chain_puma(q, tw, c, out) == 0
        ref = np.linalg.solve(arm.pin_jacobian(q), tw)
        assert np.linalg.norm(out - ref) <= tol * np.linalg.norm(ref)


def test_diagnostics_are_the_singular_factors(arm):
    """c[-6:] = [k1, k2, k3, λ1, λ2, λ3]: |k1 k2 k3| a2 = |det J| (docs/derivations.md, s. 1)."""
    rng = np.random.default_rng(4)
    c = arm.constants(EDR, PAPER)
    for q in rng.uniform(-np.pi, np.pi, (10, 6)):
        separated_chain_puma(q, rng.normal(size=6), c, np.empty(6))
        k1, k2, k3 = c[-6:-3]
        det = abs(np.linalg.det(arm.pin_jacobian(q)))
        assert abs(arm.a2 * k1 * k2 * k3) == pytest.approx(det, rel=1e-9, abs=1e-13)
        lam = c[-3:]
        for i, k in enumerate((k1, k2, k3)):
            eps, lam0 = P_TEST[2 * i], P_TEST[2 * i + 1]
            expected = lam0 * (1 - (k / eps) ** 2) if abs(k) <= eps else 0.0
            assert lam[i] == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize("which", [0, 1, 2])
def test_damped_modes_finite_at_singular_configurations(arm, which):
    """At k_i = 0 (and 1e-9 rad beside it) DR and EDR give finite rates; the exact mode reports
    status 2 at the singular point.

    At the singular point the joint driven by ρ_i nearly stops, by the bound |ρ(k)| ≤ |k|/λ²
    of both reciprocals (DR: k/(k² + λ²); EDR: (1 - exp(-k²/λ²))/k; λ = λ0 at k = 0) applied
    to the formulas of docs/derivations.md, section 7 (|z| = 1, |z × r| ≤ |r|):
    |thd1| ≤ |ρ1| |v_w|, |thd2| ≤ |ρ2|/a2 (|v_w| + |thd1| |r1|) |r3|,
    |thd4| ≤ |ρ3| (|w| + |thd1| + |thd2| + |thd3|), with |v_w| ≤ |v| + |w| |p_e - p_w|.
    """
    rng = np.random.default_rng(5 + which)
    q = _singular(arm, rng.uniform(-np.pi, np.pi, 6), which)
    k = arm.factors(q)[which]
    assert abs(k) < SINGULAR_TOL
    tw = rng.normal(size=6)
    out = np.empty(6)
    assert separated_chain_puma(q, tw, arm.constants(EXACT, PAPER), out) == 2
    j = (1, 2, 4)[which]
    rho = abs(k) / P_TEST[2 * which + 1] ** 2
    _, P, pw, pe = chain_geometry_py(q, arm.chain.data)
    v, w = np.linalg.norm(tw[:3]), np.linalg.norm(tw[3:])
    vw = v + w * np.linalg.norm(pe - pw)
    for kind in (DR, EDR):
        for variant in (PAPER, DIRECTION):
            c = arm.constants(kind, variant)
            assert separated_chain_puma(q, tw, c, out) == 0
            t = np.abs(out)
            bound = (rho * vw,
                     rho / arm.a2 * (vw + t[0] * np.linalg.norm(pw - P[0]))
                     * np.linalg.norm(pw - P[2]),
                     rho * (w + t[0] + t[1] + t[2]))[which]
            assert t[(0, 1, 3)[which]] <= bound * (1 + 1e-12)
            for dq in (1e-9, -1e-9):
                qq = q.copy()
                qq[j] += dq
                assert separated_chain_puma(qq, tw, c, out) == 0
                assert np.all(np.isfinite(out))


@pytest.mark.parametrize(("kind", "variant"), MODES)
def test_shipped_puma_equals_the_dh_closed_form(kind, variant):
    """On urdf/puma560.urdf the chain kernel equals separated_dh on puma560's DH table, in every
    mode, at random and near-singular configurations.

    Tolerance 1e-12 of the largest rate; with exact reciprocals plus the rounding of the factors
    (~4e-16 m or 1 absolute) amplified by 1/k: 4e-16/min|k_i| relative.
    """
    a = Loaded(urdf_dir() / "puma560.urdf", "tool")
    d = singav.load("puma560").family.dh
    cd = dh_constants(np.array([d.a1, d.a2, d.a3, d.d3, d.d4, d.d6]), P_TEST, kind, variant)
    c = a.constants(kind, variant)
    rng = np.random.default_rng(6)
    qs = list(rng.uniform(-np.pi, np.pi, (30, 6)))
    for which in range(3):
        q = _singular(a, rng.uniform(-np.pi, np.pi, 6), which)
        for dq in (1e-3, 1e-6, 1e-9):
            qq = q.copy()
            qq[(1, 2, 4)[which]] += dq
            qs.append(qq)
    for q in qs:
        tw = rng.normal(size=6)
        out, ref = np.empty(6), np.empty(6)
        st = separated_chain_puma(q, tw, c, out)
        assert st == separated_dh(q, tw, cd, ref) == 0
        rel = 1e-12 + (4e-16 / np.abs(cd[14:17]).min() if kind == EXACT else 0.0)
        np.testing.assert_allclose(out, ref, rtol=0, atol=rel * np.abs(ref).max())
        np.testing.assert_allclose(c[-6:], cd[14:20], rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize(("kind", "variant"), MODES)
def test_batch_equals_single_bit_for_bit(arm, kind, variant):
    rng = np.random.default_rng(8)
    Q = rng.uniform(-np.pi, np.pi, (40, 6))
    Q[5] = _singular(arm, Q[5], 2)
    Q[6] = _singular(arm, Q[6], 1)
    TW = rng.normal(size=(40, 6))
    c = arm.constants(kind, variant)
    OUT, DIAG = np.empty((40, 6)), np.empty((40, 6))
    st = separated_chain_puma_batch(Q, TW, c, OUT, DIAG)
    OUT2 = np.empty((40, 6))
    st2 = separated_chain_puma_batch(Q, TW, c, OUT2, np.empty((1, 6)))
    assert st == st2 == (2 if kind == EXACT else 0)
    for i in range(40):
        out = np.empty(6)
        s = separated_chain_puma(Q[i], TW[i], c, out)
        if s == 0:
            assert np.array_equal(out, OUT[i]) and np.array_equal(out, OUT2[i])
        else:
            assert s == 2 and i in (5, 6) and not np.all(np.isfinite(OUT[i]))
        assert np.array_equal(c[-6:], DIAG[i])


# ----------------------------------------------------------------------------- contract
def test_status_codes(arm):
    c = arm.constants(EDR, PAPER)
    out = np.empty(6)
    q, tw = np.full(6, 0.3), np.ones(6)
    assert separated_chain_puma(q, tw, c, out) == 0
    assert separated_chain_puma(np.array([0.3, np.nan, 0, 0, 0, 0]), tw, c, out) == 1
    assert separated_chain_puma(q, np.array([0, 0, np.inf, 0, 0, 0.0]), c, out) == 1
    assert separated_chain_puma(q[:5], tw, c, out) == 3
    assert separated_chain_puma(q, tw[:5], c, out) == 3
    assert separated_chain_puma(q[None, :], tw, c, out) == 3
    Q = np.tile(q, (3, 1))
    Q[2, 0] = np.nan
    assert separated_chain_puma_batch(Q, np.ones((3, 6)), c, np.empty((3, 6)),
                                      np.empty((1, 6))) == 1


def test_constants_layout_and_refusals(arm):
    c = arm.constants(DR, DIRECTION)
    assert c.shape == (PUMA_CHAIN.size,) and np.array_equal(c[:CHAIN.size], arm.chain.data)
    with pytest.raises(ValueError, match="a2"):
        chain_constants(arm.chain, 0.0, P_TEST, EDR, PAPER)
    with pytest.raises(ValueError, match="p = "):
        chain_constants(arm.chain, arm.a2, -P_TEST, EDR, PAPER)
    with pytest.raises(ValueError, match="code"):
        chain_constants(arm.chain, arm.a2, P_TEST, 7, PAPER)
    with pytest.raises(ValueError, match="variant"):
        chain_constants(arm.chain, arm.a2, P_TEST, EDR, 5)
    with pytest.raises(ValueError, match="ChainData"):
        chain_constants(arm.chain.data, arm.a2, P_TEST, EDR, PAPER)
    with pytest.raises(ValueError, match="differs from the chain's distance between axes 2"):
        chain_constants(arm.chain, arm.a2 + 1e-3, P_TEST, EDR, PAPER)


def test_constants_refuse_a_chain_without_the_puma_pattern(tmp_path):
    """paper6r with joint 3's axis tilted by 0.01 rad about x: z2 ∥ z3 fails, nothing is built."""
    root = ET.fromstring((urdf_dir() / "paper6r.urdf").read_text())
    for e in root.findall("joint"):
        if e.get("name") == "joint3":
            e.find("origin").set("rpy", "0.01 0.0 0.0")
    path = tmp_path / "tilted.urdf"
    path.write_text(ET.tostring(root, encoding="unicode"))
    sc = serial_chain(path, "tool")
    chain = chain_from_model(sc.model, sc.joint_ids, sc.tool_frame_id)
    with pytest.raises(PatternError, match="z2 ∥ z3 fails by 0.01 rad"):
        chain_constants(chain, 0.4, P_TEST, EDR, PAPER)


def test_verify_chain_detects_a_wrong_placement(arm):
    """A 1e-9 error in one placement entry (or the tool) is caught at the 1e-10 tolerance."""
    for i in (13, 75, 81):  # a rotation entry of joint 2, tool rotation, tool translation
        bad = arm.chain._replace(data=arm.chain.data.copy())
        bad.data[i] += 1e-9
        with pytest.raises(ValueError, match="disagrees with Pinocchio"):
            verify_chain(bad, arm.model)


def test_chain_from_model_refusals():
    a = Loaded(urdf_dir() / "puma560.urdf", "tool")
    model, ids, tool = a.model, a.sc.joint_ids, a.sc.tool_frame_id
    with pytest.raises(ValueError, match="6 joint ids"):
        chain_from_model(model, ids[:5], tool)
    with pytest.raises(ValueError, match=r"joint 2 \('joint3'\) hangs from 'joint2', not from "
                                         r"'joint1'"):
        chain_from_model(model, (1, 3, 2, 4, 5, 6), tool)
    with pytest.raises(ValueError, match="not a joint of the model"):
        chain_from_model(model, (1, 2, 3, 4, 5, 9), tool)
    with pytest.raises(ValueError, match=r"tool frame 'link3' is carried by 'joint3', not by "
                                         r"joint 6"):
        chain_from_model(model, ids, model.getFrameId("link3"))
    with pytest.raises(ValueError, match="lies .* m from joint 6's axis"):
        chain_from_model(model, ids, tool, wrist_local_in_joint6=[0.01, 0.0, 0.0])
    with pytest.raises(ValueError, match="wrist_local_in_joint6"):
        chain_from_model(model, ids, tool, wrist_local_in_joint6=[0.0, np.nan, 0.0])


def test_axes_4_to_6_must_meet(tmp_path):
    """A wrist offset (axis 5 moved 1 cm off the centre) is refused when the centre is sought."""
    text = (urdf_dir() / "paper6r.urdf").read_text()
    root = ET.fromstring(text)
    for e in root.findall("joint"):
        if e.get("name") == "joint5":
            e.find("origin").set("xyz", "0.0 0.01 0.0")
    path = tmp_path / "offset_wrist.urdf"
    path.write_text(ET.tostring(root, encoding="unicode"))
    sc = serial_chain(path, "tool")
    with pytest.raises(ValueError, match="axes 4-6 do not meet in one point: axis 4"):
        chain_from_model(sc.model, sc.joint_ids, sc.tool_frame_id)


def test_compiled_kinematics_refuse_bad_q(arm):
    c = arm.chain.data
    for f in (chain_fk, chain_jacobian):
        with pytest.raises(ValueError, match=r"q must have shape \(6,\), got \(5,\)"):
            f(np.zeros(5), c)
        with pytest.raises(ValueError, match="q must be finite"):
            f(np.array([0.0, 0.0, np.nan, 0.0, 0.0, 0.0]), c)
        with pytest.raises(ValueError, match=r"q must have shape \(6,\), got \(1, 6\)"):
            f(np.zeros((1, 6)), c)
        with pytest.raises(ValueError, match="CHAIN.size = 87"):
            f(np.zeros(6), c[:50])
    with pytest.raises(ValueError, match="q must have shape"):
        chain_geometry_py(np.zeros(7), c)
