"""One engine: every scenario runs the same on the compiled law and on its reference.

Every run of redundo goes through :class:`redundo.law.controller.Controller` (the compiled
law); :class:`redundo.law.reference.RedundancyLaw` is its oracle, driven through the same
runner (``engine="reference"``). These tests hold the two equal

1. over whole runs of every scenario (step-prep, climb-step, walk, the crawl, the
   disturbance, a feet file, massless legs, plan tracking) on the paper's biped, a
   four-link variant, Solo-12 and TALOS's legs: the same statuses at every inner step and
   every configuration within 1e-9 (they sum in different orders: ~1e-15 per step);
2. per step from the same state, where hard bounds are active (ProxSuite solves those
   steps to its tolerance, so two whole runs may part by more than rounding): both laws
   reset at each logged configuration of a run and stepped towards its target give the
   same status and q_next within 1e-12;
3. family by family: each compiled constraint family's V and grad V against the
   reference's, at random configurations (terrain on level and inclined ground, chassis-only
   CoM, tracking, joint torques on one sole included).

The torque family (spec ``[statics] torque_limits``) is held equal in whole runs too:
step-prep on the biped and TALOS, a climb-step on a biped with heavy legs.
"""

from __future__ import annotations

import dataclasses
from dataclasses import replace
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from redundo.gait.schedule import GaitParameters, climb_step_trajectory
from redundo.io.runlog import RunLog
from redundo.law.controller import Controller
from redundo.law.parameters import Target
from redundo.law.reference import ReferenceController
from redundo.model.biped import BipedParameters, write_biped
from redundo.model.robot import Robot, load_robot
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.model.terrain import Terrain
from redundo.objective import (
    CenterOfMassInSupport,
    ChassisCenterOfMassInSupport,
    JointTorques,
    Objective,
    PostureTracking,
    TerrainClearance,
    gait_objective,
    tracking_objective,
)
from redundo.objective.support import Interval, Polygon, support_from_feet
from redundo.planner.setup import end_of_sample, run_online, scenario_setup
from redundo.scenarios import climb_step, crawl, disturbance, feet_file, step_prep, walk
from redundo.scenarios.gait_scenarios import start_feet, with_velocity_bound
from redundo.simulation.trajectory import samples_of

SHORT = GaitParameters(samples_settle=3, samples_transfer=20, samples_swing=15)
"""Short phases: every phase of a gait, a few hundred inner steps."""


TIE = {"ok", "bound_active"}
"""The statuses of a step met by a step bound with equality: shortened by alpha = 1 (to
rounding) is "bound_active", not shortened "ok"; which one the last bit decides."""


def assert_same_run(compiled: RunLog, reference: RunLog, what: str, atol: float = 1e-9) -> None:
    """The same statuses and, to *atol*, the same configurations, margins, feet errors and
    penalties. A status may differ only at a tie (:data:`TIE`): the two steps then are the
    same to 1e-12 (a step really shortened in one run and not in the other differs by far
    more)."""
    assert len(compiled) == len(reference), f"{what}: {len(compiled)} vs {len(reference)} steps"
    ours, theirs = compiled.column("status"), reference.column("status")
    dq_ours, dq_theirs = np.diff(compiled["q"], axis=0), np.diff(reference["q"], axis=0)
    for k, (a, b) in enumerate(zip(ours, theirs, strict=True)):
        if a == b:
            continue
        tie = {a, b} == TIE and k < len(dq_ours) and np.max(np.abs(dq_ours[k] - dq_theirs[k])) <= 1e-12
        assert tie, f"{what}: statuses differ at step {k}: {a} vs {b}"
    gap = np.abs(compiled["q"] - reference["q"]).max(axis=1)
    worst = int(np.argmax(gap))
    assert gap[worst] <= atol, f"{what}: |q - reference| = {gap[worst]:.3e} at step {worst} > {atol:g}"
    for key in ("com_margin", "feet_error", "penalty.total"):
        a, b = compiled[key], reference[key]
        scale = max(1.0, float(np.max(np.abs(b))))
        assert np.max(np.abs(a - b)) <= 1e-7 * scale, f"{what}: {key} differs"


def both(run: Any, *args: Any, **kwargs: Any) -> tuple[RunLog, RunLog]:
    return run(*args, engine="compiled", **kwargs), run(*args, engine="reference", **kwargs)


# ---------------------------------------------------------------- 1. whole runs
@pytest.mark.slow  # whole scenario runs
@pytest.mark.parametrize("robot_name", ["biped", "four_link_biped", "solo12", "talos"])
@pytest.mark.parametrize("solver", ["qp", "law"])
def test_step_prep_is_the_same_on_both_laws(request, robot_name, solver):
    robot = request.getfixturevalue(robot_name)
    compiled, reference = both(step_prep, robot, solver=solver, steps=400)
    assert_same_run(compiled, reference, f"step-prep on {robot_name}, {solver}")


@pytest.mark.slow  # whole scenario runs
def test_climb_step_is_the_same_on_both_laws(biped):
    compiled, reference = both(climb_step, biped, gait=SHORT)
    statuses = set(compiled.column("status"))
    assert {"ok", "bound_active"} <= statuses, statuses  # the joints' velocity bounds do bind
    assert_same_run(compiled, reference, "climb-step")


@pytest.mark.slow
def test_walk_is_the_same_on_both_laws(four_link_biped):
    compiled, reference = both(walk, four_link_biped, gait=SHORT, strides=1)
    assert_same_run(compiled, reference, "walk, four links per leg")


@pytest.mark.slow
def test_crawl_is_the_same_on_both_laws(solo12):
    compiled, reference = both(crawl, solo12, gait=SHORT, cycles=1)
    assert_same_run(compiled, reference, "crawl on Solo-12")


@pytest.mark.slow
def test_disturbance_is_the_same_on_both_laws(biped):
    """The payload appears in the model mid-run: both laws learn of it the same way."""
    compiled, reference = both(disturbance, biped, gait=SHORT, payload=4.0, hold_samples=20)
    assert compiled.header["recovery"]["lowest_margin"] < 0  # the payload did push the CoM out
    assert_same_run(compiled, reference, "disturbance, 4 kg")


@pytest.mark.slow
def test_massless_legs_and_a_feet_file_are_the_same_on_both_laws(biped, tmp_path):
    compiled, reference = both(climb_step, biped, gait=SHORT, massless_legs=True)
    assert_same_run(compiled, reference, "climb-step, massless legs")
    assert np.allclose(compiled["model_margin"], reference["model_margin"], atol=1e-9)
    path = tmp_path / "feet.csv"
    path.write_text("t,phase,contacts,stance,left_x,left_z,right_x,right_z\n"
                    "0.0,settle,left right,left right,-0.125,0.0,0.125,0.0\n"
                    + "".join(f"{0.05 * n:.2f},shift,left right,left,-0.125,0.0,0.125,0.0\n"
                              for n in range(1, 15))
                    + "".join(f"{0.7 + 0.05 * n:.2f},lift,left,left,-0.125,0.0,0.125,{0.002 * n:.3f}\n"
                              for n in range(1, 8)))
    compiled, reference = both(feet_file, biped, path=path)
    assert_same_run(compiled, reference, "feet file")


@pytest.mark.slow  # whole scenario runs
@pytest.mark.parametrize("robot_name,scenario", [("biped", "climb-step"), ("solo12", "crawl")])
def test_plan_tracking_is_the_same_on_both_laws(request, robot_name, scenario):
    """The tracking pull of a plan's configurations (here a run's own end-of-sample ones,
    moved): q - q_hat on the planar base, Pinocchio's difference on the free flyer."""
    robot = request.getfixturevalue(robot_name)
    setup = scenario_setup(robot, scenario, gait=SHORT, cycles=1)
    free = run_online(robot, setup)
    rng = np.random.default_rng(0)
    postures = [np.array(pin.integrate(robot.model, q, rng.uniform(-0.01, 0.01, robot.nv)))
                for q in end_of_sample(free.log, len(setup.trajectory))]
    runs = [run_online(robot, setup, postures=postures, tracking_weight=100.0, engine=engine).log
            for engine in ("compiled", "reference")]
    assert "tracking" in runs[0].steps[0]["penalty"]
    assert_same_run(*runs, f"{scenario} tracking on {robot_name}")


def with_torque_limits(robot: Robot) -> Robot:
    """*robot* with the spec's ``[statics] torque_limits`` on."""
    return Robot.load(robot.urdf_path, dataclasses.replace(robot.spec, torque_limits=True))


@pytest.mark.slow  # whole scenario runs
@pytest.mark.parametrize("robot_name", ["biped", "talos"])
def test_step_prep_with_the_torque_family_is_the_same_on_both_laws(request, robot_name):
    """step-prep's target is one sole (the biped's left, TALOS's left): the family has rows."""
    robot = with_torque_limits(request.getfixturevalue(robot_name))
    compiled, reference = both(step_prep, robot, steps=300)
    assert compiled.steps[-1]["penalty"]["torque"] > 0
    assert_same_run(compiled, reference, f"step-prep with torque limits on {robot_name}")


@pytest.mark.slow  # whole scenario runs
def test_a_heavy_legged_climb_with_the_torque_family_is_the_same_on_both_laws(tmp_path):
    """Legs twice as heavy, the default actuators: the family binds during the swings."""
    urdf, _ = write_biped(BipedParameters(link_mass=2.0, effort_lever=1.25), tmp_path, "heavy")
    robot = with_torque_limits(load_robot(urdf))
    compiled, reference = both(climb_step, robot, gait=SHORT)
    torque = compiled["penalty.torque"]
    assert torque.max() > 10 * torque[torque > 0].min(), "the family's rows matter somewhere"
    # A step that lands exactly on a joint's velocity bound (|dq_j| = 0.01 rad to 1e-16) is
    # "bound_active" on one law and "ok" on the other, by rounding: such ties aside, the same.
    bound = robot.velocity_limit * SHORT.dt / SHORT.iterations
    ours, theirs = compiled.column("status"), reference.column("status")
    q = compiled["q"]
    for k in [k for k, (a, b) in enumerate(zip(ours, theirs, strict=True)) if a != b]:
        assert {ours[k], theirs[k]} == {"ok", "bound_active"}, (k, ours[k], theirs[k])
        on_bound = np.max(np.abs(q[k + 1] - q[k])[robot.actuated_v] / bound)
        assert abs(on_bound - 1.0) < 1e-12, f"step {k}: statuses differ away from a bound ({on_bound!r})"
    gap = np.abs(compiled["q"] - reference["q"]).max()
    assert gap <= 1e-9, f"|q - reference| = {gap:.3e}"
    assert np.abs(compiled["penalty.total"] - reference["penalty.total"]).max() <= 1e-7 * torque.max()


# ---------------------------------------------------------------- 2. per step, bounds active
@pytest.mark.slow  # a whole scenario run
def test_every_step_of_a_bounded_run_is_the_same_from_the_same_state(biped):
    """climb-step with the joints' velocity bounds and a |dq| bound that bind often: from
    each logged configuration, both laws (fresh, no warm start) take the same step."""
    gait = SHORT
    trajectory, terrain = climb_step_trajectory(biped, start_feet(biped), gait)
    parameters = replace(with_velocity_bound(None, gait), max_step=0.004)
    log = climb_step(biped, gait=gait, parameters=parameters)
    targets = [target for target, _ in samples_of(biped, trajectory)]
    objective = gait_objective(biped, terrain)
    ours, theirs = Controller(biped, objective, parameters), ReferenceController(biped, objective, parameters)
    bound = 0
    for step in log.steps[::3]:
        target = targets[step["i"]]
        results = []
        for law in (ours, theirs):
            law.reset(np.array(step["q"]))
            results.append(law.step(target))
        a, b = results
        assert a.status is b.status, (step["k"], a.status, b.status)
        assert np.max(np.abs(a.q_next - b.q_next)) <= 1e-12, (step["k"], np.max(np.abs(a.q_next - b.q_next)))
        bound += a.status == "bound_active"
    assert bound >= 20, f"only {bound} steps with an active bound: the test would not test them"


# ---------------------------------------------------------------- 3. family by family
SETTINGS = settings(deadline=None, max_examples=25,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
STEP = Terrain(0.0, ())


def family_matches(robot: Robot, objective: Objective, q: np.ndarray, target: Target) -> None:
    reference = objective.evaluate(compute_state(robot, q), target)
    controller = Controller(robot, objective)
    assert not controller._python, "every family here is compiled"
    controller.reset(q)
    ours = controller.evaluate(target)
    # V is the weighted sum of its terms: held to its terms' tolerance (a sliver of a support
    # polygon, 6e-5 m wide, puts the CoM's term at 300 with a 1e-12 relative rounding difference)
    assert ours.total == pytest.approx(reference.total, rel=1e-11, abs=1e-12)
    for term, value in reference.terms.items():
        assert ours.terms[term] == pytest.approx(value, rel=1e-11, abs=1e-12), term
    scale = max(1.0, float(np.max(np.abs(reference.gradient))))
    assert np.max(np.abs(ours.gradient - reference.gradient)) <= 1e-11 * scale


SLIVER = 1e-4
"""[m] the narrowest random polygon held to the reference at rounding: a sliver's constraint rows
are divided by its half-width, which scales the two sums' rounding too (a fresh-clone CI drew one
whose gradient was 2e6, the two laws 5.5e-5 apart). Degenerate regions (their 5 mm band) stay in."""

@SETTINGS
@given(u=arrays(float, 6, elements=st.floats(0.02, 0.98)), lift=st.floats(-0.05, 0.15),
       edge=st.floats(-0.3, 0.3), height=st.floats(0.0, 0.3))
def test_terrain_and_chassis_com_families_equal_the_reference(biped, u, lift, edge, height):
    """Leg points above, beside and inside a step (its quadrant, its corner), the chassis-only
    CoM in a support interval."""
    q = stance(biped).copy()
    q[1] += lift
    q[biped.actuated_q] = biped.joint_lower + u * (biped.joint_upper - biped.joint_lower)
    terrain = Terrain.with_step(edge, height) if height > 0 else Terrain.flat()
    objective = Objective([TerrainClearance(biped, terrain, 0.05), ChassisCenterOfMassInSupport()],
                          gait_objective(biped, terrain).penalty, {"terrain": 0.7, "com": 1.3})
    family_matches(biped, objective, q, Target(np.zeros(biped.task_size), Interval(-0.1, 0.15)))


@SETTINGS
@given(u=arrays(float, 6, elements=st.floats(0.02, 0.98)), slope=st.floats(-0.5, 0.5))
def test_terrain_family_on_a_slope_equals_the_reference(biped, u, slope):
    q = stance(biped).copy()
    q[biped.actuated_q] = biped.joint_lower + u * (biped.joint_upper - biped.joint_lower)
    terrain = Terrain.inclined(slope)
    objective = Objective([TerrainClearance(biped, terrain, 0.05), CenterOfMassInSupport()],
                          gait_objective(biped, terrain).penalty)
    family_matches(biped, objective, q, Target(np.zeros(biped.task_size), Interval(-0.1, 0.15)))


@SETTINGS
@given(u=arrays(float, 12, elements=st.floats(0.02, 0.98)), v=arrays(float, 6, elements=st.floats(-0.1, 0.1)),
       foot=st.sampled_from([0, 1]), weight=st.floats(0.1, 10.0))
def test_torque_family_equals_the_reference(biped, talos, u, v, foot, weight):
    """tau(q) on one sole within its limits (the biped's segment soles, TALOS's rectangles):
    the kernel's elimination of the sole's wrench against the reference's."""
    for robot in (biped, talos):
        q = stance(robot).copy()
        n = len(robot.actuated_q)
        q[robot.actuated_q] = robot.joint_lower + u[:n] * (robot.joint_upper - robot.joint_lower)
        tangent = np.zeros(robot.nv)
        tangent[:robot.base_nv] = v[:robot.base_nv]
        q = np.array(pin.integrate(robot.model, q, tangent))
        state = compute_state(robot, q)
        name = robot.spec.foot_names[foot]
        region = support_from_feet(robot.spec, state.feet_position, (name,),
                                   None if robot.planar else state.feet_rotation)
        objective = Objective([JointTorques.of(robot), CenterOfMassInSupport()],
                              gait_objective(robot, STEP).penalty, {"torque": weight})
        family_matches(robot, objective, q, Target(state.task.copy(), region))


@SETTINGS
@given(v=arrays(float, 18, elements=st.floats(-0.3, 0.3)), w=arrays(float, 18, elements=st.floats(-0.2, 0.2)),
       corners=arrays(float, (4, 2), elements=st.floats(-0.3, 0.3)))
@example(v=np.zeros(18), w=np.zeros(18),  # two points 1e-8 m apart: a segment whose band had no ends
         corners=np.array([[0.0, 1e-8], [1e-8, 1e-8], [1e-8, 1e-8], [1e-8, 1e-8]]))
def test_tracking_family_equals_the_reference_on_a_free_flyer(solo12, v, w, corners):
    """r = W^1/2 (q (-) q_hat) through Pinocchio's difference and dDifference, weighted."""
    q = np.array(pin.integrate(solo12.model, stance(solo12), v))
    posture = np.array(pin.integrate(solo12.model, q, w))
    weights = np.linspace(0.5, 3.0, solo12.nv)
    objective = tracking_objective(Objective([CenterOfMassInSupport()], gait_objective(solo12, STEP).penalty),
                                   solo12, weights, 40.0)
    assert isinstance(objective.constraints[-1], PostureTracking)
    region = Polygon(corners)
    assume(region.degenerate or float(np.min(region._half)) >= SLIVER)
    family_matches(solo12, objective, q, Target(np.zeros(solo12.task_size), region, posture))
