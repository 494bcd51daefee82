"""The static equilibrium of every logged step (redundo.physics.statics), measured.

- the force QP against cases solvable by hand: one sole carries the whole weight, m g, at
  the CoM's ground projection; two (or four) feet placed symmetrically about the CoM carry a
  half (a quarter) each, straight up;
- the torques against Pinocchio's RNEA at zero velocity and acceleration with the QP's
  contact forces as external forces (an independent computation of tau = g - J^T f);
- friction where it matters: step-prep on a 15 degree slope has a static equilibrium at
  every step with mu = 0.5 and none with mu below tan 15 = 0.268, which the verdict, the
  summary and the exit status say (naming the step and the sample); level coplanar soles use
  no friction; on the default climb-step the force QP finds an equilibrium at every step;
- the solver's status is read (an infeasible QP is no equilibrium, never a force), the
  backend is the user's (DAQP gives ProxSuite's forces), bad settings are refused.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from redundo.cli import main
from redundo.errors import InputError, SpecError
from redundo.model.robot import Robot
from redundo.model.spec import parse_spec
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.model.task import contact_points
from redundo.model.terrain import Terrain
from redundo.physics.efforts import effort_limits
from redundo.physics.statics import Statics, StaticsParameters, StaticsResult
from redundo.scenarios import climb_step, step_prep
from redundo.summary import summarise

SLOPE = math.radians(15.0)


@pytest.fixture(scope="module")
def biped_on_one_sole(biped: Robot) -> np.ndarray:
    """The end of step-prep: the CoM over the left sole."""
    log = step_prep(biped)
    assert log.final["com_margin"] > 0.01
    return np.array(log.final["q"])


def rnea_torques(robot: Robot, q: np.ndarray, result: StaticsResult) -> np.ndarray:
    """tau = RNEA(q, 0, 0, f_ext): each contact point's force, on its foot's parent joint, in
    that joint's frame (Pinocchio's convention for external forces)."""
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    assert result.points is not None
    for foot, p, f in zip(result.points.foot, result.points.position, result.point_forces, strict=True):
        joint = model.frames[robot.feet_frames[foot]].parentJoint
        placement = data.oMi[joint]
        local = placement.rotation.T @ f
        moment = placement.rotation.T @ np.cross(p - placement.translation, f)
        fext[joint] = fext[joint] + pin.Force(local, moment)
    return np.array(pin.rnea(model, data, q, np.zeros(robot.nv), np.zeros(robot.nv), fext))


# ------------------------------------------------------------------ hand-solvable cases
def test_one_sole_carries_the_whole_weight_at_the_com_projection(biped, biped_on_one_sole):
    q = biped_on_one_sole
    result = Statics(biped).at(q, ("left",))
    weight = biped.total_mass * 9.81
    com = compute_state(biped, q).com
    assert result.equilibrium, result.status
    assert result.forces[0] == pytest.approx([0.0, 0.0, weight], abs=1e-6 * weight)
    assert np.all(result.forces[1] == 0.0), "the right foot is not a contact"
    assert result.cop[0] == pytest.approx(com[0], abs=1e-8), "the CoP is the CoM's ground projection"
    assert result.friction_use == pytest.approx(0.0, abs=1e-6)


def test_a_humanoid_sole_carries_it_too(talos):
    """TALOS on its left sole (rectangle: four corners, six wrench components)."""
    log = step_prep(talos, steps=600)
    q = np.array(log.final["q"])
    assert log.final["com_margin"] > 0
    result = Statics(talos).at(q, ("left",))
    weight = talos.total_mass * 9.81
    com = compute_state(talos, q).com
    assert result.equilibrium, result.status
    assert result.forces[0] == pytest.approx([0.0, 0.0, weight], abs=1e-6 * weight)
    assert result.cop[:2] == pytest.approx(com[:2], abs=1e-8)


def mirrored_biped(biped: Robot) -> np.ndarray:
    """The biped with its legs mirror images of each other about x = 0, chassis level: a
    configuration symmetric about the CoM's vertical (joint sectors do not matter to statics)."""
    q = np.zeros(biped.nq)
    left = np.array([-0.6, 1.2, -0.6])
    q[biped.actuated_q] = np.concatenate([left, -left])
    feet = compute_state(biped, q).feet_position
    q[1] -= feet[:, 2].mean()
    return q


def test_two_symmetric_feet_carry_half_each(biped):
    q = mirrored_biped(biped)
    state = compute_state(biped, q)
    assert state.feet_position[0, 0] == pytest.approx(-state.feet_position[1, 0])
    assert state.com[0] == pytest.approx(0.0, abs=1e-12)
    result = Statics(biped).at(q, ("left", "right"))
    half = biped.total_mass * 9.81 / 2
    assert result.equilibrium, result.status
    for foot in range(2):
        assert result.forces[foot] == pytest.approx([0.0, 0.0, half], abs=1e-6 * half)
    left, right = np.split(result.torques, 2)
    assert left == pytest.approx(-right, abs=1e-6), "mirrored legs, mirrored torques"
    assert result.friction_use == pytest.approx(0.0, abs=1e-6)


def test_four_symmetric_point_feet_carry_a_quarter_each(solo12):
    q = stance(solo12, tilt=0.0)
    com = compute_state(solo12, q).com
    assert com[:2] == pytest.approx([0.0, 0.0], abs=1e-6)
    result = Statics(solo12).at(q, solo12.spec.foot_names)
    quarter = solo12.total_mass * 9.81 / 4
    assert result.equilibrium, result.status
    assert result.forces == pytest.approx(np.tile([0.0, 0.0, quarter], (4, 1)), abs=1e-5 * quarter)


def test_torques_equal_rnea_at_zero_velocity_with_the_contact_forces(biped, biped_on_one_sole, solo12, talos):
    cases = [(biped, biped_on_one_sole, ("left",)), (biped, stance(biped), ("left", "right")),
             (solo12, stance(solo12), solo12.spec.foot_names),
             (talos, stance(talos, tilt=0.0), talos.spec.foot_names)]
    for objective in ("force", "effort"):
        for robot, q, contacts in cases:
            result = Statics(robot, parameters=StaticsParameters(objective=objective)).at(q, contacts)
            assert result.equilibrium, (robot.model.name, result.status)
            tau = rnea_torques(robot, q, result)
            scale = robot.total_mass * 9.81
            assert np.max(np.abs(tau[:robot.base_nv])) < 1e-6 * scale, "the base is in equilibrium"
            assert np.max(np.abs(tau[robot.base_nv:] - result.torques)) < 1e-9 * scale, robot.model.name


def test_the_effort_objective_lowers_the_torques_it_minimises(biped, talos):
    """objective="effort" minimises sum (tau_j / e_j)^2 over the equilibrium forces: never above
    the least forces' (strictly below where the feet can share the load otherwise); it may
    squeeze the ground to do so, which the least forces never do on level soles."""
    for robot in (biped, talos):
        q = stance(robot)
        force = Statics(robot).at(q, robot.spec.foot_names)
        effort = Statics(robot, parameters=StaticsParameters(objective="effort")).at(q, robot.spec.foot_names)
        assert force.equilibrium and effort.equilibrium
        cost = [float(np.sum((r.torques / effort_limits(robot)) ** 2)) for r in (force, effort)]
        assert cost[1] < cost[0], (robot.model.name, cost)
        assert force.friction_use < 1e-6 < effort.friction_use


# ------------------------------------------------------------------ friction where it matters
@pytest.mark.parametrize("robot_name", ["biped", "solo12"])
def test_step_prep_on_a_slope_needs_friction(request, robot_name):
    robot = request.getfixturevalue(robot_name)
    slope = Terrain.inclined(SLOPE)
    held = step_prep(robot, terrain=slope, statics=StaticsParameters(friction=0.5))
    assert held.header["terrain"]["slope"] == pytest.approx(SLOPE)
    assert held.header["verdict"]["equilibrium"] and held.header["verdict"]["stable"]
    assert held["equilibrium"].all(), "mu = 0.5 > tan 15: an equilibrium at every step"
    assert held["friction_use"].max() > 0.3, "the slope does take friction"
    q0 = np.array(held.steps[0]["q"])
    feet = contact_points(robot, compute_state(robot, q0).feet_position)  # Solo's: a ball's radius below
    assert feet[:, 2] == pytest.approx(np.tan(SLOPE) * feet[:, 0], abs=1e-9), "the feet stand on the slope"
    slipping = step_prep(robot, terrain=slope, statics=StaticsParameters(friction=0.25))
    verdict = slipping.header["verdict"]
    assert not verdict["stable"] and not verdict["equilibrium"]
    assert verdict["steps_outside"] == 0, "the CoM stays over the soles: friction alone fails"
    assert verdict["no_equilibrium"]["k"] == 0 and verdict["no_equilibrium"]["i"] == 0
    assert "PRIMAL_INFEASIBLE" in verdict["no_equilibrium"]["reason"]
    assert not slipping["equilibrium"].any()
    assert np.all(slipping["contact_forces"] == 0.0), "no force is made up"
    text = summarise(slipping)
    assert "no static equilibrium at k = 0 (sample 0" in text and "NOT statically stable" in text


def test_the_friction_threshold_is_tan_15_degrees(biped):
    """Just above tan 15 = 0.2679 the planar cone (exact) holds the robot; just below it does not."""
    q = step_prep_start(biped)
    statics = {mu: Statics(biped, Terrain.inclined(SLOPE), StaticsParameters(friction=mu))
               for mu in (0.27, 0.265)}
    assert statics[0.27].at(q, ("left", "right")).equilibrium
    assert not statics[0.265].at(q, ("left", "right")).equilibrium


def step_prep_start(robot: Robot) -> np.ndarray:
    from redundo.scenarios.step_prep import stance_on

    return stance_on(robot, Terrain.inclined(SLOPE))


def test_slope_no_equilibrium_exits_3_and_says_so(tmp_path, capsys):
    out = tmp_path / "slope.json"
    rc = main(["simulate", "step-prep", "--slope", "15", "--friction", "0.25", "--steps", "40",
               "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 3
    assert "no static equilibrium at k = 0 (sample 0, phase 'step-prep')" in text
    assert main(["simulate", "step-prep", "--slope", "15", "--friction", "0.5", "--steps", "40"]) == 0


def test_level_coplanar_soles_use_no_friction(biped, solo12):
    """None at a stance (the soles exactly coplanar); next to none while step-prep's feet are
    tracked to a few micrometres (soles a few micrometres apart in height take a horizontal
    force of a fraction of a millinewton: 2.8e-4 of the cone on the biped)."""
    for robot in (biped, solo12):
        result = Statics(robot).at(stance(robot), robot.spec.foot_names)
        assert result.equilibrium and result.friction_use < 1e-6, robot.model.name
        log = step_prep(robot, steps=100)
        assert log["equilibrium"].all()
        assert log["friction_use"].max() < 1e-3, robot.model.name


@pytest.mark.slow  # a whole scenario run
def test_the_default_climb_step_has_an_equilibrium_at_every_step(biped):
    log = climb_step(biped)
    assert log.header["statics"]["friction"] == 0.5  # the default mu
    equilibrium = log["equilibrium"]
    assert len(equilibrium) == log.header["steps_run"], "every step is logged and checked"
    missing = [s["k"] for s, e in zip(log.steps, equilibrium, strict=True) if not e]
    assert not missing, f"no static equilibrium at steps {missing[:5]}"
    assert {s["i"] for s in log.steps} == set(range(log.header["parameters"]["samples"]))
    assert log.header["verdict"]["equilibrium"] and log.header["verdict"]["stable"]
    ratio = log["torque_ratio"]
    assert 0 < ratio.max() < 1, f"largest torque ratio {ratio.max():.3f}"
    assert log.header["extremes"]["torque_ratio"]["value"] == pytest.approx(ratio.max())


# ------------------------------------------------------------------ the solver
def test_an_infeasible_qp_is_no_equilibrium_with_the_solvers_status(solo12):
    """One point foot holds no posture (it transmits no moment)."""
    result = Statics(solo12).at(stance(solo12), ("FL",))
    assert not result.equilibrium
    assert "proxqp" in result.status and "PROXQP_" in result.status
    assert result.torque_ratio == 0.0 and np.all(result.forces == 0) and np.all(result.torques == 0)


def test_the_backend_is_the_users(biped, biped_on_one_sole):
    pytest.importorskip("daqp")
    q = stance(biped)
    ours = Statics(biped).at(q, ("left", "right"))
    theirs = Statics(biped, parameters=StaticsParameters(solver="daqp")).at(q, ("left", "right"))
    assert theirs.equilibrium and theirs.status == "solved"
    assert theirs.forces == pytest.approx(ours.forces, abs=1e-6)
    slipping = Statics(biped, Terrain.inclined(SLOPE), StaticsParameters(friction=0.1, solver="daqp"))
    result = slipping.at(biped_on_one_sole, ("left",))
    assert not result.equilibrium and "daqp" in result.status


@pytest.mark.parametrize("kwargs,message", [
    (dict(solver="nosuchsolver"), "installed qpsolvers backends"),
    (dict(friction=-0.1), "friction = -0.1"),
    (dict(faces=2), "faces = 2"),
    (dict(objective="torque"), "valid: ['force', 'effort']"),
])
def test_bad_statics_settings_are_refused(kwargs, message):
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")):
        StaticsParameters(**kwargs)


def test_bad_spec_statics_are_refused(biped):
    base = {"format": 1, "base": "planar", "chassis_frame": "chassis",
            "feet": [{"name": "left", "frame": "left_foot", "sole": "point"}],
            "legs": [{"name": "left", "foot": "left", "joints": ["left_joint1"]}],
            "ranges": {"tilt": [-0.1, 0.1], "height": [0.1, 0.2], "incidence": [0.5, 2.5]}}
    with pytest.raises(SpecError, match="statics.friction = -1"):
        parse_spec({**base, "statics": {"friction": -1}})
    with pytest.raises(SpecError, match="statics.torque_limits = 'yes'"):
        parse_spec({**base, "statics": {"torque_limits": "yes"}})
    with pytest.raises(SpecError, match=r"unknown key\(s\) \['mu'\]"):
        parse_spec({**base, "statics": {"mu": 0.3}})
    with pytest.raises(SpecError, match="efforts.left_joint1 = 0"):
        parse_spec({**base, "efforts": {"left_joint1": 0}})
    spec = parse_spec({**base, "efforts": {"no_such_joint": 3.0}})
    robot = Robot.load(biped.urdf_path, spec)
    with pytest.raises(SpecError, match="efforts.no_such_joint: not an actuated joint"):
        effort_limits(robot)


def test_the_bundled_robots_effort_limits(biped, solo12, talos):
    assert effort_limits(biped) == pytest.approx(np.full(6, 2 * 10.0 * 9.81 * 0.25))  # 2 M g l
    assert effort_limits(solo12) == pytest.approx(np.full(12, 2.5))  # the spec's, not the URDF's 1000
    assert np.array(solo12.model.effortLimit)[solo12.actuated_v] == pytest.approx(np.full(12, 1000.0))
    assert effort_limits(talos) == pytest.approx(np.array(talos.model.effortLimit)[talos.actuated_v])
    assert set(effort_limits(talos)) == {100.0, 160.0, 300.0}
