"""The paper's first simulation: preparing a step (section 4, fig. 1-3).

From a double-support stance computed from the spec (feet on the ground, the CoM
between them, the chassis tilted by the spec's ``stance.initial_tilt``), the CoM
region switches to the stance foot's sole while the feet stay where they are, and
the inner loop runs until stationary.
"""

from __future__ import annotations

from dataclasses import asdict

from ..errors import InputError
from ..law import LawParameters, RedundancyLaw, Target
from ..objective import Objective, default_objective
from ..robot import Robot
from ..runlog import RunLog, file_record
from ..simulation import Stopping, run_inner_loop
from ..stance import stance
from ..state import compute_state
from ..support import support_from_feet

__all__ = ["step_prep", "ranges_of"]


def ranges_of(robot: Robot) -> dict[str, object]:
    """Each constraint's [lo, hi] as the law uses it (for a run log's header)."""
    ranges: dict[str, object] = {k: list(v) for k, v in robot.spec.ranges.items()}
    names = list(robot.model.names)
    ranges["joints"] = {
        names[robot.model.joints[j].id]: [float(lo), float(hi)]
        for j, lo, hi in zip(range(2, robot.model.njoints), robot.joint_lower, robot.joint_upper,
                             strict=True)
    }
    return ranges


def header_of(robot: Robot, scenario: str, solver: str, law: LawParameters,
              extra: dict[str, object]) -> dict[str, object]:
    return {
        "urdf": file_record(robot.urdf_path),
        "spec": file_record(robot.spec_path),
        "robot": robot.model.name,
        "nq": robot.nq,
        "nv": robot.nv,
        "scenario": scenario,
        "solver": solver,
        "parameters": {"law": {k: (list(v) if isinstance(v, tuple) else v)
                               for k, v in asdict(law).items()},
                       "penalty": {"exponent": robot.spec.exponent, "kappa": robot.spec.kappa,
                                   "weights": dict(robot.spec.weights)},
                       **extra},
        "ranges": ranges_of(robot),
    }


def step_prep(robot: Robot, *, solver: str = "qp", steps: int = 2000,
              parameters: LawParameters | None = None, stance_foot: str | None = None,
              tilt: float | None = None, stopping: Stopping | None = None,
              objective: Objective | None = None) -> RunLog:
    """Run step-prep on *robot*; the CoM goes onto *stance_foot* (default: the spec's first foot)."""
    parameters = parameters or LawParameters()
    stopping = stopping or Stopping(max_steps=steps)
    feet = robot.spec.foot_names
    stance_foot = stance_foot or feet[0]
    if stance_foot not in feet:
        raise InputError(f"stance foot {stance_foot!r}; valid: {list(feet)}")
    q0 = stance(robot, tilt)
    state = compute_state(robot, q0)
    double = support_from_feet(robot.spec, state.feet_position, feet)
    single = support_from_feet(robot.spec, state.feet_position, [stance_foot])
    target = Target(state.task.copy(), single)
    law = RedundancyLaw(robot, objective or default_objective(robot), parameters, solver)
    header = header_of(robot, "step-prep", solver, parameters, {
        "stopping": stopping.as_dict(), "stance_foot": stance_foot,
        "initial_tilt": robot.spec.initial_tilt if tilt is None else tilt})
    header["ranges"]["com"] = [{"phase": "stance", "support": double.to_dict()},  # type: ignore[index]
                               {"phase": "step-prep", "support": single.to_dict()}]
    log = RunLog(header)
    outcome = run_inner_loop(law, state, target, stopping, log.steps, phase="step-prep")
    log.header["stationary"] = outcome.stationary
    return log
