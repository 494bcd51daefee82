"""The simulated robot: its true model, its contacts' statics, its force sensors.

Every run has a :class:`Plant`: the robot as physics sees it. Its statics
(:class:`redundo.physics.statics.Statics`: the least-effort contact forces and joint torques,
or no static equilibrium) are recorded at every logged step
(:class:`redundo.simulation.recorder.Recorder`). Usually the plant's model *is* the
controller's (a payload the scenario puts on the robot is known to the controller). With a
payload the controller does not know (``disturbance --unknown-payload``) the plant has a
model of its own, which carries the payload while the controller's does not; the run's CoM,
margins and verdict are then the plant's (the truth), the controller's own CoM is logged as
its estimate, and the controller learns of the payload only through the plant's force
sensors (:meth:`Plant.measure`) and an estimator (:class:`EstimatingEngine`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ..law.controller import ControlStep, Readout
from ..law.parameters import Target
from ..model.robot import Robot
from ..model.state import Kinematics
from ..model.terrain import Terrain
from ..objective.support import Interval, Polygon, support_from_feet
from ..physics.estimator import Measurement, PayloadEstimator
from ..physics.statics import Equilibria, Statics, StaticsParameters, StaticsResult
from .loop import Engine

__all__ = ["Plant", "EstimatingEngine", "copy_robot"]


def copy_robot(robot: Robot) -> Robot:
    """A robot with a model of its own (a copy of *robot*'s, inertias included), the same spec
    and files: what a payload can be put on without the original knowing."""
    return Robot(robot.model.copy(), robot.spec, robot.urdf_path, robot.spec_path)


class Plant:
    """The simulated robot (see the module doc).

    *robot* is the true robot; *controller_robot* the controller's, when it is another model
    (default: the same robot, the controller knows everything).
    """

    def __init__(self, robot: Robot, terrain: Terrain | None = None,
                 parameters: StaticsParameters | None = None, controller_robot: Robot | None = None):
        self.robot = robot
        self.terrain = terrain or Terrain()
        self.statics = Statics(robot, self.terrain, parameters)
        self.separate = controller_robot is not None and controller_robot is not robot
        """whether the controller's model is another one (its CoM is then an estimate)."""
        self._data = robot.model.createData()

    def com(self, q: np.ndarray) -> np.ndarray:
        """The true CoM at *q* [m]."""
        return np.array(pin.centerOfMass(self.robot.model, self._data, np.asarray(q, dtype=float)))

    def at(self, q: np.ndarray, contacts: Sequence[str],
           kinematics: Kinematics | None = None) -> StaticsResult:
        """The static equilibrium at *q* on *contacts* (*kinematics*: those of *q* a controller
        read, used when they are of this plant's model: :meth:`redundo.physics.statics.Statics.at`)."""
        return self.statics.at(q, contacts, kinematics)

    def at_many(self, q: Sequence[np.ndarray], contacts: Sequence[str], com_jacobian: np.ndarray,
                feet_placement: np.ndarray, feet_jacobian: np.ndarray) -> Equilibria:
        """:meth:`at` of many configurations on the same *contacts*, from the kinematics a
        controller read there, stacked (:meth:`redundo.physics.statics.Statics.at_many`)."""
        return self.statics.at_many(q, contacts, com_jacobian, feet_placement, feet_jacobian)

    def measure(self, q: np.ndarray, contacts: Sequence[str]) -> tuple[Measurement, StaticsResult]:
        """What the feet's force sensors read at *q* on *contacts*: the total vertical force and
        the CoP of the true model's equilibrium contact forces.

        When no static equilibrium exists (the true CoM outside the contact soles' hull), a
        real robot starts to tip about the hull's edge and its sensors read the CoP on that
        edge: the point of the hull nearest the true CoM's projection, with the whole weight
        (the quasi-static simulation holds the robot where it is; the run's ``equilibrium``
        and verdict say it could not stand there)."""
        result = self.statics.at(q, contacts)
        if result.equilibrium:
            return Measurement(result.vertical_force, result.cop), result
        com = self.com(q)
        data = self._data
        pin.forwardKinematics(self.robot.model, data, np.asarray(q, dtype=float))
        pin.updateFramePlacements(self.robot.model, data)
        feet = np.array([data.oMf[f].translation for f in self.robot.feet_frames])
        rotations = (None if self.robot.planar
                     else np.array([data.oMf[f].rotation for f in self.robot.feet_frames]))
        region = support_from_feet(self.robot.spec, feet, tuple(contacts), rotations)
        edge = _nearest_point(region, com)
        height = float(np.mean([feet[self.robot.spec.foot_names.index(c)][2] for c in contacts]))
        return Measurement(self.statics.weight(), np.array([edge[0], edge[1], height])), result

    def drive(self, engine: Engine, estimator: PayloadEstimator | None, contacts: Any) -> Engine:
        """*engine* as the run drives it: through an estimator when there is one."""
        if estimator is None:
            return engine
        return EstimatingEngine(engine, self, estimator, contacts)


def _nearest_point(region: Any, point: np.ndarray) -> np.ndarray:
    """The point of a support region nearest *point*'s ground projection (x, y) [m]."""
    p = np.asarray(point, dtype=float)
    if isinstance(region, Interval):
        return np.array([min(max(p[0], region.lo), region.hi), p[1]])
    assert isinstance(region, Polygon)
    if region.margin(p) >= 0:
        return p[:2].copy()
    vertices = region.points
    best, best_d = vertices[0], np.inf
    for a, b in zip(vertices, np.roll(vertices, -1, axis=0), strict=True):
        ab = b - a
        t = float(np.clip((p[:2] - a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0))
        c = a + t * ab
        d = float(np.linalg.norm(p[:2] - c))
        if d < best_d:
            best, best_d = c, d
    return np.array(best)


class EstimatingEngine:
    """A controller that, before each step, reads the plant's force sensors at its current
    configuration, updates its payload estimate and writes it into its own model (the
    :class:`~redundo.simulation.loop.Engine` protocol, around the controller).

    *contacts* is a callable giving the feet on the ground for a target (the trajectory's
    sample): the feet the sensors are under.
    """

    def __init__(self, engine: Engine, plant: Plant, estimator: PayloadEstimator, contacts: Any):
        self.engine = engine
        self.plant = plant
        self.estimator = estimator
        self.contacts = contacts
        self.terms = engine.terms
        self.last: Measurement | None = None

    def reset(self, q: np.ndarray) -> None:
        self.engine.reset(q)

    def model_changed(self) -> None:
        self.engine.model_changed()

    @property
    def q(self) -> np.ndarray:
        return self.engine.q

    def readout(self, target: Target) -> Readout:
        return self.engine.readout(target)

    def feet_error(self, target: Target) -> float:
        return self.engine.feet_error(target)

    def step(self, target: Target) -> ControlStep:
        q = np.array(self.engine.q)
        measurement, _ = self.plant.measure(q, self.contacts(target))
        self.last = measurement
        self.estimator.update(q, measurement)
        self.estimator.apply(self.estimator.robot.model)
        self.engine.model_changed()
        return self.engine.step(target)
