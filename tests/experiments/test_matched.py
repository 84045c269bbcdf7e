"""The matched-cost selection rule (singav.experiments.matched) on a reduced scan."""

from __future__ import annotations

import numpy as np

from singav.experiments import matched


def test_matched_member_is_at_least_as_smooth_as_the_reference(monkeypatch):
    monkeypatch.setattr(matched, "FAMILIES", {"dls": ("epsilon = lambda_max",
                                                      np.array([1e-3, 0.05]))})
    monkeypatch.setattr(matched, "WINDOWS", {"boundary touch": ((3.0, 3.6), "linear")})
    tab = matched.matched_table()
    rows = tab["windows"]["boundary touch"]["rows"]
    ref = rows["sep-edr"]
    assert ref["peak_acc"] > 0 and ref["error"] > 0
    d = rows["dls"]
    if not d.get("not_matched"):
        assert d["peak_acc"] <= ref["peak_acc"]
    assert "| dls |" in matched.markdown(tab)
