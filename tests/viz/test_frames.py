"""Animation frames: every singular region a run enters has frames inside it (viz._frames), on
synthetic factors and on the pages of the paper and jaco2 scenarios (keyframes read back from
the page); the jaco2 page with its Kinova meshes renders in Chromium; ``singav animate`` and
``singav compare`` run end to end on jaco2.
"""

from __future__ import annotations

import base64
import re
from pathlib import Path

import numpy as np
import pytest
import umsgpack
from helpers import CHROMIUM, CHROMIUM_ARGS, SEEK_JS, png_pixels, require_chromium

from singav import viz
from singav.cli import main as singav_main
from singav.experiments import outputs, runner
from singav.params import PAPER_EPS, preset
from singav.viz import _data, _frames
from singav.viz._animation import FLOAT32_EXT

EPS = np.array(PAPER_EPS)
N_INSIDE = _frames.MIN_REGION_FRAMES


# --------------------------------------------------------------------------- synthetic
def synthetic_factors():
    """k3 inside its region for t in [2.0, 2.05] (short), k2 for [5, 7] (long), k1 never."""
    t = np.linspace(0.0, 10.0, 10001)
    k = np.column_stack([np.full_like(t, 0.2), np.abs(t - 6.0) * EPS[1],
                         np.abs(t - 2.025) / 0.025 * EPS[2]])
    return t, k


def test_region_visits_match_the_factors():
    t, k = synthetic_factors()
    visits = _frames.region_visits(t, {"a": k, "b": None}, EPS)
    assert [(v.run, v.region) for v in visits] == [("a", "elbow"), ("a", "wrist")]
    for v in visits:
        i = _data.REGIONS.index(v.region)
        inside = np.abs(k[:, i]) <= EPS[i]
        assert inside[v.first:v.last + 1].all()
        assert not inside[v.first - 1] and not inside[v.last + 1]
        assert (v.t_in, v.t_out) == (t[v.first], t[v.last])
    assert visits[0].t_in == pytest.approx(5.0, abs=2e-3)
    assert visits[1].t_out == pytest.approx(2.05, abs=2e-3)


@pytest.mark.parametrize("fps", [0.5, 1.0, 30.0])
def test_every_visit_gets_frames_inside(fps):
    t, k = synthetic_factors()
    plan = _frames.plan_frames(t, {"a": k}, EPS, fps)
    ts = plan.times
    assert ts[0] == t[0] and ts[-1] == t[-1] and np.all(np.diff(ts) > 0)
    for v in plan.visits:
        n_samples = v.last - v.first + 1
        inside = ts[(ts >= v.t_in) & (ts <= v.t_out)]
        assert len(inside) >= min(N_INSIDE, n_samples)
        assert len(inside) >= (v.t_out - v.t_in) * _frames.REGION_FPS_FACTOR * fps
        assert v.t_in in ts and v.t_out in ts  # the border samples themselves
        assert t[v.first - 1] in ts and t[v.last + 1] in ts  # and their outer neighbours
    # outside the regions the coarse rate holds: no gap longer than 1 / fps
    assert np.diff(ts).max() <= 1.0 / fps + 1e-9


def test_a_visit_shorter_than_n_frames_shows_every_sample():
    t = np.linspace(0.0, 1.0, 101)
    k = np.ones((101, 3))
    k[40:43, 2] = 0.0  # three samples inside the wrist region
    plan = _frames.plan_frames(t, {"a": k}, EPS, 2.0)
    assert set(t[39:44]) <= set(plan.times)


def test_plan_frames_rejects_bad_input():
    t, k = synthetic_factors()
    with pytest.raises(ValueError, match="fps"):
        _frames.plan_frames(t, {"a": k}, EPS, 0.0)
    with pytest.raises(ValueError, match="min_frames"):
        _frames.plan_frames(t, {"a": k}, EPS, 1.0, min_frames=1)
    with pytest.raises(ValueError, match=r"factors\['a'\]"):
        _frames.plan_frames(t, {"a": k[:-1]}, EPS, 1.0)


# --------------------------------------------------------------------------- pages
def page_animation(html: str) -> dict[str, dict[str, np.ndarray]]:
    """{node path: {track name: keyframe times (s)}} of the page's animation."""
    out: dict[str, dict[str, np.ndarray]] = {}
    for b64 in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html):
        cmd = umsgpack.unpackb(base64.b64decode(b64))
        if cmd.get("type") != "set_animation":
            continue
        for a in cmd["animations"]:
            clip = a["clip"]
            tracks = out.setdefault(a["path"], {})
            for tr in clip["tracks"]:
                if "times" in tr:
                    assert tr["times"].type == FLOAT32_EXT
                    times = np.frombuffer(tr["times"].data, dtype=np.float32).astype(float)
                else:
                    times = np.array([key["time"] for key in tr["keys"]], dtype=float)
                tracks[tr["name"]] = times / clip["fps"]
    return out


def check_page_frames(html: str, arm, t: np.ndarray, runs: dict, eps=EPS) -> int:
    """Every region |k_i| <= eps_i each run enters has >= N frames of its tool track inside (or
    every sample of a shorter visit); returns the number of visits checked."""
    anim = page_animation(html)
    nodes = _data.node_names(list(runs))
    checked = 0
    for (name, q), node in zip(runs.items(), nodes, strict=True):
        times = anim[f"/meshcat/singav/solvers/{node}/tool"][".position"] + t[0]
        k = np.array([arm.factors(qi) for qi in q])
        inside = np.abs(k) <= np.asarray(eps)
        for i in range(3):
            d = np.diff(np.concatenate([[0], inside[:, i].astype(int), [0]]))
            for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True):
                # float32 keyframe times: compare with a tolerance far below a sample step
                tol = 1e-5 * max(1.0, float(t[-1]))
                n = np.count_nonzero((times >= t[a] - tol) & (times <= t[b] + tol))
                assert n >= min(N_INSIDE, b - a + 1), (name, _data.REGIONS[i], t[a], t[b], n)
                checked += 1
    return checked


@pytest.fixture(scope="module")
def paper_inputs():
    res = runner.run("paper", list(runner.PAPER_TRIO), modes=("closed_loop",),
                     progress=False, params="paper")
    return outputs.animation_inputs(res, list(runner.PAPER_TRIO))


def test_paper_page_has_frames_in_every_region(paper_inputs, tmp_path):
    arm, t, runs, desired = paper_inputs
    path = viz.animate(arm, t, runs, desired=desired, eps=PAPER_EPS, out=tmp_path / "paper.html")
    assert path.stat().st_size < 20e6
    checked = check_page_frames(path.read_text(encoding="utf-8"), arm, t, runs)
    assert checked >= 5  # elbow for all three runs, wrist for DR and EDR


@pytest.fixture(scope="module")
def jaco2_page(tmp_path_factory) -> Path:
    """``singav animate --scenario jaco2`` (the default solvers), written to a file."""
    out = tmp_path_factory.mktemp("jaco2") / "animation.html"
    assert singav_main(["animate", "--scenario", "jaco2", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def jaco2_runs():
    """The runs the CLI animates, recomputed the same way (same call, the same ``default``
    damping, deterministic: no noise, seed 0)."""
    res = runner.run("jaco2", list(runner.PAPER_TRIO), modes=("closed_loop",),
                     progress=False)
    return outputs.animation_inputs(res, list(runner.PAPER_TRIO))


def test_jaco2_animate_cli_page_has_frames_in_every_region(jaco2_page, jaco2_runs):
    """The CLI page: under 20 MB, and frames in every visit of the regions it draws (the
    ``default`` preset's, which ran)."""
    assert jaco2_page.stat().st_size < 20e6
    arm, t, runs, _ = jaco2_runs
    eps = preset("default", arm).eps
    assert check_page_frames(jaco2_page.read_text(encoding="utf-8"), arm, t, runs, eps) >= 3


def test_jaco2_compare_cli_runs_end_to_end(tmp_path):
    """``singav compare --scenario jaco2`` restricted to the paper's three solvers (the CLI has
    no shorter horizon option): outputs and the meshed animation page are written."""
    out = tmp_path / "cmp"
    assert singav_main(["compare", "--scenario", "jaco2", "--solvers", *runner.PAPER_TRIO,
                        "--quiet", "--workers", "1", "--out", str(out)]) == 0
    for name in ("summary.json", "comparison.md", "animation.html"):
        assert (out / name).is_file(), name
    html = (out / "animation.html").read_text(encoding="utf-8")
    assert len(html.encode()) < 20e6


# --------------------------------------------------------------------------- browser
def test_jaco2_page_renders_the_kinova_meshes(jaco2_page, jaco2_runs, tmp_path):
    """Chromium draws the three Kinova arms: each arm's screen box is inside the view and has
    a good share of non-background pixels; the robot nodes hold triangle meshes; every part
    sits where Pinocchio places it at a keyframe inside the wrist region (float32: 1e-5 m)."""

    require_chromium()
    from playwright.sync_api import sync_playwright

    arm, t, runs, _ = jaco2_runs
    solvers = _data.node_names(list(runs))
    k_key = int(np.searchsorted(t, 5.8))  # a sample inside the wrist region of every run
    t_key = float(t[k_key])
    for q in runs.values():
        assert abs(arm.factors(q[k_key])[2]) <= EPS[2]
    js = """(solvers) => {
        const THREE = MeshCat.THREE, cam = viewer.camera, el = viewer.renderer.domElement;
        const W = el.clientWidth, H = el.clientHeight, out = {};
        for (const s of solvers) {
            const robot = viewer.scene_tree.find(['meshcat', 'singav', 'solvers', s, 'robot']);
            const box = new THREE.Box3().setFromObject(robot.object);
            const xs = [], ys = [];
            for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y])
                for (const z of [box.min.z, box.max.z]) {
                    const p = new THREE.Vector3(x, y, z).project(cam);
                    xs.push((p.x + 1) / 2 * W); ys.push((1 - p.y) / 2 * H); }
            let tris = 0;
            robot.object.traverse((o) => { if (o.isMesh && o.geometry.index)
                                              tris += o.geometry.index.count / 3; });
            const inv = robot.object.matrixWorld.clone().invert(), parts = {};
            for (const [k, n] of Object.entries(robot.children['visuals'].children)) {
                const m = inv.clone().multiply(n.object.matrixWorld);
                parts[k] = Array.from(m.elements); }
            out[s] = {box: [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)],
                      tris: tris, parts: parts};
        }
        return out;
    }"""
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 720})
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(jaco2_page.resolve().as_uri())
            page.wait_for_function(
                "() => window.viewer && viewer.animator && viewer.animator.duration > 0",
                timeout=60_000)
            page.wait_for_timeout(1000)
            page.evaluate(SEEK_JS, t_key - t[0])
            page.wait_for_timeout(300)
            img = png_pixels(page.screenshot(path=str(tmp_path / "jaco2.png")))
            proj = page.evaluate(js, solvers)
        finally:
            browser.close()
    assert not errors, errors
    h, w = img.shape[:2]
    background = np.array([round(255 * c) for c in (0.96, 0.96, 0.97)])
    for s in solvers:
        x0, y0, x1, y1 = proj[s]["box"]
        assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h, (s, proj[s]["box"])
        assert proj[s]["tris"] > 50_000, (s, proj[s]["tris"])  # the Kinova meshes, not boxes
        patch = img[int(y0):int(y1), int(x0):int(x1)]
        drawn = np.abs(patch - background).sum(axis=-1) > 60
        assert drawn.mean() > 0.06, (s, drawn.mean())
        dark = patch.max(axis=-1) < 140  # the grey (0.3) links under the lights
        assert dark.mean() > 0.03, (s, dark.mean())
    gm = viz.visual_model(arm)
    for s, q in zip(solvers, runs.values(), strict=True):
        frames = _data.run_frames(arm, gm, q[:1], q[k_key:k_key + 1])
        for i, go in enumerate(gm.geometryObjects):
            shown = np.array(proj[s]["parts"][go.name]).reshape(4, 4).T  # three.js: columns
            assert np.allclose(shown, frames.geom[i][0], atol=1e-5), (s, go.name)
