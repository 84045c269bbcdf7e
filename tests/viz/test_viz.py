"""viz.animate: input checks, the exported page, and the page rendered in headless Chromium.

The browser tests drive Debian's /usr/bin/chromium through Playwright (never a downloaded
browser). Without it they fail when CI=true and are skipped otherwise.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import (
    CHROMIUM,
    CHROMIUM_ARGS,
    SEEK_JS,
    VIEWPORT,
    png_pixels,
    require_chromium,
    synthetic_runs,
)

from singav import viz
from singav.params import PAPER_EPS
from singav.viz import _data

T_WRIST = 2.0  # theta5 = 0 here: inside the wrist region
T_REGULAR = 0.3  # outside every region


@pytest.fixture(scope="module")
def data(paper6r):
    return synthetic_runs(paper6r)


def test_synthetic_path_crosses_only_the_wrist_region(paper6r, data):
    t, runs, _ = data
    eps = np.array(PAPER_EPS)
    for q in runs.values():
        k = np.array([paper6r.factors(qi) for qi in q])
        assert np.all(np.abs(k[:, :2]) > 20 * eps[:2])
        inside = np.abs(k[:, 2]) <= eps[2]
        assert inside[np.searchsorted(t, T_WRIST)] and not inside[np.searchsorted(t, T_REGULAR)]


def test_epsilon_is_the_deprecated_spelling_of_eps(paper6r, data, monkeypatch):
    """viz.PAPER_EPSILON is singav.params.PAPER_EPS; animate(epsilon=) and serve(epsilon=) pass
    their thresholds on as eps= does, each with a DeprecationWarning."""
    from singav.viz import export, live

    t, runs, desired = data
    with pytest.warns(DeprecationWarning, match="use singav.params.PAPER_EPS"):
        assert viz.PAPER_EPSILON == PAPER_EPS
    seen = []

    def stop(arm, t, runs, desired, eps, *rest):
        seen.append(tuple(eps))
        raise ValueError("checked")

    monkeypatch.setattr(export, "check_inputs", stop)
    monkeypatch.setattr(live, "check_inputs", stop)
    for f in (viz.animate, viz.serve):
        with pytest.raises(ValueError, match="checked"):
            f(paper6r, t, runs, eps=(2e-3, 2e-3, 0.06))
        with pytest.warns(DeprecationWarning, match="epsilon= is deprecated, use eps="), \
                pytest.raises(ValueError, match="checked"):
            f(paper6r, t, runs, epsilon=(3e-3, 2e-3, 0.06))
    assert seen == [(2e-3, 2e-3, 0.06), (3e-3, 2e-3, 0.06)] * 2


# --------------------------------------------------------------------------- input checks
def _bad_inputs(t, runs, desired):
    q = runs["exp-DLS"]
    nan_q = q.copy()
    nan_q[5, 2] = np.nan
    t_back = t.copy()
    t_back[10] = t_back[9]
    return {
        "runs wrong width": dict(t=t, runs={"a": q[:, :5]}),
        "runs wrong length": dict(t=t, runs={"a": q[:-1]}),
        "runs mismatched lengths": dict(t=t, runs={"a": q, "b": q[:-3]}),
        "runs NaN": dict(t=t, runs={"a": nan_q}),
        "runs empty": dict(t=t, runs={}),
        "runs not a mapping": dict(t=t, runs=[q]),
        "t not increasing": dict(t=t_back, runs={"a": q}),
        "t NaN": dict(t=np.where(np.arange(len(t)) == 3, np.nan, t), runs={"a": q}),
        "t 2-D": dict(t=t[:, None], runs={"a": q}),
        "desired wrong shape": dict(t=t, runs={"a": q}, desired=desired[:, :2]),
        "desired NaN": dict(t=t, runs={"a": q}, desired=np.full_like(desired, np.nan)),
        "eps negative": dict(t=t, runs={"a": q}, eps=(1e-3, -1e-3, 0.05)),
        "eps length": dict(t=t, runs={"a": q}, eps=(1e-3, 0.05)),
        "fps zero": dict(t=t, runs={"a": q}, fps=0.0),
        "spacing negative": dict(t=t, runs={"a": q}, spacing=-1.0),
        "warn_ratio <= 1": dict(t=t, runs={"a": q}, warn_ratio=1.0),
    }


BAD_CASES = list(_bad_inputs(np.linspace(0.0, 1.0, 11), {"exp-DLS": np.zeros((11, 6))},
                             np.zeros((11, 3))))


@pytest.mark.parametrize("case", BAD_CASES)
def test_animate_rejects_bad_input(paper6r, data, case):
    kwargs = _bad_inputs(*data)[case]
    with pytest.raises(ValueError):
        viz.animate(paper6r, **kwargs)


def test_serve_rejects_bad_input_before_starting(paper6r, data):
    t, runs, _ = data
    with pytest.raises(ValueError, match="shape"):
        viz.serve(paper6r, t, {"a": runs["exp-DLS"][:, :3]})
    with pytest.raises(ValueError, match="port"):
        viz.start_server(port=70000)


# --------------------------------------------------------------------------- helpers
def test_frame_times_cover_t():
    t = np.array([1.0, 1.5, 2.05])
    ts = _data.frame_times(t, 10.0)
    assert ts[0] == 1.0 and ts[-1] == pytest.approx(2.05)
    assert np.allclose(np.diff(ts)[:-1], 0.1)


def test_marker_colour_red_only_inside():
    assert _data.marker_colour(0.3, 10.0) == [1.0, 0.0, 0.0]
    assert _data.marker_colour(1.0, 10.0) == [1.0, 0.0, 0.0]
    just_out = _data.marker_colour(1.01, 10.0)
    assert just_out[1] > 0.4  # orange, not red
    far = _data.marker_colour(50.0, 10.0)
    assert far[1] > 0.6 and far[0] < 0.2  # green


def test_node_names_are_safe_and_unique():
    assert _data.node_names(["a/b", "a b", "", "x"]) == ["a_b", "a_b_2", "solver", "x"]


# --------------------------------------------------------------------------- the page
@pytest.fixture(scope="module")
def page_file(paper6r, data, tmp_path_factory):
    t, runs, desired = data
    out = tmp_path_factory.mktemp("viz") / "sub" / "anim.html"
    path = viz.animate(paper6r, t, runs, desired=desired, out=out, fps=30)
    return path


def test_animate_writes_self_contained_page(page_file, paper6r, data):
    assert page_file.exists()
    size = page_file.stat().st_size
    assert size < 20e6
    html = page_file.read_text(encoding="utf-8")
    assert "new MeshCat.Viewer" in html
    assert "<script src" not in html and "<link" not in html  # nothing to fetch
    t, runs, desired = data
    text = viz.animate(paper6r, t, {"a": runs["exp-DLS"]}, fps=5)
    assert isinstance(text, str) and text.lstrip().startswith("<!DOCTYPE html>")


def test_animate_lowers_fps_to_keep_the_page_small(paper6r, data, monkeypatch):
    import singav.viz.export as va

    t, runs, _ = data
    monkeypatch.setattr(va, "MAX_HTML_BYTES", 1_300_000)
    with pytest.warns(UserWarning, match="fps"):
        html = viz.animate(paper6r, t, runs, fps=60)
    assert len(html.encode()) <= 1_300_000


@pytest.fixture(scope="module")
def browser():
    require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


# Screen boxes (pixels) of each arm and screen positions of its markers, from the scene.
PROJECT_JS = """(solvers) => {
    const THREE = MeshCat.THREE;
    const cam = viewer.camera, el = viewer.renderer.domElement;
    const W = el.clientWidth, H = el.clientHeight;
    const px = (v) => { const p = v.clone().project(cam);
                        return [(p.x + 1) / 2 * W, (1 - p.y) / 2 * H]; };
    const out = {};
    for (const s of solvers) {
        const root = ['meshcat', 'singav', 'solvers', s];
        const node = (path) => viewer.scene_tree.find(root.concat(path));
        const box = new THREE.Box3().setFromObject(node(['robot']).object);
        const xs = [], ys = [];
        for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y])
            for (const z of [box.min.z, box.max.z]) {
                const q = px(new THREE.Vector3(x, y, z)); xs.push(q[0]); ys.push(q[1]); }
        const markers = {};
        for (const r of ['shoulder', 'elbow', 'wrist']) {
            const v = new THREE.Vector3();
            node(['markers', r]).object.getWorldPosition(v);
            markers[r] = px(v);
        }
        const labels = {};
        for (const [k, n] of Object.entries(node(['region']).children))
            labels[k] = n.object.visible;
        out[s] = {box: [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)],
                  markers: markers, labels: labels};
    }
    return out;
}"""


def _pure_red(img: np.ndarray) -> np.ndarray:
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 200) & (g < 40) & (b < 40)


def _region(img: np.ndarray, box, pad: int = 0) -> np.ndarray:
    h, w = img.shape[:2]
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    return img[max(0, y0 - pad):min(h, y1 + pad), max(0, x0 - pad):min(w, x1 + pad)]


@pytest.fixture(scope="module")
def shots(browser, page_file, tmp_path_factory):
    """Screenshots (and scene projections) at T_REGULAR and T_WRIST."""
    page = browser.new_page(viewport=VIEWPORT)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(page_file.resolve().as_uri())
    solvers = _data.node_names(["exp-DLS", "pinv baseline"])
    wrist = ["meshcat", "singav", "solvers", solvers[-1], "markers", "wrist", "level0", "<object>"]
    page.wait_for_function(
        """(p) => window.viewer && viewer.animator && viewer.animator.duration > 0
                  && viewer.scene_tree.find(p).object.type === 'Mesh'""",
        arg=wrist, timeout=30_000)
    page.wait_for_timeout(300)
    out_dir = tmp_path_factory.mktemp("screenshots")
    result = {"dir": out_dir, "duration": page.evaluate("() => viewer.animator.duration")}
    for name, t in (("regular", T_REGULAR), ("wrist", T_WRIST)):
        page.evaluate(SEEK_JS, t)
        page.wait_for_timeout(150)
        png = page.screenshot(path=str(out_dir / f"{name}.png"))
        result[name] = {"img": png_pixels(png), "proj": page.evaluate(PROJECT_JS, solvers)}
    page.close()
    assert not errors, errors
    return result


def test_page_animation_has_the_run_duration(shots):
    assert shots["duration"] == pytest.approx(4.0, abs=1e-6)


def test_arms_visible_and_framed(shots):
    for name in ("regular", "wrist"):
        img, proj = shots[name]["img"], shots[name]["proj"]
        h, w = img.shape[:2]
        for solver, p in proj.items():
            x0, y0, x1, y1 = p["box"]
            assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h, (name, solver, p["box"])
            assert (x1 - x0) > 0.1 * w and (y1 - y0) > 0.2 * h  # not a speck
            patch = _region(img, p["box"])
            coloured = (patch.max(axis=-1) - patch.min(axis=-1)) > 60  # links are saturated
            assert coloured.mean() > 0.12, (name, solver, coloured.mean())


def test_frames_differ_where_the_arm_moved(shots):
    a, b = shots["regular"]["img"], shots["wrist"]["img"]
    for solver in shots["regular"]["proj"]:
        boxes = [shots[n]["proj"][solver]["box"] for n in ("regular", "wrist")]
        union = [min(boxes[0][0], boxes[1][0]), min(boxes[0][1], boxes[1][1]),
                 max(boxes[0][2], boxes[1][2]), max(boxes[0][3], boxes[1][3])]
        changed = np.abs(_region(a, union) - _region(b, union)).sum(axis=-1) > 60
        assert changed.mean() > 0.05, (solver, changed.mean())
    outside = np.ones(a.shape[:2], bool)  # far from every arm (and label) nothing changes
    outside[:, int(0.15 * a.shape[1]):int(0.85 * a.shape[1])] = False
    assert (np.abs(a - b).sum(axis=-1)[outside] > 60).mean() < 0.01


def test_wrist_marker_red_inside_region_only(shots):
    wrist_img, regular_img = shots["wrist"]["img"], shots["regular"]["img"]
    for solver, p in shots["wrist"]["proj"].items():
        x, y = p["markers"]["wrist"]
        red = _pure_red(_region(wrist_img, (x, y, x, y), pad=14))
        assert red.sum() > 60, (solver, red.sum())
        for other in ("shoulder", "elbow"):
            x, y = p["markers"][other]
            assert _pure_red(_region(wrist_img, (x, y, x, y), pad=6)).sum() == 0
    assert _pure_red(regular_img).sum() == 0  # outside every region: no red anywhere


def test_region_label_follows_the_animation(shots):
    for solver in shots["wrist"]["proj"]:
        assert shots["wrist"]["proj"][solver]["labels"] == {"none": False, "wrist": True}
        assert shots["regular"]["proj"][solver]["labels"] == {"none": True, "wrist": False}


def test_cli_animate_and_view_options(paper6r, data, tmp_path, capsys, monkeypatch):
    import argparse

    from singav.cli import animate, view

    parser = argparse.ArgumentParser()
    animate.add_arguments(parser)
    out = tmp_path / "cli.html"
    args = parser.parse_args(["--out", str(out), "--fps", "10", "--epsilon", "2e-3", "2e-3",
                              "0.06"])
    assert args.epsilon == [2e-3, 2e-3, 0.06]
    monkeypatch.setattr(animate, "scenario_runs", lambda a: (paper6r, *data, a.epsilon))
    assert animate.run(args) == 0
    assert out.exists() and str(out) in capsys.readouterr().out
    parser = argparse.ArgumentParser()
    view.add_arguments(parser)
    v = parser.parse_args([])
    assert v.host == "127.0.0.1" and v.port is None


# --------------------------------------------------------------------------- framing
# Screen boxes of each arm, of its title and visible region label (the text band of the
# plane: full width, from just below the baseline to above the capitals) and of the legend.
FRAMING_JS = """(solvers) => {
    const THREE = MeshCat.THREE;
    const cam = viewer.camera, el = viewer.renderer.domElement;
    const W = el.clientWidth, H = el.clientHeight;
    const px = (v) => { const p = v.clone().project(cam);
                        return [(p.x + 1) / 2 * W, (1 - p.y) / 2 * H]; };
    const bbox = (pts) => [Math.min(...pts.map(p => p[0])), Math.min(...pts.map(p => p[1])),
                           Math.max(...pts.map(p => p[0])), Math.max(...pts.map(p => p[1]))];
    const text = (obj) => {
        const w = obj.geometry.parameters.width, pts = [];
        for (const x of [-0.5 * w, 0.5 * w]) for (const y of [-0.05 * w, 0.13 * w])
            pts.push(px(obj.localToWorld(new THREE.Vector3(x, y, 0))));
        return bbox(pts);
    };
    const find = (path) => viewer.scene_tree.find(['meshcat', 'singav'].concat(path));
    const out = {arms: {}, labels: {}, legend: []};
    for (const s of solvers) {
        const box = new THREE.Box3().setFromObject(find(['solvers', s, 'robot']).object);
        const pts = [];
        for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y])
            for (const z of [box.min.z, box.max.z]) pts.push(px(new THREE.Vector3(x, y, z)));
        out.arms[s] = bbox(pts);
        out.labels[s] = [text(find(['solvers', s, 'title', 'text', '<object>']).object)];
        for (const n of Object.values(find(['solvers', s, 'region']).children))
            if (n.object.visible)
                out.labels[s].push(text(n.children['text'].children['<object>'].object));
    }
    for (const n of Object.values(find(['legend']).children))
        out.legend.push(text(n.children['text'].children['<object>'].object));
    return {W: W, H: H, ...out};
}"""


def test_paper_scene_is_framed(browser, tmp_path):
    """Paper scenario (arm nearly vertical), three arms: every arm and label stays in view at
    several times, the labels sit above the arms and the legend below them."""
    from singav.experiments import scenarios

    sc = scenarios.get("paper")
    arm = sc.arm()
    traj, q = sc.track(arm, dt=0.1)
    wobble = np.sin(np.linspace(0.0, 3 * np.pi, len(q)))[:, None] * np.array(
        [0.05, -0.05, 0.05, 0.1, 0.1, 0.1])
    runs = {"sep-exact": q, "sep-dr": q + wobble, "sep-edr": q - wobble}
    desired = np.array([arm.fk(qi).translation for qi in q])
    out = viz.animate(arm, traj.t, runs, desired=desired, out=tmp_path / "paper.html", fps=2)
    page = browser.new_page(viewport={"width": 1200, "height": 700})
    page.goto(out.resolve().as_uri())
    page.wait_for_function("() => window.viewer && viewer.animator"
                           " && viewer.animator.duration > 0", timeout=30_000)
    page.wait_for_timeout(300)
    solvers = _data.node_names(list(runs))
    for t in (0.0, 3.3, 10.0, 15.4, 20.0):
        page.evaluate(SEEK_JS, t)
        f = page.evaluate(FRAMING_JS, solvers)
        w, h = f["W"], f["H"]
        inside = [f["arms"][s] for s in solvers] + [b for s in solvers for b in f["labels"][s]]
        for x0, y0, x1, y1 in inside + f["legend"]:
            assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h, (t, (x0, y0, x1, y1))
        arms = [f["arms"][s] for s in solvers]
        for s in solvers:
            assert f["arms"][s][3] - f["arms"][s][1] > 0.35 * h, (t, s)  # not a speck
            assert max(b[3] for b in f["labels"][s]) <= f["arms"][s][1] + 0.02 * h, (t, s)
        for a in arms:  # the legend overlaps no arm
            for b in f["legend"]:
                assert a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1], (t, a, b)
        assert all(a[2] <= b[0] for a, b in zip(arms, arms[1:], strict=False)), t
    page.close()
