"""The quadruped's crawl (issue 7): Solo-12, two full cycles of the wave gait.

One foot swings at a time; before each lift-off the CoM (all links) is moved into the
support triangle of the three other feet. Measured: the CoM margin at every inner step,
the feet error at the end of every sample, the advance of the body, the joints in
their sectors.
"""

from __future__ import annotations

import numpy as np
import pytest

from redundo.errors import InputError
from redundo.gait.schedule import GaitParameters, crawl_order, crawl_trajectory
from redundo.io.runlog import RunLog
from redundo.model.robot import Robot
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.objective.support import support_from_feet
from redundo.scenarios import SCENARIOS, crawl
from redundo.summary import end_of_sample_errors

CYCLES = 2


@pytest.fixture(scope="module")
def run(solo12: Robot) -> RunLog:
    return crawl(solo12, cycles=CYCLES)


def test_crawl_is_a_registered_scenario():
    assert SCENARIOS["crawl"] is crawl


@pytest.mark.slow  # a whole scenario run
def test_com_margin_is_never_negative(run):
    worst = min(run.steps, key=lambda s: s["com_margin"])
    assert worst["com_margin"] >= 0, (
        f"CoM margin {worst['com_margin']:.4g} m at k = {worst['k']} ({worst['phase']})")
    physical = min(run.steps, key=lambda s: s["support_margin"])
    assert physical["support_margin"] >= 0.02, (
        f"CoM {physical['support_margin']:.4g} m from the contact feet's edges at k = {physical['k']}")
    assert set(run.column("status")) == {"ok"}


@pytest.mark.slow  # a whole scenario run
def test_feet_are_tracked_at_the_end_of_every_sample(run):
    errors = end_of_sample_errors(run)
    worst = max(errors, key=lambda i: errors[i])
    assert errors[worst] < 1e-4, f"feet error {errors[worst]:.3g} m at the end of sample {worst}"
    assert len(errors) == run.header["parameters"]["samples"] and run.header["stationary"]


@pytest.mark.slow  # a whole scenario run
def test_one_foot_swings_at_a_time_in_the_wave_order(run, solo12):
    order = run.header["parameters"]["order"]
    assert order == ["HL", "FL", "HR", "FR"], "hind left, front left, hind right, front right"
    column = run.column("phase")
    phases = [p for n, p in enumerate(column) if n == 0 or column[n - 1] != p]  # one per run of steps
    expected = ["settle"] + [f"{kind}-{foot}" for _ in range(CYCLES) for foot in order
                             for kind in ("unload", "swing")] + ["settle", "final"]
    assert phases == expected, phases
    for step in run.steps:
        contacts = step["contacts"]
        if step["phase"].startswith("swing-"):
            assert len(contacts) == 3 and step["phase"][6:] not in contacts, (step["k"], contacts)
        else:
            assert len(contacts) == 4, (step["k"], step["phase"], contacts)


@pytest.mark.slow  # a whole scenario run
def test_com_is_in_the_next_triangle_before_each_lift_off(run, solo12):
    """At the end of each unload phase, and all through the swing that follows, the CoM is
    inside the triangle of the three feet that stay (checked here from the feet targets)."""
    checked = 0
    for n, step in enumerate(run.steps[:-1]):
        following = run.steps[n + 1]
        if step["phase"].startswith("unload-") and following["phase"].startswith("swing-"):
            foot = step["phase"][len("unload-"):]
            assert following["phase"] == f"swing-{foot}"
            targets = np.array(step["feet_target"]).reshape(4, 3)
            stay = [f for f in solo12.spec.foot_names if f != foot]
            triangle = support_from_feet(solo12.spec, targets, stay)
            margin = triangle.margin(np.array(step["com"]))
            assert margin > 0.02, f"before lifting {foot} (k = {step['k']}) the CoM is {margin:.4f} m inside"
            checked += 1
    assert checked == 4 * CYCLES


@pytest.mark.slow  # a whole scenario run
def test_the_body_advances_with_the_feet(run, solo12):
    stride = run.header["parameters"]["stride"]
    first = np.array(run.steps[0]["feet_target"]).reshape(4, 3)
    last = np.array(run.final["feet_target"]).reshape(4, 3)
    assert np.allclose(last[:, 0] - first[:, 0], CYCLES * stride), "every foot moved cycles x stride"
    assert np.allclose(last[:, 1:], first[:, 1:])
    advance = run.header["advance"]
    assert 0.9 * CYCLES * stride < advance < 1.1 * CYCLES * stride, (
        f"the chassis advanced {advance:.4f} m for {CYCLES} cycles of {stride:.4f} m")
    q = np.array(run.column("q"))[:, solo12.base_nq:]
    assert np.all(q >= solo12.joint_lower) and np.all(q <= solo12.joint_upper), "a joint left its sector"
    clearance = min(run.column("terrain_clearance"))
    assert clearance > 0.01, f"a leg {clearance:.4f} m from the ground"


def test_crawl_bad_input(biped, solo12):
    with pytest.raises(InputError, match=r"the crawl \(wave gait\) is for robots with a 3D base and at "
                                         r"least 4 feet; planar_biped has feet \['left', 'right'\] and "
                                         r"base 'planar'"):
        crawl(biped)
    start = compute_state(solo12, stance(solo12, tilt=0.0)).feet_position
    with pytest.raises(InputError, match=r"cycles = 0: must be an integer >= 1"):
        crawl_trajectory(solo12, start, 0, GaitParameters())
    with pytest.raises(InputError, match=r"crawl order \['FL', 'FL', 'HR', 'FR'\]: must name each of"):
        crawl_trajectory(solo12, start, 1, GaitParameters(), order=("FL", "FL", "HR", "FR"))
    with pytest.raises(InputError, match=r"stride = 1\.0 m: must be > 0 and shorter than the legs"):
        crawl_trajectory(solo12, start, 1, GaitParameters(stride=1.0))
    with pytest.raises(InputError, match=r"clearance = 0\.0 m: a swing must leave the ground"):
        crawl_trajectory(solo12, start, 1, GaitParameters(clearance=0.0))
    squashed = np.array(start)
    squashed[:, 1] = 0.0  # four feet in a line: lifting a hind foot leaves a segment
    with pytest.raises(InputError, match=r"the feet left standing \['FL', 'FR', 'HR'\] give a support "
                                         r"that is a segment.*no static stability"):
        crawl_order(solo12, squashed)
