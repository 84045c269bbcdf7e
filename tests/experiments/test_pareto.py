"""The fronts study: non-dominated fronts, bit-for-bit reproducibility, the matched budget, the
benchmark paths' measured misses, and the ``singav pareto`` files.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from singav.cli import main
from singav.experiments import bench_paths as B
from singav.experiments import fronts as F
from singav.experiments import pareto, pareto_outputs

#: A small study: two families and the direct inverse on the wrist paths of paper6r.
SMALL = {"robot": "paper6r", "grid": "small", "workers": 1,
         "family_names": ["EDR", "DLS", "Servo", "direct"], "kinds": ["wrist"]}


def _no_timing(rows):
    """The rows without their timings, as exact text (repr of every float; NaN == NaN)."""
    return json.dumps([{k: v for k, v in r.items() if not k.endswith("_step_us")}
                       for r in rows])


@pytest.fixture(scope="module")
def small():
    res = pareto.study(**SMALL)
    return res, pareto_outputs.analyse(res)


def test_stored_paths_meet_their_misses():
    for p in B.paths("paper6r"):
        if p.label == "unreachable" or p.kind != "wrist" and p.label != "miss":
            continue
        tp = B.tracked("paper6r", B.SEED, p.name)
        got = float(np.abs(tp.K[:, p.factor]).min())
        assert got == pytest.approx(p.measured_miss, rel=1e-9, abs=1e-12)
        if p.label == "miss":
            assert B.miss_ok(tp.K[:, p.factor], p.miss)
            assert got >= p.miss * (1.0 - 1e-3)  # never closer than the line's own minimum
        elif p.label in ("through", "leaving"):
            assert got <= 1e-6
        if p.label == "leaving":
            # starts on the singular configuration (the stretched elbow's IK: k2 to ~1e-8, the
            # square root of the rounding in its cosine)
            assert abs(tp.K[0, p.factor]) <= 1e-6


def test_every_front_is_non_dominated(small):
    res, an = small
    pts = an["points"]
    assert an["fronts"]
    for front in an["fronts"].values():
        g, x, y = front["group"], front["x"], front["y"]
        ok = [p for p in pts if p["group"] == g and p["on_fronts"]]
        for fam, values in [*front["families"].items(), ("all", None)]:
            pool = ok if values is None else [p for p in ok if p["family"] == fam]
            chosen = ([p for p in ok if [p["family"], p["value"]] in front["all"]]
                      if values is None else [p for p in pool if p["value"] in values])
            for p in chosen:
                assert not any(F.dominated((p[x], p[y]), (o[x], o[y])) for o in pool)
            for p in pool:  # every member left out is dominated by one on the front
                if p not in chosen and math.isfinite(p[x]) and math.isfinite(p[y]):
                    assert any(F.dominated((p[x], p[y]), (c[x], c[y])) or
                               (c[x], c[y]) == (p[x], p[y]) for c in chosen)


def test_pareto_filter_on_known_points():
    xy = [(1.0, 5.0), (2.0, 2.0), (3.0, 3.0), (2.0, 2.0), (0.5, math.nan), (4.0, 1.0)]
    assert F.pareto(xy) == [0, 1, 3, 5]


def test_study_is_reproducible_bit_for_bit(small):
    res, _ = small
    B.tracked.cache_clear()  # the references recomputed too
    again = pareto.study(**SMALL)
    assert _no_timing(again["rows"]) == _no_timing(res["rows"])
    assert again["paths"] == res["paths"]


def test_matched_member_satisfies_its_definition(small):
    res, an = small
    near = [p for p in an["points"] if p["group"] == "near-misses"]
    order = {f["name"]: f["values"] for f in res["families"] if f["name"] != "direct"}
    assert set(an["matched"]) == set(order)
    for fam, m in an["matched"].items():
        mine = {p["value"]: p for p in near if p["family"] == fam}
        ok = [v for v in order[fam] if F.within_budget(mine[v])]
        if m["value"] is None:
            assert not ok
            continue
        p = m["point"]
        assert p["path_peak"] <= 1.0
        assert not [s for s in p["stops"] if "halted" in s or "refused" in s]
        assert m["value"] == ok[0]  # the least damping member within the budget
        rows = [r for r in res["rows"] if r["family"] == fam and r["value"] == m["value"]
                and r["label"] == "miss"]
        assert rows and all(r["path_peak"] <= 1.0 for r in rows)


def test_cli_writes_its_files(tmp_path):
    out = tmp_path / "pareto"
    rc = main(["pareto", "--robot", "paper6r", "--grid", "small", "--families", "EDR",
               "direct", "--kinds", "wrist", "--workers", "1", "--out", str(out)])
    assert rc == 0
    for name in ("points.csv", "pareto.json", "matched_budget.md", "matched_budget.csv",
                 "fronts_paper6r_rate.png", "fronts_paper6r_jump.png",
                 "fronts_paper6r_loop.png"):
        assert (out / name).stat().st_size > 0, name
    data = json.loads((out / "pareto.json").read_text())
    assert data["arms"]["paper6r"]["matched_budget"].keys() == {"EDR"}
    with (out / "points.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    paths = [p for p in B.paths("paper6r") if p.kind == "wrist"]
    assert len(rows) == len(paths) * (3 + 1)  # EDR's small grid (3 members) and direct
