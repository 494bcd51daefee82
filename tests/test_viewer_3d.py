"""The viewer on a 3D robot (issue 7): Solo-12's crawl in Debian's chromium, no mocks.

The exported page of a short crawl is opened from disk and its scene compared with the
run log at chosen frames (every link visual, the CoM and its projection on the ground,
the feet targets, the support polygon of the contact feet, its height and colour): one
frame while the polygon shrinks towards the next support triangle, one during a swing
over the triangle; and a run whose CoM projection starts outside the triangle (red)
and ends inside it (green).
"""

from __future__ import annotations

import numpy as np
import pytest
from viewer_browser import browser as chromium
from viewer_browser import check_frame, expected_of_step, open_page

from redundo.gait.schedule import GaitParameters
from redundo.io.runlog import RunLog
from redundo.law.controller import Controller
from redundo.law.parameters import LawParameters, Target
from redundo.model.robot import Robot
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.objective.support import support_from_feet
from redundo.scenarios import crawl
from redundo.simulation import Recorder, Sample, Stopping, run_inner_loop
from redundo.simulation.header import header_of
from redundo.viewer import export_html

pytestmark = pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated:DeprecationWarning")
RATE = 30.0


@pytest.fixture(scope="module")
def context(tmp_path_factory: pytest.TempPathFactory):
    with chromium(tmp_path_factory.mktemp("chromium_profile_3d")) as ctx:
        yield ctx


@pytest.fixture(scope="module")
def crawl_log(solo12: Robot) -> RunLog:
    gait = GaitParameters(samples_settle=2, samples_transfer=8, samples_swing=6, iterations=4)
    return crawl(solo12, cycles=1, gait=gait, steps=300)


def _check(context, robot: Robot, log: RunLog, path, frames: list[int]) -> None:
    page = open_page(context, export_html(robot, log, path, rate=RATE).as_uri())
    for n in frames:
        step = log.steps[n]
        problems = check_frame(page, expected_of_step(robot, step), step["k"] / RATE)
        assert not problems, f"step {n} (k = {step['k']}, {step['phase']}):\n" + "\n".join(problems)
    assert not page.errors, page.errors
    assert not context.refused, f"the page fetched from the network: {context.refused}"
    page.close()


@pytest.mark.slow  # a browser session
def test_crawl_scene_shows_the_support_polygons(solo12, crawl_log, context, tmp_path):
    steps = crawl_log.steps
    unload = next(n for n, s in enumerate(steps) if s["phase"] == "unload-FL" and s["i"] > 0)
    # Frames inside a sample (not its first step): a support region that changes with the
    # sample flips its visibility at the sample's first step, whose key time three.js holds
    # in single precision, a hair after the step's own time.
    shrinking = unload + 4 * 3 + 2  # a few samples into the transfer: between four feet and three
    swing = next(n for n, s in enumerate(steps) if s["phase"] == "swing-FL") + 10
    for n in (shrinking, swing):
        support = steps[n]["support"]
        assert support == steps[n - 1]["support"], f"step {n} is a sample's first"
        assert support["kind"] == "polygon" and len(support["contacts"]) == 3
    four = support_from_feet(solo12.spec, np.array(steps[shrinking]["feet_target"]).reshape(4, 3),
                             solo12.spec.foot_names)
    assert len(steps[shrinking]["support"]["vertices"]) > 3, "the shrinking polygon is no triangle yet"
    assert four.area > 0 and steps[swing]["com_margin"] > 0
    _check(context, solo12, crawl_log, tmp_path / "crawl.html", [shrinking, swing, len(steps) - 1])


@pytest.mark.slow  # a browser session
def test_com_projection_outside_then_inside_the_triangle(solo12, context, tmp_path):
    """The base shifted 3 cm towards the front left foot with the feet kept where they
    stood: the CoM projection starts outside the triangle of the three other feet."""
    q = stance(solo12, tilt=0.0)
    feet = compute_state(solo12, q)
    shifted = q.copy()
    shifted[:2] += 0.03
    triangle = support_from_feet(solo12.spec, feet.feet_position, ["FR", "HL", "HR"])
    controller = Controller(solo12)
    controller.reset(shifted)
    recorder = Recorder(controller.terms)
    run_inner_loop(controller, Target(feet.task.copy(), triangle), Stopping(max_steps=60), recorder,
                   Sample(0, 0.0, "shift"))
    log = recorder.log(header_of(solo12, "viewer-3d", "qp", LawParameters(), {}))
    margins = [s["com_margin"] for s in log.steps]
    assert margins[0] < -0.02 and margins[-1] > 0, (margins[0], margins[-1])
    _check(context, solo12, log, tmp_path / "outside.html", [0, len(log.steps) - 1])
