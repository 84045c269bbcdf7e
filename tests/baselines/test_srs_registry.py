"""The registry on an SRS arm: the separation in its direction form, with and without the ψ̇
rule, beside every baseline and the redundant-arm methods; the rule's solvers on SRS arms only."""

from __future__ import annotations

import numpy as np
import pytest

import singav
from singav.baselines import registry


def test_separation_offered_on_the_iiwa_beside_the_baselines():
    iiwa = singav.load("iiwa14")
    offered = [n for n in registry.names() if registry.offered(iiwa, n)]
    assert {"sep-exact", "sep-dr-dir", "sep-edr-dir", "sep-exact-psi", "sep-edr-dir-psi",
            "dls", "sdls", "jparse", "qp", "task-priority", "manip-grad"} <= set(offered)
    assert not {"sep-dr", "sep-edr"} & set(offered)  # the PUMA elbow form is not derived
    built = registry.solvers(iiwa, ["sep-edr-dir", "sep-edr-dir-psi", "sep-exact-psi"])
    assert {n: s.name for n, s in built.items()} == {n: n for n in built}
    assert built["sep-edr-dir-psi"].rule == iiwa.family.task_rule()
    q = np.array([0.4, 1.0, 0.4, -1.2, 0.4, 1.0, 0.4])  # outside every region
    tw = np.array([0.1, 0.0, -0.05, 0.0, 0.2, 0.0])
    for s in built.values():
        assert np.allclose(iiwa.pin_jacobian(q) @ s.joint_velocity(q, tw), tw, atol=1e-12)


def test_rule_solvers_only_on_families_with_a_rule():
    for name in ("puma560", "ur5"):
        arm = singav.load(name)
        assert not registry.offered(arm, "sep-exact-psi")
        with pytest.raises(ValueError, match="no rule on an extra task coordinate"):
            registry.solvers(arm, ["sep-exact-psi"])
    panda = singav.load("panda")
    assert not registry.offered(panda, "sep-edr-dir-psi")
    with pytest.raises(singav.PatternError, match="no arm family separates this arm"):
        registry.solvers(panda, ["sep-edr-dir-psi"])
