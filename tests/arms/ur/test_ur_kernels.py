"""UR-pattern separated inverse (singav's extension) against Pinocchio on example-robot-data.

Arms: the real UR3 (``ur_description/urdf/ur3_robot.urdf``: ``load("ur3")`` returns the UR5),
UR5, UR10 (tool frame ``tool0``) and the Unitree Z1 (tool frame ``gripperStator``; its gripper
joint does not support that frame). Z, P from :func:`singav.arms.geometry.axes_and_points`, J from
``pin.computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)``.
"""

from __future__ import annotations

import math
import zlib
from functools import cache

import numpy as np
import pinocchio as pin
import pytest
from helpers import SUBSETS, UR_DH, configurations_with_factors, place, rig, ur_model
from hypothesis import given, settings
from hypothesis import strategies as st

from singav.arms.geometry import axes_and_points
from singav.arms.ur._kernels import separated_ur_cf, ur_factors
from singav.arms.ur.geometry import (
    check_ur_model,
    check_ur_pattern,
    ur_damping_lengths,
    ur_error_directions,
    ur_rate_bound,
    ur_wrist_point,
)
from singav.exceptions import PatternError
from singav.reciprocals import DR, EDR, EXACT, error_coefficient, peak_reciprocal

ARMS = ("ur3", "ur5", "ur10", "z1")
#: the URDFs write π/2 as 1.57079632679: joints 2 and 4 sit this much short of the DH model
URDF_SHORT = math.pi / 2 - 1.57079632679
PAPER = np.array([0.0015, 0.0005, 0.0015, 0.0005, 0.05, 0.5])  # the "paper" preset
WIDE = np.array([0.02, 0.01, 0.02, 0.01, 0.2, 0.1])  # wider regions, λ0 = ε/2
N_EXACT = 10_000


def rates(Z, P, pw, pe, tw, p, kind):
    out, diag = np.empty(6), np.empty(6)
    status = separated_ur_cf(Z, P, pw, pe, tw, p, kind, out, diag)
    return status, out, diag


def bounds(p: np.ndarray, kind: str) -> np.ndarray:
    return np.array([peak_reciprocal(kind, p[2 * i], p[2 * i + 1]) for i in range(3)])


@cache
def sample(name: str):
    """N_EXACT random configurations with Z, P, p_w, p_e, J and a random twist each."""
    r = rig(name)
    rng = np.random.default_rng(7)
    Q = rng.uniform(-np.pi, np.pi, (N_EXACT, 6))
    TW = rng.standard_normal((N_EXACT, 6))
    G = [r.at_fast(q) for q in Q]
    for i in range(0, N_EXACT, 1000):  # the fast path equals axes_and_points
        for x, y in zip(G[i], r.at(Q[i]), strict=True):
            assert np.array_equal(x, y) or np.abs(x - y).max() < 1e-15
    J = np.array([g[4] for g in G])
    return Q, TW, G, J, np.linalg.cond(J)


# ----------------------------------------------------------------------------- exact mode
@pytest.mark.parametrize("name", ARMS)
def test_exact_equals_solve(name):
    Q, TW, G, J, cond = sample(name)
    keep = np.flatnonzero(cond < 1e6)
    assert len(keep) > 0.9 * N_EXACT
    ref = np.linalg.solve(J[keep], TW[keep][:, :, None])[:, :, 0]
    got = np.empty_like(ref)
    for n, i in enumerate(keep):
        Z, P, pw, pe, _ = G[i]
        st_, got[n], _ = rates(Z, P, pw, pe, TW[i], PAPER, EXACT)
        assert st_ == 0
    rel = np.linalg.norm(got - ref, axis=1) / np.linalg.norm(ref, axis=1)
    assert rel.max() < 1e-10, (rel.max(), Q[keep[np.argmax(rel)]])


@pytest.mark.parametrize("name", ARMS)
def test_determinant_is_product_of_factors(name):
    """|det J| = |u2| |z5p| |k1 k2 k3|; LU's own relative error is ≈ eps cond(J): cond < 1e3."""
    Q, TW, G, J, cond = sample(name)
    keep = np.flatnonzero(cond < 1e3)
    g = rig(name).ur.geometry
    k = np.array([ur_factors(*G[i][:3]) for i in keep])
    det = np.abs(np.linalg.det(J[keep]))
    rel = np.abs(det / (g.u2 * g.z5p * np.abs(np.prod(k, axis=1))) - 1.0)
    assert rel.max() < 1e-12


@pytest.mark.parametrize("name", ("ur3", "ur5", "ur10"))
def test_factors_are_the_dh_factors(name):
    """k1 = a2 c2 + a3 c23 + d5 s234, k2 = a3 s3, k3 = s5; det J = a2 k1 k2 k3 (UR DH)."""
    d1, a2, a3, d4, d5, d6 = UR_DH[name]
    Q, TW, G, J, cond = sample(name)
    g = rig(name).ur.geometry
    assert abs(g.u2 - abs(a2)) < 1e-12 and abs(g.u3 - abs(a3)) < 1e-12
    assert abs(g.e4 - d5) < 1e-12 and abs(g.tool_offset - d6) < 1e-12
    q = Q[:2000].copy()
    q[:, [1, 3]] -= URDF_SHORT  # the exact DH model of the raw URDF
    kdh = np.stack([a2 * np.cos(q[:, 1]) + a3 * np.cos(q[:, 1] + q[:, 2])
                    + d5 * np.sin(q[:, 1] + q[:, 2] + q[:, 3]),
                    a3 * np.sin(q[:, 2]), np.sin(q[:, 4])], axis=1)
    k = np.array([ur_factors(*G[i][:3]) for i in range(2000)])
    assert np.abs(k - kdh).max() < 1e-14
    keep = np.flatnonzero(cond[:2000] < 1e3)
    det = np.linalg.det(J[keep])
    rel = np.abs(np.abs(det) / np.abs(a2 * np.prod(kdh[keep], axis=1)) - 1.0)
    assert rel.max() < 1e-12


@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("p", [PAPER, WIDE], ids=["paper", "wide"])
def test_outside_regions_damped_equals_exact_bitwise(name, p):
    Q, TW, G, J, cond = sample(name)
    n_out = 0
    for i in range(2000):
        Z, P, pw, pe, _ = G[i]
        s0, exact, diag = rates(Z, P, pw, pe, TW[i], p, EXACT)
        if np.any(np.abs(diag[:3]) <= p[0::2]):
            continue
        n_out += 1
        for kind in (DR, EDR):
            s, out, dg = rates(Z, P, pw, pe, TW[i], p, kind)
            assert s == s0 == 0 and np.array_equal(out, exact) and np.all(dg[3:] == 0.0)
    assert n_out > 1000


@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("which", SUBSETS, ids=lambda w: "+".join(f"k{i + 1}" for i in w))
def test_singular_surfaces_finite_and_bounded(name, which):
    r = rig(name)
    rng = np.random.default_rng(zlib.crc32(f"{name}{which}".encode()))
    g = r.ur.geometry
    for p in (PAPER, WIDE):
        eps = p[0::2]
        for q, targets in configurations_with_factors(r, rng, which, eps, 8):
            Z, P, pw, pe, J = r.at(q)
            k = ur_factors(Z, P, pw)
            for i, t in targets.items():
                assert abs(k[i] - t) < 1e-15 + 1e-12 * abs(t)
            tw = rng.standard_normal(6)
            for kind, kname in ((DR, "dr"), (EDR, "edr")):
                s, out, _ = rates(Z, P, pw, pe, tw, p, kind)
                assert s == 0 and np.all(np.isfinite(out))
                bound = ur_rate_bound(tw, bounds(p, kname), g)
                assert np.all(np.abs(out) <= bound * (1 + 1e-12)), (out, bound)
            if any(abs(t) < 1e-12 for t in targets.values()):
                assert rates(Z, P, pw, pe, tw, p, EXACT)[0] == 2


# ----------------------------------------------------------------------------- error directions
def _lost_components(Z, P, pw, pe, tw):
    """(c1, c2, c3) = (a·v_w, v_o·û3, w_r·n) of docs/ur.md with exact upstream rates (numpy)."""
    a, z1, z5, z6 = Z[1], Z[0], Z[4], Z[5]
    perp = lambda x: x - (x @ a) * a  # noqa: E731
    vw = tw[:3] + np.cross(tw[3:], pw - pe)
    b1 = np.cross(z1, pw - P[0])
    q1 = (a @ vw) / (a @ b1)
    wr = tw[3:] - q1 * z1
    z5p = perp(z5)
    n = np.cross(a, z5) / np.linalg.norm(z5p)
    q6 = (wr @ n) / (z6 @ n)
    q5 = (wr @ z5p - q6 * (z6 @ z5p)) / (z5p @ z5p)
    wa = a @ (wr - q5 * z5 - q6 * z6)
    vo = vw - q1 * b1 - wa * np.cross(a, pw - P[3])
    u3 = perp(P[3] - P[2])
    return np.array([a @ vw, vo @ u3 / np.linalg.norm(u3), wr @ n])


def _solve_components(Z, P, J, tw, k):
    """c2 = s2 q̇2 a·(u2 × u3)/|u3| and c3 = q̇6 D3 = -q̇6 k3 from np.linalg.solve (k ≠ 0)."""
    qd = np.linalg.solve(J, tw)
    a = Z[1]
    u2 = P[2] - P[1] - ((P[2] - P[1]) @ a) * a
    u3 = P[3] - P[2] - ((P[3] - P[2]) @ a) * a
    return qd[1] * (a @ np.cross(u2, u3)) / np.linalg.norm(u3), -qd[5] * k[2]


@pytest.mark.parametrize("name", ARMS)
def test_each_damped_factor_errs_along_its_direction(name):
    r = rig(name)
    rng = np.random.default_rng(3)
    eps = np.array([0.01, 0.01, 0.1])
    for i in range(3):
        p = np.zeros(6)
        p[0::2] = eps
        p[2 * i + 1] = 0.5 * eps[i]  # only factor i damped (λ0 = 0: the others are exact)
        for frac in (0.0, 0.25, 0.5):
            for q, _ in configurations_with_factors(r, rng, (i,), eps, 3):
                q = place(r, q, i, frac * eps[i] * rng.choice([-1, 1]))
                if q is None:
                    continue
                Z, P, pw, pe, J = r.at(q)
                tw = rng.standard_normal(6)
                s, out, diag = rates(Z, P, pw, pe, tw, p, EDR)
                assert s == 0
                err = J @ out - tw
                eta = float(error_coefficient(diag[i], diag[3 + i], "edr"))
                assert eta > 0.05  # a real error to place
                c = _lost_components(Z, P, pw, pe, tw)
                if frac != 0.0:  # the same components from Pinocchio's Jacobian
                    c2, c3 = _solve_components(Z, P, J, tw, diag[:3])
                    cscale = np.linalg.norm(tw) * np.linalg.cond(J)
                    assert abs(c[1] - c2) < 1e-12 * cscale and abs(c[2] - c3) < 1e-12 * cscale
                pred = -eta * c[i] * ur_error_directions(Z, P, pw, pe)[i]
                scale = np.linalg.norm(tw) + np.linalg.norm(J, 2) * np.linalg.norm(out)
                assert np.linalg.norm(err - pred) < 1e-10 * scale, (i, frac, err, pred)


@pytest.mark.parametrize("name", ARMS)
def test_all_damped_error_in_span_of_directions(name):
    r = rig(name)
    rng = np.random.default_rng(4)
    p = WIDE
    for q, _ in configurations_with_factors(r, rng, (0, 1, 2), p[0::2], 10):
        Z, P, pw, pe, J = r.at(q)
        tw = rng.standard_normal(6)
        s, out, diag = rates(Z, P, pw, pe, tw, p, EDR)
        err = J @ out - tw
        D = ur_error_directions(Z, P, pw, pe).T
        coef = np.linalg.lstsq(D, err, rcond=None)[0]
        scale = np.linalg.norm(tw) + np.linalg.norm(J, 2) * np.linalg.norm(out)
        assert np.linalg.norm(D @ coef - err) < 1e-10 * scale


def test_error_directions_at_wrist_point_and_shape():
    r = rig("ur5")
    Z, P, pw, pe, _ = r.at(np.array([0.1, -1.0, 1.2, 0.3, 0.7, -0.4]))
    d = ur_error_directions(Z, P, pw)
    assert d.shape == (3, 6)
    assert np.allclose(np.linalg.norm(d[:, :3], axis=1)[:2], 1.0, atol=1e-15)
    assert np.all(d[2, :3] == 0.0) and abs(np.linalg.norm(d[2, 3:]) - 1.0) < 1e-15
    assert abs(d[1, :3] @ Z[1]) < 1e-15 and abs(d[2, 3:] @ Z[1]) < 1e-15


# ----------------------------------------------------------------------------- hypothesis
@st.composite
def cases(draw):
    name = draw(st.sampled_from(ARMS))
    q = np.array(draw(st.lists(st.floats(-np.pi, np.pi), min_size=6, max_size=6)))
    tw = np.array(draw(st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6)))
    p = draw(st.sampled_from([PAPER, WIDE]))
    snap = draw(st.lists(st.tuples(st.sampled_from([0, 1, 2]), st.floats(-1.5, 1.5)),
                         max_size=3, unique_by=lambda t: t[0]))
    return name, q, tw, p, sorted(snap, key=lambda t: -t[0])


@settings(max_examples=150, deadline=None)
@given(cases(), st.sampled_from([(DR, "dr"), (EDR, "edr")]))
def test_hypothesis_finite_and_bounded(case, kind):
    name, q, tw, p, snap = case
    r = rig(name)
    for i, frac in snap:
        moved = place(r, q, i, frac * p[2 * i])
        q = q if moved is None else moved
    Z, P, pw, pe, _ = r.at(q)
    s, out, _ = rates(Z, P, pw, pe, tw, p, kind[0])
    assert s == 0 and np.all(np.isfinite(out))
    bound = ur_rate_bound(tw, bounds(p, kind[1]), r.ur.geometry)
    assert np.all(np.abs(out) <= bound * (1 + 1e-12))


# ----------------------------------------------------------------------------- detection
@pytest.mark.parametrize("name", ARMS)
def test_detection_accepts(name):
    g = rig(name).ur.geometry
    assert g.parallel_dev < 1e-12 and g.wrist_dev < 1e-12
    assert g.signs == (1, 1, 1) and abs(g.z5p - 1.0) < 1e-12
    L = ur_damping_lengths(g)
    assert L.a2 == g.u2 and L.L == g.u3


def test_z1_skew_axes_4_5_handled():
    """Z1: axes 4 and 5 skew by 0.07 m (no UR DH table), yet the coordinate-free form is exact."""
    r = rig("z1")
    Z, P, *_ = r.at(np.array([0.3, 1.0, -1.2, 0.4, 0.6, 0.2]))
    z4, z5, w0 = Z[3], Z[4], P[3] - P[4]
    n = np.cross(z4, z5)
    assert abs(w0 @ n) / np.linalg.norm(n) == pytest.approx(0.07, abs=1e-9)
    assert r.ur.geometry.e4 == pytest.approx(0.07, abs=1e-12)


def test_detection_refuses_puma560():
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "urdf" / "puma560.urdf"
    model = pin.buildModelFromUrdf(str(path))
    with pytest.raises(PatternError, match=r"axes 2 and 4 are not parallel, off by 1\.57 rad"):
        check_ur_model(model, "tool")


def test_detection_refuses_tilted_axis_3():
    model = ur_model("ur5")
    data = model.createData()
    Z, _ = axes_and_points(model, data, pin.neutral(model), tuple(range(1, 7)))
    local = data.oMi[3].rotation.T @ Z[2]
    e = np.cross(local, [1.0, 0.0, 0.0])
    if np.linalg.norm(e) < 0.5:
        e = np.cross(local, [0.0, 1.0, 0.0])
    tilt = pin.SE3(pin.exp3(1e-3 * e / np.linalg.norm(e)), np.zeros(3))
    model.jointPlacements[3] = model.jointPlacements[3] * tilt
    with pytest.raises(PatternError, match=r"axes 2 and 3 are not parallel, off by 0\.001 rad"):
        check_ur_model(model, "tool0")


def _ur5_axes():
    r = rig("ur5")
    Z, P, pw, pe, _ = r.at(np.array([0.2, -0.9, 1.1, -0.5, 0.8, 0.3]))
    return Z.copy(), P.copy(), pw, pe


def _rot(axis, angle):
    return pin.exp3(angle * np.asarray(axis, float) / np.linalg.norm(axis))


@pytest.mark.parametrize("case, message", [
    ("shift6", r"axes 5 and 6 do not meet, they pass 0\.001 m apart"),
    ("par56", r"axes 5 and 6 are parallel"),
    ("z1a", r"\|z1 × a\| = .* singular at every configuration"),
    ("u3", r"\|u3 \(axes 3 and 4\)\| = .* m"),
    ("tilt4", r"axes 2 and 4 are not parallel, off by 0\.0001 rad"),
])
def test_check_ur_pattern_names_the_condition(case, message):
    Z, P, pw, pe = _ur5_axes()
    a = Z[1]
    if case == "shift6":
        off = np.cross(Z[4], Z[5])
        P[5] += 1e-3 * off / np.linalg.norm(off)
    elif case == "par56":
        Z[5] = Z[4]
    elif case == "z1a":
        Z[0] = a
    elif case == "u3":
        P[3] = P[2] + 0.3 * a
    elif case == "tilt4":
        Z[3] = _rot(np.cross(a, Z[4]), 1e-4) @ Z[3]
    with pytest.raises(PatternError, match=message):
        check_ur_pattern(Z, P)


def test_either_sense_of_the_parallel_axes():
    Z, P, pw, pe = _ur5_axes()
    tw = np.array([0.1, -0.2, 0.3, 0.5, -0.4, 0.2])
    s0, ref, _ = rates(Z, P, pw, pe, tw, PAPER, EXACT)
    Z[2] *= -1.0
    Z[3] *= -1.0
    assert check_ur_pattern(Z, P, pe=pe).signs == (1, -1, -1)
    s1, out, _ = rates(np.ascontiguousarray(Z), P, pw, pe, tw, PAPER, EXACT)
    assert s0 == s1 == 0
    assert np.allclose(out, ref * np.array([1, 1, -1, -1, 1, 1]), rtol=1e-13, atol=1e-13)


# ----------------------------------------------------------------------------- bad input
def test_statuses_and_bad_input():
    Z, P, pw, pe = _ur5_axes()
    tw = np.ones(6)
    out, diag = np.empty(6), np.empty(6)
    bad = tw.copy()
    bad[4] = np.nan
    assert separated_ur_cf(Z, P, pw, pe, bad, PAPER, EDR, out, diag) == 1
    assert separated_ur_cf(Z, P, pw, pe, np.ones(5), PAPER, EDR, out, diag) == 3
    assert separated_ur_cf(Z[:5], P, pw, pe, tw, PAPER, EDR, out, diag) == 3
    with pytest.raises(ValueError, match="Z must have shape"):
        ur_factors(Z[:5], P, pw)
    with pytest.raises(ValueError, match="pw must be finite"):
        ur_factors(Z, P, np.array([0.0, np.nan, 0.0]))
    Zs = Z.copy()
    Zs[2] *= 2.0
    with pytest.raises(ValueError, match="Z: axis 3 is not a unit vector"):
        check_ur_pattern(Zs, P)
    with pytest.raises(ValueError, match="angle_tol must be finite and > 0"):
        check_ur_pattern(Z, P, angle_tol=-1.0)
    g = check_ur_pattern(Z, P)
    with pytest.raises(ValueError, match="no tool offset"):
        ur_rate_bound(tw, np.ones(3), g)
    g = check_ur_pattern(Z, P, pe=pe)
    with pytest.raises(ValueError, match="B must be finite"):
        ur_rate_bound(tw, np.array([1.0, np.inf, 1.0]), g)
    with pytest.raises(ValueError, match="B must be ≥ 0"):
        ur_rate_bound(tw, np.array([1.0, -1.0, 1.0]), g)
    with pytest.raises(PatternError, match="axes 5 and 6 are parallel"):
        Zp = Z.copy()
        Zp[5] = Zp[4]
        ur_wrist_point(Zp, P)
    assert np.allclose(ur_wrist_point(Z, P), pw, atol=1e-12)
    with pytest.raises(ValueError, match="no frame 'nope'"):
        check_ur_model(rig("ur5").model, "nope")
