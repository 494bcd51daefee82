"""Running a feet trajectory through the on-line law, sample by sample (section 4).

Each sample's feet targets and CoM region are fed to the law for a fixed number of inner
iterations, slower than the law converges (the first sample settles from the stance until
stationary, and after the last the law settles again, phase ``final``). The trajectory
flows down once: the samples' targets are made here, the controller steps, the recorder
keeps each step (:mod:`redundo.simulation.recorder`). Before the run, a pre-flight check
(:func:`redundo.simulation.preflight.check_reachable`) refuses a trajectory the robot
cannot follow.

Besides the core keys, each step of a trajectory's log carries ``contacts``,
``support_margin``, ``terrain_clearance``, ``feet_error_next``, the statics of its
configuration on the sample's contacts (:mod:`redundo.simulation.plant`) and, in massless-leg
runs, ``model_margin`` (:mod:`redundo.io.logformat`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, MutableSequence, Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..gait.trajectory import FeetTrajectory, target_supports
from ..io.runlog import RunLog
from ..law.parameters import LawParameters, Target
from ..model.robot import Robot
from ..model.stance import stance
from ..model.task import task_of
from ..model.terrain import Terrain
from ..objective.objective import Objective, gait_objective, tracking_objective
from ..objective.support import SupportMemo
from ..physics.estimator import PayloadEstimator
from ..physics.statics import StaticsParameters
from .engines import make_engine
from .header import header_of
from .loop import Stopping, advance, run_inner_loop
from .plant import Plant
from .preflight import check_reachable, check_supports, check_task
from .recorder import STATICS_BATCH, Recorder, RunStopped, Sample

__all__ = ["run_trajectory", "Event", "samples_of", "PostureSource"]

Event = Callable[[Robot], None]
"""Something that happens to the robot model at a sample (a payload appearing, say)."""

Progress = Callable[[int, int], None]
"""Called with (samples done, samples in all)."""

PostureSource = Callable[[int, np.ndarray], np.ndarray]
"""Asked at the start of each sample n with the configuration q the law is at, the posture
q_hat it tracks during the sample (a receding horizon's plan, made in closed loop)."""


def samples_of(robot: Robot, trajectory: FeetTrajectory,
               postures: Sequence[np.ndarray] | None = None) -> list[tuple[Target, Sample]]:
    """Each sample's target (feet task, CoM region, posture to track if *postures*) and what
    it says (time, phase, contacts and the hull of their soles)."""
    regions = target_supports(robot.spec, trajectory)
    if postures is not None and len(postures) != len(trajectory):
        raise InputError(f"{len(postures)} postures to track for {len(trajectory)} samples: need one per "
                         "sample")
    out = []
    support_from = SupportMemo(robot.spec)
    for n in range(len(trajectory)):
        contacts = trajectory.contacts[n]
        target = Target(task_of(robot.spec, trajectory.positions[n]), regions[n],
                        None if postures is None else postures[n])
        physical = support_from(trajectory.positions[n], contacts)
        sample = Sample(n, float(trajectory.t[n]), trajectory.phase[n], tuple(contacts), physical)
        out.append((target, sample))
    return out


def run_trajectory(robot: Robot, trajectory: FeetTrajectory, terrain: Terrain, *, scenario: str,
                   solver: str = "qp", parameters: LawParameters | None = None, iterations: int = 10,
                   final_steps: int = 2000, massless_legs: bool = False,
                   events: Mapping[int, Event] | None = None, check: bool = True,
                   header: dict[str, Any] | None = None,
                   postures: Sequence[np.ndarray] | PostureSource | None = None,
                   tracking_weight: float | None = None, objective: Objective | None = None,
                   entries: MutableSequence[dict[str, Any]] | None = None, every: int = 1,
                   progress: Progress | None = None, engine: str = "compiled",
                   statics: StaticsParameters | None = None, plant: Plant | None = None,
                   estimator: PayloadEstimator | None = None) -> RunLog:
    """Run *trajectory* on *robot*: returns the run log (see the module doc for its keys).

    *postures* (one configuration per sample, or a :data:`PostureSource` asked at each
    sample) makes the law track them with the weight *tracking_weight* (the plan-tracking
    pull of :mod:`redundo.objective.tracking`); the
    objective is :func:`redundo.objective.gait_objective` unless *objective* is given.
    *entries*, if given, receives each step's dictionary as it is made (a
    :meth:`redundo.viewer.LiveViewer.steps` list shows each one at once); *every* keeps one
    step in N; *engine* ``"reference"`` runs the reference law instead (tests). *statics* sets
    the force QP of the logged statics; *plant* is the simulated robot when it is not the
    controller's own model (a payload the controller does not know), *estimator* what the
    controller corrects its model with, from the plant's force sensors
    (:mod:`redundo.simulation.plant`).
    """
    parameters = parameters or LawParameters()
    base = objective or gait_objective(robot, terrain, massless_legs)
    if postures is not None:
        if tracking_weight is None:
            raise InputError("postures to track need a tracking weight")
        base = tracking_objective(base, robot, parameters.weight_vector(robot.nv), tracking_weight)
    check_task(robot)
    source = postures if callable(postures) else None
    samples = samples_of(robot, trajectory, None if source is not None else postures)  # type: ignore[arg-type]
    stands = {sample.contacts: (sample.phase, sample.physical) for _, sample in samples}
    check_supports(robot, [(phase, region) for phase, region in stands.values() if region is not None])
    q0 = stance(robot, tilt=0.0, feet=trajectory.positions[0], ground=terrain.ground)
    if check:
        check_reachable(robot, trajectory, terrain, q0, targets=[target for target, _ in samples])
    plant = plant or Plant(robot, terrain, statics)
    contacts = {id(target): sample.contacts for target, sample in samples}
    controller = plant.drive(make_engine(engine, robot, base, parameters, solver), estimator,
                             lambda target: contacts[id(target)])
    # the estimator reads the plant's statics between the steps: each step's solved at once, in turn
    recorder = Recorder(controller.terms, gait=True, massless=massless_legs, every=every, entries=entries,
                        plant=plant, batch=1 if estimator is not None else STATICS_BATCH)
    log_header = header_of(robot, scenario, solver, parameters, {
        "iterations": iterations, "final_steps": final_steps, "massless_legs": massless_legs,
        "samples": len(trajectory), "dt": float(trajectory.t[1] - trajectory.t[0]) if len(trajectory) > 1
        else None, **(header or {})})
    log_header["terrain"] = terrain.to_dict()
    log_header["feet"] = list(trajectory.feet)
    log_header["statics"] = plant.statics.describe()
    log_header["ranges"]["com"] = "per step: see each step's support"
    events = events or {}
    controller.reset(q0)
    k = 0
    try:
        for n, (target, sample) in enumerate(samples):
            if n in events:
                recorder.flush()  # the steps before it on the model they were run on
                events[n](robot)
                controller.model_changed()
            if source is not None:
                target = Target(target.task, target.support, source(n, np.array(controller.q)))
            # The first sample settles from the stance until stationary, then every sample runs
            # a fixed number of inner iterations.
            for _ in range(final_steps if n == 0 else iterations):
                step = advance(controller, target, recorder, k, sample)
                k += 1
                if n == 0 and step.feet_error < 1e-9 and step.null_gradient < 1e-6:
                    break
            if progress is not None:
                progress(n + 1, len(samples))
        target, last = samples[-1]
        if source is not None:
            target = Target(target.task, target.support, source(len(samples), np.array(controller.q)))
        final = Sample(last.i, last.t, "final", last.contacts, last.physical)
        outcome = run_inner_loop(controller, target, Stopping(max_steps=final_steps), recorder, final, k0=k)
        log_header["stationary"] = outcome.stationary
        log_header["complete"] = True
    except RunStopped as stop:
        log_header["complete"] = False
        log_header["stationary"] = False
        log_header["stopped_at"] = {"k": stop.k, "i": stop.sample.i, "phase": stop.sample.phase,
                                    "reason": stop.reason}
    return recorder.log(log_header)
