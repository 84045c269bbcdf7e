"""The per-robot ``default`` damping on the catalogue arms: how much of the joint space its
regions cover, and what it does on near misses against other EDR scalings
(:mod:`singav.experiments.default_sweep`; docs/defaults.md).
"""

from __future__ import annotations

import pytest

import singav
from singav.experiments import default_sweep
from singav.params import default_for, preset, region_coverage

#: Arms whose default covers more than 25 %, documented in docs/defaults.md: the command scale
#: is at its floor (0.3), below which the sweep shows the shoulder near miss over the limit.
COVERAGE_EXCEPTIONS = {"jaco2": 0.31}
#: Families whose default has its own rule, not the coverage-capped one (the SRS default,
#: singav.arms.srs.damping, sized from the velocity limits alone): their coverage is reported in
#: docs/srs.md, not capped.
OWN_RULE = {"iiwa14": 0.45}


@pytest.mark.parametrize("name", default_sweep.family_arms())
def test_default_regions_cover_at_most_a_quarter_of_the_joint_space(name):
    """On a sample independent of the rule's own (seed 1), the union of the default's regions
    covers ≤ 25 % of the joint space within limits; an exception only where the command scale
    sits at its documented floor.
    """
    arm = singav.load(name)
    p = preset("default", arm)
    cover = region_coverage(arm, p.eps, seed=default_sweep.COVERAGE_SEED)
    if name in OWN_RULE:
        assert cover <= OWN_RULE[name]
    elif name in COVERAGE_EXCEPTIONS:
        tenth = default_for(arm, v_nom=0.01, w_nom=0.05)  # the rule is linear in the command
        assert p.eps[0] / (10 * tenth.eps[0]) == pytest.approx(0.3, rel=1e-12)
        assert 0.25 < cover <= COVERAGE_EXCEPTIONS[name]
    else:
        assert cover <= 0.25


@pytest.mark.parametrize("name", ["paper6r", "jaco2", "ur5"])
def test_default_within_limits_and_not_dominated_on_near_misses(name):
    """On a shoulder, an elbow and a wrist near miss (min |k| = 1e-3), EDR at the default keeps
    every joint within its velocity limit, and neither half nor twice its regions beats it by
    more than 10 % on both peak rate and loss; a narrower region loses less, a wider one
    peaks no higher.
    """
    r = default_sweep.arm_sweep(singav.load(name), scales=(0.5, 1.0, 2.0), dt=4e-3)
    assert set(r["lines"]) == {"shoulder", "elbow", "wrist"}
    for kind, line in r["lines"].items():
        rows = line["rows"]
        assert all(row["failed"] == 0 for row in rows.values()), kind
        assert rows[1.0]["peak_over_limit"] <= 1.0, kind
        assert line["dominated_by"] == [], kind
        assert rows[0.5]["loss"] <= rows[1.0]["loss"] <= rows[2.0]["loss"], kind
    assert r["coverage"][0.5] < r["coverage"][1.0] < r["coverage"][2.0]
