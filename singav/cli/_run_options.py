"""Options and output shared by ``singav reproduce`` and ``singav compare``."""

from __future__ import annotations

import argparse
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

from singav.cli._checks import known, nonneg_float, positive_int, seed

#: Terminal width of the printed summary (the full table is in comparison.md).
WIDTH = 100

#: Columns of the terminal summary: (short header, header of outputs.COLUMNS).
COMPACT = [
    ("path rad/s", "path: peak rate (rad/s)"),
    ("loop rad/s", "loop: peak rate (rad/s)"),
    ("pos RMS mm", "loop: pos err RMS (mm)"),
    ("ori RMS deg", "loop: ori err RMS (deg)"),
    ("step µs", "step median (µs)"),
    ("loop outcome", "loop: outcome"),  # last, left-aligned: its reasons run long
]
#: On the dynamic plant: the loop's columns and the plant's.
COMPACT_PLANT = [
    ("loop peak rad/s", "loop: peak rate (rad/s)"),
    ("pos RMS mm", "loop: pos err RMS (mm)"),
    ("τ/τmax", "dyn: peak τ/τmax"),
    ("τ sat s", "dyn: τ saturated (s)"),
    ("at limit s", "dyn: at a position limit (s)"),
    ("peak q̈", "dyn: peak q̈ (rad/s²)"),
    ("loop outcome", "loop: outcome"),  # last, left-aligned: its reasons run long
]


def add_force_argument(p: argparse.ArgumentParser) -> None:
    """``--force``: write into an output folder holding files singav did not write."""
    p.add_argument("--force", action="store_true",
                   help="write into an --out holding other files (they are kept; only "
                   "singav's own unchanged files are replaced; a file of yours with the name "
                   "of a new output is moved aside to NAME.bak-DATE and named)")


def add_run_arguments(p: argparse.ArgumentParser, default_out: Path | None,
                      params: str = "default") -> None:
    """Options of a scenario run (solvers, damping, animation, noise, workers, output);
    ``params`` the default damping preset (``"default"``, the one of the API; ``singav
    reproduce`` keeps the paper's).
    """
    p.add_argument("--out", type=Path, default=default_out,
                   help="output folder" + ("" if default_out else " (default: out/SCENARIO)"))
    add_force_argument(p)
    p.add_argument("--solvers", nargs="+", default=None, metavar="NAME",
                   help="solver names (default: all; see `singav compare --list`)")
    p.add_argument("--params", default=params,
                   help="damping preset of the separation solvers and the singular regions: "
                   "default (per robot, docs/defaults.md) or paper (the paper's); default: "
                   f"{params}")
    p.add_argument("--no-animation", action="store_true", help="skip animation.html")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--noise", type=nonneg_float, nargs=2, default=(0.0, 0.0),
                   metavar=("POS_M", "ORI_RAD"),
                   help="closed loop: std of the measured position (m) and orientation (rad)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the measurement noise")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="processes (default: one per core)")
    p.add_argument("--plant", choices=("kinematic", "dynamic"), default="kinematic",
                   help="closed loop: integrate the commanded rates (kinematic, the paper's) "
                   "or drive a joint-velocity controller on the arm's rigid-body model with "
                   "torque, acceleration and position limits (dynamic, docs/plant.md)")


def check_run_names(args: argparse.Namespace) -> None:
    """Refuse unknown solver and preset names before any work (one line, exit status 2)."""
    from singav.baselines.registry import names as solver_names
    from singav.params import presets

    known("solver(s)", args.solvers, solver_names())
    known("damping preset", args.params, presets())


def resolve_scenario(text: str) -> Any:
    """A stored scenario by name, or a scenario file (``.json``/``.toml``, :func:`load_file`).

    Raises:
        ValueError: for an unknown name (listing the known ones) or a bad file.
    """
    from singav.experiments import scenarios

    if text.endswith((".json", ".toml")) or Path(text).is_file():
        return scenarios.load_file(text)
    return scenarios.get(text)


def compact_table(summary: dict[str, Any]) -> str:
    """The terminal summary of a run: a few columns of comparison.md, <= :data:`WIDTH` wide."""
    from singav.experiments import outputs

    header = [c for c, _ in outputs.columns(summary)]
    compact = COMPACT_PLANT if any(h.startswith("dyn: ") for h in header) else COMPACT
    idx = [header.index(full) for _, full in compact]
    all_rows = outputs.table_rows(summary, missing="")
    na = [r for r in all_rows if r[1].startswith("n/a")]  # not applicable to the arm
    outcome = [c == "loop outcome" for c, _ in compact]  # the column that keeps the reasons
    rows = [[r[0]] + [_compact(r[i], keep) for i, keep in zip(idx, outcome, strict=True)]
            for r in all_rows if r not in na]
    head = ["solver"] + [c for c, _ in compact]
    widths = [max(len(x) for x in col) for col in zip(head, *rows, strict=False)]
    last = len(head) - 1
    lines = ["  ".join(x.rjust(w) if 0 < j < last else x.ljust(w) for j, (x, w) in
                       enumerate(zip(r, widths, strict=True))) for r in [head, *rows]]
    lines = [line.rstrip()[:WIDTH] for line in lines]
    if na:
        lines.append(_wrap(f"{', '.join(r[0] for r in na)}: {na[0][1]}"))
    return "\n".join(lines)


def _compact(cell: str, reason: bool = False, width: int = 28) -> str:
    """A cell for the terminal summary: a failure without its reason (comparison.md has it),
    and outside the outcome column (``reason``) a halt or refusal by its word alone; any text
    cut to ``width`` characters.
    """
    if cell.startswith("failed at ") and " (" in cell:
        cell = cell.split(" (", 1)[0]
    if not reason and cell.startswith(("halted at ", "refused at ")):
        cell = cell.split(" at ", 1)[0]  # the outcome column says when and why
    return cell if len(cell) <= width else cell[:width - 1] + "…"


def _wrap(text: str) -> str:
    """``text`` wrapped to the terminal width."""
    return textwrap.fill(text, WIDTH, subsequent_indent="  ", break_on_hyphens=False)


def check_animation_meshes(sc: Any) -> None:
    """Look at the scenario arm's meshes before any simulation: a missing or unreadable one is
    warned about now (it gets a stand-in in the animation), not after the run.
    """
    try:
        from singav import viz
    except ImportError:  # viz is optional at run time; execute() says so
        return
    viz.check_meshes(sc.arm().urdf_path)


def execute(sc: Any, args: argparse.Namespace, folder: Path) -> dict[str, Any]:
    """Run scenario ``sc`` for ``args.solvers`` and write its outputs (summary, tables, figures,
    runs.npz, animation) into ``folder``; the summary.
    """
    from singav.experiments import outputs, runner

    loop: dict[str, Any] = {"noise": tuple(args.noise), "seed": args.seed}
    if getattr(args, "plant", "kinematic") == "dynamic":
        loop["plant"] = "dynamic"
    res = runner.run(sc, args.solvers, progress=not args.quiet, workers=args.workers,
                     loop=loop, params=args.params)
    s = outputs.write_outputs(res, folder)
    if not args.no_animation:
        t1 = time.perf_counter()
        try:
            from singav import viz
        except ImportError as exc:  # viz is optional at run time
            print(f"animation skipped: {exc}", file=sys.stderr)
        else:
            arm, t, runs, desired = outputs.animation_inputs(res)
            viz.animate(arm, t, runs, desired=desired, eps=s["damping"]["eps"],
                        out=folder / "animation.html")
        s["stages_s"]["animation_s"] = time.perf_counter() - t1
        outputs.write_summary(s, folder)
    return s


def measures_line(s: dict[str, Any]) -> str:
    """σ6 and κ = σ1/σ6 of J along the reference path (the summary's events)."""
    ev = s["events"]
    return (f"along the path σ6 of J = {ev['sigma6_min']:.3g}-{ev['sigma6_max']:.3g} (min at "
            f"{ev['sigma6_min_s']:.3f} s), κ = σ1/σ6 = {ev['kappa_min']:.4g}-"
            f"{ev['kappa_max']:.4g} (κ(q0) = {ev['kappa_q0']:.4g})")


def own_regions_line(s: dict[str, Any]) -> str:
    """The share of the path inside each method's own damping region (summary "own_region")."""
    parts = [f"{n} {100 * m['own_region']['share']:.3g} %" for n, m in s["methods"].items()
             if "own_region" in m]
    return ("share of the path inside each method's own damping region: "
            + (", ".join(parts) if parts else "no method with a region ran"))


def print_report(s: dict[str, Any], out: Path, total: float) -> None:
    """The terminal report of one scenario run written to ``out``."""
    ev = s["events"]
    if "measure" in s["damping"]:  # an arm without a family: σ_6 is its measure
        print(_wrap(f"{s['scenario']['name']} on {s['robot']} (baseline-only): min σ6 of J = "
                    f"{ev['sigma6_min']:.2e} at {ev['sigma6_min_s']:.3f} s; near-singular "
                    f"region σ6 <= {s['damping']['eps'][0]:g}"))
    else:
        crossings = (", ".join(f"{x:.3f} s" for x in ev["wrist_crossings_s"]) or "none",
                     ", ".join(f"{x:.3f} s" for x in ev["shoulder_crossings_s"]) or "none")
        print(_wrap(f"{s['scenario']['name']} on {s['robot']} (damping "
                    f"{s['damping']['preset']}): min |k2| = {abs(ev['boundary_k2_m']):.2e} m at "
                    f"{ev['boundary_touch_s']:.3f} s; min |k1| = {ev['k1_min_m'] * 1e3:.2f} mm; "
                    f"wrist crossings (θ5 = 0) at {crossings[0]}{_k3_min(ev)}; shoulder "
                    f"crossings (k1 = 0) at {crossings[1]}"))
    print(_wrap(measures_line(s)))
    print(compact_table(s))
    print(_wrap(f"(rad/s: peak joint rate; empty: not applicable; full table in "
                f"{out / 'comparison.md'})"))
    print(_wrap(own_regions_line(s)))
    stages = ", ".join(f"{k[:-2].replace('_', ' ')} {v:.1f} s" for k, v in s["stages_s"].items())
    print(_wrap(f"stages: {stages}; total {total:.1f} s"))


def _k3_min(ev: dict[str, Any]) -> str:
    """The wrist's closest approach (min |k3| = |sin θ5| and when) for a path that does not
    cross it; "" for one that does (or a summary written before it was recorded).
    """
    if ev["wrist_crossings_s"] or "k3_min" not in ev:
        return ""
    return f" (min |k3| = {ev['k3_min']:.3g} at {ev['k3_min_at_s']:.3f} s)"


def run_scenario(scenario: Any, args: argparse.Namespace, out: Path, command: str) -> int:
    """Run ``scenario`` (a name or a Scenario), write its outputs into ``out`` atomically
    (:class:`singav.utils.outdir.Output`) and print a compact summary and the files written.
    """
    from singav.utils.outdir import Output, summary_line

    check_run_names(args)
    sc = resolve_scenario(scenario) if isinstance(scenario, str) else scenario
    if not args.no_animation:
        check_animation_meshes(sc)
    t0 = time.perf_counter()
    with Output(out, force=args.force, command=command) as o:
        s = execute(sc, args, o.path)
    print_report(s, out, time.perf_counter() - t0)
    print(_wrap(summary_line(o.files)))
    return 0
