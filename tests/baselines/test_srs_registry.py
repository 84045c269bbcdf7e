"""The registry on an SRS arm: the separation in its direction form, with and without the ψ̇
rule, beside every baseline and the redundant-arm methods; the rule's solvers on SRS arms only."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import BAD_VECTORS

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


@pytest.mark.parametrize("name", sorted(registry.SEPARATION_RULE))
def test_rule_solvers_refuse_bad_inputs_and_describe_themselves(name):
    iiwa = singav.load("iiwa14")
    s = registry.solvers(iiwa, [name])[name]
    q = np.array([0.4, 1.0, 0.4, -1.2, 0.4, 1.0, 0.4])  # regular
    for bad in BAD_VECTORS:  # bad twists; as q (7 joints here), all but the (7,) zeros
        if not (isinstance(bad, np.ndarray) and bad.shape == (7,)):
            with pytest.raises(ValueError):
                s.joint_velocity(bad, np.zeros(6))
        with pytest.raises(ValueError):
            s.joint_velocity(q, bad)
    with pytest.raises(ValueError, match=r"q must have shape \(7,\)"):
        s.joint_velocity(np.zeros(6), np.zeros(6))
    d = s.describe()
    assert d["rule"] == {"gain": 1.0, "region": 0.2} and d["psi_dot"] == 0.0
    assert isinstance(s.bench_calls, int) and s.bench_calls > 0 and s.nominal_call_us > 0
