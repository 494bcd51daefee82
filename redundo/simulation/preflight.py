"""The pre-flight checks, before any run: a run the robot cannot do is refused with the reason
and what would fix it, instead of run.

- :func:`check_task`: every leg has at least as many joints as its foot has task rows
  (a leg of two joints cannot place its foot anywhere in 3D);
- :func:`check_supports`: every support the run stands on has an area (two point feet
  give a segment, one a point: no posture is statically stable on them);
- :func:`check_reachable`: the robot can take the posture at the end of each phase of a
  trajectory (feet on their targets, the CoM over the phase's support, the legs off the
  terrain, the joints in their sectors), solved on the compiled law.

Checked earlier still, when the robot is loaded (:class:`redundo.model.robot.Robot`), so that no
run starts from them: a root joint in the URDF that is not the spec's base (refused naming it),
and a nominal posture outside its sectors (refused naming the joint, its value and its sector).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InputError, ScenarioError
from ..gait.trajectory import FeetTrajectory
from ..law.controller import Controller
from ..law.parameters import LawParameters, Target
from ..model.geometry import leg_lengths
from ..model.robot import Robot
from ..model.terrain import Terrain
from ..objective.objective import gait_objective
from ..objective.support import SupportRegion

__all__ = ["check_task", "check_supports", "check_reachable"]


def check_task(robot: Robot) -> None:
    """Refuse a robot whose feet task over-determines a leg (see the module doc)."""
    rows = robot.task_size // len(robot.feet_frames)
    names = (["x", "z"] + (["pitch"] if robot.spec.foot_pitch else []) if robot.planar
             else ["x", "y", "z"] + (["roll", "pitch", "yaw"] if robot.spec.foot_orientation else []))
    short = [(leg.name, len(leg.joint_ids)) for leg in robot.legs if len(leg.joint_ids) < rows]
    if short:
        detail = ", ".join(f"leg {name!r} has {n}" for name, n in short)
        raise ScenarioError(
            f"{robot.model.name}: {detail} joint(s) for the {rows} task rows of its foot "
            f"({', '.join(names)}): "
            f"such a leg cannot place its foot on every target, and the law would damp every step; the "
            f"feet task needs legs of at least {rows} joints"
            + (" (without task.foot_orientation, 3)" if robot.spec.foot_orientation else "")
            + (" (without task.foot_pitch, 2)" if robot.spec.foot_pitch else "")
            + ("; the rows that fit a leg moving in its own vertical plane, (x, z), would leave each "
               "foot's y free to slide on the ground, which a standing robot cannot do: redundo does not "
               "offer that task (a planar robot, base = \"planar\", is the sagittal model of one)"
               if not robot.planar and min(n for _, n in short) == 2 else ""))


def check_supports(robot: Robot, supports: Sequence[tuple[str, SupportRegion]]) -> None:
    """Refuse a run whose support regions (phase name, region) include one with no area."""
    for phase, region in supports:
        kind = getattr(region, "degenerate", "")
        if kind:
            feet = list(region.contacts)
            raise ScenarioError(
                f"{robot.model.name}: in phase {phase!r} it stands on {feet}, whose soles give a {kind} "
                f"({region.to_dict().get('points')} m), not an area: no posture is statically stable there "
                "(the CoM would have to be exactly above it). A robot needs feet with soles (the spec's "
                "sole = \"rectangle\", with their length and width) or at least three point contacts "
                "for that phase")


def _posture(controller: Controller, target: Target) -> tuple[float, float, float]:
    """(feet error [m], CoM margin in the target's support [m], legs' terrain clearance [m])."""
    readout = controller.readout(target)
    clearance = readout.clearance if readout.clearance is not None else 0.0
    return controller.feet_error(target), target.support.margin(readout.com), clearance


def _describe_posture(trajectory: FeetTrajectory, n: int) -> str:
    feet = ", ".join(f"{f} at ({p[0]:.3f}, {p[2]:.3f})" for f, p in
                     zip(trajectory.feet, trajectory.positions[n], strict=True))
    return f"phase {trajectory.phase[n]!r} (sample {n}, t = {trajectory.t[n]:.3f} s; feet {feet} m)"


def check_reachable(robot: Robot, trajectory: FeetTrajectory, terrain: Terrain, q0: np.ndarray,
                    tolerance: float = 1e-4, steps: int = 600,
                    targets: Sequence[Target] | None = None) -> None:
    """Solve the posture at the end of each phase (feet on their targets, the CoM over the
    phase's support, the legs off the terrain, joints within their sectors: the QP's hard
    bounds); raise ScenarioError for one the robot cannot take, naming the limits.
    *targets*, one per sample, are the trajectory's (:func:`~.trajectory.samples_of`'s, made
    here when not given: a run that has them passes them, so that the CoM regions are made
    once; a posture they hold is not tracked here)."""
    controller = Controller(robot, gait_objective(robot, terrain), LawParameters(), solver="qp")
    controller.reset(q0)
    if targets is None:
        from .trajectory import samples_of

        targets = [target for target, _ in samples_of(robot, trajectory)]
    if len(targets) != len(trajectory):
        raise InputError(f"{len(targets)} targets for {len(trajectory)} samples: need one per sample")
    ends = [n for n in range(len(trajectory)) if n + 1 == len(trajectory)
            or trajectory.phase[n + 1] != trajectory.phase[n]]
    for n in ends:
        target = Target(targets[n].task, targets[n].support)
        error, margin, clearance = _posture(controller, target)
        for k in range(1, steps + 1):
            step = controller.step(target)
            converged = step.feet_error < 1e-9 and step.null_gradient < 1e-6
            if converged or k % 10 == 0:  # can the posture be taken? stop as soon as it is
                error, margin, clearance = _posture(controller, target)
                if converged or (error <= tolerance and margin >= 0 and clearance >= 0):
                    break
        if error <= tolerance and margin >= 0 and clearance >= 0:
            continue
        state = controller.state()
        q = state.q[robot.actuated_q]
        names = [robot.model.names[int(j)] for j in range(2, robot.model.njoints)]
        at_limit = [f"{name} at its {'lower' if v - lo < hi - v else 'upper'} limit "
                    f"({lo if v - lo < hi - v else hi:.3f} rad)"
                    for name, v, lo, hi in zip(names, q, robot.joint_lower, robot.joint_upper, strict=True)
                    if min(v - lo, hi - v) < 0.02 * (hi - lo)]
        lengths = leg_lengths(robot)
        reach = [f"leg {leg.name}: hip to foot target "
                 f"{np.linalg.norm((trajectory.positions[n, leg.foot] - state.hips_position[k])[[0, 2]]):.3f}"
                 f" m for a leg of {lengths[k]:.3f} m"
                 for k, leg in enumerate(robot.legs)]
        failed = []
        if error > tolerance:
            failed.append(f"feet error {error:.3g} m (> {tolerance:g} m)")
        if margin < 0:
            failed.append(f"CoM {-margin:.3g} m outside the support {target.support.to_dict()}")
        if clearance < 0:
            failed.append(f"a leg {-clearance:.3g} m into the terrain")
        raise ScenarioError(
            f"{robot.model.name} cannot take the posture of {_describe_posture(trajectory, n)} "
            f"with its joints in their sectors: " + "; ".join(failed) + "; "
            + ("joints at their limits: " + ", ".join(at_limit) if at_limit else "no joint at a limit")
            + "; " + "; ".join(reach))
