"""The law's torque family, |tau_j| <= e_j on one sole (redundo.objective.torque), measured.

- tau(q) on one sole and its Jacobian (redundo.physics.single_support) against central
  differences on the configuration manifold, at random admissible configurations
  (hypothesis: the Jacobian is the derivative everywhere), on the planar biped and TALOS;
- the family's rows and their Jacobian likewise; tau(q) equals the force QP's torques when
  the CoM is over the sole (two computations of one thing); no rows on several feet or on a
  point foot; off by default, on with the spec's ``[statics] torque_limits``;
- the scenario where it changes the posture: the paper's climb-step on a biped whose legs
  are twice as heavy, with the default biped's actuators (49.05 N m): the largest torque
  ratio is > 1 without the family and <= 1 with it, the run statically stable both ways.

(Its compiled twin is held equal to it in tests/test_engine.py.)
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from helpers import central_difference
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from redundo.errors import SpecError
from redundo.law.parameters import Target
from redundo.model.biped import BipedParameters, write_biped
from redundo.model.robot import Robot, load_robot
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.objective import JointTorques, default_objective
from redundo.objective.support import support_from_feet
from redundo.physics.single_support import single_support_torques
from redundo.physics.statics import Statics
from redundo.scenarios import climb_step, step_prep

SETTINGS = settings(deadline=None, max_examples=25,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def admissible(robot: Robot, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """A configuration with every joint in its sector (fractions *u*) and the base moved by *v*."""
    q = stance(robot).copy()
    n = len(robot.actuated_q)
    q[robot.actuated_q] = robot.joint_lower + u[:n] * (robot.joint_upper - robot.joint_lower)
    tangent = np.zeros(robot.nv)
    tangent[:robot.base_nv] = v[:robot.base_nv]
    return np.array(pin.integrate(robot.model, q, tangent))


def one_sole(robot: Robot, q: np.ndarray, foot: str) -> Target:
    state = compute_state(robot, q)
    region = support_from_feet(robot.spec, state.feet_position, (foot,),
                               None if robot.planar else state.feet_rotation)
    return Target(state.task.copy(), region)


# ------------------------------------------------------------------ Jacobians
@SETTINGS
@given(u=arrays(float, 12, elements=st.floats(0.02, 0.98)), v=arrays(float, 6, elements=st.floats(-0.2, 0.2)),
       foot=st.sampled_from(["left", "right"]))
def test_single_support_torque_jacobian_is_its_derivative(biped, talos, u, v, foot):
    for robot in (biped, talos):
        q = admissible(robot, u, v)
        torques = single_support_torques(robot, q, foot)
        numeric = central_difference(robot, q, lambda x, r=robot: single_support_torques(r, x, foot).torques)
        error = np.max(np.abs(torques.jacobian - numeric))
        scale = max(1.0, float(np.max(np.abs(numeric))))
        assert error <= 1e-6 * scale, f"{robot.model.name}: |J - FD| = {error:.3e} (scale {scale:.3g})"


@SETTINGS
@given(u=arrays(float, 12, elements=st.floats(0.02, 0.98)), v=arrays(float, 6, elements=st.floats(-0.2, 0.2)))
def test_the_torque_rows_jacobian_is_their_derivative(biped, talos, u, v):
    for robot in (biped, talos):
        family = JointTorques.of(robot)
        q = admissible(robot, u, v)
        target = one_sole(robot, q, "left")
        values, jacobian = family.evaluate(compute_state(robot, q), target)
        assert values.shape == (2 * len(robot.actuated_v),)
        def values_at(x, r=robot, f=family, t=target):
            return f.evaluate(compute_state(r, x), t)[0]

        numeric = central_difference(robot, q, values_at)
        assert np.max(np.abs(jacobian - numeric)) <= 1e-6 * max(1.0, float(np.max(np.abs(numeric))))


def test_the_torques_on_one_sole_are_the_force_qps(biped):
    """The CoM over the left sole (the end of step-prep): the determined wrench's torques
    (RNEA with the sole's wrench) and the force QP's (its corners' forces) are one thing."""
    q = np.array(step_prep(biped).final["q"])
    ours = single_support_torques(biped, q, "left")
    qp = Statics(biped).at(q, ("left",))
    assert qp.equilibrium
    assert ours.torques == pytest.approx(qp.torques, abs=1e-6)
    data = biped.model.createData()
    pin.forwardKinematics(biped.model, data, q)
    parent = biped.model.frames[biped.feet_frames[0]].parentJoint
    world = data.oMi[parent].rotation @ ours.wrench[:3]  # the wrench is in the parent joint's frame
    assert world == pytest.approx([0.0, 0.0, biped.total_mass * 9.81], abs=1e-6), "f = m g, upward"


def test_no_rows_on_several_feet_or_a_point_foot(biped, solo12):
    q = stance(biped)
    state = compute_state(biped, q)
    both = Target(state.task.copy(), support_from_feet(biped.spec, state.feet_position, ("left", "right")))
    values, jacobian = JointTorques.of(biped).evaluate(state, both)
    assert values.shape == (0,) and jacobian.shape == (0, biped.nv)
    point = Target(np.zeros(solo12.task_size), support_from_feet(solo12.spec, np.zeros((4, 3)), ("FL",)))
    assert JointTorques.of(solo12).foot(point) is None, "a point foot holds no posture alone"


def test_off_by_default_on_with_the_spec_key(biped):
    assert not any(isinstance(c, JointTorques) for c in default_objective(biped).constraints)
    on = Robot.load(biped.urdf_path, dataclasses.replace(biped.spec, torque_limits=True))
    family = [c for c in default_objective(on).constraints if isinstance(c, JointTorques)]
    assert len(family) == 1 and family[0].effort == pytest.approx(np.full(6, 49.05))


def test_a_robot_without_effort_limits_is_refused(biped):
    with pytest.raises(SpecError, match=r"\[efforts\]"):
        JointTorques(biped, np.array([49.05, np.nan, 49.05, 49.05, 49.05, 49.05]))


# ------------------------------------------------------------------ the posture it changes
@pytest.fixture(scope="module")
def heavy_legs(tmp_path_factory) -> tuple[Robot, Robot]:
    """The biped with legs twice as heavy (2 kg links, 16 kg in all) and the default biped's
    actuators, 49.05 N m (effort_lever 2 x 10 / 16), without and with the torque family."""
    params = BipedParameters(link_mass=2.0, effort_lever=1.25)
    urdf, _ = write_biped(params, tmp_path_factory.mktemp("heavy"), "heavy")
    robot = load_robot(urdf)
    assert robot.model.effortLimit[robot.actuated_v] == pytest.approx(np.full(6, 49.05))
    return robot, Robot.load(urdf, dataclasses.replace(robot.spec, torque_limits=True))


@pytest.mark.slow
def test_the_torque_family_keeps_heavy_legs_within_their_limits(heavy_legs):
    off, on = (climb_step(robot) for robot in heavy_legs)
    ratio_off, ratio_on = off["torque_ratio"].max(), on["torque_ratio"].max()
    assert ratio_off > 1.05, f"without the family the stance knee needs {ratio_off:.3f} of its limit"
    assert ratio_on <= 1.0, f"with it, {ratio_on:.3f}"
    for log in (off, on):
        assert log.header["verdict"]["stable"] and log["equilibrium"].all()
        assert log.header["complete"]
    assert "torque" in on.steps[0]["penalty"] and "torque" not in off.steps[0]["penalty"]
    worst = int(np.argmax(off["torque_ratio"]))
    assert np.max(np.abs(off["q"][worst] - on["q"][worst])) > 0.05, "the family changed the posture"


@settings(deadline=None, max_examples=200)
@given(n=st.integers(1, 6), k=st.integers(1, 20), seed=st.integers(0, 2**32 - 1))
def test_the_compiled_twins_square_solve_is_numpys(n, k, seed):
    """The kernel's small solve (partial pivoting, in place) gives numpy.linalg.solve's answer
    on any well-conditioned square system (B_b of a sole is one: 3 x 3 planar, 6 x 6 in 3D)."""
    from redundo.law.kernel.torque import _solve_square

    rng = np.random.default_rng(seed)
    M = rng.standard_normal((n, n))
    if np.linalg.cond(M) > 1e6:
        M += 10.0 * np.eye(n)  # keep to the well-conditioned: the comparison is of rounding
    R = rng.standard_normal((n, k))
    expected = np.linalg.solve(M, R)
    work, out = M.copy(), R.copy()
    _solve_square(work, out)
    scale = np.linalg.cond(M) * max(1.0, float(np.max(np.abs(expected))))
    assert np.max(np.abs(out - expected)) <= 1e-14 * scale
