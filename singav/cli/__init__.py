"""The ``singav`` command line: one module per subcommand, each with ``add_arguments(parser)``
and ``run(args)``.

Only the chosen subcommand's work is imported: building the parser imports the light CLI
modules alone, so ``singav --help`` does not load Meshcat, CasADi or matplotlib. A mistake on
the command line or in the input (an unknown name, a value out of range, a file that cannot be
written) is answered in one line with exit status 2; ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys

#: (subcommand, module under singav.cli, one-line help).
COMMANDS: list[tuple[str, str, str]] = [
    ("robots", "robots", "list the known robots and their singular factors at a pose"),
    ("reproduce", "reproduce",
     "run the paper's scenario and its wrist near miss for every solver (paper preset): "
     "summary.json, figures, comparison tables, runs.npz"),
    ("compare", "compare",
     "run a stored scenario or a scenario file for every (or some) solver(s)"),
    ("stats", "stats", "every solver along seeded random lines through singular configurations"),
    ("defaults", "defaults",
     "damping presets vs DLS and the direct inverse on near-miss paths (docs/defaults.md)"),
    ("matched", "matched",
     "compare the SVD-based baselines with EDR at matched smoothness (paper scenario)"),
    ("pareto", "pareto",
     "fronts of every method over a log grid of its damping, on benchmark paths around each "
     "singularity; the matched rate budget per arm"),
    ("bench", "bench", "time every solver side by side (Python calls, kernels, closed loop, "
     "first call); separation batch, flop counts"),
    ("qp-plugins", "qp_plugins", "time and check every CasADi QP plugin on the baseline QP"),
    ("qp-search", "qp_search", "seeded search for QP inputs the plugin gets wrong near singular"
     " configurations"),
    ("stress", "stress", "near-singular samples through every damped separation solver"),
    ("animate", "animate", "write a self-contained Meshcat page of closed-loop runs"),
    ("view", "view", "show the animation in a live Meshcat viewer (127.0.0.1)"),
    ("urdf", "urdf", "regenerate (or --check) the shipped URDFs from their DH tables"),
    ("scenarios", "scenarios", "list the stored scenarios or reconstruct their poses"),
]


def _version() -> str:
    from singav import __version__

    return __version__


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``singav CMD: error: ...``), exit 2."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows ``(default: X)`` after every option whose default is a value (a default of
    ``None`` or a flag's ``False`` is described in the help text itself).
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.default is False or "(default:" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand (imports only the CLI modules)."""
    parser = _Parser(
        prog="singav",
        description="Singularity separation + exponential damped reciprocal for 6-DOF arms "
        "(Cui et al., China Mechanical Engineering 28(11), 2017).",
    )
    parser.add_argument("--version", action="version", version=f"singav {_version()}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an error instead of one line")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module, help_ in COMMANDS:
        p = sub.add_parser(name, help=help_, description=help_,
                           formatter_class=_Formatter)
        p.set_defaults(_module=module)
        importlib.import_module(f"singav.cli.{module}").add_arguments(p)
    return parser


class Terminated(BaseException):
    """SIGTERM received (a scheduler or ``kill``): unwinds like Ctrl-C, so the output folder's
    cleanup runs (the lock and the temporary folder are removed).
    """


def _terminate(signum: int, frame: object) -> None:
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    """Run the ``singav`` command line; returns the exit status.

    Exit status: 0 done, 2 a mistake in the command line or the input (one line on stderr),
    130 interrupted (SIGINT, Ctrl-C), 143 terminated (SIGTERM); an interrupted or terminated
    run leaves earlier outputs unchanged and removes its lock and temporary folder.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from singav.exceptions import SingavError

    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return int(importlib.import_module(f"singav.cli.{args._module}").run(args) or 0)
    except (ValueError, SingavError, OSError) as exc:
        if args.debug:
            raise
        print(f"singav {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError:
        if args.debug:
            raise
        print(f"singav {args.command}: error: out of memory (a scenario or a study too large "
              "for this machine; shorten it or run fewer solvers)", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Terminated) as exc:
        if args.debug:
            raise
        what = "interrupted" if isinstance(exc, KeyboardInterrupt) else "terminated"
        print(f"singav {args.command}: {what}; earlier outputs are unchanged", file=sys.stderr)
        return 130 if isinstance(exc, KeyboardInterrupt) else 143
    finally:
        signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
