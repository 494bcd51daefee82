"""The exported page explains itself (issue 17), in Debian's chromium through playwright.

A short Solo-12 crawl (a gait run: it has a time axis, contacts and support margins) and
a step-prep run of the biped (no time axis: its strips are against the inner step k) are
exported; the page's readout, legend, strips, cursor, click-to-seek, speed and camera
controls are checked against the run log, and the page is checked to fetch nothing.
"""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import pytest
from viewer_browser import browser as chromium
from viewer_browser import check_frame, expected_of_step, open_page, scene_report

from redundo.gait.schedule import GaitParameters
from redundo.io.runlog import RunLog
from redundo.scenarios import crawl, step_prep
from redundo.viewer import export_html
from redundo.viewer.scene import COM_PALETTE, _rgb
from redundo.viewer.timeline import LONGEST_DEFAULT_DURATION, default_rate

pytestmark = pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated:DeprecationWarning")


@pytest.fixture(scope="module")
def context(tmp_path_factory: pytest.TempPathFactory):
    with chromium(tmp_path_factory.mktemp("chromium_profile_page")) as ctx:
        yield ctx


@pytest.fixture(scope="module")
def crawl_log(solo12) -> RunLog:
    gait = GaitParameters(samples_settle=2, samples_transfer=6, samples_swing=4, iterations=4)
    log = crawl(solo12, cycles=1, gait=gait, steps=200)
    log.header["verdict"] = {"stable": True, "first_outside": None, "steps_outside": 0,
                             "lowest_margin": min(s["com_margin"] for s in log.steps), "phase": "swing-FR"}
    return log


@pytest.fixture(scope="module")
def crawl_page(solo12, crawl_log, tmp_path_factory) -> tuple[str, RunLog]:
    path = export_html(solo12, crawl_log, tmp_path_factory.mktemp("page") / "crawl.html")
    return path.as_uri(), crawl_log


def readout(page) -> dict[str, tuple[str, str]]:
    """key -> (text shown, data-value) of every readout row."""
    rows = page.evaluate("() => Array.from(document.querySelectorAll('#redundo-readout td.value'))"
                         ".map(e => [e.dataset.key, e.textContent, e.dataset.value])")
    return {key: (text, value) for key, text, value in rows}


def seek(page, time: float) -> dict:
    page.evaluate("(t) => window.redundo.seek(t)", time)
    return page.evaluate("() => window.redundo.state()")


@pytest.mark.slow  # a browser session
def test_readout_at_three_seek_times_is_the_run_log(crawl_page, context):
    url, log = crawl_page
    page = open_page(context, url)
    meta = page.evaluate("() => window.redundo.meta")
    rate, keys, steps = meta["rate"], meta["keys"], meta["steps"]
    assert len(keys) == len(log.steps), "one frame per inner step"
    swing = next(n for n, s in enumerate(log.steps) if s["phase"].startswith("swing"))
    chosen = [3, swing + 2, len(log.steps) - 1]
    for frame in chosen:
        step = log.steps[steps[frame]]
        state = seek(page, keys[frame] / rate)
        assert state["frame"] == frame and not state["playing"], state
        shown = readout(page)
        assert set(shown) == {"k", "i", "t", "phase", "com_margin", "support_margin", "feet_error", "status"}
        for key in ("k", "i", "t", "com_margin", "support_margin", "feet_error"):
            assert json.loads(shown[key][1]) == step[key], (frame, key, shown[key], step[key])
        assert shown["phase"] == (step["phase"], step["phase"]) and shown["status"][0] == step["status"]
        assert float(shown["com_margin"][0]) == pytest.approx(1000 * step["com_margin"], abs=0.006)
        assert float(shown["support_margin"][0]) == pytest.approx(1000 * step["support_margin"], abs=0.006)
        assert float(shown["feet_error"][0]) == pytest.approx(step["feet_error"], rel=0.006, abs=1e-300)
        assert float(shown["t"][0]) == pytest.approx(step["t"], abs=6e-4)
        problems = check_frame(page, expected_of_step(page_robot(log), step), None)
        assert not problems, "\n".join(problems)
    between = seek(page, (keys[chosen[1]] + 0.5) / rate)
    assert between["frame"] == chosen[1], "between two frames the readout shows the earlier one"
    verdict = page.inner_text("#redundo-verdict")
    assert verdict.startswith("verdict: stable") and "lowest margin" in verdict, verdict
    assert not page.errors, page.errors
    page.close()


def page_robot(log: RunLog):
    from redundo import load_robot

    return load_robot(log.header["urdf"]["path"], log.header["spec"]["path"])


@pytest.mark.slow  # a browser session
def test_a_quantity_the_log_lacks_is_left_out(biped, tmp_path, context):
    """step-prep logs have no support margin: no row for it (not a zero), and its strips are
    against the inner step k (no time axis)."""
    log = step_prep(biped, steps=30)
    page = open_page(context, export_html(biped, log, tmp_path / "sp.html").as_uri())
    shown = readout(page)
    assert "support_margin" not in shown and "com_margin" in shown
    labels = page.evaluate("() => Array.from(document.querySelectorAll('.redundo-strip text'))"
                           ".map(e => e.textContent)")
    assert "inner step k" in labels and "t [s]" not in labels
    assert page.inner_text("#redundo-verdict").startswith("verdict: stable")
    speeds = page.evaluate("() => Array.from(document.querySelectorAll('#redundo-speed option'))"
                           ".map(o => o.value)")
    assert "real time" not in speeds, "a run without a time axis has no real time"
    page.close()
    del log.header["verdict"]  # a log written before runs had a verdict: no empty verdict line
    page = open_page(context, export_html(biped, log, tmp_path / "old.html").as_uri())
    assert page.evaluate("() => document.getElementById('redundo-verdict')") is None
    page.close()


def _cursor(page, key: str) -> tuple[float, int]:
    x, frame = page.evaluate("(key) => { const c = document.querySelector("
                             "`.redundo-strip[data-key='${key}'] .redundo-cursor`);"
                             " return [Number(c.getAttribute('x1')), Number(c.dataset.frame)]; }", key)
    return x, frame


@pytest.mark.slow  # a browser session
def test_cursor_follows_the_animation(crawl_page, context):
    url, log = crawl_page
    page = open_page(context, url)
    keys = page.evaluate("() => Array.from(document.querySelectorAll('.redundo-strip'))"
                         ".map(e => e.dataset.key)")
    assert keys == ["com_margin", "feet_error", "tilt", "height"]
    seek(page, 0.0)
    start = {key: _cursor(page, key) for key in keys}
    page.evaluate("() => { window.redundo.setSpeed(4); window.redundo.play(); }")
    page.wait_for_function("() => window.redundo.state().frame > 20")
    page.evaluate("() => window.redundo.pause()")
    state = page.evaluate("() => window.redundo.state()")
    for key in keys:
        x, frame = _cursor(page, key)
        assert frame == state["frame"] and x > start[key][0], (key, x, frame, start[key], state)
    # the 3D scene is at the frame the cursor shows
    rate, steps = page.evaluate("() => [window.redundo.meta.rate, window.redundo.meta.steps]")
    step = log.steps[steps[state["frame"]]]
    if abs(state["time"] - step["k"] / rate) < 1e-9:
        problems = check_frame(page, expected_of_step(page_robot(log), step), None)
        assert not problems, "\n".join(problems)
    page.close()


@pytest.mark.slow  # a browser session
def test_click_on_a_strip_seeks_the_animation(crawl_page, context):
    url, log = crawl_page
    page = open_page(context, url)
    page.evaluate("() => window.redundo.pause()")
    run, clip = page.evaluate("() => [window.redundo.timeline.run, window.redundo.timeline.clip]")
    for key, fraction in (("com_margin", 0.3), ("height", 0.75)):
        box = page.evaluate("(key) => { const r = document.querySelector("
                            "`.redundo-strip[data-key='${key}'] svg rect`).getBoundingClientRect(); "
                            "return [r.left, r.top, r.width, r.height]; }", key)
        left, top, width, height = box
        x = left + fraction * width
        page.mouse.click(x, top + height / 2)
        state = page.evaluate("() => window.redundo.state()")
        wanted = run[0] + fraction * (run[-1] - run[0])
        nearest = int(np.argmin(np.abs(np.array(run) - wanted)))
        assert abs(state["frame"] - nearest) <= 1, (key, state, nearest)
        assert state["time"] == pytest.approx(clip[state["frame"]], abs=1e-9) and not state["playing"]
        animated = page.evaluate("() => viewer.animator.actions[0].time")
        assert animated == pytest.approx(clip[state["frame"]], abs=1e-5), "the 3D animation was seeked"
        steps = page.evaluate("() => window.redundo.meta.steps")
        step = log.steps[steps[state["frame"]]]
        assert json.loads(readout(page)["k"][1]) == step["k"]
        problems = check_frame(page, expected_of_step(page_robot(log), step), None)
        assert not problems, f"{key}:\n" + "\n".join(problems)
    page.close()


@pytest.mark.slow  # a browser session
def test_page_fetches_nothing(crawl_page, context):
    url, _ = crawl_page
    before = len(context.requests)
    page = open_page(context, url)
    page.evaluate("() => { window.redundo.setView('top'); window.redundo.setSpeed('real time'); "
                  "window.redundo.play(); }")
    page.wait_for_timeout(400)
    made = context.requests[before:]
    page.close()
    assert made == [url], f"the page made requests besides its own file: {made}"
    assert not context.refused


@pytest.mark.slow  # a browser session
def test_legend_and_colours(crawl_page, context):
    url, _ = crawl_page
    page = open_page(context, url)
    legend = page.evaluate("() => Array.from(document.querySelectorAll('#redundo-legend div'))"
                           ".map(e => [e.dataset.key, e.textContent, e.firstChild.style.backgroundColor])")
    keys = [k for k, _, _ in legend]
    assert keys == ["com", "com_projection", "com_path", "support_inside", "support_outside", "feet_targets",
                    "ground"]
    colours = page.evaluate("() => window.redundo.meta.colours")
    report = scene_report(page, ["meshcat/redundo/com"])
    com = np.array(report["meshcat/redundo/com"]["colour"])
    assert np.allclose(com, _rgb(int(colours["com"][1:], 16)), atol=0.01), "the legend names the CoM's colour"
    assert int(colours["com"][1:], 16) in COM_PALETTE
    visuals = page.evaluate("""() => Object.values(viewer.scene_tree.children.meshcat.children.robot
        .children.visuals.children).map(n => n.children['<object>'].object.material.color.toArray())""")
    distances = [float(np.linalg.norm(com - np.array(v))) for v in visuals]
    assert min(distances) > 0.3, f"the CoM's colour is close to a link's: {min(distances)}"
    # The tests' 640 px window is narrow: the legend starts folded (it would hide the robot),
    # a click on its summary unfolds it; a wide window shows it unfolded.
    assert not page.is_visible("#redundo-legend") and page.is_visible("#redundo-key summary")
    page.click("#redundo-key summary")
    assert page.is_visible("#redundo-legend")
    page.set_viewport_size({"width": 1280, "height": 720})
    page.reload()
    page.wait_for_function("window.redundo !== undefined && window.redundo.ready === true")
    assert page.is_visible("#redundo-legend")
    page.close()


@pytest.mark.slow  # a browser session
def test_camera_views(crawl_page, context):
    url, _ = crawl_page
    page = open_page(context, url)
    assert page.evaluate("() => window.redundo.meta.view") == "oblique", "3D robots start oblique"
    for view in ("side", "top", "oblique"):
        position = page.evaluate("(v) => { window.redundo.setView(v); "
                                 "return viewer.camera.position.toArray(); }", view)
        target = page.evaluate("() => viewer.controls.target.toArray()")
        offset = np.array(position) - np.array(target)  # three.js: (x, z, -y) of the world
        world = np.array([offset[0], -offset[2], offset[1]])
        world /= np.linalg.norm(world)
        if view == "side":
            assert world[1] < -0.95, world
        elif view == "top":
            assert world[2] > 0.95, world
        else:
            assert world[0] > 0.3 and world[1] < -0.3 and world[2] > 0.3, world
    page.close()


def test_planar_robot_is_seen_from_its_side(biped, tmp_path):
    page = export_html(biped, step_prep(biped, steps=5), tmp_path / "side.html").read_text()
    meta = json.loads(re.search(r'id="redundo-meta">(.*?)</script>', page, re.S).group(1))
    assert meta["view"] == "side"


def test_default_duration_is_under_a_minute():
    assert default_rate(range(0, 61)) == 30.0
    long = range(0, 3270)
    assert (3269 / default_rate(long)) == pytest.approx(LONGEST_DEFAULT_DURATION)


def test_each_mesh_is_embedded_once(solo12, tmp_path):
    """Solo-12's four feet are one STL: its vertices are in the page once."""
    from redundo.viewer.visuals import RobotVisuals

    visuals = RobotVisuals(solo12)
    feet = [v for v in visuals.visual_meshes if "FOOT" in v.node.upper()]
    assert len(feet) == 4 and len({v.mesh for v in feet}) == 1
    log = step_prep(solo12, steps=3)
    page = export_html(solo12, log, tmp_path / "solo.html", visuals=visuals).read_text()
    foot = visuals.meshes[feet[0].mesh]
    encoded = base64.b64encode(foot.vertices.astype("<f4").tobytes()).decode()
    assert page.count(encoded) == 1
