"""What a plan is made for: a scenario's feet trajectory, terrain and law, and the on-line
law's run on it.

:func:`scenario_setup` builds the same trajectory, terrain and law parameters as the
scenarios of :mod:`redundo.scenarios.gait_scenarios` (``climb-step``, ``walk``,
``disturbance`` without its payload: a plan knows nothing of a disturbance) and
:mod:`redundo.scenarios.crawl` (``crawl``, quadrupeds), and
:func:`run_online` runs the on-line law on it through
:func:`redundo.simulation.trajectory.run_trajectory`, as ``redundo simulate`` does, and
extracts its end-of-sample configurations (the configuration after the last inner
iteration of each sample; for sample 0, after it settled).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError, ScenarioError
from ..gait.schedule import (
    GaitParameters,
    climb_step_trajectory,
    crawl_order,
    crawl_trajectory,
    hold_trajectory,
    stride_length,
    walk_trajectory,
)
from ..gait.trajectory import FeetTrajectory, target_supports
from ..io.runlog import RunLog
from ..law.parameters import LawParameters
from ..model.robot import Robot
from ..model.task import task_of
from ..model.terrain import Terrain
from ..objective.objective import Objective, gait_objective
from ..objective.support import SupportRegion
from ..scenarios.gait_scenarios import (
    HOLD_SAMPLES,
    disturbance_law,
    disturbance_lift,
    start_feet,
    with_velocity_bound,
)
from ..simulation.trajectory import Event, PostureSource, run_trajectory
from .names import PLANNABLE
from .problem import PlanProblem

__all__ = ["PLANNABLE", "PlanningSetup", "scenario_setup", "OnlineRun", "run_online", "end_of_sample",
           "truncate", "problem_of", "ENGINES"]



@dataclass(frozen=True, eq=False)
class PlanningSetup:
    """One scenario's feet trajectory, terrain, law and what the run log header says of it."""

    scenario: str
    trajectory: FeetTrajectory
    terrain: Terrain
    law: LawParameters
    """the on-line law's parameters, with the joint velocity bound of one inner step."""
    iterations: int
    """the on-line law's inner iterations per sample."""
    supports: tuple[SupportRegion, ...]
    """the CoM target region of every sample (:func:`redundo.gait.trajectory.target_supports`)."""
    options: dict[str, Any] = field(default_factory=dict)
    """the scenario's own parameters (gait, strides, ...), JSON-ready."""
    disturbance: dict[str, Any] | None = None
    """for ``disturbance``: the sample where the hold starts (``hold_sample``), the stance foot
    and the lift."""

    def targets(self, robot: Robot) -> np.ndarray:
        """x_0 .. x_N: the feet task vector of every sample."""
        return np.array([task_of(robot.spec, p) for p in self.trajectory.positions])

    def objective(self, robot: Robot) -> Objective:
        return gait_objective(robot, self.terrain)


def scenario_setup(robot: Robot, scenario: str, *, gait: GaitParameters | None = None,
                   parameters: LawParameters | None = None, strides: int = 2, cycles: int = 2,
                   horizon: int | None = None) -> PlanningSetup:
    """The trajectory, terrain and law of *scenario* (one of :data:`PLANNABLE`), as the
    scenario builds them (*strides*: walk's, *cycles*: crawl's, with its default feet
    order); *horizon* keeps its first horizon + 1 samples."""
    if scenario not in PLANNABLE:
        raise ScenarioError(f"scenario {scenario!r} cannot be planned; valid: {list(PLANNABLE)} "
                            "(step-prep has no trajectory: its target does not move)")
    gait = gait or GaitParameters()
    options: dict[str, Any] = {"gait": asdict(gait)}
    disturbance = None
    if scenario == "climb-step":
        trajectory, terrain = climb_step_trajectory(robot, start_feet(robot), gait)
        options["step_height"] = terrain.steps[0].height
        law = parameters or LawParameters()
    elif scenario == "walk":
        trajectory, terrain = walk_trajectory(robot, start_feet(robot), strides, gait)
        options["strides"] = strides
        options["stride"] = stride_length(robot, gait)
        law = parameters or LawParameters()
    elif scenario == "crawl":
        start = start_feet(robot)
        order = crawl_order(robot, start)
        trajectory, terrain = crawl_trajectory(robot, start, cycles, gait, order)
        options.update(cycles=cycles, stride=stride_length(robot, gait), order=list(order))
        law = parameters or LawParameters()
    else:
        # gait_scenarios.disturbance's defaults: stand on the first foot, the others lifted
        stance_foot = robot.spec.foot_names[0]
        lift = disturbance_lift(robot)
        trajectory = hold_trajectory(robot, start_feet(robot), stance_foot, lift, HOLD_SAMPLES, gait)
        terrain = Terrain.flat()
        law = parameters or disturbance_law()
        disturbance = {"hold_sample": trajectory.phase.index("hold"), "stance_foot": stance_foot,
                       "lift": lift}
        options.update(disturbance)
    # the CoM regions of the whole trajectory, cut with it (a transfer's region depends on its length)
    supports = tuple(target_supports(robot.spec, trajectory))
    if horizon is not None:
        trajectory = truncate(trajectory, horizon)
        supports = supports[:len(trajectory)]
        options["horizon"] = horizon
    return PlanningSetup(scenario, trajectory, terrain, with_velocity_bound(law, gait), gait.iterations,
                         supports,
                         options, disturbance)


def truncate(trajectory: FeetTrajectory, horizon: int) -> FeetTrajectory:
    """The first *horizon* + 1 samples of *trajectory*."""
    if isinstance(horizon, bool) or not isinstance(horizon, int) or not 1 <= horizon < len(trajectory):
        raise InputError(f"horizon = {horizon!r}: must be an integer in 1..{len(trajectory) - 1} "
                         f"(the trajectory has {len(trajectory)} samples)")
    n = horizon + 1
    return FeetTrajectory(trajectory.feet, trajectory.t[:n], trajectory.positions[:n],
                          trajectory.contacts[:n], trajectory.stance[:n], trajectory.phase[:n])


@dataclass(frozen=True, eq=False)
class OnlineRun:
    """The on-line law's run on a setup's trajectory and its end-of-sample configurations."""

    log: RunLog
    configurations: np.ndarray
    """(N + 1, nq): q after the last inner iteration of each sample."""
    seconds: float = math.nan
    """[s] the wall-clock time of the run (its preflight, its samples' inner steps with their
    log, its final settle)."""


def end_of_sample(log: RunLog, samples: int) -> np.ndarray:
    """The configuration after the last inner step of each trajectory sample, (samples, nq):
    the configuration of the step that follows it, when the log holds both (a log keeping one
    step in N lacks them: a sample's last kept step is then not its last step)."""
    steps = log.steps
    out: list[Any] = [None] * samples
    for k, step in enumerate(steps[:-1]):
        after = steps[k + 1]
        if step["phase"] != "final" and 0 <= step["i"] < samples and after["k"] == step["k"] + 1 \
                and (after["i"] != step["i"] or after["phase"] == "final"):
            out[step["i"]] = after["q"]
    missing = [n for n, q in enumerate(out) if q is None]
    if missing:
        raise ScenarioError(f"the on-line run has no end-of-sample configuration for samples {missing[:5]}")
    return np.array(out, dtype=float)


def run_online(robot: Robot, setup: PlanningSetup, *, solver: str = "qp", final_steps: int = 2000,
               postures: Sequence[np.ndarray] | PostureSource | None = None,
               tracking_weight: float | None = None,
               events: Mapping[int, Event] | None = None, header: dict[str, Any] | None = None,
               check: bool = True, entries: list[dict[str, Any]] | None = None, **run: Any) -> OnlineRun:
    """Run the on-line law on *setup* (tracking *postures*, a plan's configurations, with
    *tracking_weight* if given: see :mod:`redundo.planner.tracking`) and collect its
    end-of-sample configurations: from the log, or, when the log keeps one step in N
    (``every`` > 1) and *postures* are given, from what the posture source is given (the
    configuration at the start of each sample is the end of the one before; a sequence of
    postures is then asked as a source)."""
    seen: dict[int, np.ndarray] = {}
    samples = len(setup.trajectory)
    if postures is not None and not callable(postures) and run.get("every", 1) != 1:
        fixed = list(postures)  # the same targets, asked sample by sample (to see each start)
        if len(fixed) != samples:
            raise InputError(f"{len(fixed)} postures to track for {samples} samples: need one per sample")

        def planned(n: int, q: np.ndarray) -> np.ndarray:
            return fixed[min(n, samples - 1)]

        postures = planned
    if callable(postures):
        source = postures

        def asked(n: int, q: np.ndarray) -> np.ndarray:
            seen[n] = np.array(q)
            return source(n, q)

        postures = asked
    start = time.perf_counter()
    log = run_trajectory(robot, setup.trajectory, setup.terrain, scenario=setup.scenario, solver=solver,
                         parameters=setup.law, iterations=setup.iterations, final_steps=final_steps,
                         events=events, check=check, header={**setup.options, **(header or {})},
                         postures=postures, tracking_weight=tracking_weight, entries=entries, **run)
    seconds = time.perf_counter() - start
    if run.get("every", 1) != 1 and all(n in seen for n in range(1, samples + 1)):
        return OnlineRun(log, np.array([seen[n] for n in range(1, samples + 1)]), seconds)
    return OnlineRun(log, end_of_sample(log, samples), seconds)


ENGINES = ("compiled", "reference")
"""``compiled``: :class:`redundo.planner.compiled.CompiledProblem`, what plans run on;
``reference``: :class:`redundo.planner.problem.PlanProblem`, its oracle."""


def problem_of(robot: Robot, setup: PlanningSetup, q0: np.ndarray, corrections: int = 2,
               velocity_weight: float = 1e4, engine: str = "reference") -> Any:
    """The discrete problem on *setup*'s trajectory from *q0* (see :mod:`redundo.planner.problem`)
    on *engine* (:data:`ENGINES`)."""
    if engine not in ENGINES:
        raise InputError(f"engine {engine!r}; valid: {list(ENGINES)}")
    arguments = (robot, setup.objective(robot), setup.targets(robot), setup.supports, q0, setup.law,
                 corrections, setup.trajectory.t, velocity_weight)
    if engine == "compiled":
        from .compiled import CompiledProblem

        return CompiledProblem(*arguments)
    return PlanProblem(*arguments)
