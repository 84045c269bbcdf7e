"""Speed: batch == single call, read-only install, ``singav bench`` smoke test.

No timing thresholds here: timings depend on the machine; ``singav bench`` reports them.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import configuration_with_factors, singular_configuration

import singav
from singav import SeparationSolver
from singav.arms.files import urdf_dir
from singav.bench.report import evaluate_targets
from singav.bench.suite import bench_arms
from singav.params import preset

KINDS = ("exact", "dr", "edr")
VARIANTS = ("paper", "direction")
ROOT = Path(__file__).resolve().parents[2]


def _near_singular_rows(arm, rng):
    """Configurations at, inside, on the edge of and just outside every singular region."""
    eps = preset("paper").eps
    rows = [singular_configuration(arm, w, rng)
            for w in ("k1", "k2", "k3", "k1k2", "k1k3", "k2k3", "k1k2k3") for _ in range(3)]
    for i, key in enumerate(("k1", "k2", "k3")):
        for f in (1e-12, 1e-6, 0.3, 0.999999, 1.0, 1.000001, 2.0):
            for sign in (1.0, -1.0):
                rows.append(configuration_with_factors(arm, rng, **{key: sign * f * eps[i]}))
    for _ in range(20):  # all three inside at once
        kw = {k: rng.uniform(-1, 1) * eps[i] for i, k in enumerate(("k1", "k2", "k3"))}
        rows.append(configuration_with_factors(arm, rng, **kw))
    return np.vstack([arm.random_configurations(100, rng), rows])


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_batch_equals_single_near_singular(arm, kind, variant):
    rng = np.random.default_rng(20)
    Q = _near_singular_rows(arm, rng)
    TW = rng.normal(size=Q.shape) * rng.choice([1e-3, 1.0, 1e3], size=(len(Q), 1))
    s = SeparationSolver(arm, kind, variant=variant, params="paper")
    if kind == "exact":  # drop the rows at which the exact reciprocal raises
        ok = [i for i in range(len(Q)) if np.all(np.abs(arm.factors(Q[i])) > 1e-12)]
        Q, TW = Q[ok], TW[ok]
    B = s.joint_velocity(Q, TW)  # diagnostics into the (1, 6) scratch
    res = s.solve(Q, TW)  # diagnostics into an (N, 6) array: the same rates
    assert np.array_equal(res.qd, B)
    for i in range(len(Q)):
        assert np.array_equal(B[i], s.joint_velocity(Q[i], TW[i]))
        r = s.solve(Q[i], TW[i])
        assert np.array_equal(r.factors, res.factors[i]) and np.array_equal(r.damping,
                                                                            res.damping[i])


def test_fast_path_accepts_other_layouts(paper6r):
    """Strided, read-only, int and list inputs give the same rates as the plain arrays."""
    s = SeparationSolver(paper6r, "edr", params="paper")
    rng = np.random.default_rng(21)
    q = configuration_with_factors(paper6r, rng, k3=0.01)
    tw = rng.normal(size=6)
    ref = s.joint_velocity(q, tw)
    wide = np.zeros((2, 6))
    wide[0] = q
    strided = np.repeat(q, 2)[::2]
    ro = q.copy()
    ro.flags.writeable = False
    for qq in (strided, ro, wide[0], list(q), np.asfortranarray(q)):
        assert np.array_equal(s.joint_velocity(qq, tw), ref)
    assert np.array_equal(s.joint_velocity(np.zeros(6, dtype=int), tw),
                          s.joint_velocity(np.zeros(6), tw))
    assert np.array_equal(s.joint_velocity(q[None, :], tw[None, :])[0], ref)
    for bad in (np.zeros(7), np.zeros((6, 6)), np.full(6, np.nan)):
        with pytest.raises(ValueError):
            s.joint_velocity(bad, tw)
    with pytest.raises(ValueError):
        s.joint_velocity(np.array([q, np.full(6, np.inf)]), np.array([tw, tw]))


_READ_ONLY_SCRIPT = r"""
import json, sys, warnings
sys.path.insert(0, sys.argv[1])
warnings.simplefilter("always")
caught = []
warnings.showwarning = lambda m, c, *a, **k: caught.append(f"{c.__name__}: {m}")
import numpy as np
import singav
from singav.arms.puma._kernels import dh_constants, separated_dh, separated_dh_batch
data = json.loads(sys.stdin.read())
c = np.array(data["c"])
Q, TW = np.array(data["Q"]), np.array(data["TW"])
single = []
for q, tw in zip(Q, TW):
    out = np.empty(6)
    separated_dh(q, tw, c, out)
    single.append(out.tolist())
B = np.empty_like(Q)
separated_dh_batch(Q, TW, c, B, np.empty((1, 6)))
print(json.dumps({"file": singav.__file__, "single": single, "batch": B.tolist(),
                  "warnings": caught}))
"""


def _read_only_copy(tmp_path: Path) -> Path:
    """The ``singav`` package copied without caches, then made read-only.

    Permissions do not bind root, so as root the in-tree cache directories are blocked
    instead by a *file* named ``__pycache__`` (numba's writability probe, makedirs plus a
    temporary file, then fails exactly as in a read-only tree).
    """
    site = tmp_path / "site"
    shutil.copytree(ROOT / "singav", site / "singav",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    if os.geteuid() == 0:
        for d in [site / "singav", *(p for p in (site / "singav").rglob("*") if p.is_dir())]:
            (d / "__pycache__").write_text("not a directory: in-tree cache blocked\n")
    for p in sorted(site.rglob("*"), reverse=True):
        p.chmod(stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH
                | (stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH if p.is_dir() else 0))
    site.chmod(0o555)
    return site


def _run_read_only(site: Path, home: Path, payload: str) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME", "PYTHONPATH")}
    env["HOME"] = str(home)
    r = subprocess.run([sys.executable, "-c", _READ_ONLY_SCRIPT, str(site)], input=payload,
                       env=env, capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_read_only_install_compiles_and_caches(tmp_path, paper6r):
    """From a read-only copy, numba caches user-wide (or warns) and the rates are identical."""
    site = _read_only_copy(tmp_path)
    home = tmp_path / "home"
    home.mkdir()
    s = SeparationSolver(paper6r, "edr", params="paper")
    rng = np.random.default_rng(22)
    Q = np.vstack([paper6r.random_configurations(20, rng),
                   [singular_configuration(paper6r, "k1k2k3", rng)]])
    TW = rng.normal(size=Q.shape)
    payload = json.dumps({"c": s._c.tolist(), "Q": Q.tolist(), "TW": TW.tolist()})
    try:
        first = _run_read_only(site, home, payload)
        assert first["file"].startswith(str(site))
        ref = s.joint_velocity(Q, TW)
        assert np.array_equal(np.array(first["single"]), ref)  # JSON floats round-trip exactly
        assert np.array_equal(np.array(first["batch"]), ref)
        assert not any(site.rglob("*.nbi")) and not any(site.rglob("*.nbc"))  # tree untouched
        user_cache = list((home / ".cache").rglob("*.nbi")) if (home / ".cache").exists() else []
        # numba falls back to its user-wide cache (~/.cache/numba); if it cannot, it warns
        assert user_cache or any("cache" in w.lower() for w in first["warnings"])
        if user_cache:  # a second process loads from it and computes the same
            second = _run_read_only(site, home, payload)
            assert second["single"] == first["single"] and second["batch"] == first["batch"]
    finally:
        for p in [site, *site.rglob("*")]:
            p.chmod(0o755 if p.is_dir() else 0o644)


def _finite_numbers(x, path="$"):
    if isinstance(x, dict):
        for k, v in x.items():
            _finite_numbers(v, f"{path}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            _finite_numbers(v, f"{path}[{i}]")
    elif isinstance(x, float):
        assert math.isfinite(x), path


def test_bench_json_smoke(tmp_path):
    """One quick run with a URDF arm added (--urdf/--tool) and a robot named twice."""
    exe = Path(sys.executable).with_name("singav")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "singav.cli"]
    urdf = tmp_path / "myarm.urdf"
    urdf.write_text((urdf_dir() / "puma560.urdf").read_text())
    r = subprocess.run([*cmd, "bench", "--json", "--quick", "--robot", "puma560",
                        "--urdf", str(urdf), "--tool", "tool"], capture_output=True,
                       text=True, timeout=300, check=False)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    _finite_numbers(data)
    from singav.baselines.registry import REDUNDANT, SEPARATION_RULE

    # six-joint arms: no redundant-arm methods, no rule on an extra task coordinate
    names = set(singav.solver_factories()) - set(REDUNDANT) - set(SEPARATION_RULE)
    arms = ["paper6r", "puma560", "jaco2", "ur5", "urdf:myarm"]
    assert list(data["single"]) == arms and list(data["batch"]) == arms
    assert {a: x["kernel"] for a, x in data["arms"].items()} == {
        "paper6r": "separated_dh", "puma560": "separated_dh", "jaco2": "separated_dh_mapped",
        "ur5": "separated_ur_planar", "urdf:myarm": "separated_dh_mapped"}
    ur_names = {"sep-exact", "sep-dr-dir", "sep-edr-dir"} | {
        n for n in names if not n.startswith("sep-")}  # the UR family's variants only
    for arm in arms:
        single = data["single"][arm]
        assert set(single) == (ur_names if arm == "ur5" else names)
        for v in single.values():
            assert v["median_us"] > 0 and v["p95_us"] >= v["median_us"] * 0.999
            assert v["ratio_to_dls"] > 0
        assert single["dls"]["ratio_to_dls"] == 1.0
        # Python call vs Python call: the baselines' reference backend, their compiled step's
        # call beside; kernel vs kernel for the compiled ones
        assert single["dls"]["backend"] == "reference" and single["dls"]["compiled_median_us"] > 0
        k = data["kernels"][arm]
        assert k["separation"] in single and k["batch_n"] == 10**3
        for name in ("dls", "selective", "sdls", "jparse", "direct"):
            assert k[name]["single_ns"] > 0 and k[name]["batch_ns"] > 0
            assert k[name]["ratio_single"] == pytest.approx(
                k[name]["single_ns"] / k[k["separation"]]["single_ns"])
        assert [b["n"] for b in data["batch"][arm]] == [10**3, 10**4, 10**5]
        assert all(b["configs_per_s"] > 0 and b["bytes_per_config"] == 144
                   for b in data["batch"][arm])
    # every arm whose kernel has a row function to count (DH, identified DH table, UR planar)
    assert list(data["flops"]) == arms
    assert {a: f["kernel"] for a, f in data["flops"].items()} == {
        "paper6r": "_dh_rates, EDR", "puma560": "_dh_rates, EDR", "jaco2": "_mapped_rates, EDR",
        "ur5": "_planar_rates, EDR", "urdf:myarm": "_mapped_rates, EDR"}
    for f in data["flops"].values():
        assert f["inside"]["equals_compiled"] and f["outside"]["equals_compiled"]
        assert f["inside"]["active"] == [True, True, True]
        assert f["outside"]["active"] == [False, False, False]
        assert f["inside"]["function_calls"]["expm1"] == 3
        assert f["svd_flops"] == 4 * 216 + 8 * 216 + 9 * 216
    assert {"cpu", "cores", "python", "numpy", "numba", "pinocchio", "casadi", "date"} <= set(
        data["machine"])
    loops = data["loops"]
    for name in ("sep-edr", "sep-exact", "dls", "selective", "sdls", "jparse", "direct"):
        x = loops[name]
        assert x["compiled"] and x["same_as_python"] and x["compiled_steps_per_s"] > 0
        assert x["speedup_vs_before"] == pytest.approx(
            x["compiled_steps_per_s"] / x["before_steps_per_s"])
    # 1 + 4 per arm + 1 (DH batch) + 3 per URDF arm + 1 per loop solver; no --cold
    assert data["cold"] is None and len(data["targets"]) == 1 + 4 * 5 + 1 + 3 * 3 + 7
    assert "sep-edr-dir median per call, ur5 (URDF; µs)" in {t["name"] for t in data["targets"]}
    assert all(isinstance(t["pass"], bool) for t in data["targets"])
    urdf_targets = {t["name"]: t for t in data["targets"] if "urdf:myarm" in t["name"]}
    ratio = urdf_targets["sep-edr urdf:myarm / paper6r, same run"]
    assert ratio["value"] == pytest.approx(data["single"]["urdf:myarm"]["sep-edr"]["median_us"]
                                           / data["single"]["paper6r"]["sep-edr"]["median_us"])
    assert ratio["target"] == 1.5 and ratio["pass"] == (ratio["value"] <= 1.5)


def test_evaluate_targets_for_urdf_arms():
    def row(us):
        return {"sep-edr": {"median_us": us}, "dls": {"median_us": 50.0},
                "qp": {"median_us": 60.0}}

    single = {"paper6r": row(1.0), "mine": row(1.6)}
    batch = {"paper6r": [{"n": 10**5, "configs_per_s": 6e6}],
             "mine": [{"n": 10**3, "configs_per_s": 9e6}, {"n": 10**5, "configs_per_s": 4e6}]}
    t = {x["name"]: x for x in evaluate_targets(single, batch, ["mine"])}
    assert t["sep-edr median per call, mine (URDF; µs)"]["pass"]  # 1.6 <= 2
    assert not t["sep-edr mine / paper6r, same run"]["pass"]  # 1.6 > 1.5
    assert t["sep-edr mine / paper6r, same run"]["margin"] == pytest.approx(1.5 / 1.6)
    assert not t["batch N >= 1e5, mine (URDF; M configurations/s)"]["pass"]  # 4 < 5
    assert t["batch N >= 1e5, slowest DH arm (M configurations/s)"]["value"] == 6.0


def test_bench_arms_options():
    arms = bench_arms(["puma560", "paper6r"])
    assert list(arms) == ["paper6r", "puma560", "jaco2", "ur5"]
    with pytest.raises(ValueError, match="unknown robot 'nope'"):
        bench_arms(["nope"])
    with pytest.raises(ValueError, match="--urdf PATH and --tool FRAME go together"):
        bench_arms(urdf=urdf_dir() / "puma560.urdf")
    with pytest.raises(ValueError, match="go together"):
        bench_arms(tool="tool")
    with pytest.raises(ValueError, match="not a str"):
        bench_arms("puma560")
    with pytest.raises(ValueError, match=r"panda is a baseline-only arm \(puma: serves 6-joint"):
        bench_arms(["panda"])
    with pytest.raises(ValueError, match="tool frame 'base_link', found 0"):
        bench_arms(urdf=urdf_dir() / "paper6r.urdf", tool="base_link")


@pytest.mark.parametrize("name, kernel, active_inside", [
    ("jaco2", "_mapped_rates", [True, True, True]),
    ("ur5", "_planar_rates", [True, True, True]),
])
def test_flop_count_of_urdf_kernels(name, kernel, active_inside):
    """The counter runs the row function of the kernel serving the arm (identified DH table,
    UR planar form), bit-equal to the compiled kernel; five sincos (tool point on axis 6), an
    expm1 per damped factor, and the mapping costs flops on top of the DH closed form's."""
    from singav.bench.flops import bench_flops, countable

    arm = singav.load(name)
    assert countable(arm)
    f = bench_flops(arm)
    ref = bench_flops(singav.load("paper6r"))
    for where in ("inside", "outside"):
        x = f[where]
        assert x["kernel"] == kernel and x["equals_compiled"] and x["status"] == 0
        assert x["function_calls"].get("sincos") == 5
        assert x["flops"] > ref[where]["flops"]
    assert f["inside"]["active"] == active_inside and f["inside"]["function_calls"]["expm1"] == 3
    assert f["outside"]["active"] == [False, False, False]
    assert "expm1" not in f["outside"]["function_calls"]


def test_first_call_measurement_runs_fresh_processes():
    """--cold: a cold (empty cache) then a warm process per arm, wall and CPU time, the
    in-process breakdown; here for one arm."""
    from singav.bench.cold import bench_cold

    r = bench_cold(("paper6r",))
    cold, warm = r["paper6r"]["cold"], r["paper6r"]["warm"]
    for x in (cold, warm):
        assert x["wall_s"] > 0 and x["cpu_s"] > 0
        assert x["wall_s"] >= x["numpy_s"] + x["import_singav_s"] + x["first_call_s"]
    assert cold["first_call_s"] > warm["first_call_s"]  # compiled, then loaded
    t = {x["name"]: x for x in evaluate_targets(
        {"paper6r": {"sep-edr": {"median_us": 1.0}, "dls": {"median_us": 50.0},
                     "qp": {"median_us": 60.0}}}, {"paper6r": []}, cold=r)}
    assert t["first call cold, paper6r (wall s)"]["target"] == 2.0
    assert t["first call warm, paper6r (wall s)"]["value"] == warm["wall_s"]
