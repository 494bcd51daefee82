"""The periodic plan of a steady gait and the receding horizon (issue 15).

On a faster walk than the default (20 samples per transfer, 15 per swing: a 70-sample
cycle) so that the suite stays quick; the default walk and Solo-12's crawl are measured by
tools/mpc_horizon.py. The periodic plan must close its cycle (end = start + stride to 1e-6)
and cost, repeated over the cycles of a 4-stride walk, within 0.5 % of the 4-cycle plan; the
receding horizon must beat the on-line law in closed loop with the law's guarantees (the
feet on their targets at the end of every sample, the CoM inside its region), record its
per-tick times in the header, and rejoin its plan after a disturbance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from redundo.errors import InputError, ScenarioError
from redundo.gait.schedule import GaitParameters
from redundo.io.logformat import HEADER_KEYS
from redundo.model.geometry import mean_link_length
from redundo.planner.command import main as plan_main
from redundo.planner.mpc import Lbfgs, MpcParameters, RecedingHorizon, run_mpc
from redundo.planner.periodic import compare_cycles, cycle_setup, find_cycle, make_periodic_plan
from redundo.planner.planfile import read_plan
from redundo.planner.setup import problem_of, run_online, scenario_setup
from redundo.planner.solvers import SolverParameters, lbfgs
from redundo.scenarios.gait_scenarios import Payload
from redundo.simulation.trajectory import run_trajectory
from redundo.summary import summarise

FAST = GaitParameters(samples_transfer=20, samples_swing=15)


@pytest.fixture(scope="module")
def walk(biped):
    """Five strides: the first transfer is not yet steady (its CoM region grows out of the
    settle's); from the first swing on, four cycles repeat."""
    return scenario_setup(biped, "walk", gait=FAST, strides=5)


@pytest.fixture(scope="module")
def online(biped, walk):
    return run_online(biped, walk)


@pytest.fixture(scope="module")
def periodic(biped, online):
    return make_periodic_plan(biped, "walk", gait=FAST, strides=5, online=online)


def test_the_walks_cycle_is_found(biped, walk):
    cycle = find_cycle(walk.trajectory, walk.supports)
    assert (cycle.first, cycle.samples, cycle.count) == (22, 70, 4)  # from the first swing on (settle 2)
    assert cycle.stride == pytest.approx([0.6 * mean_link_length(biped), 0.0, 0.0])
    one = cycle_setup(walk, cycle)
    assert len(one.trajectory) == 71 and one.trajectory.phase[0] == one.trajectory.phase[-1]
    with pytest.raises(ScenarioError, match="no steady cycle"):
        climb = scenario_setup(biped, "climb-step", gait=FAST)
        find_cycle(climb.trajectory, climb.supports)


@pytest.mark.slow  # an optimised plan
def test_the_periodic_plan_closes_its_cycle(biped, periodic):
    q = periodic.configurations
    gap = np.abs(biped.difference(q[0] + periodic.shift, q[-1])).max()
    assert gap < 1e-6, f"end of cycle off the shifted start by {gap:.3g}"
    assert periodic.residual == pytest.approx(gap, abs=1e-12)
    assert periodic.cost < periodic.online_cost.total
    # reused for every cycle: consecutive cycles meet, each shifted by the stride
    for k in range(1, periodic.cycle.count):
        boundary = periodic.cycle.first + k * periodic.cycle.samples
        assert np.abs(biped.difference(periodic.configuration_at(boundary),
                                       q[0] + k * periodic.shift)).max() < 1e-12
    assert periodic.configuration_at(0) is None


@pytest.mark.slow
def test_reusing_the_cycle_is_within_half_a_percent_of_planning_all_cycles(periodic):
    comparison = compare_cycles(periodic, 4, iterations=300)
    assert comparison.whole_cost <= comparison.repeated_cost + 1e-9
    assert comparison.gap_percent < 0.5, comparison
    assert comparison.repeated_cost < comparison.online_cost


@pytest.mark.slow
def test_plan_periodic_command(tmp_path, capsys):
    out = tmp_path / "cycle.json"
    assert plan_main(["plan", "walk", "--periodic", "--samples-transfer", "20", "--samples-swing", "15",
                      "--strides", "4", "--compare-cycles", "2", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "the steady cycle is samples 22..92" in printed
    assert "2 cycles: the cycle repeated" in printed
    plan = read_plan(out)
    assert len(plan.samples) == 71 and len(plan.controls) == 70
    assert plan.header["periodic"]["residual"] < 1e-6
    assert plan.header["parameters"]["planner"]["periodic"] is True
    with pytest.raises(SystemExit) as info:  # climb-step has no steady cycle: no --periodic option
        plan_main(["plan", "climb-step", "--periodic"])
    assert info.value.code == 2


@pytest.mark.slow
def test_receding_horizon_beats_the_online_law_in_closed_loop(biped, walk, online, periodic):
    """Closed-loop cost below the on-line law's, at least half of the gap to the whole plan
    closed, the feet on their targets (1e-4 m) at every sample's end, the CoM inside."""
    two = scenario_setup(biped, "walk", gait=FAST, strides=2)
    base = run_online(biped, two)
    problem = problem_of(biped, two, base.configurations[0], engine="compiled")
    online_cost = problem.cost_of_configurations(base.configurations).total
    whole = lbfgs(problem, problem.rollout_following(base.configurations).controls,
                  parameters=SolverParameters(iterations=300))
    run = run_mpc(biped, two, periodic=periodic, parameters=MpcParameters(horizon=25), online=base)
    cost = problem.cost_of_configurations(run.configurations).total
    closed = (online_cost - cost) / (online_cost - whole.cost)
    assert cost < online_cost and closed >= 0.5, (cost, online_cost, whole.cost, closed)
    ends: dict[int, float] = {}
    for step in run.log.steps:
        if step["phase"] != "final":
            ends[step["i"]] = step["feet_error_next"]
    assert max(ends.values()) < 1e-4, f"feet {max(ends.values()):.3g} m off at a sample's end"
    assert min(s["com_margin"] for s in run.log.steps) >= 0
    mpc = run.log.header["mpc"]
    assert mpc["horizon"] == 25 and mpc["periodic"] and mpc["ticks"] == len(two.trajectory) - 1
    assert 0 < mpc["tick_median"] <= mpc["tick_p99"] <= mpc["tick_max"]
    assert "mpc" in {key.name for key in HEADER_KEYS}
    assert "receding horizon: 25 samples" in summarise(run.log)


def test_default_horizon_fits_the_tick_budget(biped, walk, online):
    planner = RecedingHorizon(biped, walk, online.configurations[0], None, MpcParameters(tick_budget=0.003))
    longer = RecedingHorizon(biped, walk, online.configurations[0], None, MpcParameters(tick_budget=0.03))
    assert 5 <= planner.horizon < longer.horizon
    assert planner.calibration["fits"] > 0


def test_the_inner_steps_time_is_taken_from_the_tick_budget(biped, walk, online):
    """The plan gets what the sample's inner steps leave of the tick: their time per sample is
    the on-line law's own run's (timed), and none left gives the shortest horizon."""
    assert online.seconds > 0
    settled, budget = online.configurations[0], MpcParameters(tick_budget=0.03)
    free = RecedingHorizon(biped, walk, settled, None, budget)
    taken = RecedingHorizon(biped, walk, settled, None, budget, inner=0.02)
    assert taken.calibration["inner"] == 0.02
    assert taken.calibration["fits"] < free.calibration["fits"]
    assert RecedingHorizon(biped, walk, settled, None, budget, inner=0.05).horizon == budget.shortest
    for bad in (-1.0, math.nan, True):
        with pytest.raises(InputError, match="inner"):
            RecedingHorizon(biped, walk, settled, None, budget, inner=bad)


@pytest.mark.slow
def test_the_law_meets_a_disturbance_and_rejoins_the_plan(biped, online, periodic):
    """A 2 kg payload during a transfer, removed 15 samples later: the law keeps the CoM in
    by redundancy while the receding horizon replans, then the run rejoins the undisturbed one."""
    two = scenario_setup(biped, "walk", gait=FAST, strides=2)
    base = run_online(biped, two)
    parameters = MpcParameters(horizon=15)
    calm = run_mpc(biped, two, periodic=periodic, parameters=parameters, online=base)
    load = Payload(2.0, (mean_link_length(biped), 0.0, 0.0))
    appear, remove = 10, 25
    try:
        disturbed = run_mpc(biped, two, periodic=periodic, parameters=parameters, online=base,
                            events={appear: load.attach, remove: load.detach})
    finally:
        load.detach(biped)
    gap = np.abs(disturbed.configurations - calm.configurations).max(axis=1)
    assert gap[:appear].max() < 1e-9
    assert gap[appear:remove].max() > 1e-3, "the payload should move the robot off its plan"
    assert min(s["com_margin"] for s in disturbed.log.steps) >= 0
    assert gap[remove + 30:].max() < 0.1 * gap[appear:remove].max()


def test_posture_source_and_bad_input(biped, walk, online):
    """run_trajectory asks a posture source once per sample (and for the final settle)."""
    asked: list[int] = []

    def source(n, q):
        asked.append(n)
        return online.configurations[min(n, len(online.configurations) - 1)]

    short = scenario_setup(biped, "walk", gait=FAST, strides=2)
    run_trajectory(biped, short.trajectory, short.terrain, scenario="walk", parameters=short.law,
                   postures=source, tracking_weight=100.0)
    assert asked == list(range(len(short.trajectory) + 1))
    with pytest.raises(InputError, match="iterations = 0"):
        MpcParameters(iterations=0)
    with pytest.raises(InputError, match="tick_budget"):
        MpcParameters(tick_budget=-1.0)
    with pytest.raises(InputError, match="walk', 'crawl'"):
        make_periodic_plan(biped, "climb-step")
    lbfgs_memory = Lbfgs(3)
    lbfgs_memory.add(np.ones((2, 2)), -np.ones((2, 2)))  # negative curvature: not kept
    assert not lbfgs_memory.pairs
    g = np.arange(4.0).reshape(2, 2)
    assert np.allclose(lbfgs_memory.direction(g), -g)


@pytest.mark.slow
def test_simulate_mpc_command(tmp_path, capsys):
    """`redundo simulate walk --mpc --mpc-horizon N --mpc-iterations K`: the run log's header
    has mpc with its tick times, the summary prints them; the options without --mpc and
    --mpc with --track are refused."""
    from redundo.cli import main as cli_main
    from redundo.io import runlog

    out = tmp_path / "mpc.json"
    fast = ["--samples-transfer", "20", "--samples-swing", "15"]
    assert cli_main(["simulate", "walk", *fast, "--mpc", "--mpc-horizon", "8", "--mpc-iterations", "3",
                     "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "receding horizon: 8 samples, 3 L-BFGS iterations at most, periodic plan" in printed
    header = runlog.read(out).header
    mpc = header["mpc"]
    assert (mpc["horizon"], mpc["iterations"]) == (8, 3)
    assert mpc["closed_loop_cost"] < mpc["online_cost"]
    assert all(mpc[k] > 0 for k in ("tick_median", "tick_p99", "tick_max"))
    assert cli_main(["simulate", "walk", *fast, "--mpc-horizon", "8"]) == 1
    assert "apply with --mpc only" in capsys.readouterr().err
    assert cli_main(["simulate", "walk", "--mpc", "--track", str(out)]) == 1
    assert "give one" in capsys.readouterr().err


@pytest.mark.slow
def test_a_log_keeping_one_step_in_n_gives_the_same_closed_loop(biped, online, periodic):
    """`simulate walk --mpc --every N` stopped with "no end-of-sample configuration" (the log
    keeps one step in N): the end of each sample is then what the posture source is given at
    the next one, the same configuration the full log holds."""
    two = scenario_setup(biped, "walk", gait=FAST, strides=2)
    base = run_online(biped, two)
    asked: dict[int, np.ndarray] = {}

    def source(n, q):
        asked[n] = np.array(q)
        return base.configurations[min(n, len(base.configurations) - 1)]

    full = run_online(biped, two, postures=source, tracking_weight=100.0)
    starts = np.array([asked[n] for n in range(1, len(two.trajectory) + 1)])
    assert np.abs(starts - full.configurations).max() == 0.0
    parameters = MpcParameters(horizon=8, iterations=3)
    every = run_mpc(biped, two, periodic=periodic, parameters=parameters, online=base, every=7)
    assert every.log.header["every"] == 7 and len(every.log.steps) < len(two.trajectory) * 3
    whole = run_mpc(biped, two, periodic=periodic, parameters=parameters, online=base)
    assert np.abs(every.configurations - whole.configurations).max() < 1e-12
    # a plan's configurations tracked (simulate --track --every N): the same run as with the full log
    plan = list(whole.configurations)
    tracked = run_online(biped, two, postures=plan, tracking_weight=100.0)
    sparse = run_online(biped, two, postures=plan, tracking_weight=100.0, every=7)
    assert np.abs(sparse.configurations - tracked.configurations).max() < 1e-12
    with pytest.raises(ScenarioError, match="no end-of-sample configuration"):
        run_online(biped, two, every=7)  # nothing tracked: the log is all there is
