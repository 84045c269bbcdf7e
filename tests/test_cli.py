"""The one ``singav`` command line: every subcommand answers ``--help`` without doing its work,
and the parser loads neither Meshcat, CasADi nor matplotlib."""

from __future__ import annotations

import subprocess
import sys

import pytest

from singav.cli import COMMANDS, main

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
