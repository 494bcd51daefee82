"""Making a plan of a scenario: the on-line law's run, the problem, a solver, the document.

:func:`make_plan` runs the on-line law on the scenario's trajectory (its settled
configuration at sample 0 is the plan's q_0, and its end-of-sample configurations are
scored by the same cost: ``online_cost``), starts the solver from the controls that
follow the on-line law (``init="online"``, so the plan starts at the on-line cost and
only improves on it) or from u = 0 (``init="zero"``), and returns a :class:`Plan` whose
:meth:`~Plan.document` is the plan file (:mod:`redundo.planner.planfile`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputError
from ..gait.schedule import GaitParameters
from ..law.parameters import LawParameters
from ..model.robot import Robot
from .names import INITS
from .planfile import FORMAT, KIND, header_records, sample_entries
from .problem import CostBreakdown
from .setup import ENGINES, OnlineRun, PlanningSetup, problem_of, run_online, scenario_setup
from .solvers import PlanResult, Progress, SolverParameters, solve

__all__ = ["Plan", "make_plan", "INITS"]



@dataclass(frozen=True, eq=False)
class Plan:
    """A solved plan with everything its file holds."""

    setup: PlanningSetup
    problem: Any
    """the problem solved (:class:`~redundo.planner.compiled.CompiledProblem` or the reference)."""
    online: OnlineRun
    online_cost: CostBreakdown
    result: PlanResult
    init: str
    solver: SolverParameters

    @property
    def cost(self) -> float:
        return self.result.cost

    @property
    def breakdown(self) -> CostBreakdown:
        return self.result.rollout.breakdown

    def samples(self, breakdown: CostBreakdown | None = None) -> list[dict[str, Any]]:
        b = self.breakdown if breakdown is None else breakdown
        trajectory = self.setup.trajectory
        return sample_entries(self.problem.robot, b, self.problem.targets, trajectory.t, trajectory.phase,
                              self.setup.supports)

    def summary(self) -> dict[str, float]:
        """The figures the command prints: costs, tracking and margins."""
        samples = self.samples()
        gain = self.online_cost.total - self.cost
        return {"cost": self.cost, "online_cost": self.online_cost.total, "gain": gain,
                "gain_percent": 100.0 * gain / self.online_cost.total,
                "largest_feet_error": max(s["feet_error"] for s in samples),
                "lowest_com_margin": min(s["com_margin"] for s in samples)}

    def document(self) -> dict[str, Any]:
        """The plan file's content (see :mod:`redundo.planner.planfile`)."""
        robot, problem, result = self.problem.robot, self.problem, self.result
        header: dict[str, Any] = {
            **header_records(robot),
            "scenario": self.setup.scenario,
            "parameters": {
                "law": {k: (list(v) if isinstance(v, tuple) else v)
                        for k, v in asdict(self.setup.law).items()},
                "penalty": {"exponent": robot.spec.exponent, "kappa": robot.spec.kappa,
                            "weights": dict(robot.spec.weights)},
                "scenario": self.setup.options,
                "iterations": self.setup.iterations,
                "planner": {"method": result.method, "adjoint": result.adjoint, "init": self.init,
                            "corrections": problem.corrections, "velocity_weight": problem.velocity_weight,
                            **asdict(self.solver)},
            },
            "terrain": self.setup.terrain.to_dict(),
            "feet": list(self.setup.trajectory.feet),
            "samples": len(self.setup.trajectory),
            "status": result.status, "message": result.message, "iterations": result.iterations,
            "forward_passes": result.forward_passes, "backward_passes": result.backward_passes,
            "seconds": result.seconds, "gradient_norm": result.gradient_norm,
        }
        return {
            "format": FORMAT, "kind": KIND,
            "header": {"redundo": __version__, **header},
            "samples": self.samples(),
            "online_samples": self.samples(self.online_cost),
            "controls": result.controls.tolist(),
            "cost_history": list(result.cost_history),
            "cost": self.cost,
            "online_cost": self.online_cost.total,
            "terms": self.breakdown.terms(),
            "online_terms": self.online_cost.terms(),
        }


def make_plan(robot: Robot, scenario: str, *, gait: GaitParameters | None = None,
              parameters: LawParameters | None = None, strides: int = 2, cycles: int = 2,
              horizon: int | None = None,
              method: str = "lbfgs", adjoint: str = "exact", init: str = "online",
              solver: SolverParameters | None = None, corrections: int = 2, velocity_weight: float = 1e4,
              progress: Progress | None = None, online_solver: str = "qp", engine: str = "compiled") -> Plan:
    """Plan *scenario* on *robot* (see the module doc) on *engine* (``compiled``, or the
    ``reference`` the tests hold it equal to)."""
    if init not in INITS:
        raise InputError(f"init {init!r}; valid: {list(INITS)}")
    if engine not in ENGINES:
        raise InputError(f"engine {engine!r}; valid: {list(ENGINES)}")
    solver = solver or SolverParameters()
    setup = scenario_setup(robot, scenario, gait=gait, parameters=parameters, strides=strides,
                           cycles=cycles, horizon=horizon)
    online = run_online(robot, setup, solver=online_solver)
    problem = problem_of(robot, setup, online.configurations[0], corrections, velocity_weight, engine)
    online_cost = problem.cost_of_configurations(online.configurations)
    if init == "online":
        controls = problem.rollout_following(online.configurations).controls
    else:
        controls = np.zeros(problem.control_shape)
    result = solve(problem, controls, method=method, adjoint=adjoint, parameters=solver, progress=progress)
    return Plan(setup, problem, online, online_cost, result, init, solver)
