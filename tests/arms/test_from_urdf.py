"""singav.from_urdf: every refusal at load, the compiled chain against Pinocchio on URDFs with
other conventions than ours, and the default damping computed from the URDF's own limits.

Every URDF is written by the test: the six-joint arm of test_urdf_check (retyped, re-parented,
limits changed) and puma560 re-expressed in rotated link frames (test_chain)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from helpers import ARM, rotated_puma_cases, write_urdf

import singav
from singav.arms.files import urdf_dir
from singav.arms.puma._chain import (
    chain_constants,
    separated_chain_puma,
    separated_chain_puma_batch,
)
from singav.arms.puma._kernels import (
    DIRECTION,
    PAPER,
    separated_dh_mapped,
    separated_dh_mapped_batch,
)
from singav.params import COVERAGE_SAMPLES, default_for, preset, region_coverage
from singav.reciprocals import DR, EDR, peak_reciprocal


# ----------------------------------------------------------------------------- refusals
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_refuses_a_prismatic_joint(tmp_path, n):
    path = write_urdf(tmp_path, types={f"j{n}": "prismatic"})
    with pytest.raises(ValueError, match=rf"joint 'j{n}' \(moving joint {n} .*\) is prismatic"):
        singav.from_urdf(path, "tool")


def test_refuses_a_tool_frame_that_leaves_no_joint():
    with pytest.raises(ValueError, match=r"tool frame 'base_link', found 0"):
        singav.from_urdf(urdf_dir() / "paper6r.urdf", "base_link")


def test_refuses_a_branch_that_leaves_three_joints(tmp_path):
    path = write_urdf(tmp_path, parents={"j4": "base"})
    with pytest.raises(ValueError, match=r"found 3: .* \(3 joints off it locked\)"):
        singav.from_urdf(path, "tool")


def test_refuses_a_mimic_joint(tmp_path):
    path = write_urdf(tmp_path, mimic={"j5": "j4"})
    with pytest.raises(ValueError, match=r"joint 'j5' \(moving joint 5 .*\) mimics joint 'j4'"):
        singav.from_urdf(path, "tool")


def test_refuses_fewer_than_six_joints(tmp_path):
    with pytest.raises(ValueError, match=r"expected at least 6 revolute or continuous joints .* "
                                         r"found 5"):
        singav.from_urdf(write_urdf(tmp_path, types={"j3": "fixed"}), "tool")


def test_refuses_a_missing_frame_and_file(tmp_path):
    with pytest.raises(ValueError, match=r"no frame named 'nope'"):
        singav.from_urdf(write_urdf(tmp_path), "nope")
    with pytest.raises(ValueError, match=r"no URDF file at"):
        singav.from_urdf(tmp_path / "missing.urdf", "tool")


@pytest.mark.parametrize("args,match", [
    ((None,), r"^tool_frame must be a str"),
    ((3,), r"^tool_frame must be a str"),
    (("tool", 5), r"^name must be a str"),
])
def test_refuses_wrong_argument_types(tmp_path, args, match):
    with pytest.raises(ValueError, match=match):
        singav.from_urdf(write_urdf(tmp_path), *args)
    with pytest.raises(ValueError, match=r"^path must be a str or os.PathLike"):
        singav.from_urdf(12, "tool")


def test_a_model_without_the_puma_pattern_is_baseline_only(tmp_path, caplog):
    """Axis 3 turned about x: z2 ∥ z3 fails, named by the family: the arm loads baseline-only
    (one line says why), the separation refuses it with the same reason, and
    ``require_family=True`` refuses it at load.
    """
    root = ET.parse(write_urdf(tmp_path)).getroot()
    for e in root.findall("joint"):
        if e.get("name") == "j3":
            e.find("axis").set("xyz", "1 0 0")
    path = tmp_path / "tilted.urdf"
    ET.ElementTree(root).write(path)
    with caplog.at_level("WARNING", logger="singav.arms"):
        arm = singav.from_urdf(path, "tool")
    assert arm.family is None and arm.baseline_only
    assert "z2 ∥ z3 fails" in arm.no_family_reason
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 1 and "baseline-only arm (6 joints)" in lines[0]
    assert arm.no_family_reason in lines[0]
    with pytest.raises(singav.PatternError, match=r"no arm family separates this arm \(puma: "
                                                  r".*z2 ∥ z3 fails"):
        singav.SeparationSolver(arm)
    with pytest.raises(singav.PatternError, match=r"puma: .*z2 ∥ z3 fails"):
        singav.from_urdf(path, "tool", require_family=True)


@pytest.mark.parametrize("bad", [[1.0] * 5, [1, 1, 1, 0, 1, 1], [1, 1, np.nan, 1, 1, 1]])
def test_refuses_bad_qd_max(tmp_path, bad):
    with pytest.raises(ValueError, match="qd_max"):
        singav.from_urdf(write_urdf(tmp_path), "tool", qd_max=bad)


# ----------------------------------------------------------------------------- other conventions
@pytest.fixture(scope="module", params=["axes_x", "mixed", "oblique"])
def rotated(request, tmp_path_factory) -> singav.Arm:
    path = tmp_path_factory.mktemp("urdf") / f"{request.param}.urdf"
    path.write_text(rotated_puma_cases()[request.param])
    return singav.from_urdf(path, "tool")


def _well_conditioned(arm: singav.Arm, n: int, seed: int = 3) -> list[np.ndarray]:
    """Random q with |k1|, |k2| ≥ 0.05 m and |k3| ≥ 0.2."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = rng.uniform(-np.pi, np.pi, 6)
        k = np.abs(arm.factors(q))
        if k[0] >= 0.05 and k[1] >= 0.05 and k[2] >= 0.2:
            out.append(q)
    return out


def test_an_identified_dh_table_serves_the_arm(rotated):
    """No Pinocchio call per solve: the DH closed form of the identified table, compiled."""
    s = singav.SeparationSolver(rotated, "edr")
    assert s._kernel is separated_dh_mapped and s._batch_kernel is separated_dh_mapped_batch
    assert rotated.family.check.n_configurations == 6  # chain verified against Pinocchio
    assert max(rotated.family.check[:3]) <= 1e-10
    ident = rotated.family.identified
    assert ident.error <= 1e-10 and set(ident.signs) <= {-1.0, 1.0}
    # puma560's lengths, whatever the link frames (a3, d3 change sign together with x3, z3)
    d = ident.dh
    assert (d.a1, d.a2, abs(d.a3), abs(d.d3), d.d4) == pytest.approx(
        (0.0, 0.4318, 0.0203, 0.15005, 0.4318), abs=1e-12)


@pytest.mark.parametrize("kind", ["dr", "edr"])
@pytest.mark.parametrize("variant", ["paper", "direction"])
def test_identified_table_equals_the_coordinate_free_chain(rotated, kind, variant):
    """The DH kernel of the identified table and the chain's coordinate-free kernel give the
    same damped rates (the same damping: |k| agree) and |factors|."""
    p = singav.DampingParams((0.04, 0.04, 0.1), (0.02, 0.02, 0.05))
    s = singav.SeparationSolver(rotated, kind, params=p, variant=variant)
    c = chain_constants(rotated.family.chain, rotated.family.pattern.a2, p.as_array(),
                        {"dr": DR, "edr": EDR}[kind], {"paper": PAPER, "direction": DIRECTION}[
                            variant])
    rng = np.random.default_rng(4)
    for q in rng.uniform(-np.pi, np.pi, size=(30, 6)):
        tw = rng.normal(size=6)
        out = np.empty(6)
        assert separated_chain_puma(q, tw, c, out) == 0
        qd = s.joint_velocity(q, tw)
        assert np.linalg.norm(qd - out) <= 1e-9 * (1.0 + np.linalg.norm(out))
        np.testing.assert_allclose(np.abs(rotated.factors(q)), np.abs(c[-6:-3]), rtol=0,
                                   atol=1e-12)


def test_the_chain_serves_an_arm_without_a_dh_table(tmp_path):
    """Axis 4 tilted 0.2 rad off the normal to axis 3 (still the PUMA pattern: spherical
    wrist): no DH table of the pattern, the compiled chain serves it, exact to 1e-10."""
    joints = [j if j[0] != "j4" else ("j4", "l3", "l4", "0.02 0.43 0",
                                      "-1.3707963267948966 0 0") for j in ARM]
    arm = singav.from_urdf(write_urdf(tmp_path, joints=joints), "tool")
    assert arm.family.identified is None
    assert "z3 ⊥ z4 fails" in arm.family.identification_failure
    s = singav.SeparationSolver(arm, "exact")
    assert s._kernel is separated_chain_puma and s._batch_kernel is separated_chain_puma_batch
    rng = np.random.default_rng(8)
    for q in _well_conditioned(arm, 6):
        tw = rng.normal(size=6)
        ref = np.linalg.solve(arm.pin_jacobian(q), tw)
        assert np.linalg.norm(s.joint_velocity(q, tw) - ref) <= 1e-10 * np.linalg.norm(ref)


def test_fk_and_jacobian_equal_pinocchio(rotated):
    for q in _well_conditioned(rotated, 5):
        np.testing.assert_allclose(rotated.fk(q).homogeneous, rotated.pin_fk(q).homogeneous,
                                   rtol=0, atol=1e-10)
        np.testing.assert_allclose(rotated.jacobian(q), rotated.pin_jacobian(q),
                                   rtol=0, atol=1e-10)


@pytest.mark.parametrize("variant", ["paper", "direction"])
def test_exact_mode_equals_the_inverse_of_pinocchio_jacobian(rotated, variant):
    s = singav.SeparationSolver(rotated, "exact", variant=variant)
    rng = np.random.default_rng(11)
    for q in _well_conditioned(rotated, 8):
        tw = rng.normal(size=6)
        ref = np.linalg.solve(rotated.pin_jacobian(q), tw)
        qd = s.joint_velocity(q, tw)
        assert np.linalg.norm(qd - ref) <= 1e-10 * np.linalg.norm(ref)


def test_batch_equals_single_and_factors_match_the_separation(rotated):
    s = singav.SeparationSolver(rotated, "edr", params="default")
    Q = np.array(_well_conditioned(rotated, 6))
    TW = np.random.default_rng(5).normal(size=(6, 6))
    qd = s.joint_velocity(Q, TW)
    for i in range(6):
        np.testing.assert_array_equal(qd[i], s.joint_velocity(Q[i], TW[i]))
        np.testing.assert_array_equal(s.solve(Q[i], TW[i]).factors, rotated.factors(Q[i]))


# ----------------------------------------------------------------------------- default damping
def _with_velocities(path: Path, velocity: dict[str, str | None], out: Path) -> Path:
    """The URDF with joint velocity limits replaced (None: the <limit> tag removed)."""
    root = ET.parse(path).getroot()
    for e in root.findall("joint"):
        if e.get("name") in velocity:
            v = velocity[e.get("name")]
            if v is None:
                e.set("type", "continuous")
                e.remove(e.find("limit"))
            else:
                e.find("limit").set("velocity", v)
    ET.ElementTree(root).write(out)
    return out


def _targets(arm, p, v, w):
    """B_i x nominal command against the limits the rule sizes each region from."""
    B = [peak_reciprocal("edr", e, lam) for e, lam in zip(p.eps, p.lam0, strict=True)]
    a2, L = arm.family.sizing(arm)
    qd = arm.qd_max
    return (B[0] * v / qd[0], B[1] * L / a2 * v / min(qd[1], qd[2]),
            B[2] * w / min(qd[3], qd[5]))


def _check_coverage_rule(arm) -> float:
    """The default preset is the nominal command's regions scaled by one s in [0.3, 1], s < 1
    only where the unscaled union covers more than 22 % of the rule's sample, and then covering
    22 % of it to one sample unless s is at its floor 0.3; returns s.
    """
    p = preset("default", arm)
    tenth = default_for(arm, v_nom=0.01, w_nom=0.05)  # a given command is not scaled
    np.testing.assert_allclose(_targets(arm, tenth, 0.01, 0.05), 1.0, rtol=1e-9)
    full = 10.0 * np.array(tenth.eps)  # the rule is linear in the command (ε3 may pass 1)
    s = p.eps[2] / full[2]
    np.testing.assert_allclose(_targets(arm, p, 0.1 * s, 0.5 * s), 1.0, rtol=1e-9)
    assert p.lam0 == pytest.approx(tuple(e / 2 for e in p.eps), rel=1e-15)
    cover = region_coverage(arm, p.eps)  # the rule's own sample (seed 0, 4096)
    assert s <= 1.0 + 1e-12 and p.eps[2] <= 0.5 * (1 + 1e-12)
    if s < 1.0 - 1e-12:
        assert region_coverage(arm, full) > 0.22
    if p.eps[2] >= 0.5 * (1 - 1e-12):  # the wrist cap: below the floor if need be
        assert s == pytest.approx(0.5 / full[2], rel=1e-12)
    elif s > 0.3 + 1e-12:  # not at the floor: the coverage cap holds, and binds where s < 1
        assert cover <= 0.22
        assert s > 1.0 - 1e-12 or cover >= 0.22 - 1.5 / COVERAGE_SAMPLES
    else:  # at the floor: the cap would have asked for less
        assert s == pytest.approx(0.3, rel=1e-12) and cover > 0.22
    return s


def test_default_damping_from_the_urdf_limits(tmp_path):
    arm = singav.from_urdf(write_urdf(tmp_path), "tool")
    _check_coverage_rule(arm)


def test_default_damping_scales_the_command_for_a_slow_wrist(tmp_path):
    fast = _check_coverage_rule(singav.from_urdf(write_urdf(tmp_path), "tool"))
    slow = {"j4": "0.3", "j5": "0.3", "j6": "0.25"}
    path = _with_velocities(write_urdf(tmp_path), slow, tmp_path / "slow.urdf")
    arm = singav.from_urdf(path, "tool")
    s = _check_coverage_rule(arm)
    assert s < fast  # the slow wrist's wider unscaled region is cut back further
    assert singav.SeparationSolver(arm, "edr", params="default").params == preset("default", arm)


def test_default_damping_names_a_missing_limit_and_the_ways_out(tmp_path):
    path = _with_velocities(write_urdf(tmp_path), {"j4": None}, tmp_path / "nolimit.urdf")
    arm = singav.from_urdf(path, "tool")  # loads: limits are needed only by the default
    assert np.isinf(arm.qd_max[3]) and np.all(np.isfinite(np.delete(arm.qd_max, 3)))
    with pytest.raises(ValueError, match=r"joint 4 has no velocity limit .*qd_max=.*"
                                         r"params=DampingParams"):
        singav.SeparationSolver(arm, "edr", params="default")
    p = singav.DampingParams((0.02, 0.02, 0.1), (0.01, 0.01, 0.05))
    assert singav.SeparationSolver(arm, "edr", params=p).params == p
    limited = singav.from_urdf(path, "tool", qd_max=[2.0] * 6)
    assert default_for(limited) == preset("default", singav.from_urdf(write_urdf(tmp_path),
                                                                        "tool"))


def test_default_for_refuses_bad_nominal_commands(tmp_path):
    arm = singav.from_urdf(write_urdf(tmp_path), "tool")
    with pytest.raises(ValueError, match="v_nom"):
        default_for(arm, v_nom=-1.0)
    with pytest.raises(ValueError, match=r"w_nom = 100 rad/s needs a wrist region"):
        default_for(arm, w_nom=100.0)


def test_non_finite_input_refused_by_the_mapped_kernel(rotated):
    s = singav.SeparationSolver(rotated, "edr")
    q, tw = np.full(6, 0.3), np.full(6, 0.1)
    for bad_q, bad_tw in ((np.where(np.arange(6) == 2, np.nan, q), tw),
                          (q, np.where(np.arange(6) == 4, np.inf, tw))):
        with pytest.raises(ValueError, match=r"(q|twist).*(must be finite|exceeds)"):
            s.joint_velocity(bad_q, bad_tw)
        with pytest.raises(ValueError, match=r"(q|twist)\[1\].*(must be finite|exceeds)"):
            s.joint_velocity(np.vstack([q, bad_q]), np.vstack([tw, bad_tw]))
