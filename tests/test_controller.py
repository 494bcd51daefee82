"""The real-time controller is the law of redundo.law, step by step (real Pinocchio models).

:class:`redundo.law.controller.Controller` computes in :mod:`redundo.law.kernel` what
:class:`redundo.law.RedundancyLaw` computes with the reference modules (state,
constraints, penalty, analysis, gain). These tests hold the two equal:

1. along whole step-prep runs (biped and a variant, Solo-12, TALOS's legs; both solvers):
   every q_next, status, gain and backtrack count;
2. on random problems whose step control backtracks, fails its line search, meets a hard
   bound (ProxSuite) or damps a near-singular task: each branch must occur;
3. V, its terms, grad V, the feet task and its Jacobian at random configurations and
   support regions (hypothesis), the frame Jacobians against Pinocchio's, the gradient
   against finite differences, the kernel's eigenvalue against LAPACK's;
4. clear errors for what the controller does not take.

Tolerances: the two implementations sum in different orders, so they differ by rounding
(~1e-15 per step); 1e-10 on configurations after hundreds of steps leaves room for that
growth while any wrong term, sign or branch is off by far more.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import aim
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from redundo.errors import InputError
from redundo.law.analysis import conditioning
from redundo.law.controller import Controller
from redundo.law.kernel import analysis as kernel_analysis
from redundo.law.parameters import LawParameters, StepStatus, Target
from redundo.law.reference import RedundancyLaw
from redundo.model.robot import Robot
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.model.terrain import Terrain
from redundo.objective import ChassisTilt, TerrainClearance
from redundo.objective.objective import Objective, default_objective
from redundo.objective.penalty import Superquadric
from redundo.objective.support import Interval, Polygon, support_from_feet
from redundo.scenarios.step_prep import step_prep_problem

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SETTINGS = settings(deadline=None, max_examples=30,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def step_prep_target(robot: Robot) -> tuple[np.ndarray, Target]:
    problem = step_prep_problem(robot)
    return problem.q0, problem.target


def assert_same_step(reference, ours, what: str, atol: float = 1e-10) -> None:
    assert ours.status is reference.status, f"{what}: status {ours.status} vs reference {reference.status}"
    assert ours.backtracks == reference.backtracks, (
        f"{what}: {ours.backtracks} backtracks vs reference {reference.backtracks}")
    err = float(np.max(np.abs(ours.q_next - reference.q_next)))
    assert err <= atol, f"{what}: |q_next - reference| = {err:.3e} > {atol:g}"
    assert ours.zeta == pytest.approx(reference.zeta, rel=1e-8, abs=1e-300), f"{what}: gain"
    assert ours.penalty == pytest.approx(reference.penalty.total, rel=1e-10), f"{what}: V at q"
    assert ours.next_penalty == pytest.approx(reference.next_penalty.total, rel=1e-10), f"{what}: V next"
    assert ours.feet_error == pytest.approx(reference.feet_error, rel=1e-8, abs=1e-12), f"{what}: feet error"
    assert ours.null_gradient == pytest.approx(reference.null_gradient, rel=1e-7, abs=1e-12), (
        f"{what}: |P g|")
    assert ours.damping == pytest.approx(reference.damping, rel=1e-8, abs=1e-14), f"{what}: damping"


# ------------------------------------------------------------ 1. whole runs
@pytest.mark.slow  # whole scenario runs
@pytest.mark.parametrize("solver", ["qp", "law"])
@pytest.mark.parametrize("robot_name,steps", [("biped", 330), ("four_link_biped", 150), ("solo12", 120),
                                              ("talos", 120)])
def test_controller_equals_reference_along_step_prep(request, robot_name, steps, solver):
    robot = request.getfixturevalue(robot_name)
    q0, target = step_prep_target(robot)
    law = RedundancyLaw(robot, default_objective(robot), LawParameters(), solver)
    controller = Controller(robot, solver=solver)
    controller.reset(q0)
    state, penalty = compute_state(robot, q0), None
    largest = 0.0
    for k in range(steps):
        reference = law.step(state, target, penalty)
        ours = controller.step(target)
        assert_same_step(reference, ours, f"{robot_name} {solver} step {k}")
        state, penalty = reference.next_state, reference.next_penalty
        largest = max(largest, ours.null_gradient)
    assert np.array_equal(controller.q, ours.q_next)
    if robot_name == "biped":  # the README's step-prep: stationary after 327 steps
        assert ours.null_gradient <= 1e-8 * largest, (ours.null_gradient, largest)


# ------------------------------------------------------------ 2. every branch of a step
def random_planar_problem(robot: Robot, rng: np.random.Generator) -> tuple[np.ndarray, Target]:
    """Joints anywhere in their sectors, the base moved and pitched, a target within 1 cm
    per foot, double or single support."""
    q = stance(robot).copy()
    span = robot.joint_upper - robot.joint_lower
    q[robot.actuated_q] = robot.joint_lower + rng.uniform(0.02, 0.98, len(span)) * span
    q[:2] += rng.uniform(-0.03, 0.03, 2)
    q[2] = rng.uniform(-0.1, 0.1)
    state = compute_state(robot, q)
    task = state.task + rng.uniform(-0.007, 0.007, robot.task_size)
    feet = state.feet_position.copy()
    feet[:, 0], feet[:, 2] = task[0::2], task[1::2]
    contacts = list(robot.spec.foot_names) if rng.uniform() < 0.5 else [robot.spec.foot_names[0]]
    return q, Target(task, support_from_feet(robot.spec, feet, contacts))


@pytest.mark.slow  # whole scenario runs
@pytest.mark.parametrize("solver", ["qp", "law"])
def test_controller_equals_reference_on_every_branch(biped, solver):
    """Large gains (gain_safety 1.99 with max_null_step 1; zeta 10 with max_null_step 0.5)
    make the step control backtrack; with no backtrack allowed it gives up on the null
    space (line_search_failed); hard bounds meet the joint limits; each outcome must be
    seen."""
    rng = np.random.default_rng(7)
    pairs = []
    for parameters in (LawParameters(gain_safety=1.99, max_null_step=1.0),
                       LawParameters(zeta=10.0, max_null_step=0.5),
                       LawParameters(gain_safety=1.99, max_null_step=1.0, max_backtracks=0)):
        pairs.append((RedundancyLaw(biped, default_objective(biped), parameters, solver),
                      Controller(biped, parameters=parameters, solver=solver)))
    seen: dict[str, int] = {}
    for n in range(210):
        law, controller = pairs[n % 3]
        q, target = random_planar_problem(biped, rng)
        law.reset()  # as the controller's reset: no warm start from the previous problem
        reference = law.step(compute_state(biped, q), target)
        controller.reset(q)
        ours = controller.step(target)
        assert_same_step(reference, ours, f"{solver} problem {n}", atol=1e-9)
        key = ours.status.value if ours.backtracks == 0 else f"{ours.status.value} after backtracking"
        seen[key] = seen.get(key, 0) + 1
    expected = {"ok", "ok after backtracking", "line_search_failed"}
    if solver == "qp":
        expected |= {"bound_active"}
    assert expected <= set(seen), f"branches seen: {seen}"


def test_controller_equals_reference_when_proxsuite_solves(biped):
    """Every step through ProxSuite (qp_shortcut off) with a box |dq| <= 5 mm that is
    active in the first steps: the same QPs, the same warm starts, the same answers."""
    q0, target = step_prep_target(biped)
    parameters = LawParameters(qp_shortcut=False, max_step=5e-3, dt=0.01)
    law = RedundancyLaw(biped, default_objective(biped), parameters, "qp")
    controller = Controller(biped, parameters=parameters)
    controller.reset(q0)
    state, penalty = compute_state(biped, q0), None
    statuses = set()
    for k in range(150):
        reference = law.step(state, target, penalty)
        ours = controller.step(target)
        assert_same_step(reference, ours, f"ProxSuite step {k}", atol=1e-8)
        statuses.add(ours.status)
        state, penalty = reference.next_state, reference.next_penalty
    assert StepStatus.BOUND_ACTIVE in statuses and StepStatus.OK in statuses, statuses


@pytest.mark.parametrize("solver", ["qp", "law"])
def test_controller_damps_like_reference(biped, solver):
    """Both legs straight and horizontal: J loses rank, the task is damped (status DAMPED);
    and a target 10 m away, out of reach under the joint limits (QP: the damped problem)."""
    q = stance(biped).copy()
    for leg in biped.legs:
        q[list(leg.q_indices)] = [-np.pi / 2] + [0.0] * (len(leg.q_indices) - 1)
    state = compute_state(biped, q)
    support = Interval(-0.3, 0.3)
    for offset in (np.array([0.005, -0.004, 0.003, 0.002]), np.array([0.0, 0.0, 10.0, 0.0])):
        start = q if offset[2] < 1 else stance(biped)
        start_state = state if offset[2] < 1 else compute_state(biped, start)
        target = Target(start_state.task + offset, support)
        reference = RedundancyLaw(biped, default_objective(biped), LawParameters(), solver).step(
            start_state, target)
        controller = Controller(biped, solver=solver)
        controller.reset(start)
        ours = controller.step(target)
        assert_same_step(reference, ours, f"{solver} offset {offset}", atol=1e-9)
        if offset[2] < 1 or solver == "qp":
            assert ours.status is StepStatus.DAMPED, ours.status


@pytest.mark.parametrize("solver", ["qp", "law"])
def test_controller_equals_reference_with_weights_and_a_partial_objective(biped, solver):
    """A weighted metric W (random diagonal) and an objective of two families only (CoM and
    joint sectors, weighted, exponent 2): the kernel's table and W^-1 everywhere."""
    rng = np.random.default_rng(5)
    q0, target = step_prep_target(biped)
    parameters = LawParameters(weights=tuple(rng.uniform(0.2, 5.0, biped.nv)))
    full = default_objective(biped)
    partial = Objective([full.constraints[0], full.constraints[3]], Superquadric(2.0, 0.1),
                        {"com": 3.0, "joints": 0.5})
    for objective in (full, partial):
        law = RedundancyLaw(biped, objective, parameters, solver)
        controller = Controller(biped, objective, parameters, solver)
        controller.reset(q0)
        state, penalty = compute_state(biped, q0), None
        for k in range(80):
            reference = law.step(state, target, penalty)
            assert_same_step(reference, controller.step(target), f"{len(objective.constraints)} families, "
                                                                  f"step {k}")
            state, penalty = reference.next_state, reference.next_penalty
    assert set(controller.evaluate(target.support).terms) == {"com", "joints"}


def test_controller_follows_support_changes(biped):
    """A new support region mid-run: V is evaluated afresh at the current q, as the
    reference does when it is given no penalty."""
    q0, target = step_prep_target(biped)
    other = Target(target.task, Interval(target.support.lo - 0.05, target.support.hi - 0.02))  # type: ignore[attr-defined]
    law = RedundancyLaw(biped, default_objective(biped), LawParameters(), "qp")
    controller = Controller(biped)
    controller.reset(q0)
    state = compute_state(biped, q0)
    for k in range(40):
        t = target if (k // 10) % 2 == 0 else other
        reference = law.step(state, t)
        assert_same_step(reference, controller.step(t), f"step {k}")
        state = reference.next_state


def test_an_equal_support_rebuilt_each_tick_is_the_same_region(biped):
    """A caller that builds a new but equal Interval every tick gets the same steps as one
    that passes the same object (and the kernel is not asked to evaluate twice)."""
    q0, target = step_prep_target(biped)
    support = target.support
    assert isinstance(support, Interval)
    same, rebuilt = Controller(biped), Controller(biped)
    same.reset(q0)
    rebuilt.reset(q0)
    first = Interval(support.lo, support.hi, support.contacts)
    for k in range(30):
        a = same.step(target)
        b = rebuilt.step(Target(target.task, first if k == 0 else Interval(support.lo, support.hi,
                                                                            support.contacts)))
        assert np.array_equal(a.q_next, b.q_next) and a.status is b.status, k
    assert rebuilt._support is first, "an equal region should not replace the one evaluated"


def test_steps_do_not_share_arrays(biped):
    """A ControlStep keeps its values when the controller moves on (no buffer aliasing),
    and the configurations it reports are read-only."""
    q0, target = step_prep_target(biped)
    controller = Controller(biped)
    controller.reset(q0)
    first = controller.step(target)
    kept = (first.q.copy(), first.dq.copy(), first.q_next.copy())
    for _ in range(5):
        controller.step(target)
    assert all(np.array_equal(a, b) for a, b in zip(kept, (first.q, first.dq, first.q_next), strict=True))
    with pytest.raises(ValueError):
        controller.q[0] = 1.0


# ------------------------------------------------------------ 3. the arithmetic
@st.composite
def planar_cases(draw):
    u = draw(arrays(float, 6, elements=st.floats(0.0, 1.0)))
    base = draw(arrays(float, 2, elements=st.floats(-0.05, 0.05)))
    pitch = draw(st.floats(-0.2, 0.2))
    lo = draw(st.floats(-0.3, 0.2))
    width = draw(st.floats(0.01, 0.4))
    weights = draw(arrays(float, 5, elements=st.floats(0.0, 10.0)))
    exponent = draw(st.sampled_from([0.5, 1.0, 2.0]))
    return u, base, pitch, Interval(lo, lo + width), weights, exponent


def evaluation_matches_reference(robot: Robot, q: np.ndarray, support, objective: Objective) -> None:
    state = compute_state(robot, q)
    reference = objective.evaluate(state, aim(support))
    controller = Controller(robot, objective)
    controller.reset(q)
    ours = controller.evaluate(support)
    scale = max(1.0, abs(reference.total))
    assert ours.total == pytest.approx(reference.total, rel=1e-12, abs=1e-12)
    assert ours.terms.keys() == reference.terms.keys()
    for term, value in reference.terms.items():
        assert ours.terms[term] == pytest.approx(value, rel=1e-12, abs=1e-12 * scale), term
    gscale = max(1.0, float(np.max(np.abs(reference.gradient))))
    # the gradient to test_engine's 1e-11: the CoM outside a one-point support's 5 mm square
    # puts its term's rows far out on the penalty, where the two sums' orders differ by 1.4e-12
    assert np.max(np.abs(ours.gradient - reference.gradient)) <= 1e-11 * gscale
    assert np.max(np.abs(ours.task - state.task)) <= 1e-14
    assert np.max(np.abs(ours.task_jacobian - state.task_jacobian)) <= 1e-13


SLIVER = 1e-4
"""[m] the narrowest random polygon held to the reference at rounding: a sliver's constraint rows
are divided by its half-width, which scales the two sums' rounding too (a fresh-clone CI drew one
whose gradient was 2e6, the two laws 5.5e-5 apart). Degenerate regions (their 5 mm band) stay in."""

@SETTINGS
@given(case=planar_cases())
def test_evaluation_equals_reference_planar(biped, case):
    u, base, pitch, support, weights, exponent = case
    q = stance(biped).copy()
    q[:2] += base
    q[2] = pitch
    q[biped.actuated_q] = biped.joint_lower + u * (biped.joint_upper - biped.joint_lower)
    objective = default_objective(biped)
    objective = Objective(objective.constraints, Superquadric(exponent, 0.1),
                          dict(zip(objective.terms, weights.tolist(), strict=True)))
    evaluation_matches_reference(biped, q, support, objective)


@SETTINGS
@given(v=arrays(float, 18, elements=st.floats(-0.3, 0.3)),
       corners=arrays(float, (4, 2), elements=st.floats(-0.3, 0.3)))
@example(v=np.full(18, 1e-9), corners=np.zeros((4, 2)))  # a one-point support (CI drew it)
def test_evaluation_equals_reference_solo12(solo12, v, corners):
    """Random free-flyer poses (roll and pitch too) and random polygons, degenerate ones
    included (their band is a rectangle)."""
    q = np.array(pin.integrate(solo12.model, stance(solo12), v))
    region = Polygon(corners)
    assume(region.degenerate or float(np.min(region._half)) >= SLIVER)
    evaluation_matches_reference(solo12, q, region, default_objective(solo12))


def test_evaluation_equals_reference_talos_feet_orientation(talos):
    """TALOS's legs: the feet task holds each sole's roll, pitch and yaw (Euler rates)."""
    rng = np.random.default_rng(3)
    q0, target = step_prep_target(talos)
    for _ in range(5):
        q = np.array(pin.integrate(talos.model, q0, rng.uniform(-0.2, 0.2, talos.nv)))
        evaluation_matches_reference(talos, q, target.support, default_objective(talos))


@pytest.mark.parametrize("kinematics", ["compiled", "pinocchio"])
@pytest.mark.parametrize("robot_name", ["biped", "solo12", "talos"])
def test_frame_jacobians_equal_pinocchio(request, robot_name, kinematics):
    """The kernel's frame Jacobians (from the compiled kinematics' J, or Pinocchio's data.J)
    against pin.getFrameJacobian, LOCAL_WORLD_ALIGNED, and its frame placements (compiled; or
    read, or derived from the base's: the chassis exactly, a hip's position) against Pinocchio's."""
    robot = request.getfixturevalue(robot_name)
    rng = np.random.default_rng(1)
    controller = Controller(robot, kinematics=kinematics)
    assert (controller._tree is not None) == (kinematics == "compiled")
    _, target = step_prep_target(robot)
    derived = 0
    for _ in range(3):
        q = np.array(pin.integrate(robot.model, stance(robot), rng.uniform(-0.3, 0.3, robot.nv)))
        controller.reset(q)
        slot = controller._ready(target)
        data = robot.model.createData()
        pin.computeJointJacobians(robot.model, data, q)
        pin.updateFramePlacements(robot.model, data)
        hips = {leg.hip_frame for leg in robot.legs}
        for i, f in enumerate(controller._frames):
            name = robot.model.frames[f].name
            expected = pin.getFrameJacobian(robot.model, data, f, LWA)
            assert np.max(np.abs(slot.jac[i] - expected)) <= 1e-13, name
            placement = data.oMf[f].homogeneous
            assert np.max(np.abs(slot.H[i][:3, 3] - placement[:3, 3])) <= 1e-14, name
            if f not in hips:  # a derived hip's rotation is not used (nor the joint's)
                assert np.max(np.abs(slot.H[i] - placement)) <= 1e-14, name
            derived += int(controller._source[i] == 0)
        assert np.max(np.abs(slot.com - pin.centerOfMass(robot.model, data, q))) <= 1e-14
        assert np.max(np.abs(slot.jcom - pin.jacobianCenterOfMass(robot.model, data, q))) <= 1e-13
    assert derived > 0, "no frame was derived from the base's placement"


@pytest.mark.parametrize("robot_name,steps", [("biped", 330), ("solo12", 120), ("talos", 120)])
def test_compiled_kinematics_step_like_pinocchios(request, robot_name, steps):
    """The default controller (the compiled kinematics inside the kernel's call, a step's
    first trial made in the call that gives its direction, q (+) dq compiled) and one on
    Pinocchio's passes (a call per piece, pin.integrate) take the same steps, to rounding,
    along the step-prep."""
    robot = request.getfixturevalue(robot_name)
    q0, target = step_prep_target(robot)
    ours, theirs = Controller(robot), Controller(robot, kinematics="pinocchio")
    assert ours._tree is not None and theirs._tree is None
    assert ours._one_call and not theirs._one_call
    ours.reset(q0)
    theirs.reset(q0)
    statuses = set()
    for k in range(steps):
        a, b = ours.step(target), theirs.step(target)
        assert a.status is b.status and a.backtracks == b.backtracks, f"step {k}: {a.status} vs {b.status}"
        assert np.max(np.abs(a.q_next - b.q_next)) <= 1e-12, f"step {k}"
        assert a.next_penalty == pytest.approx(b.next_penalty, rel=1e-12), f"step {k}"
        statuses.add(a.status)
    assert StepStatus.OK in statuses


def test_a_python_constraint_runs_on_pinocchios_passes(biped):
    """A user's constraint reads a KinematicState made from Pinocchio's data: that
    controller runs Pinocchio's passes (the compiled kinematics would leave the data stale)."""
    objective = default_objective(biped)
    extra = objective.with_constraint(objective.constraints[0])
    assert Controller(biped, objective)._tree is not None
    assert Controller(biped, extra)._tree is None


@pytest.mark.parametrize("robot_name", ["biped", "solo12", "talos"])
def test_gradient_and_task_jacobian_match_finite_differences(request, robot_name):
    """The controller's grad V and feet task Jacobian against central differences of its
    own V and task, stepping with pin.integrate (eps = 1e-6)."""
    robot = request.getfixturevalue(robot_name)
    q0, target = step_prep_target(robot)
    rng = np.random.default_rng(2)
    q = np.array(pin.integrate(robot.model, q0, rng.uniform(-0.05, 0.05, robot.nv)))
    controller = Controller(robot)

    def at(x: np.ndarray):
        controller.reset(x)
        return controller.evaluate(target.support)

    base = at(q)
    eps = 1e-6
    dv, dtask = np.zeros(robot.nv), np.zeros((robot.task_size, robot.nv))
    for i in range(robot.nv):
        step = np.zeros(robot.nv)
        step[i] = eps
        plus, minus = at(pin.integrate(robot.model, q, step)), at(pin.integrate(robot.model, q, -step))
        dv[i] = (plus.total - minus.total) / (2 * eps)
        dtask[:, i] = (plus.task - minus.task) / (2 * eps)
    assert np.max(np.abs(base.gradient - dv)) <= 1e-6 * max(1.0, float(np.max(np.abs(dv)))), (
        f"grad V vs FD: {base.gradient} vs {dv}")
    assert np.max(np.abs(base.task_jacobian - dtask)) <= 1e-7


@settings(deadline=None, max_examples=60)
@given(a=arrays(float, st.tuples(st.integers(1, 12), st.integers(1, 20)), elements=st.floats(-2.0, 2.0)),
       threshold=st.floats(1e-4, 1.0))
def test_conditioning_test_equals_lapack(a, threshold):
    """The kernel's conditioning test (a Cholesky of J J^T - t^2 I) says 'well conditioned'
    exactly when LAPACK's smallest eigenvalue of J J^T is above t^2 (up to rounding), as the
    reference's test does; below, the singular value it computes is LAPACK's."""
    A = a @ a.T
    smallest = float(np.linalg.eigvalsh(A)[0])
    scale = max(1.0, float(np.max(np.abs(A))))
    passed = kernel_analysis.cholesky(A, threshold * threshold, np.zeros_like(A))
    if abs(smallest - threshold * threshold) > 1e-10 * scale:
        assert passed == (smallest > threshold * threshold), (smallest, threshold)
        assert (conditioning(a, threshold) is None) == passed
    sigma = kernel_analysis._smallest_singular_value(A.copy())
    assert abs(sigma ** 2 - max(smallest, 0.0)) <= 1e-12 * scale


# ------------------------------------------------------------ 4. any constraint, and what it refuses
class LowCoM:
    """A user's own constraint, which the kernel does not know: the CoM below 0.9 m, one
    inequality normalised by 0.1 m."""

    term = "low_com"

    def evaluate(self, state, target):
        return np.array([(state.com[2] - 0.9) / 0.1]), state.com_jacobian[2:3] / 0.1


@pytest.mark.parametrize("solver", ["qp", "law"])
def test_controller_evaluates_any_constraint_like_the_reference(biped, solver):
    """A user's constraint (evaluated in Python beside the compiled families), a second
    ChassisTilt (the kernel takes the first of a class: the second goes to Python) and the
    terrain clearance: the same steps as the reference."""
    objective = default_objective(biped)
    extra = Objective([*objective.constraints, LowCoM(), ChassisTilt(-0.05, 0.08),
                       TerrainClearance(biped, Terrain.with_step(0.2, 0.05), 0.05)], objective.penalty,
                      {"low_com": 2.0, "terrain": 0.5})
    q0, target = step_prep_target(biped)
    law = RedundancyLaw(biped, extra, LawParameters(), solver)
    controller = Controller(biped, extra, solver=solver)
    assert [type(c).__name__ for c in controller._python] == ["LowCoM", "ChassisTilt"]
    controller.reset(q0)
    state, penalty = compute_state(biped, q0), None
    for k in range(60):
        reference = law.step(state, target, penalty)
        assert_same_step(reference, controller.step(target), f"{solver} step {k}")
        state, penalty = reference.next_state, reference.next_penalty
    assert set(controller.evaluate(target).terms) == set(extra.terms)


def test_controller_refuses_bad_calls(biped):
    with pytest.raises(InputError, match=r"solver 'ipopt'; valid: \['qp', 'law'\]"):
        Controller(biped, solver="ipopt")
    with pytest.raises(InputError, match=r"kinematics 'casadi'; valid: \['compiled', 'pinocchio'\]"):
        Controller(biped, kinematics="casadi")
    controller = Controller(biped)
    q0, target = step_prep_target(biped)
    with pytest.raises(InputError, match=r"call reset\(q\) first"):
        controller.step(target)
    with pytest.raises(InputError, match=r"q has shape \(3,\); this robot needs \(9,\)"):
        controller.reset(np.zeros(3))
    controller.reset(q0)
    with pytest.raises(InputError, match="feet target has 2 entries; this robot's task has 4"):
        controller.step(Target(np.zeros(2), target.support))
