"""On-line tracking of a plan: the on-line law with a cost on the distance to q_hat.

Section 2: "being q_hat the solution of the off-line optimum problem, in the on-line
problem formulation, a suitable cost function, weighting the distance of q from q_hat,
can be added". At sample n the law minimises

.. math::

    V(q) + \\tfrac12\\,\\rho\\, r^T r, \\qquad r = W^{1/2} (q \\ominus \\hat q_n),

through the same machinery as every other term: the constraint family
:class:`redundo.objective.tracking.PostureTracking` gives r and dr/dq, its penalty is
quadratic, and each sample's target carries its q_hat_n (``Target.posture``). The law, its
QP and its hard bounds are unchanged: the tracker still keeps the CoM over its support by
redundancy when a disturbance comes, and falls back to the plan when it goes.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..model.robot import Robot
from ..simulation.trajectory import Event
from .names import DEFAULT_TRACKING_WEIGHT
from .planfile import PlanFile, check_robot, check_trajectory
from .setup import OnlineRun, PlanningSetup, run_online

__all__ = ["track_plan", "DEFAULT_TRACKING_WEIGHT"]



def track_plan(robot: Robot, plan: PlanFile, setup: PlanningSetup, *,
               weight: float = DEFAULT_TRACKING_WEIGHT, solver: str = "qp", final_steps: int = 2000,
               events: Mapping[int, Event] | None = None, header: dict[str, Any] | None = None,
               entries: list[dict[str, Any]] | None = None, **run: Any) -> OnlineRun:
    """Run the on-line law on *setup* with the cost on the distance to *plan* (checked to be
    a plan of this robot and this trajectory); *events* happen as in
    :func:`redundo.simulation.trajectory.run_trajectory` (a payload, say)."""
    check_robot(plan, robot)
    check_trajectory(plan, setup.targets(robot), setup.trajectory.phase, setup.scenario)
    record = {"plan": plan.source, "weight": weight, "plan_cost": plan.cost,
              "plan_online_cost": plan.online_cost}
    result = run_online(robot, setup, solver=solver, final_steps=final_steps,
                        postures=list(plan.configurations), tracking_weight=weight, events=events,
                        header=header, entries=entries, **run)
    result.log.header["track"] = record
    return result
