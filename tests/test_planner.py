"""The off-line planner (issue 6): the discrete problem, its exact and paper adjoints, the
gradient method and L-BFGS, the plan file, on-line tracking, the command and bad input.

The climb used here is the default climb-step with shorter phases (30 samples per transfer
and swing instead of 60 and 40, dt = 0.1 s: 150 samples, settles of 2 and 28); the lead's 20/20 climb at
dt = 0.05 s is too fast for the on-line law itself (its CoM leaves the support by 0.2 m),
so it would compare the plan with a failed run. The full climb's figures are the
README's, measured by tools/plan_benchmark.py.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import aim
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from redundo.errors import InputError, RedundoError
from redundo.gait.schedule import GaitParameters
from redundo.law.parameters import LawParameters
from redundo.model.geometry import mean_link_length
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.model.task import task_of
from redundo.objective import ChassisHeight, ChassisTilt, JointSectors, gait_objective, tracking_objective
from redundo.objective.objective import Objective
from redundo.objective.penalty import Superquadric
from redundo.objective.support import Interval
from redundo.planner.adjoint import exact_gradient, paper_gradient
from redundo.planner.command import main as plan_main
from redundo.planner.command import track_run
from redundo.planner.errors import PlanFileError
from redundo.planner.kinematics import TaskHessian
from redundo.planner.planfile import read_plan
from redundo.planner.problem import PlanProblem
from redundo.planner.setup import problem_of, scenario_setup, truncate
from redundo.planner.solvers import SolverParameters, gradient_method, lbfgs, solve
from redundo.planner.tracking import track_plan
from redundo.scenarios.gait_scenarios import Payload
from redundo.simulation.trajectory import run_trajectory

REPO = Path(__file__).resolve().parents[1]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CLIMB = GaitParameters(samples_transfer=30, samples_swing=30, dt=0.1)
CLIMB_OPTIONS = ["--samples-transfer", "30", "--samples-swing", "30", "--dt", "0.1"]


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def climb(biped):
    return scenario_setup(biped, "climb-step", gait=CLIMB)


@pytest.fixture(scope="module")
def plan_path(tmp_path_factory):
    """A plan of the climb made by the command (L-BFGS, 20 iterations), with its figure."""
    folder = tmp_path_factory.mktemp("plan")
    out, plot = folder / "plan.json", folder / "plan.png"
    code = plan_main(["plan", "climb-step", *CLIMB_OPTIONS, "--max-iterations", "20", "--out", str(out),
                      "--plot", str(plot)])
    assert code == 0
    return out


@pytest.fixture(scope="module")
def plan(plan_path):
    return read_plan(plan_path)


@pytest.fixture(scope="module")
def problem(biped, climb, plan):
    return problem_of(biped, climb, plan.configurations[0])


@pytest.fixture(scope="module")
def warm_start(problem, plan):
    online = np.array([s["q"] for s in plan.online_samples])
    return problem.rollout_following(online).controls


@pytest.fixture(scope="module")
def tracked(biped, climb, plan):
    return track_plan(biped, plan, climb)


def window_problem(robot, setup, start, horizon, law=None):
    """The problem on samples start .. start + horizon of *setup*, from a stance there."""
    trajectory = setup.trajectory
    rows = slice(start, start + horizon + 1)
    targets = np.array([task_of(robot.spec, p) for p in trajectory.positions[rows]])
    q0 = stance(robot, tilt=0.0, feet=trajectory.positions[start])
    return PlanProblem(robot, setup.objective(robot), targets, setup.supports[rows], q0,
                       law or setup.law, 2, trajectory.t[rows])


def fd_gradient(problem, controls, h=1e-6):
    grad = np.zeros_like(controls)
    for index in np.ndindex(controls.shape):
        up, down = controls.copy(), controls.copy()
        up[index] += h
        down[index] -= h
        grad[index] = (problem.cost(up) - problem.cost(down)) / (2 * h)
    return grad


def relative(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def away_from_switches(problem, rollout, law):
    """No sub-step near the damping switch, no joint near its velocity bound."""
    for subs in rollout.substeps:
        for sub in subs:
            J = sub.state.task_jacobian
            sigma = np.sqrt(max(np.linalg.eigvalsh(J @ J.T)[0], 0.0))
            if abs(sigma - law.sigma_min) < 0.1 * law.sigma_min:
                return False
    bounds = problem._bounds
    if bounds is not None:
        ratio = np.abs(rollout.breakdown.motions) / bounds
        if np.any(np.abs(ratio - 1.0) < 1e-3):
            return False
    return True


# ------------------------------------------------------------------ dJ/dq and gradients
@pytest.mark.parametrize("robot_name", ["biped", "solo12"])
@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1))
def test_task_hessian_matches_finite_differences(request, robot_name, seed):
    robot = request.getfixturevalue(robot_name)
    rng = np.random.default_rng(seed)
    q = robot.integrate(stance(robot, tilt=0.05), 0.3 * rng.normal(size=robot.nv))
    hessian = TaskHessian(robot)(compute_state(robot, q))
    h = 1e-6
    fd = np.array([(compute_state(robot, robot.integrate(q, h * e)).task_jacobian
                    - compute_state(robot, robot.integrate(q, -h * e)).task_jacobian) / (2 * h)
                   for e in np.eye(robot.nv)])
    assert np.abs(hessian - fd).max() < 1e-7 * max(1.0, np.abs(fd).max()), (
        f"{robot_name}: dJ/dq off by {np.abs(hessian - fd).max():.3g}")


@pytest.mark.slow  # a plan's gradient by finite differences
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), start=st.sampled_from([2, 20, 40, 50, 75, 100, 110]),
       scale=st.sampled_from([0.02, 0.2]), weighted=st.booleans())
def test_exact_gradient_equals_finite_differences(biped, climb, seed, start, scale, weighted):
    """The exact adjoint's gradient is the finite-difference gradient of the whole discrete
    objective (4 steps of the climb, random controls), to 1e-5 relative."""
    rng = np.random.default_rng(seed)
    law = LawParameters(weights=tuple(rng.uniform(0.5, 2.0, biped.nv))) if weighted else climb.law
    problem = window_problem(biped, climb, start, 4, law)
    controls = scale * rng.normal(size=problem.control_shape)
    rollout = problem.rollout(controls)
    assume(away_from_switches(problem, rollout, problem.law))
    exact, fd = exact_gradient(problem, rollout), fd_gradient(problem, controls)
    assert relative(exact, fd) < 1e-5, f"start {start}: exact adjoint off by {relative(exact, fd):.3g}"


def test_exact_gradient_where_damped_and_too_fast(biped, climb):
    """The two switches' other sides: J damped everywhere (sigma_min above every singular
    value) and joints past their velocity bounds, where C_v > 0."""
    damped = LawParameters(sigma_min=5.0, dt=climb.law.dt)
    problem = window_problem(biped, climb, 40, 4, damped)
    rng = np.random.default_rng(3)
    controls = 0.05 * rng.normal(size=problem.control_shape)
    rollout = problem.rollout(controls)
    assert all(sub.damping > 0 for subs in rollout.substeps for sub in subs)
    assert relative(exact_gradient(problem, rollout), fd_gradient(problem, controls)) < 1e-5
    fast = window_problem(biped, climb, 40, 4)
    controls = 2.0 * rng.normal(size=fast.control_shape)
    rollout = fast.rollout(controls)
    assert rollout.breakdown.velocity_total > 0
    assert away_from_switches(fast, rollout, fast.law)
    assert relative(exact_gradient(fast, rollout), fd_gradient(fast, controls)) < 1e-5


def test_exact_gradient_on_a_free_flyer(solo12):
    """A quadruped on a free flyer: (+) is not +, dIntegrate and dDifference enter."""
    q0 = stance(solo12)
    state = compute_state(solo12, q0)
    feet = state.feet_position.copy()
    targets = []
    for n in range(4):
        moved = feet.copy()
        moved[0] += [0.01 * n, 0.0, 0.015 * n]  # the first foot rises and moves forward
        targets.append(task_of(solo12.spec, moved))
    ranges = solo12.spec.ranges
    objective = Objective([ChassisTilt(*ranges["tilt"]), ChassisHeight(*ranges["height"]),
                           JointSectors(solo12.joint_lower, solo12.joint_upper, solo12.actuated_q,
                                        solo12.actuated_v, solo12.nv)], Superquadric())
    problem = PlanProblem(solo12, objective, np.array(targets), [Interval(-1.0, 1.0)] * 4, q0,
                          LawParameters(), 2, np.arange(4) * 0.05)
    controls = 0.05 * np.random.default_rng(0).normal(size=problem.control_shape)
    rollout = problem.rollout(controls)
    assert relative(exact_gradient(problem, rollout), fd_gradient(problem, controls)) < 1e-5


def test_paper_gradient_is_not_the_gradient(biped, climb):
    """Eq. 6's adjoint neglects how A and P depend on q: a few % off the true gradient."""
    problem = window_problem(biped, climb, 40, 4)
    controls = 0.05 * np.random.default_rng(1).normal(size=problem.control_shape)
    rollout = problem.rollout(controls)
    error = relative(paper_gradient(problem, rollout), fd_gradient(problem, controls))
    assert 1e-3 < error < 1.0, f"the paper's gradient is {error:.3g} off"


@pytest.mark.slow  # a plan's gradient by finite differences
def test_tracking_term_gradient(biped, climb, plan):
    objective = tracking_objective(climb.objective(biped), biped, np.full(biped.nv, 2.0), 50.0)
    q = plan.configurations[50]
    target = aim(climb.supports[50], posture=plan.configurations[60])
    value = objective.evaluate(compute_state(biped, q), target)
    assert value.terms["tracking"] > 0 and "tracking" in objective.terms
    h = 1e-6
    fd = np.array([(objective.evaluate(compute_state(biped, biped.integrate(q, h * e)), target).total
                    - objective.evaluate(compute_state(biped, biped.integrate(q, -h * e)), target).total)
                   / (2 * h) for e in np.eye(biped.nv)])
    assert relative(value.gradient, fd) < 1e-6


# ---------------------------------------------------------------------------- solvers
@pytest.mark.slow
def test_gradient_method_never_increases_with_either_adjoint(problem, warm_start, plan):
    exact = gradient_method(problem, warm_start, adjoint="exact", parameters=SolverParameters(iterations=5))
    assert exact.iterations == 5 and exact.status == "iterations"
    assert np.all(np.diff(exact.cost_history) <= 0), exact.cost_history
    assert exact.cost < plan.online_cost - 1.0, (exact.cost, plan.online_cost)
    paper = gradient_method(problem, np.zeros(problem.control_shape), adjoint="paper",
                            parameters=SolverParameters(iterations=5))
    assert np.all(np.diff(paper.cost_history) <= 0), paper.cost_history
    assert paper.cost < 0.75 * paper.cost_history[0], "eq. 6's direction descends far from the optimum"
    # from the on-line law's controls, where the exact adjoint still descends (above), -g of
    # eq. 6 is no descent direction at all
    stalled = gradient_method(problem, warm_start, adjoint="paper", parameters=SolverParameters(iterations=5))
    assert stalled.status == "line_search_failed" and stalled.cost <= stalled.cost_history[0]


@pytest.mark.slow
def test_lbfgs_reaches_the_gradient_methods_cost_with_fewer_evaluations(problem, warm_start):
    gradient = gradient_method(problem, warm_start, parameters=SolverParameters(iterations=10))
    quasi = lbfgs(problem, warm_start, parameters=SolverParameters(iterations=200, target=gradient.cost))
    assert quasi.status == "target_reached" and quasi.cost <= gradient.cost
    assert np.all(np.diff(quasi.cost_history) <= 0)
    passes = (quasi.forward_passes + quasi.backward_passes,
              gradient.forward_passes + gradient.backward_passes)
    assert passes[0] < passes[1], f"L-BFGS {passes[0]} passes, gradient method {passes[1]}"


@pytest.mark.slow  # an optimised plan
def test_interrupt_keeps_the_best_plan(problem, warm_start):
    """Ctrl-C (KeyboardInterrupt) inside the iterations: the best plan so far comes back."""
    def interrupt(iteration, cost, gradient):
        if iteration == 3:
            raise KeyboardInterrupt

    for method in ("gradient", "lbfgs"):
        result = solve(problem, warm_start, method=method,
                       parameters=SolverParameters(iterations=50), progress=interrupt)
        assert result.status == "interrupted", method
        assert result.cost == pytest.approx(min(result.cost_history), abs=1e-9)
        assert result.cost == pytest.approx(problem.cost(result.controls), rel=1e-12)


# --------------------------------------------------------------------------- the plan
def test_plan_beats_the_online_law_and_tracks_the_feet(biped, climb, plan, plan_path, problem):
    document = json.loads(plan_path.read_text())
    assert document["format"] == 1 and document["kind"] == "redundo.plan"
    for key in ("samples", "cost_history", "cost", "online_cost", "online_samples", "controls"):
        assert key in document
    assert len(plan.samples) == len(climb.trajectory) == 150
    assert plan.cost < plan.online_cost * 0.98, (plan.cost, plan.online_cost)
    assert np.all(np.diff(plan.cost_history) <= 0)
    assert plan.cost_history[-1] == pytest.approx(plan.cost, abs=1e-9)
    worst = max(plan.samples, key=lambda s: s["feet_error"])
    assert worst["feet_error"] < 1e-4, f"feet error {worst['feet_error']:.3g} m at sample {worst['i']}"
    lowest = min(plan.samples, key=lambda s: s["com_margin"])
    assert lowest["com_margin"] >= 0, f"CoM margin {lowest['com_margin']:.3g} m at sample {lowest['i']}"
    joints = plan.configurations[:, biped.base_nq:]
    assert np.all(joints > biped.joint_lower) and np.all(joints < biped.joint_upper)
    # the file's costs are the discrete cost of its configurations, plan and on-line law alike
    assert problem.cost_of_configurations(plan.configurations).total == pytest.approx(plan.cost, rel=1e-12)
    online = np.array([s["q"] for s in plan.online_samples])
    assert problem.cost_of_configurations(online).total == pytest.approx(plan.online_cost, rel=1e-12)
    assert problem.rollout(plan.controls).cost == pytest.approx(plan.cost, rel=1e-9)
    header = plan.header
    assert header["parameters"]["planner"]["method"] == "lbfgs"
    assert header["parameters"]["scenario"]["gait"]["samples_transfer"] == 30
    assert header["parameters"]["law"]["dt"] == pytest.approx(0.01)
    assert (plan_path.parent / "plan.png").read_bytes()[:8] == PNG_SIGNATURE


def test_tracking_cost_within_five_percent(problem, plan, tracked):
    """Within 5 % of the plan's cost, and much nearer to it than the on-line law alone."""
    assert tracked.log.header["track"]["plan_cost"] == plan.cost
    assert all("tracking" in s["penalty"] for s in tracked.log.steps)
    cost = problem.cost_of_configurations(tracked.configurations).total
    assert cost <= 1.05 * plan.cost, (cost, plan.cost)
    assert abs(cost - plan.cost) < 0.2 * (plan.online_cost - plan.cost), (cost, plan.cost, plan.online_cost)
    assert min(s["com_margin"] for s in tracked.log.steps) >= 0


def test_tracker_returns_to_the_plan_after_a_payload(biped, climb, plan, tracked):
    """A disturbance-style payload (2 kg, l ahead of the chassis) during the first transfer,
    removed 15 samples later: the tracker leaves the plan, then rejoins it."""
    load = Payload(2.0, (mean_link_length(biped), 0.0, 0.0))
    appear, remove = 10, 25
    try:
        disturbed = track_plan(biped, plan, climb, events={appear: load.attach, remove: load.detach})
    finally:
        load.detach(biped)
    gap = np.abs(disturbed.configurations - tracked.configurations).max(axis=1)
    assert gap[:appear].max() < 1e-9
    assert gap[appear:remove].max() > 0.01, "the tracker should leave the plan to carry the payload"
    assert min(s["com_margin"] for s in disturbed.log.steps) >= 0
    after = gap[remove + 10:].max()
    assert after < 1e-6, f"10 samples after the payload left: {after:.3g} from the undisturbed tracker"
    away = np.abs(disturbed.configurations - plan.configurations).max(axis=1)
    assert away[remove + 10:].max() < 2 * np.abs(tracked.configurations - plan.configurations).max()


# ------------------------------------------------------------------ simulate --track
def test_track_run_checks_the_plan_against_robot_and_trajectory(biped, four_link_biped, plan_path):
    log = track_run(plan_path, biped, "climb-step", {"gait": CLIMB})
    assert log.header["track"]["plan"] == str(plan_path)
    with pytest.raises(PlanFileError, match="150 samples"):
        track_run(plan_path, biped, "climb-step", {"gait": GaitParameters(samples_transfer=25, dt=0.1)})
    with pytest.raises(PlanFileError, match="another feet trajectory"):
        track_run(plan_path, biped, "climb-step",
                  {"gait": GaitParameters(samples_transfer=30, samples_swing=30, dt=0.1, step_height=0.1)})
    with pytest.raises(PlanFileError, match="is a plan of 'climb-step', not of 'walk'"):
        track_run(plan_path, biped, "walk", {"gait": CLIMB})
    with pytest.raises(PlanFileError, match="is a plan for"):
        track_run(plan_path, four_link_biped, "climb-step", {"gait": CLIMB})
    with pytest.raises(InputError, match="massless"):
        track_run(plan_path, biped, "climb-step", {"gait": CLIMB, "massless_legs": True})


def test_an_objective_given_to_run_trajectory_is_the_one_minimised(biped, climb):
    """The gait's objective given explicitly runs the same law as the default."""
    trajectory = truncate(climb.trajectory, 12)
    objective = gait_objective(biped, climb.terrain)
    plain = run_trajectory(biped, trajectory, climb.terrain, scenario="t", parameters=climb.law, check=False)
    hooked = run_trajectory(biped, trajectory, climb.terrain, scenario="t", parameters=climb.law, check=False,
                            objective=objective)
    assert len(plain.steps) == len(hooked.steps)
    assert np.abs(np.array(plain.column("q")) - np.array(hooked.column("q"))).max() < 1e-12
    assert plain.column("status") == hooked.column("status")


# -------------------------------------------------------------------------- bad input
def test_bad_input(biped, climb, problem, plan_path, tmp_path):
    with pytest.raises(InputError, match="horizon of 0 steps"):
        PlanProblem(biped, climb.objective(biped), problem.targets[:1], climb.supports[:1], problem.q0)
    with pytest.raises(InputError, match="horizon = 0"):
        scenario_setup(biped, "climb-step", gait=CLIMB, horizon=0)
    bad = np.zeros(problem.control_shape)
    bad[7, 4] = np.nan
    with pytest.raises(InputError, match=r"u\[7\]\[4\] = nan"):
        problem.rollout(bad)
    with pytest.raises(InputError, match="controls of shape"):
        problem.cost(np.zeros((3, 3)))
    with pytest.raises(InputError, match="L-BFGS needs the true gradient"):
        solve(problem, bad * 0, method="lbfgs", adjoint="paper")
    with pytest.raises(InputError, match="method 'newton'"):
        solve(problem, np.zeros(problem.control_shape), method="newton")
    text = plan_path.read_text()
    truncated = tmp_path / "truncated.json"
    truncated.write_text(text[: len(text) // 2])
    with pytest.raises(PlanFileError, match="not valid JSON"):
        read_plan(truncated)
    document = json.loads(text)
    document["samples"][3]["q"][2] = float("nan")
    (tmp_path / "nan.json").write_text(json.dumps(document))
    with pytest.raises(PlanFileError, match=r"samples\[3\]\.q"):
        read_plan(tmp_path / "nan.json")
    document = json.loads(text)
    document["format"] = 2
    (tmp_path / "v2.json").write_text(json.dumps(document))
    with pytest.raises(PlanFileError, match="plan format 2"):
        read_plan(tmp_path / "v2.json")
    with pytest.raises(PlanFileError, match="does not exist"):
        read_plan(tmp_path / "missing.json")
    assert issubclass(PlanFileError, RedundoError)


def test_command_line_errors(capsys, tmp_path):
    with pytest.raises(SystemExit) as info:  # each scenario has its own options
        plan_main(["plan", "climb-step", "--strides", "2"])
    assert info.value.code == 2
    assert "unrecognized arguments: --strides 2" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:  # optimiser iterations are --max-iterations
        plan_main(["plan", "climb-step", "--iterations", "20"])
    assert info.value.code == 2
    assert plan_main(["plan", "climb-step", "--method", "lbfgs", "--adjoint", "paper"]) == 1
    assert "L-BFGS needs the exact gradient" in capsys.readouterr().err
    assert plan_main(["plan", "climb-step", "--plot", str(tmp_path / "fig.txt")]) == 1
    assert "unknown suffix" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        plan_main(["plan", "step-prep"])
    assert info.value.code == 2
    with pytest.raises(SystemExit) as info:
        plan_main(["plan", "climb-step", "--max-iterations", "0"])
    assert info.value.code == 2


def test_ctrl_c_writes_the_best_plan_whole(tmp_path):
    """SIGINT to a running `plan`: exit 130, a whole plan file, status interrupted. Its stderr
    is a terminal (a pseudo-terminal), so the progress bar shows: the test waits for it."""
    import pty

    out = tmp_path / "interrupted.json"
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    master, slave = pty.openpty()
    process = subprocess.Popen(
        [sys.executable, "-m", "redundo.planner", "plan", "disturbance", "--samples-transfer", "10",
         "--method", "gradient", "--max-iterations", "100000", "--out", str(out)],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    os.set_blocking(master, False)

    def read_terminal() -> bytes:
        try:
            return os.read(master, 65536)
        except (BlockingIOError, OSError):
            return b""

    seen, deadline = b"", time.monotonic() + 60
    try:
        while b"3/100000" not in seen and time.monotonic() < deadline and process.poll() is None:
            seen += read_terminal()
            time.sleep(0.05)
        assert b"3/100000" in seen, seen.decode(errors="replace")  # tqdm's "n/total"
        process.send_signal(signal.SIGINT)
        try:
            stdout, _ = process.communicate(timeout=60)
        finally:
            process.kill()
        for _ in range(20):
            chunk = read_terminal()
            if not chunk:
                break
            seen += chunk
    finally:
        os.close(master)
    stderr = seen
    assert process.returncode == 130, (stdout.decode(), stderr.decode(errors="replace"))
    plan = read_plan(out)
    assert plan.header["status"] == "interrupted"
    assert plan.header["iterations"] >= 3
    assert plan.cost == pytest.approx(min(plan.cost_history), abs=1e-9)
    assert plan.cost <= plan.online_cost
    assert b"best plan so far" in stderr


# ------------------------------------------------------------------ the crawl (a quadruped)
@pytest.mark.slow  # an optimised plan
def test_crawl_is_planned_and_tracked_on_solo12(tmp_path, capsys):
    """The crawl on Solo-12, its first 40 samples (settle and the first unload), by the
    command: L-BFGS from the on-line law lowers the cost, the plan file reads back, and
    simulate --track follows it with the CoM inside the support."""
    from redundo.model.robot import URDF_DIR, load_robot

    path = tmp_path / "crawl-plan.json"
    assert plan_main(["plan", "crawl", "--robot", "solo12", "--horizon", "40",
                      "--max-iterations", "10", "--out", str(path)]) == 0
    printed = capsys.readouterr().out
    assert "crawl on solo: 41 samples" in printed, printed
    plan = read_plan(path)
    assert plan.cost < plan.online_cost, (plan.cost, plan.online_cost)
    solo12 = load_robot(spec=URDF_DIR / "solo12.toml")
    assert plan.configurations.shape == (41, solo12.nq)
    log = track_run(path, solo12, "crawl", {"gait": GaitParameters()})
    assert log.header["track"]["plan"] == str(path)
    assert min(s["com_margin"] for s in log.steps) >= 0
    with pytest.raises(PlanFileError, match="another feet trajectory"):
        track_run(path, solo12, "crawl", {"gait": GaitParameters(samples_transfer=30)})
