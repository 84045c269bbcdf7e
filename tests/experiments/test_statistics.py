"""singav stats: aggregates over seeded random singular lines."""

from __future__ import annotations

import json

import pytest

from singav.experiments import statistics


@pytest.fixture(scope="module")
def stats():
    return statistics.random_line_stats("paper6r", n=3, seed=1, dt=0.02,
                                        solver_names=["sep-exact", "sep-edr", "dls"])


def test_every_solver_on_every_line(stats):
    assert stats["n_lines"] == 3 and sorted(stats["kinds"]) == ["elbow", "shoulder", "wrist"]
    for name in ("sep-exact", "sep-edr", "dls"):
        agg = stats["solvers"][name]
        assert agg["lines"] == 3 - stats["skipped"]
        assert agg["peak_rate_median"] <= agg["peak_rate_p90"]
        assert agg["max_jump_median"] <= agg["max_jump_p90"]


def test_damped_solver_never_fails_and_output_is_finite(stats, tmp_path):
    assert stats["solvers"]["sep-edr"]["lines_failed"] == 0
    statistics.write(stats, tmp_path)
    assert json.loads((tmp_path / "stats.json").read_text()) == json.loads(json.dumps(stats))
    md = (tmp_path / "stats.md").read_text()
    assert md.count("| sep-") == 2 and "| dls |" in md


def test_seeded_and_reproducible():
    a = statistics.random_line_stats("paper6r", n=2, seed=5, dt=0.05, solver_names=["sep-dr"])
    b = statistics.random_line_stats("paper6r", n=2, seed=5, dt=0.05, solver_names=["sep-dr"])
    assert a == b


def test_stats_cli_on_a_ur_arm(tmp_path, capsys):
    """``singav stats --robot ur5``: lines of an arm without a DH table, its family's solver
    names (sep-edr-dir), every line run, no damped failure."""
    from singav.cli import main

    out = tmp_path / "s"
    assert main(["stats", "--robot", "ur5", "--n", "3", "--dt", "0.02", "--out", str(out),
                 "--solvers", "sep-exact", "sep-edr-dir", "dls"]) == 0
    data = json.loads((out / "stats.json").read_text())
    assert data["robot"] == "ur5" and data["n_lines"] == 3 and data["skipped"] == 0
    assert sorted(data["kinds"]) == ["elbow", "shoulder", "wrist"]
    assert data["solvers"]["sep-edr-dir"]["lines_failed"] == 0
    out = capsys.readouterr().out
    assert any(line.split()[:1] == ["sep-edr-dir"] for line in out.splitlines())
    assert max(len(line) for line in out.splitlines()) <= 100


def test_terminal_table_fits_the_width_and_keeps_every_cell(stats):
    md_rows = {r.split("|")[1].strip(): [c.strip() for c in r.split("|")[2:-1]]
               for r in statistics.markdown(stats).splitlines()[4:]}
    for width in (100, 60):
        text = statistics.terminal_table(stats, width=width)
        assert max(len(line) for line in text.splitlines()) <= width
        rows: dict[str, list[str]] = {}
        for line in text.splitlines():
            if line.split()[:1] and line.split()[0] in md_rows:
                rows.setdefault(line.split()[0], []).extend(line.split()[1:])
        assert rows == md_rows  # the same cells as stats.md, split over tables if need be
    assert len(statistics.terminal_table(stats, width=60).split("\nmethod")) > 2
