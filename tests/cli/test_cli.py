"""The one ``singav`` command line: every subcommand answers ``--help`` without doing its work,
and the parser loads neither Meshcat, CasADi nor matplotlib."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from singav.cli import COMMANDS, main
from singav.exceptions import UnreachablePose
from singav.experiments import scenarios

HEAVY = ("meshcat", "casadi", "matplotlib")

PROBE = r"""
import sys
from singav.cli import main
argv = sys.argv[1:]
try:
    code = main(argv)
except SystemExit as exc:
    code = exc.code
heavy = [m for m in ("meshcat", "casadi", "matplotlib") if m in sys.modules]
print("HEAVY", heavy, "CODE", code)
"""


def _probe(*argv: str) -> str:
    r = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip().splitlines()[-1]


@pytest.mark.parametrize("argv", [("--help",), ("robots",)])
def test_help_and_robots_stay_light(argv):
    assert _probe(*argv) == "HEAVY [] CODE 0"


def test_every_subcommand_honours_help(capsys):
    for name, _, help_ in COMMANDS:
        with pytest.raises(SystemExit) as exc:
            main([name, "--help"])
        assert exc.value.code == 0
        out = capsys.readouterr().out
        assert out.startswith(f"usage: singav {name}") and help_ in " ".join(out.split())


def test_all_commands_help_in_one_process_loads_nothing_heavy():
    # the parser of every subcommand is built for any call: one probe covers them all
    assert _probe("bench", "--help") == "HEAVY [] CODE 0"


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.startswith("singav ")


# ------------------------------------------------------------------ mistakes in one line
MISTAKES = [
    ("stats", "--n", "-5"),
    ("stats", "--n", "0"),
    ("stats", "--dt", "0"),
    ("stats", "--robot", "r2d2"),
    ("stats", "--solvers", "sep-edr", "nope"),
    ("stats", "--params", "strong"),
    ("stats", "--miss", "0", "-1", "0"),
    ("bench", "--calls", "0"),
    ("bench", "--calls", "two"),
    ("defaults", "--n", "-1"),
    ("compare",),
    ("compare", "--scenario", "nope"),
    ("compare", "--scenario", "paper", "--solvers", "edr"),
    ("compare", "--scenario", "paper", "--robot", "puma560"),
    ("compare", "--scenario", "missing.toml"),
    ("reproduce", "--params", "strong"),
    ("reproduce", "--workers", "0"),
    ("reproduce", "--noise", "-1", "0"),
    ("reproduce", "--noise", "nan", "0"),
    ("reproduce", "--noise", "inf", "0"),
    ("animate", "--fps", "0"),
    ("animate", "--fps", "-30"),
    ("animate", "--solvers", "dls", "x"),
    ("animate", "--scenario", "nope"),
    ("animate", "--warn-ratio", "0.5"),
    ("animate", "--epsilon", "0", "1e-3", "0.05"),
    ("animate", "--out", "page.txt"),
    ("view", "--scenario", "nope"),
    ("qp-search", "-n", "0"),
    ("qp-search", "--robot", "r2d2"),
    ("qp-plugins", "-n", "-3"),
    ("matched", "--reference", "edr"),
    ("matched", "--scenario", "nope"),
]


@pytest.mark.parametrize("argv", MISTAKES, ids=" ".join)
def test_each_mistake_is_one_line_and_exit_2(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing may be written anyway
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse's own refusals
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("singav") and "error:" in err, err
    assert list(tmp_path.iterdir()) == []


def test_unknown_names_list_the_known_ones(capsys):
    from singav.baselines.registry import names
    from singav.experiments import scenarios

    assert main(["compare", "--scenario", "paper", "--solvers", "edr"]) == 2
    err = capsys.readouterr().err
    assert "'edr'" in err and all(n in err for n in names())
    assert main(["compare", "--scenario", "nope"]) == 2
    err = capsys.readouterr().err
    assert all(n in err for n in scenarios.names())


def test_a_mistake_has_no_traceback_and_debug_shows_it():
    argv = [sys.executable, "-m", "singav.cli", "compare", "--scenario", "nope"]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.count("\n") == 1
    argv.insert(3, "--debug")
    r = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "Traceback" in r.stderr and "ValueError" in r.stderr


def test_every_option_has_help_and_its_default_is_shown():
    from singav.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        fmt = p._get_formatter()
        for a in p._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            assert a.help, f"singav {name} {a.option_strings}: no help text"
            shown = fmt._get_help_string(a)
            if a.default is None or a.default is False:
                continue  # described in the help text itself
            assert "%(default)s" in shown or "default:" in shown, (name, a.option_strings)
        assert "(default: paper)" in p.format_help() or name != "reproduce"


# ------------------------------------------------------------------ scenario files
def _write(path, **keys) -> str:
    lines = [f"{k} = {json.dumps(v)}" for k, v in keys.items()]
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def _stored(name="puma-wrist-elbow") -> dict:
    sc = scenarios.get(name)
    return {"robot": sc.robot, "x0": sc.x0.tolist(), "xe": sc.xe.tolist(), "tf": sc.tf,
            "ts": sc.ts, "dt": sc.dt, "q0": sc.q0.tolist()}


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_scenario_file_reproduces_the_stored_scenario(tmp_path, suffix):
    keys = _stored()
    path = tmp_path / f"line{suffix}"
    if suffix == ".json":
        path.write_text(json.dumps(keys))
    else:
        _write(path, **keys)
    sc = scenarios.load_file(path)
    ref = scenarios.get("puma-wrist-elbow")
    assert sc.name == "line" and sc.robot == "puma560"
    _, Q = sc.track()
    _, Q_ref = ref.track()
    np.testing.assert_array_equal(Q, Q_ref)


def test_scenario_file_without_q0_starts_at_the_ik_solution_nearest_zero(tmp_path):
    keys = _stored()
    del keys["q0"]
    sc = scenarios.load_file(_write(tmp_path / "a.toml", **keys))
    arm = sc.arm()
    pose = sc.line().at(0.0).pose(0)
    err = pin.log6(arm.fk(sc.q0).actInv(pose)).vector
    assert np.abs(err).max() < 1e-9
    assert arm.within_limits(sc.q0)
    norms = []
    for c in arm.ik(pose):  # every IK solution that fits the limits is farther from 0
        try:
            norms.append(np.linalg.norm(arm.nearest_solution(c[None, :], np.zeros(6))))
        except UnreachablePose:
            continue
    assert len(norms) >= 2 and np.linalg.norm(sc.q0) <= min(norms) + 1e-12


def test_scenario_file_with_a_urdf_and_tool_frame(tmp_path):
    from singav.arms.files import urdf_dir

    keys = _stored()
    del keys["robot"]
    path = _write(tmp_path / "u.toml", name="my-puma", urdf=str(urdf_dir() / "puma560.urdf"),
                  tool_frame="tool", **keys)
    sc = scenarios.load_file(path)
    arm = sc.arm()
    assert arm.name == sc.robot == "puma560" and sc.name == "my-puma" and sc.available()
    ref = scenarios.get("puma-wrist-elbow")
    for q in ref.track()[1][::2000]:  # the URDF arm is the shipped PUMA 560
        np.testing.assert_allclose(arm.fk(q).homogeneous, ref.arm().fk(q).homogeneous,
                                   atol=1e-10)


@pytest.mark.parametrize(("change", "message"), [
    ({"x0": [0.0] * 5}, "'x0' must be a list of 6 finite numbers"),
    ({"xe": [0.0] * 5 + ["a"]}, "'xe' must be a list of 6 finite numbers"),
    ({"tf": -1.0}, "'tf' must be a finite number > 0"),
    ({"dt": 0.0}, "'dt' must be a finite number > 0"),
    ({"dt": 0.003}, "tf / dt must be an integer"),
    ({"ts": 6.0}, "need 0 < 2 ts <= tf"),
    ({"robot": "r2d2"}, "'robot' 'r2d2' unknown; known: paper6r"),
    ({"colour": "red"}, "unknown key(s) ['colour']"),
    ({"q0": [0.0] * 6}, "'q0' does not reach x0"),
    ({"name": "../x"}, "'name' must be letters"),
    ({"urdf": "nowhere.urdf"}, "give either 'robot'"),
    ({"tool_frame": "tool"}, "'tool_frame' goes with 'urdf'"),
    ({"x0": [0.0, 0.0, 0.0, 5.0, 5.0, 5.0], "q0": None}, "'x0' is out of reach"),
])
def test_scenario_file_errors_name_the_key(tmp_path, change, message):
    keys = {**_stored(), **change}
    keys = {k: v for k, v in keys.items() if v is not None}
    path = _write(tmp_path / "bad.toml", **keys)
    with pytest.raises(ValueError) as exc:
        scenarios.load_file(path)
    assert message in str(exc.value) and str(path) in str(exc.value)


def test_scenario_file_missing_keys_and_bad_syntax(tmp_path):
    with pytest.raises(ValueError, match=r"missing key\(s\) \['tf', 'ts', 'dt'\]"):
        scenarios.load_file(_write(tmp_path / "m.toml", robot="paper6r", x0=[0] * 6, xe=[0] * 6))
    (tmp_path / "s.toml").write_text("x0 = [1,\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        scenarios.load_file(tmp_path / "s.toml")
    with pytest.raises(ValueError, match=r"must end in \.json or \.toml"):
        scenarios.load_file(tmp_path / "s.yaml")


def test_example_scenario_file_loads():
    sc = scenarios.load_file(Path(__file__).resolve().parents[2] / "docs/scenario-example.toml")
    ref = scenarios.get("puma-wrist-elbow")
    assert sc.name == "my-puma-line"
    np.testing.assert_allclose(sc.q0, ref.q0, atol=1e-15)


@pytest.mark.parametrize("argv", [
    ("compare", "--scenario", "shoulder", "--seed", str(2**64)),
    ("stats", "--seed", "-1"),
    ("qp-search", "--seed", str(2**63)),
    ("bench", "--seed", "1e3"),
])
def test_a_seed_beyond_a_signed_64_bit_integer_is_refused_in_one_line(argv):
    r = subprocess.run([sys.executable, "-m", "singav.cli", *argv], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert "seed" in r.stderr and "Traceback" not in r.stderr


def test_qp_search_runs_on_a_ur_arm():
    r = subprocess.run([sys.executable, "-m", "singav.cli", "qp-search", "--robot", "ur5", "-n",
                        "5"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
