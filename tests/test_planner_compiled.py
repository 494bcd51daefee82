"""The planner on the compiled engine (issue 15) is the reference planner: CompiledProblem
against PlanProblem (the oracle) on the same problems, cost and gradient to 1e-9 relative
(they differ by rounding only, ~1e-14); its own terms (a free start, a terminal pull, the
periodic boundary) against finite differences; a window of a trajectory against the
reference on that window; and what it refuses.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_planner import CLIMB, fd_gradient, relative

from redundo.errors import InputError
from redundo.law.parameters import LawParameters
from redundo.model.stance import stance
from redundo.model.task import task_of
from redundo.objective import tracking_objective
from redundo.planner.compiled import CompiledProblem, base_shift
from redundo.planner.errors import PlanError
from redundo.planner.problem import PlanProblem
from redundo.planner.setup import scenario_setup
from redundo.planner.solvers import SolverParameters, lbfgs

SETTINGS = settings(max_examples=8, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def climb(biped):
    return scenario_setup(biped, "climb-step", gait=CLIMB)


@pytest.fixture(scope="module")
def crawl(solo12):
    return scenario_setup(solo12, "crawl", cycles=1)


def window(robot, setup, start, horizon, law=None, objective=None):
    """(targets, supports, q0, times, law, objective) of samples start .. start + horizon."""
    trajectory = setup.trajectory
    rows = slice(start, start + horizon + 1)
    targets = np.array([task_of(robot.spec, p) for p in trajectory.positions[rows]])
    q0 = stance(robot, tilt=0.0, feet=trajectory.positions[start])
    return (robot, objective or setup.objective(robot), targets, setup.supports[rows], q0,
            law or setup.law, 2, trajectory.t[rows])


def both(*arguments):
    return PlanProblem(*arguments), CompiledProblem(*arguments)


def assert_equal_passes(reference, compiled, controls, adjoints=("exact", "paper")):
    expected = reference.rollout(controls)
    got = compiled.rollout(controls)
    assert abs(got.cost - expected.cost) <= 1e-9 * abs(expected.cost), (got.cost, expected.cost)
    assert np.abs(got.configurations - expected.configurations).max() < 1e-9
    for adjoint in adjoints:
        g_ref = reference.gradient(expected, adjoint)
        g = compiled.gradient(got, adjoint)
        assert relative(g, g_ref) < 1e-9, f"{adjoint} gradient off by {relative(g, g_ref):.3g}"


@SETTINGS
@given(seed=st.integers(0, 2**31 - 1), start=st.sampled_from([0, 20, 40, 75, 100, 110]),
       scale=st.sampled_from([0.0, 0.02, 0.2]), weighted=st.booleans())
def test_compiled_equals_reference_on_the_climb(biped, climb, seed, start, scale, weighted):
    rng = np.random.default_rng(seed)
    law = LawParameters(weights=tuple(rng.uniform(0.5, 2.0, biped.nv)), dt=climb.law.dt) if weighted else None
    reference, compiled = both(*window(biped, climb, start, 12, law))
    assert_equal_passes(reference, compiled, scale * rng.normal(size=reference.control_shape))


def test_compiled_equals_reference_where_damped_and_too_fast(biped, climb):
    rng = np.random.default_rng(3)
    reference, compiled = both(*window(biped, climb, 40, 4, LawParameters(sigma_min=5.0, dt=climb.law.dt)))
    controls = 0.05 * rng.normal(size=reference.control_shape)
    assert all(sub.damping > 0 for subs in reference.rollout(controls).substeps for sub in subs)
    assert_equal_passes(reference, compiled, controls)
    reference, compiled = both(*window(biped, climb, 40, 4))
    controls = 2.0 * rng.normal(size=reference.control_shape)
    assert reference.rollout(controls).breakdown.velocity_total > 0
    assert_equal_passes(reference, compiled, controls)


@pytest.mark.slow  # an optimised plan
@pytest.mark.parametrize("start", [0, 60, 150])
def test_compiled_equals_reference_on_solo12s_crawl(solo12, crawl, start):
    """The free flyer: dIntegrate and dDifference on SE(3); the whole gait objective."""
    reference, compiled = both(*window(solo12, crawl, start, 10))
    controls = 0.05 * np.random.default_rng(start).normal(size=reference.control_shape)
    assert_equal_passes(reference, compiled, controls)
    assert relative(compiled.gradient(compiled.rollout(controls)), fd_gradient(reference, controls)) < 1e-5


def test_following_and_the_cost_of_configurations_are_the_references(biped, climb):
    reference, compiled = both(*window(biped, climb, 20, 15))
    configurations = reference.rollout(0.1 * np.ones(reference.control_shape)).configurations
    expected, got = reference.rollout_following(configurations), compiled.rollout_following(configurations)
    assert np.abs(got.controls - expected.controls).max() < 1e-9
    assert abs(got.cost - expected.cost) <= 1e-12 * expected.cost
    assert got.breakdown.total == pytest.approx(got.cost, rel=1e-12)


def test_a_window_is_the_reference_on_that_window(biped, climb):
    """set_window(first, N, q) plans samples first .. first + N from q: the reference built
    on those samples alone gives the same cost and gradient."""
    trajectory = climb.trajectory
    whole = CompiledProblem(biped, climb.objective(biped), climb.targets(biped), climb.supports,
                            stance(biped, tilt=0.0, feet=trajectory.positions[0]), climb.law, 2, trajectory.t)
    arguments = window(biped, climb, 35, 20)
    reference = PlanProblem(*arguments)
    whole.set_window(35, 20, arguments[4])
    assert whole.control_shape == reference.control_shape
    controls = 0.05 * np.random.default_rng(5).normal(size=reference.control_shape)
    assert_equal_passes(reference, whole, controls, adjoints=("exact",))
    with pytest.raises(InputError, match="window of 200 steps from sample 35"):
        whole.set_window(35, 200, arguments[4])


def terminal_problem(robot, setup, kind, free_start, rng):
    arguments = window(robot, setup, 40, 5)
    problem = CompiledProblem(*arguments, free_start=free_start)
    nv = robot.nv
    if kind == "fixed":
        reference = robot.integrate(arguments[4], 0.05 * rng.normal(size=nv))
        problem.set_terminal("fixed", weights=rng.uniform(1, 50, nv), reference=reference,
                             multiplier=rng.normal(size=nv))
    elif kind == "periodic":
        problem.set_terminal("periodic", weights=rng.uniform(1, 50, nv), multiplier=rng.normal(size=nv),
                             shift=base_shift(robot, 0.03))
    return problem


@pytest.mark.parametrize("robot_name, setup_name", [("biped", "climb"), ("solo12", "crawl")])
@pytest.mark.parametrize("kind", ["none", "fixed", "periodic"])
@pytest.mark.parametrize("free_start", [False, True])
def test_terminal_terms_and_free_start_gradients(request, robot_name, setup_name, kind, free_start):
    """The compiled terms the reference has not: their gradient against finite differences."""
    robot, setup = request.getfixturevalue(robot_name), request.getfixturevalue(setup_name)
    rng = np.random.default_rng(11)
    problem = terminal_problem(robot, setup, kind, free_start, rng)
    controls = 0.05 * rng.normal(size=problem.control_shape)
    rollout = problem.rollout(controls)
    if kind != "none":
        assert rollout.terminal != 0.0
    if free_start:
        # the first step only moves the start: the costs count from sample 1
        assert problem.control_shape[0] == 6
        costs = problem.sample_costs()
        assert rollout.cost == pytest.approx(problem._V[1] + costs[2:].sum() + rollout.terminal, rel=1e-12)
    fd = np.zeros_like(controls)
    h = 1e-6
    for index in np.ndindex(controls.shape):
        up, down = controls.copy(), controls.copy()
        up[index] += h
        down[index] -= h
        fd[index] = (problem.cost(up) - problem.cost(down)) / (2 * h)
    assert relative(problem.gradient(problem.rollout(controls)), fd) < 1e-5


def test_lbfgs_on_the_compiled_problem_is_the_references(biped, climb):
    """The same solver, same start, same iterations: the same plan (to rounding)."""
    reference, compiled = both(*window(biped, climb, 20, 25))
    start = np.zeros(reference.control_shape)
    parameters = SolverParameters(iterations=8)
    a, b = lbfgs(reference, start, parameters=parameters), lbfgs(compiled, start, parameters=parameters)
    assert a.iterations == b.iterations
    assert b.cost == pytest.approx(a.cost, rel=1e-9)
    assert np.abs(a.controls - b.controls).max() < 1e-6


def test_what_the_compiled_problem_refuses(biped, climb):
    arguments = list(window(biped, climb, 20, 4))
    objective = arguments[1]
    arguments[1] = tracking_objective(objective, biped, np.ones(biped.nv), 10.0)
    with pytest.raises(PlanError, match="posture-tracking"):
        CompiledProblem(*arguments)

    class Custom:
        term = "custom"

        def evaluate(self, state, target):
            return np.zeros(1), np.zeros((1, biped.nv))

    arguments[1] = objective.with_constraint(Custom())
    with pytest.raises(PlanError, match=r"\['Custom'\] are not among them"):
        CompiledProblem(*arguments)
    problem = CompiledProblem(*window(biped, climb, 20, 4))
    with pytest.raises(InputError, match="terminal term 'elastic'"):
        problem.set_terminal("elastic")
    with pytest.raises(InputError, match="terminal weights of shape"):
        problem.set_terminal("fixed", weights=np.ones(3))
    with pytest.raises(InputError, match=r"u\[1\]\[2\] = nan"):
        bad = np.zeros(problem.control_shape)
        bad[1, 2] = np.nan
        problem.rollout(bad)
