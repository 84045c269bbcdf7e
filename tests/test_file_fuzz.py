"""File fuzzer: hostile files through every reader singav has — scenario files, URDFs, output
manifests, runs.npz — and through ``singav compare``.

Each reader either returns its result or raises ``ValueError`` / ``SingavError`` with a one-line
message; never another exception, never a traceback, never a file touched outside the output.
The files have a valid structure with hostile values (what a file from someone else, or a
corrupted one, holds). Bounded in CI (``SINGAV_FUZZ_EXAMPLES``, default 40 per test; the
command-line fuzz runs a tenth of that); set it higher to fuzz longer.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import singav
from singav import SingavError
from singav.arms.files import urdf_dir
from singav.experiments import load_runs, scenarios
from singav.utils.outdir import MANIFEST, Output

EXAMPLES = int(os.environ.get("SINGAV_FUZZ_EXAMPLES", "40"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])
ROOT = Path(__file__).resolve().parents[1]


def refused_or_done(f, *args, **kwargs):
    """``f(*args)``'s result, or None for a one-line ValueError / SingavError; anything else
    propagates and fails the test."""
    try:
        return f(*args, **kwargs)
    except (ValueError, SingavError) as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and "Traceback" not in msg, repr(msg)
        return None


# ----------------------------------------------------------------------------- values
huge_int = st.integers(min_value=2**63, max_value=10**400) | st.integers(max_value=-(10**30))
number = (st.floats(allow_nan=True, allow_infinity=True) | st.integers(-10, 10) | huge_int
          | st.sampled_from([0, 1e-300, 5e-324, 1e308, -0.0, 1e7, 1e-7]))
scalar = number | st.booleans() | st.none() | st.text(max_size=8)
value = st.recursive(scalar, lambda c: st.lists(c, max_size=7) | st.dictionaries(
    st.text(max_size=5), c, max_size=3), max_leaves=12)
six = st.lists(number, min_size=6, max_size=6)


@st.composite
def scenario_table(draw) -> dict:
    """A scenario file's keys, each valid or hostile."""
    sc = scenarios.get("shoulder")
    base = {"robot": "paper6r", "x0": sc.x0.tolist(), "xe": sc.xe.tolist(), "tf": 2.0,
            "ts": 0.5, "dt": 0.001, "q0": sc.q0.tolist()}
    for key in draw(st.lists(st.sampled_from([*base, "name", "urdf", "tool_frame", "extra"]),
                             max_size=3, unique=True)):
        base[key] = draw(six if key in ("x0", "xe", "q0") else value)
    if draw(st.booleans()):
        base.pop(draw(st.sampled_from(sorted(base))))
    return base


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v == float("inf") else
                                     "-inf" if v == float("-inf") else repr(v))
    if isinstance(v, int):
        return str(v) if abs(v) < 10**4000 else "0"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v if x is not None) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()
                               if x is not None) + "}"
    return '""'


def _dumps(obj: object) -> str:
    """JSON text of ``obj``, huge integers included (the limit on int-to-text conversion is
    lifted for this call only)."""
    limit = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(0)
    try:
        return json.dumps(obj)
    finally:
        sys.set_int_max_str_digits(limit)


def write_scenario(folder: Path, table: dict, toml: bool) -> Path:
    if toml:
        path = folder / "fuzz.toml"
        path.write_text("".join(f"{k} = {toml_value(v)}\n" for k, v in table.items()
                                if v is not None))
    else:
        path = folder / "fuzz.json"
        path.write_text(_dumps(table))
    return path


@FUZZ
@given(table=scenario_table(), toml=st.booleans())
def test_scenario_files(tmp_path_factory, table, toml):
    path = write_scenario(tmp_path_factory.mktemp("sc"), table, toml)
    sc = refused_or_done(scenarios.load_file, path)
    if sc is not None:
        assert np.all(np.isfinite(sc.q0)) and sc.tf > 0 and sc.dt > 0


# ----------------------------------------------------------------------------- URDFs
PAPER6R = (urdf_dir() / "paper6r.urdf").read_text()
ATTRIBUTES = re.compile(r'(xyz|rpy|lower|upper|velocity|effort|value|radius|length)="([^"]*)"')


@st.composite
def hostile_urdf(draw) -> str:
    """paper6r's URDF with some numeric attributes replaced by hostile text."""
    spots = list(ATTRIBUTES.finditer(PAPER6R))
    chosen = draw(st.lists(st.integers(0, len(spots) - 1), min_size=1, max_size=4, unique=True))
    text = PAPER6R
    for i in sorted(chosen, reverse=True):
        m = spots[i]
        n = 3 if m.group(1) in ("xyz", "rpy") else 1
        junk = draw(st.lists(st.sampled_from(["nan", "inf", "-inf", "1e308", "-1e308", "1e-320",
                                              "abc", "", "1,5", "0x10", "1e999", "0"]),
                             min_size=n, max_size=n))
        text = text[:m.start(2)] + " ".join(junk) + text[m.end(2):]
    if draw(st.booleans()):  # a hostile joint type or axis
        kind = draw(st.sampled_from(["prismatic", "floating", "weird", "continuous", ""]))
        text = text.replace('type="revolute"', f'type="{kind}"', 1)
    return text


@FUZZ
@given(text=hostile_urdf(), tool=st.sampled_from(["tool", "base_link", "nowhere", ""]))
def test_urdf_files(tmp_path_factory, text, tool):
    path = tmp_path_factory.mktemp("urdf") / "fuzz.urdf"
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm = refused_or_done(singav.from_urdf, path, tool)
    if arm is not None:
        q = np.zeros(arm.n_joints) + 0.1
        assert np.all(np.isfinite(arm.jacobian(q)))


# ----------------------------------------------------------------------------- manifests
path_entry = (st.text(max_size=12) | st.sampled_from(
    ["../x", "/etc/passwd", "a/../../x", "./a", "a//b", "a/", "sub/f.txt", "f.txt", MANIFEST,
     "\0", "..", ".singav-tmp-1-x"]))


@st.composite
def manifest(draw) -> object:
    files = draw(st.dictionaries(path_entry, st.fixed_dictionaries(
        {"size": number, "sha256": st.text(max_size=4)}) | value, max_size=4)
        | st.lists(path_entry | value, max_size=4) | value)
    return draw(st.sampled_from([
        {"format": 2, "files": files, "folders": draw(st.lists(path_entry, max_size=3))},
        {"files": files}, files]))


@FUZZ
@given(m=manifest(), force=st.booleans())
def test_output_manifests(tmp_path_factory, m, force):
    root = tmp_path_factory.mktemp("out")
    sentinel = root / "x"
    sentinel.write_text("outside")
    out = root / "o"
    (out / "sub").mkdir(parents=True)
    (out / "f.txt").write_text("f")
    (out / "sub" / "f.txt").write_text("g")
    (out / MANIFEST).write_text(_dumps(m))
    before = sorted(str(p.relative_to(root)) for p in root.rglob("*"))
    o = Output(out, force=force, notify=lambda line: None)
    entered = refused_or_done(o.__enter__)
    if entered is not None:
        (o.path / "f.txt").write_text("new")
        o.__exit__(None, None, None)
        assert (out / "f.txt").read_text() == "new"
    assert sentinel.read_text() == "outside"  # nothing outside --out is touched
    after = {str(p.relative_to(root)) for p in root.rglob("*")}
    kept = [p for p in before if p not in after and not p.startswith(("o/f.txt", "o/sub",
                                                                       f"o/{MANIFEST}"))]
    assert not kept, kept
    if entered is None or not force:
        assert (out / "sub" / "f.txt").exists() or entered is not None


# ----------------------------------------------------------------------------- runs.npz
dtypes = st.sampled_from(["f8", "f4", "i8", "u1", "?", "U3", "c16"])


@st.composite
def runs_npz(draw) -> dict[str, np.ndarray]:
    n = draw(st.integers(0, 6))
    arrays: dict[str, np.ndarray] = {}
    for key, shape in (("t", (n,)), ("q_ref", (n, 6)), ("factors_ref", (n, 3)),
                       ("along_path/dls/qd", (n, 6)), ("along_path/dls/failed", (n,))):
        if draw(st.booleans()):
            shape = tuple(draw(st.lists(st.integers(0, 4), min_size=0, max_size=3)))
        arrays[key] = np.zeros(shape, dtype=draw(dtypes) if draw(st.booleans()) else "f8")
    meta = draw(st.sampled_from([json.dumps({"along_path": ["dls"], "closed_loop": []}),
                                 json.dumps(draw(value)), "{", "[]"]))
    arrays["meta"] = np.array(meta)
    return arrays


@FUZZ
@given(arrays=runs_npz())
def test_runs_files(tmp_path_factory, arrays):
    path = tmp_path_factory.mktemp("npz") / "runs.npz"
    np.savez_compressed(path, **arrays)
    runs = refused_or_done(load_runs, path)
    if runs is not None:
        assert runs.t.ndim == 1


# ----------------------------------------------------------------------------- the command line
@settings(max_examples=max(2, EXAMPLES // 10), deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(table=scenario_table(), toml=st.booleans())
def test_compare_on_hostile_scenario_files(tmp_path_factory, table, toml):
    folder = tmp_path_factory.mktemp("cli")
    path = write_scenario(folder, table, toml)
    r = subprocess.run([sys.executable, "-m", "singav.cli", "compare", "--scenario", str(path),
                        "--out", str(folder / "out"), "--solvers", "sep-edr", "--workers", "1",
                        "--quiet", "--no-animation"], capture_output=True, text=True,
                       timeout=600, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert r.returncode in (0, 2), r.stderr
    assert "Traceback" not in r.stderr
    if r.returncode == 2:
        assert r.stderr.count("\n") == 1, r.stderr
