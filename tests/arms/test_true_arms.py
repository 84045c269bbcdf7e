"""Real arms as labs have them: a set of URDFs in vendor styles (ROS-Industrial, ROS 2 UR,
plain DH, π/2 rounded, calibrated tables, ceiling mounts, off-axis TCPs, continuous joints)
and refusals, each against Pinocchio on its own file.

Accepted arms: exact = np.linalg.solve(J, twist) to 1e-9 wherever cond(J) < 1e6 (random and
near-singular configurations), SingularConfiguration where the true Jacobian is singular, the
damped modes equal to exact outside their regions, finite and within rate_bound() on and near
the true singular surfaces, their twist error in the singular rows. Refused arms: the message
names the blocker. The URDFs: tests/helpers.py, ``real_arm_cases``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from helpers import calibrated_table, real_arm_cases, singular_points

import singav
from singav.arms.dh_table import table_urdf
from singav.arms.true_family import TrueArmFamily

CASES = real_arm_cases()
ACCEPTED = [n for n, c in CASES.items() if c[2] != "refused"]
TRUE = [n for n, c in CASES.items() if c[2] == "true"]


@pytest.fixture(scope="module")
def arms(tmp_path_factory) -> dict[str, singav.Arm]:
    folder = tmp_path_factory.mktemp("real")
    out = {}
    for name in ACCEPTED:
        text, tool, _, _ = CASES[name]
        path = folder / f"{name}.urdf"
        path.write_text(text)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the paper preset's narrow regions (tested below)
            out[name] = singav.from_urdf(path, tool)
    return out


def test_the_set_is_large_and_mixed():
    kinds = [c[2] for c in CASES.values()]
    assert len(CASES) >= 20 and {"exact", "true", "refused"} == set(kinds)


@pytest.mark.parametrize("name", [n for n, c in CASES.items() if c[2] == "refused"])
def test_refusals_name_the_blocker(name, tmp_path):
    text, tool, _, match = CASES[name]
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):  # without a family: refused, not baseline-only
        singav.from_urdf(path, tool, require_family=True)


@pytest.mark.parametrize("name", ACCEPTED)
def test_form_and_description(arms, name):
    """Exact-pattern files keep the nominal kernels; the others are true arms, described with
    their nominal arm, deviations and the accuracy measured at load."""
    arm = arms[name]
    d = arm.describe()
    if CASES[name][2] == "exact":
        assert not isinstance(arm.family, TrueArmFamily) and d["form"].startswith("nominal")
        return
    assert isinstance(arm.family, TrueArmFamily) and d["form"].startswith("true arm")
    assert d["nominal"] and d["deviation"] and max(x["value"] for x in d["deviation"]) > 1e-10
    assert all(x["value"] <= x["tolerance"] for x in d["deviation"])
    a = d["accuracy"]
    assert a["configurations"] >= 20 and a["exact_vs_solve"] <= 1e-9
    assert a["nominal_vs_solve"] > a["exact_vs_solve"]  # what the nominal arm alone would give


def _configurations(arm: singav.Arm, rng: np.random.Generator) -> list[np.ndarray]:
    """Random configurations and near-singular ones (1e-5 .. 1e-2 rad off a true singular
    surface), those with cond(J) < 1e6."""
    out = list(arm.random_configurations(30, rng))
    for q in singular_points(arm, rng, 6):
        for off in (1e-5, 1e-4, 1e-2):
            out.append(q + off * rng.normal(size=6))
    return [q for q in out if np.linalg.cond(arm.pin_jacobian(q)) < 1e6]


@pytest.mark.parametrize("name", ACCEPTED)
def test_exact_equals_solve_and_raises_where_the_jacobian_is_singular(arms, name):
    arm = arms[name]
    rng = np.random.default_rng(1)
    s = singav.SeparationSolver(arm, "exact", params="paper")
    Q = np.array(_configurations(arm, rng))
    TW = rng.normal(size=Q.shape)
    batch = s.joint_velocity(Q, TW)
    worst = 0.0
    for q, tw, qd in zip(Q, TW, batch, strict=True):
        ref = np.linalg.solve(arm.pin_jacobian(q), tw)
        single = s.joint_velocity(q, tw)
        assert np.array_equal(single, qd)
        worst = max(worst, np.linalg.norm(single - ref) / np.linalg.norm(ref))
    assert worst <= 1e-9, worst
    for q in singular_points(arm, rng, 3):
        with pytest.raises(singav.SingularConfiguration):
            s.joint_velocity(q, rng.normal(size=6))


def _damped_solvers(arm: singav.Arm) -> list[singav.SeparationSolver]:
    p = singav.DampingParams((0.05, 0.05, 0.2), (0.025, 0.025, 0.1))
    return [singav.SeparationSolver(arm, r, params=p, variant=v)
            for r in ("dr", "edr") for v in arm.family.variants]


@pytest.mark.parametrize("name", ACCEPTED)
def test_damped_modes_equal_exact_outside_and_are_bounded_on_true_surfaces(arms, name):
    arm = arms[name]
    rng = np.random.default_rng(2)
    for s in _damped_solvers(arm):
        exact = singav.SeparationSolver(arm, "exact", params="paper", variant=s.variant)
        for q in arm.random_configurations(20, rng):
            tw = rng.normal(size=6)
            res = s.solve(q, tw)
            if not res.active.any():
                assert np.array_equal(res.qd, exact.joint_velocity(q, tw))
        for q0 in singular_points(arm, rng, 6):
            for off in (0.0, 1e-9, 1e-6, 1e-3, 1e-2):
                q = q0 + off * rng.normal(size=6)
                tw = rng.normal(size=6)
                qd = s.joint_velocity(q, tw)
                bound = s.rate_bound(tw)
                assert np.all(np.isfinite(qd)) and np.all(np.abs(qd) <= bound * (1 + 1e-9)), (
                    q, qd / bound)


@pytest.mark.parametrize("name", TRUE)
def test_damped_error_lies_in_the_singular_directions(arms, name):
    """J q̇ - twist is a combination of the three singular directions (error_directions) to
    rounding: the regular rows are solved exactly, on the true Jacobian."""
    arm = arms[name]
    rng = np.random.default_rng(3)
    s = _damped_solvers(arm)[-1]
    for q0 in singular_points(arm, rng, 6):
        q = q0 + 1e-4 * rng.normal(size=6)
        tw = rng.normal(size=6)
        res = s.solve(q, tw)
        err = arm.pin_jacobian(q) @ res.qd - tw
        D = arm.family.error_directions(arm, q)
        coef = np.linalg.lstsq(D.T, err, rcond=None)[0]
        assert np.linalg.norm(D.T @ coef - err) <= 1e-9 * (1 + np.linalg.norm(tw)
                                                          + np.linalg.norm(res.qd))


def test_regions_narrower_than_the_deviation_are_named(tmp_path):
    """A 2 mm calibration against the paper preset's 1.5 mm shoulder region: a warning at
    load, in describe() and when a solver uses the preset; not with the default preset."""
    path = tmp_path / "kuka_cal.urdf"
    path.write_text(table_urdf(calibrated_table("kuka_kr6_r900", 2), qd_max=[3.0] * 6))
    with pytest.warns(UserWarning, match=r"paper damping region of k\d .* narrower than the "
                                         r"true arm's deviation"):
        arm = singav.from_urdf(path, "tool")
    assert any("paper" in w for w in arm.describe()["warnings"])
    assert not any("default damping" in w for w in arm.describe()["warnings"])
    with pytest.warns(UserWarning, match="narrower"):
        singav.SeparationSolver(arm, "edr", params="paper")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        singav.SeparationSolver(arm, "edr", params="default")


def test_tolerance_bounds_the_deviation(tmp_path):
    text, tool, _, _ = CASES["kuka_kr6_calibrated"]
    path = tmp_path / "kuka.urdf"
    path.write_text(text)
    with pytest.raises(singav.PatternError, match=r"puma: not a PUMA-pattern arm: .* fails by "
                                                  r"[0-9.e-]+ rad \(tolerance 0\.0001 rad; "
                                                  r"singav\.from_urdf\(\.\.\., tolerance="):
        singav.from_urdf(path, tool, tolerance=1e-4, require_family=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm = singav.from_urdf(path, tool, tolerance=(0.005, 0.003))
    assert arm.describe()["deviation"][0]["tolerance"] == 0.005
    for bad in (0.0, -1.0, "x", (1.0,), (1.0, float("nan"))):
        with pytest.raises(ValueError, match="tolerance"):
            singav.from_urdf(path, tool, tolerance=bad)


@pytest.mark.parametrize("name,kernel", [
    ("paper6r", "separated_dh"), ("puma560", "separated_dh"), ("jaco2", "separated_dh_mapped"),
    ("ur3", "separated_ur_planar"), ("ur5", "separated_ur_planar"),
    ("ur10", "separated_ur_planar"), ("z1", "separated_ur_planar")])
def test_exact_pattern_arms_keep_their_kernels(name, kernel):
    arm = singav.load(name)
    assert singav.SeparationSolver(arm, "edr").form.single.__name__ == kernel
    assert arm.describe()["form"].startswith("nominal")
