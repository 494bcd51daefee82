"""One cycle of a steady gait, planned once with a periodic boundary, reused for every cycle.

A steady gait (the walk's strides, the crawl's cycles) repeats its contact schedule: after
one cycle of T samples every foot has moved by the same stride s and the phases start
again (:func:`find_cycle` reads the cycle off the trajectory). Its plan chooses where it
starts, q_0 on the feet task's manifold at the cycle's first sample (the compiled problem's
*free start*), and the null-space controls of the cycle, so that

.. math::

    \\min C_{\\text{cycle}} \\quad \\text{subject to} \\quad c = q_T \\ominus (q_0 + s) = 0,

q_0 + s the start shifted by the stride (:func:`redundo.planner.compiled.base_shift`). It is
solved by an augmented Lagrangian: L-BFGS on C + lambda^T c + 1/2 sum mu_i c_i^2, then
lambda <- lambda + mu c, mu multiplied by 10 while |c| does not fall below a quarter of its
last value, until |c|_inf <= ``tolerance``. The plan of every cycle of the gait is then the
same one shifted by the stride (:meth:`PeriodicPlan.configuration_at`): the receding horizon
takes its warm start and terminal cost from it (:mod:`redundo.planner.mpc`), and
:func:`compare_cycles` scores k repetitions against the plan of k cycles at once (both with
a free start), which it can only approach: a repetition is one of the k-cycle plans.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputError, ScenarioError
from ..gait.schedule import GaitParameters
from ..gait.trajectory import FeetTrajectory
from ..model.robot import Robot
from ..objective.support import Interval, Polygon, SupportRegion
from .compiled import CompiledProblem, base_shift
from .planfile import FORMAT, KIND, header_records, sample_entries
from .problem import CostBreakdown
from .setup import OnlineRun, PlanningSetup, run_online, scenario_setup
from .solvers import PlanResult, Progress, SolverParameters, lbfgs

__all__ = ["Cycle", "find_cycle", "same_region", "cycle_setup", "PeriodicPlan", "make_periodic_plan",
           "compare_cycles",
           "CycleComparison", "PERIODIC_SCENARIOS"]

PERIODIC_SCENARIOS = ("walk", "crawl")


@dataclass(frozen=True)
class Cycle:
    """Where a trajectory's steady cycle is: samples first .. first + samples, repeated
    *count* times, each time *stride* further (every foot) [m]."""

    first: int
    samples: int
    """T: steps per cycle."""
    count: int
    stride: np.ndarray
    """(3,) the feet's displacement per cycle [m]."""

    @property
    def last(self) -> int:
        """The sample where the last cycle ends."""
        return self.first + self.count * self.samples


def same_region(a: SupportRegion, b: SupportRegion, stride: np.ndarray, tolerance: float = 1e-9) -> bool:
    """Whether region *b* is region *a* moved by *stride* (an interval's ends, a polygon's vertices)."""
    if isinstance(a, Interval) and isinstance(b, Interval):
        return abs(a.lo + stride[0] - b.lo) <= tolerance and abs(a.hi + stride[0] - b.hi) <= tolerance
    if isinstance(a, Polygon) and isinstance(b, Polygon):
        va, vb = np.asarray(a.vertices), np.asarray(b.vertices)
        return va.shape == vb.shape and bool(np.allclose(va + stride[:va.shape[1]], vb, atol=tolerance))
    return False


def find_cycle(trajectory: FeetTrajectory, supports: Sequence[SupportRegion]) -> Cycle:
    """The steady cycle of a gait's feet trajectory and its CoM regions *supports*: the first
    phase start k0 after the settle and the shortest period T such that samples k0 .. k0 + T
    repeat at least once (the phases, the contacts, every foot and every region moved by the
    same horizontal stride), and how many times they do. The first cycle after a settle may
    differ from the later ones (its first region grows out of the settle's): the cycle then
    starts one period later."""
    phases, n = trajectory.phase, len(trajectory)
    positions, contacts = trajectory.positions, trajectory.contacts
    starts = [k for k in range(1, n) if phases[k] != phases[k - 1] and phases[k] != "settle"]

    def repeats(first: int, period: int, count: int, stride: np.ndarray) -> bool:
        a = first + count * period
        if a + period >= n:
            return False
        j = np.arange(period + 1)
        if not np.allclose(positions[a + j], positions[first + j] + count * stride, atol=1e-9):
            return False
        return all(phases[a + k] == phases[first + k] and contacts[a + k] == contacts[first + k]
                   and same_region(supports[first + k], supports[a + k], count * stride)
                   for k in range(period))

    for first in starts:
        for period in range(2, (n - first) // 2 + 1):
            if phases[first + period] != phases[first] or phases[first + period - 1] == phases[first]:
                continue
            stride = positions[first + period] - positions[first]
            if not np.allclose(stride, stride[0], atol=1e-12) or abs(stride[0, 2]) > 1e-12 \
                    or not np.any(np.abs(stride[0]) > 1e-9):
                continue
            if not repeats(first, period, 1, stride[0]):
                continue
            count = 1
            while repeats(first, period, count, stride[0]):
                count += 1
            return Cycle(first, period, count, np.array(stride[0]))
    raise ScenarioError("no steady cycle in this trajectory: no samples after the settle repeat, with every "
                        "foot and CoM region one stride further (a walk or crawl of at least 3 strides or "
                        "cycles has one)")


def cycle_setup(setup: PlanningSetup, cycle: Cycle, cycles: int = 1) -> PlanningSetup:
    """*setup* cut to *cycles* cycles from the first (samples first .. first + cycles T)."""
    if not 1 <= cycles <= cycle.count:
        raise InputError(f"cycles = {cycles!r}: the trajectory has {cycle.count} steady cycle(s)")
    t = setup.trajectory
    rows = slice(cycle.first, cycle.first + cycles * cycle.samples + 1)
    trajectory = FeetTrajectory(t.feet, t.t[rows] - t.t[cycle.first], t.positions[rows], t.contacts[rows],
                                t.stance[rows], t.phase[rows])
    options = {**setup.options, "cycle": {"first": cycle.first, "samples": cycle.samples, "cycles": cycles,
                                          "stride": cycle.stride.tolist()}}
    return replace(setup, trajectory=trajectory, supports=setup.supports[rows], options=options)


@dataclass(eq=False)
class PeriodicPlan:
    """A planned cycle (see the module doc) and everything its plan file holds."""

    robot: Robot
    setup: PlanningSetup
    """the whole scenario's."""
    cycle: Cycle
    cycle_setup: PlanningSetup
    problem: CompiledProblem
    """the cycle's problem (free start, periodic terminal term)."""
    result: PlanResult
    """the last inner L-BFGS run."""
    online: OnlineRun
    """the on-line law's run on the whole trajectory."""
    online_cost: CostBreakdown
    """the on-line law's cost over the cycle (from its configuration at the cycle's start)."""
    residual: float
    """|q_T (-) (q_0 + s)|_inf."""
    outer: list[dict[str, float]] = field(default_factory=list)
    """per augmented Lagrangian iteration: cost, |c|_inf, mu, L-BFGS iterations."""
    seconds: float = 0.0

    @property
    def configurations(self) -> np.ndarray:
        """q_0 .. q_T of the cycle, (T + 1, nq)."""
        return self.result.rollout.configurations

    @property
    def shift(self) -> np.ndarray:
        return base_shift(self.robot, float(self.cycle.stride[0]))

    @property
    def cost(self) -> float:
        """C of the cycle (without the augmented Lagrangian's terms)."""
        return float(self.result.rollout.cost - self.result.rollout.terminal)

    @property
    def breakdown(self) -> CostBreakdown:
        return self.result.rollout.breakdown

    def configuration_at(self, sample: int) -> np.ndarray | None:
        """The plan's configuration at trajectory sample *sample* of the whole scenario (its
        cycle's, shifted by the cycles before it); None outside the steady cycles."""
        cycle = self.cycle
        if not cycle.first <= sample <= cycle.last:
            return None
        k, j = divmod(sample - cycle.first, cycle.samples)
        if k == cycle.count:
            k, j = k - 1, cycle.samples
        return np.asarray(self.configurations[j] + k * self.shift)

    def repeated(self, cycles: int) -> np.ndarray:
        """The plan of *cycles* cycles by repeating this one, ((cycles T + 1), nq)."""
        T = self.cycle.samples
        parts = [self.configurations[:T] + k * self.shift for k in range(cycles)]
        parts.append(self.configurations[T:] + (cycles - 1) * self.shift)
        return np.vstack(parts)

    def document(self) -> dict[str, Any]:
        """The plan file (:mod:`redundo.planner.planfile`, format 1, unchanged): the cycle's
        samples, its on-line counterpart, its T controls (the free start's first step is not
        one), and ``header.periodic``."""
        setup, problem, result = self.cycle_setup, self.problem, self.result
        trajectory = setup.trajectory
        samples = sample_entries(self.robot, self.breakdown, problem.targets, trajectory.t, trajectory.phase,
                                 setup.supports)
        online = sample_entries(self.robot, self.online_cost, problem.targets, trajectory.t, trajectory.phase,
                                setup.supports)
        header: dict[str, Any] = {
            **header_records(self.robot), "scenario": setup.scenario,
            "parameters": {
                "law": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(setup.law).items()},
                "penalty": {"exponent": self.robot.spec.exponent, "kappa": self.robot.spec.kappa,
                            "weights": dict(self.robot.spec.weights)},
                "scenario": setup.options, "iterations": setup.iterations,
                "planner": {"method": "lbfgs", "adjoint": "exact", "init": "online", "periodic": True,
                            "corrections": problem.corrections, "velocity_weight": problem.velocity_weight}},
            "terrain": setup.terrain.to_dict(), "feet": list(trajectory.feet), "samples": len(trajectory),
            "status": result.status, "message": result.message,
            "iterations": int(sum(o["iterations"] for o in self.outer)),
            "forward_passes": result.forward_passes, "backward_passes": result.backward_passes,
            "seconds": self.seconds, "gradient_norm": result.gradient_norm,
            "periodic": {"first": self.cycle.first, "samples": self.cycle.samples,
                         "cycles": self.cycle.count, "stride": self.cycle.stride.tolist(),
                         "residual": self.residual, "outer": self.outer},
        }
        return {"format": FORMAT, "kind": KIND, "header": {"redundo": __version__, **header},
                "samples": samples, "online_samples": online, "controls": result.controls[1:].tolist(),
                "cost_history": [o["cost"] for o in self.outer], "cost": self.cost,
                "online_cost": self.online_cost.total, "terms": self.breakdown.terms(),
                "online_terms": self.online_cost.terms()}


def _periodic_solve(problem: CompiledProblem, controls: np.ndarray, shift: np.ndarray, *, iterations: int,
                    tolerance: float, outer: int, mu: float,
                    progress: Progress | None) -> tuple[PlanResult, float, list[dict[str, float]]]:
    """The augmented Lagrangian of the module doc, from *controls*."""
    nv = problem.robot.nv
    weights = mu * problem.weights
    multiplier = np.zeros(nv)
    history: list[dict[str, float]] = []
    previous = np.inf
    result: PlanResult | None = None
    residual = np.inf
    for _ in range(outer):
        problem.set_terminal("periodic", weights=weights, multiplier=multiplier, shift=shift)
        result = lbfgs(problem, controls, parameters=SolverParameters(iterations=iterations),
                       progress=progress)
        controls = result.controls
        rollout = result.rollout
        configurations = rollout.configurations
        c = problem.robot.difference(configurations[0] + shift, configurations[-1])
        residual = float(np.max(np.abs(c)))
        history.append({"cost": float(rollout.cost - rollout.terminal), "residual": residual,
                        "mu": float(weights.max()), "iterations": result.iterations})
        if residual <= tolerance or result.status == "interrupted":  # Ctrl-C: the cycle so far
            break
        multiplier = multiplier + weights * c
        if residual > 0.25 * previous:
            weights = weights * 10.0
        previous = residual
    assert result is not None
    return result, residual, history


def make_periodic_plan(robot: Robot, scenario: str, *, gait: GaitParameters | None = None, strides: int = 2,
                       cycles: int = 2, iterations: int = 100, tolerance: float = 1e-8, outer: int = 16,
                       mu: float = 1000.0, progress: Progress | None = None,
                       online: OnlineRun | None = None) -> PeriodicPlan:
    """Plan one steady cycle of *scenario* (``walk`` or ``crawl``, at least 3 strides or cycles:
    the first after the settle is not yet steady) with the periodic boundary (module doc):
    *iterations* L-BFGS iterations per augmented Lagrangian iteration, at most *outer* of
    these, until |c|_inf <= *tolerance*; from the on-line law's run over the steady cycles
    (*online*, of the same trajectory, run here if not given), its second one shifted back
    by the stride."""
    import time

    if scenario not in PERIODIC_SCENARIOS:
        raise InputError(f"--periodic plans a steady gait: {list(PERIODIC_SCENARIOS)}, not {scenario!r}")
    start = time.perf_counter()
    setup = scenario_setup(robot, scenario, gait=gait, strides=max(strides, 3), cycles=max(cycles, 3))
    cycle = find_cycle(setup.trajectory, setup.supports)
    one = cycle_setup(setup, cycle)
    if online is None or len(online.configurations) != len(setup.trajectory):
        online = run_online(robot, setup)
    T = cycle.samples
    shift = base_shift(robot, float(cycle.stride[0]))
    problem = CompiledProblem(robot, one.objective(robot), one.targets(robot), one.supports,
                              online.configurations[cycle.first], one.law, 2, one.trajectory.t,
                              free_start=True)
    steady = cycle.first + T if cycle.count >= 2 else cycle.first
    follow = online.configurations[steady:steady + T + 1] - (steady - cycle.first) // T * shift
    warm = problem.rollout_following(np.vstack([online.configurations[cycle.first], follow])).controls
    result, residual, history = _periodic_solve(problem, warm, shift, iterations=iterations,
                                                tolerance=tolerance, outer=outer, mu=mu, progress=progress)
    online_cost = problem.cost_of_configurations(online.configurations[cycle.first:cycle.first + T + 1])
    return PeriodicPlan(robot, setup, cycle, one, problem, result, online, online_cost, residual, history,
                        time.perf_counter() - start)


@dataclass(frozen=True)
class CycleComparison:
    """k repetitions of the periodic plan against the plan of k cycles at once."""

    cycles: int
    repeated_cost: float
    """C of the periodic plan repeated k times, over the k cycles."""
    whole_cost: float
    """C of the k-cycle plan (free start, no boundary condition)."""
    online_cost: float
    """C of the on-line law over the same samples."""
    whole: PlanResult

    @property
    def gap_percent(self) -> float:
        """(repeated - whole) / whole [%]."""
        return 100.0 * (self.repeated_cost - self.whole_cost) / self.whole_cost


def compare_cycles(plan: PeriodicPlan, cycles: int = 4, *, iterations: int = 1000) -> CycleComparison:
    """Score *cycles* repetitions of *plan* against the *cycles*-cycle plan made here on the
    same trajectory (L-BFGS with a free start, *iterations* at most, from the repetition
    itself and from the on-line law's run: the better of the two, so that a start already at
    a stationary point does not decide alone); the trajectory must hold that many cycles."""
    robot = plan.robot
    if cycles > plan.cycle.count:
        raise InputError(f"{cycles} cycles to compare: the plan's trajectory has {plan.cycle.count} (plan it "
                         "with more strides or cycles)")
    many = cycle_setup(plan.setup, plan.cycle, cycles)
    problem = CompiledProblem(robot, many.objective(robot), many.targets(robot), many.supports,
                              plan.configurations[0], many.law, 2, many.trajectory.t, free_start=True)
    repeated = plan.repeated(cycles)
    repeated_cost = problem.cost_of_configurations(repeated).total
    first = plan.cycle.first
    law = plan.online.configurations[first:first + cycles * plan.cycle.samples + 1]
    online = problem.cost_of_configurations(law).total
    whole = None
    for start in (repeated, law):
        warm = problem.rollout_following(np.vstack([start[:1], start])).controls
        result = lbfgs(problem, warm, parameters=SolverParameters(iterations=iterations))
        if whole is None or result.cost < whole.cost:
            whole = result
    assert whole is not None
    return CycleComparison(cycles, repeated_cost, whole.cost, online, whole)
