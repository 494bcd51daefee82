"""The kinematic state at one configuration: computed once per step, read by everything.

One call to :func:`compute_state` runs the Pinocchio passes (joint Jacobians with
forward kinematics, frame placements, the centre of mass of all links and its
Jacobian) and extracts what the constraints, the penalty and the step law read.
Nothing downstream calls Pinocchio's kinematics again for the same q.

Jacobians are with respect to the tangent space (size nv), in the world-aligned
frame at each point (Pinocchio's LOCAL_WORLD_ALIGNED), so that a finite-difference
check steps with ``pin.integrate``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .robot import Robot
from .task import position_rows_per_foot, task_rows_per_foot

__all__ = ["KinematicState", "Kinematics", "compute_state", "state_from_data", "pinocchio_passes",
           "tilt_angles"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True, eq=False)
class KinematicState:
    """Everything one configuration gives. Treat it as read-only (``q`` is)."""

    q: np.ndarray
    """configuration (nq)."""
    feet_position: np.ndarray
    """(nfeet, 3) world positions of the feet frames [m]."""
    feet_rotation: np.ndarray
    """(nfeet, 3, 3) world orientations of the feet frames."""
    feet_jacobian: np.ndarray
    """(nfeet, 6, nv) feet frame Jacobians, linear rows first."""
    com: np.ndarray
    """(3,) centre of mass of all links, legs included [m]."""
    com_jacobian: np.ndarray
    """(3, nv)."""
    chassis_position: np.ndarray
    """(3,) [m]."""
    chassis_rotation: np.ndarray
    """(3, 3)."""
    tilt: np.ndarray
    """chassis tilt [rad]: (pitch,) for a planar base, (roll, pitch) otherwise."""
    tilt_jacobian: np.ndarray
    """(len(tilt), nv)."""
    height: float
    """chassis origin z minus the mean z of the feet [m]."""
    height_jacobian: np.ndarray
    """(nv,)."""
    hips_position: np.ndarray
    """(nlegs, 3) world position of each leg's first joint [m]."""
    hips_jacobian: np.ndarray
    """(nlegs, 3, nv)."""
    joints_position: np.ndarray
    """(njoints - 2, 3) world position of every joint after the base [m]."""
    joints_jacobian: np.ndarray
    """(njoints - 2, 3, nv)."""
    chassis_com: np.ndarray
    """(3,) centre of mass of the chassis body alone (the massless-leg model) [m]."""
    chassis_com_jacobian: np.ndarray
    """(3, nv)."""
    task: np.ndarray
    """f(q): the feet task, stacked per foot: (x, z[, pitch]) planar, (x, y, z) 3D."""
    task_jacobian: np.ndarray
    """J = df/dq, (m, nv)."""
    chassis_jacobian: np.ndarray
    """(6, nv) the chassis frame's Jacobian (LOCAL_WORLD_ALIGNED: linear rows, then angular)."""

    def feet_error(self, target: np.ndarray, robot: Robot) -> float:
        """Largest per-foot position error to *target* (a task vector) [m]."""
        per_foot = task_rows_per_foot(robot)
        pos = position_rows_per_foot(robot)
        err = (np.asarray(target) - self.task).reshape(len(robot.feet_frames), per_foot)[:, :pos]
        return float(np.max(np.linalg.norm(err, axis=1)))


class Kinematics(NamedTuple):
    """What the Pinocchio passes at one configuration gave, handed on so that another reader
    of the same q (the statics of a run's step, :meth:`redundo.physics.statics.Statics.at`)
    does not run them again. Views of their owner's buffers (the controller's slot of that
    configuration): valid while *q* is the configuration they were computed at."""

    q: np.ndarray
    """the configuration (nq) they were computed at (its own array: identity says it is the same)."""
    model: pin.Model
    """the model they were computed on (its inertias as they were then)."""
    feet_placement: np.ndarray
    """(nfeet, 4, 4) world placements of the feet frames, homogeneous."""
    feet_jacobian: np.ndarray
    """(nfeet, 6, nv) the feet frames' LOCAL_WORLD_ALIGNED Jacobians, linear rows first."""
    com_jacobian: np.ndarray
    """(3, nv) the Jacobian of the CoM of all links (Pinocchio's ``jacobianCenterOfMass``)."""


def tilt_angles(rotation: np.ndarray, planar: bool) -> np.ndarray:
    """Tilt of a rotation: (pitch,) planar, (roll, pitch) of the ZYX Euler angles in 3D."""
    if planar:
        return np.array([math.atan2(rotation[0, 2], rotation[2, 2])])
    pitch = np.arcsin(np.clip(-rotation[2, 0], -1.0, 1.0))
    roll = np.arctan2(rotation[2, 1], rotation[2, 2])
    return np.array([roll, pitch])


def _tilt_jacobian(rotation: np.ndarray, angular_jacobian: np.ndarray, planar: bool) -> np.ndarray:
    if planar:
        # Rotation about the world y axis only: d(pitch)/dt = omega_y.
        return angular_jacobian[1:2].copy()
    # ZYX Euler: omega = E(yaw, pitch) (yaw', pitch', roll')  ->  rates = E^-1 omega.
    yaw = np.arctan2(rotation[1, 0], rotation[0, 0])
    pitch = np.arcsin(np.clip(-rotation[2, 0], -1.0, 1.0))
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    E = np.array([[0.0, -sy, cy * cp],
                  [0.0, cy, sy * cp],
                  [1.0, 0.0, -sp]])
    rates = np.linalg.solve(E, angular_jacobian)  # rows: yaw, pitch, roll
    return np.vstack([rates[2], rates[1]])


def _with_feet_orientation(feet_position: np.ndarray, feet_rotation: np.ndarray,
                           feet_jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 3D feet task with orientations (spec ``task.foot_orientation``): per foot
    (x, y, z, roll, pitch, yaw), the ZYX Euler angles of the foot frame, and its Jacobian
    (the angles' rates are E(yaw, pitch)^-1 omega, as for the chassis tilt)."""
    rows, jac_rows = [], []
    for p, R, J in zip(feet_position, feet_rotation, feet_jacobian, strict=True):
        yaw = math.atan2(R[1, 0], R[0, 0])
        roll, pitch = tilt_angles(R, False)
        cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
        E = np.array([[0.0, -sy, cy * cp], [0.0, cy, sy * cp], [1.0, 0.0, -sp]])
        rates = np.linalg.solve(E, J[3:])  # rows: yaw, pitch, roll
        rows.append(np.concatenate([p, [roll, pitch, yaw]]))
        jac_rows.append(np.vstack([J[:3], rates[2], rates[1], rates[0]]))
    return np.concatenate(rows), np.vstack(jac_rows)


def pinocchio_passes(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The Pinocchio passes of one step, into ``robot.data``: joint Jacobians with forward
    kinematics, frame placements, and the CoM of all links with its Jacobian (returned)."""
    model, data = robot.model, robot.data
    pin.computeJointJacobians(model, data, q)  # includes forward kinematics
    pin.updateFramePlacements(model, data)
    return np.asarray(pin.jacobianCenterOfMass(model, data, False))


def compute_state(robot: Robot, q: np.ndarray) -> KinematicState:
    """Run the Pinocchio passes once at *q* and collect the state."""
    q = np.array(q, dtype=float)
    pinocchio_passes(robot, q)
    return state_from_data(robot, q)


def state_from_data(robot: Robot, q: np.ndarray, data: pin.Data | None = None) -> KinematicState:
    """The state at *q* from *data* (default ``robot.data``), which must hold the Pinocchio
    passes of :func:`pinocchio_passes` at *q* (none is run again; *q* is marked read-only)."""
    model = robot.model
    data = robot.data if data is None else data
    com_jacobian = np.array(data.Jcom)
    com = np.array(data.com[0])
    oMf, oMi = data.oMf, data.oMi
    frame_jacobian, joint_jacobian = pin.getFrameJacobian, pin.getJointJacobian

    feet = robot.feet_frames
    feet_position = np.array([oMf[f].translation for f in feet])
    feet_rotation = np.array([oMf[f].rotation for f in feet])
    feet_jacobian = np.array([frame_jacobian(model, data, f, _LWA) for f in feet])

    chassis = oMf[robot.chassis_frame]
    chassis_rotation = np.array(chassis.rotation)
    chassis_position = np.array(chassis.translation)
    chassis_jacobian = frame_jacobian(model, data, robot.chassis_frame, _LWA)
    tilt = tilt_angles(chassis_rotation, robot.planar)
    tilt_jacobian = _tilt_jacobian(chassis_rotation, chassis_jacobian[3:], robot.planar)
    nfeet = len(feet)
    height = float(chassis_position[2] - feet_position[:, 2].sum() / nfeet)
    height_jacobian = chassis_jacobian[2] - feet_jacobian[:, 2, :].sum(axis=0) / nfeet

    hips = [leg.hip_frame for leg in robot.legs]
    hips_position = np.array([oMf[h].translation for h in hips])
    hips_jacobian = np.array([frame_jacobian(model, data, h, _LWA)[:3] for h in hips])

    joints = range(2, model.njoints)
    joints_position = np.array([oMi[j].translation for j in joints])
    joints_jacobian = np.array([joint_jacobian(model, data, j, _LWA)[:3] for j in joints])

    # The chassis body's own centre of mass: the base joint's body (joint 1).
    base_placement = oMi[1]
    # (read from the model each time: a payload changes the chassis inertia during a run)
    lever = base_placement.rotation @ model.inertias[1].lever
    chassis_com = base_placement.translation + lever
    base_jacobian = joint_jacobian(model, data, 1, _LWA)
    w = base_jacobian[3:]
    chassis_com_jacobian = base_jacobian[:3] + np.array([  # + omega x lever, column by column
        w[1] * lever[2] - w[2] * lever[1],
        w[2] * lever[0] - w[0] * lever[2],
        w[0] * lever[1] - w[1] * lever[0]])

    rows = robot.task_rows  # (foot, row of the foot's 6-row Jacobian) per task row
    task_jacobian = feet_jacobian[rows[:, 0], rows[:, 1]]
    if robot.planar:
        task = feet_position[rows[:, 0], np.minimum(rows[:, 1], 2)]
        if robot.spec.foot_pitch:
            pitch_rows = rows[:, 1] == 4
            task[pitch_rows] = [np.arctan2(R[0, 2], R[2, 2]) for R in feet_rotation]
    else:
        task = feet_position.reshape(-1).copy()
        if robot.spec.foot_orientation:
            task, task_jacobian = _with_feet_orientation(feet_position, feet_rotation, feet_jacobian)

    state = KinematicState(
        q=q, feet_position=feet_position, feet_rotation=feet_rotation, feet_jacobian=feet_jacobian,
        com=com, com_jacobian=com_jacobian, chassis_position=chassis_position,
        chassis_rotation=chassis_rotation, tilt=tilt, tilt_jacobian=tilt_jacobian,
        height=height, height_jacobian=height_jacobian, hips_position=hips_position,
        hips_jacobian=hips_jacobian, joints_position=joints_position,
        joints_jacobian=joints_jacobian, chassis_com=chassis_com,
        chassis_com_jacobian=chassis_com_jacobian, task=task, task_jacobian=task_jacobian,
        chassis_jacobian=np.array(chassis_jacobian))
    q.flags.writeable = False  # the configuration a state describes is not to be moved
    return state
