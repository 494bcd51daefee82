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

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .robot import Robot

__all__ = ["KinematicState", "compute_state", "tilt_angles"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True, eq=False)
class KinematicState:
    """Everything one configuration gives. Arrays are read-only."""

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

    def feet_error(self, target: np.ndarray, robot: Robot) -> float:
        """Largest per-foot position error to *target* (a task vector) [m]."""
        per_foot = task_rows_per_foot(robot)
        pos = position_rows_per_foot(robot)
        err = (np.asarray(target) - self.task).reshape(len(robot.feet_frames), per_foot)[:, :pos]
        return float(np.max(np.linalg.norm(err, axis=1)))


def task_rows_per_foot(robot: Robot) -> int:
    return robot.task_size // len(robot.feet_frames)


def position_rows_per_foot(robot: Robot) -> int:
    return 2 if robot.planar else 3


def tilt_angles(rotation: np.ndarray, planar: bool) -> np.ndarray:
    """Tilt of a rotation: (pitch,) planar, (roll, pitch) of the ZYX Euler angles in 3D."""
    if planar:
        return np.array([np.arctan2(rotation[0, 2], rotation[2, 2])])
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


def compute_state(robot: Robot, q: np.ndarray) -> KinematicState:
    """Run the Pinocchio passes once at *q* and collect the state."""
    model, data = robot.model, robot.data
    q = np.array(q, dtype=float)
    pin.computeJointJacobians(model, data, q)  # includes forward kinematics
    pin.updateFramePlacements(model, data)
    com_jacobian = np.array(pin.jacobianCenterOfMass(model, data, False))
    com = np.array(data.com[0])

    nfeet = len(robot.feet_frames)
    feet_position = np.empty((nfeet, 3))
    feet_rotation = np.empty((nfeet, 3, 3))
    feet_jacobian = np.empty((nfeet, 6, robot.nv))
    for k, fid in enumerate(robot.feet_frames):
        placement = data.oMf[fid]
        feet_position[k] = placement.translation
        feet_rotation[k] = placement.rotation
        feet_jacobian[k] = pin.getFrameJacobian(model, data, fid, _LWA)

    chassis = data.oMf[robot.chassis_frame]
    chassis_jacobian = pin.getFrameJacobian(model, data, robot.chassis_frame, _LWA)
    tilt = tilt_angles(chassis.rotation, robot.planar)
    tilt_jacobian = _tilt_jacobian(chassis.rotation, chassis_jacobian[3:], robot.planar)
    height = float(chassis.translation[2] - feet_position[:, 2].mean())
    height_jacobian = chassis_jacobian[2] - feet_jacobian[:, 2, :].mean(axis=0)

    nlegs = len(robot.legs)
    hips_position = np.empty((nlegs, 3))
    hips_jacobian = np.empty((nlegs, 3, robot.nv))
    for k, leg in enumerate(robot.legs):
        hips_position[k] = data.oMf[leg.hip_frame].translation
        hips_jacobian[k] = pin.getFrameJacobian(model, data, leg.hip_frame, _LWA)[:3]

    njoints = model.njoints - 2
    joints_position = np.empty((njoints, 3))
    joints_jacobian = np.empty((njoints, 3, robot.nv))
    for k in range(njoints):
        joints_position[k] = data.oMi[k + 2].translation
        joints_jacobian[k] = pin.getJointJacobian(model, data, k + 2, _LWA)[:3]

    # The chassis body's own centre of mass: the base joint's body (joint 1).
    base_placement = data.oMi[1]
    lever = base_placement.rotation @ model.inertias[1].lever
    chassis_com = base_placement.translation + lever
    base_jacobian = pin.getJointJacobian(model, data, 1, _LWA)
    chassis_com_jacobian = base_jacobian[:3] - pin.skew(lever) @ base_jacobian[3:]

    if robot.planar:
        rows = []
        jac_rows = []
        for k in range(nfeet):
            rows += [feet_position[k, 0], feet_position[k, 2]]
            jac_rows += [feet_jacobian[k, 0], feet_jacobian[k, 2]]
            if robot.spec.foot_pitch:
                rows.append(float(tilt_angles(feet_rotation[k], True)[0]))
                jac_rows.append(feet_jacobian[k, 4])
        task = np.array(rows)
        task_jacobian = np.array(jac_rows)
    else:
        task = feet_position.reshape(-1).copy()
        task_jacobian = feet_jacobian[:, :3, :].reshape(3 * nfeet, robot.nv).copy()

    state = KinematicState(
        q=q, feet_position=feet_position, feet_rotation=feet_rotation, feet_jacobian=feet_jacobian,
        com=com, com_jacobian=com_jacobian, chassis_position=np.array(chassis.translation),
        chassis_rotation=np.array(chassis.rotation), tilt=tilt, tilt_jacobian=tilt_jacobian,
        height=height, height_jacobian=height_jacobian, hips_position=hips_position,
        hips_jacobian=hips_jacobian, joints_position=joints_position,
        joints_jacobian=joints_jacobian, chassis_com=chassis_com,
        chassis_com_jacobian=chassis_com_jacobian, task=task, task_jacobian=task_jacobian)
    for value in vars(state).values():
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return state
