"""A robot's kinematic tree as the compiled kernel's tables (:mod:`redundo.law.kernel.kinematics`).

The kernel's forward kinematics, world joint Jacobians and CoM with its Jacobian are the
compiled twin of Pinocchio's ``computeJointJacobians``, ``updateFramePlacements`` and
``jacobianCenterOfMass``: the on-line law (:class:`~redundo.law.controller.Controller`) and
the planner (:mod:`redundo.planner.compiled`) run them inside their compiled calls, so that
a configuration costs no call into Pinocchio from Python and no copy out of its data.
:func:`kinematic_tree` builds the tables from a Pinocchio model; a tree the kernel does not
know (a joint other than those :data:`KNOWN_JOINTS` says, a frame fixed to the world) is
refused with a :class:`TreeError`, and the law then runs Pinocchio's passes instead.
tests/test_planner_kernel.py holds every output equal to Pinocchio's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import RedundoError
from .kernel import lie, plan_records

__all__ = ["KinematicTree", "TreeError", "kinematic_tree", "KNOWN_JOINTS"]

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
_REVOLUTE = {f"JointModelR{k}": a for k, a in _AXES.items()}
_PRISMATIC = {f"JointModelP{k}": a for k, a in _AXES.items()}
_UNBOUNDED = {f"JointModelRUB{k}": a for k, a in _AXES.items()}
_UNALIGNED = {"JointModelRevoluteUnaligned": lie.REVOLUTE, "JointModelPrismaticUnaligned": lie.PRISMATIC}

KNOWN_JOINTS = ("revolute and prismatic joints (about x, y, z or an axis), unbounded revolute joints about "
                "x, y or z, their composites and the free flyer")
"""What the compiled kinematics know (the words of :class:`TreeError`'s message)."""


class TreeError(RedundoError):
    """The robot's kinematic tree is not one the compiled kinematics know."""


def _one_dof(joint: Any, name: str) -> tuple[int, tuple[float, ...]]:
    kind = str(joint.shortname())
    for table, code in ((_REVOLUTE, lie.REVOLUTE), (_PRISMATIC, lie.PRISMATIC), (_UNBOUNDED, lie.UNBOUNDED)):
        if kind in table:
            return code, table[kind]
    if kind in _UNALIGNED:
        axis = np.asarray(joint.extract().axis, dtype=float)
        return _UNALIGNED[kind], tuple(float(a) for a in axis / np.linalg.norm(axis))
    raise TreeError(f"joint {name!r} is a {kind}; the compiled kinematics know {KNOWN_JOINTS}")


@dataclass(frozen=True, eq=False)
class KinematicTree:
    """The kernel's :class:`~redundo.law.kernel.plan_records.Kinematics` record and the arrays it
    holds (:meth:`masses_changed` writes the masses in place when a payload changes them)."""

    record: plan_records.Kinematics
    fields: dict[str, Any]

    def masses_changed(self, model: Any) -> None:
        """Read *model*'s link masses and CoMs again (after a payload)."""
        fields = self.fields
        fields["body_mass"][:] = [model.inertias[j].mass for j in range(1, model.njoints)]
        fields["body_lever"][:] = [model.inertias[j].lever for j in range(1, model.njoints)]
        fields["total_mass"][0] = sum(float(i.mass) for i in model.inertias)


def kinematic_tree(model: Any, frames: Sequence[int], feet: Sequence[int]) -> KinematicTree:
    """The kinematic tree of a Pinocchio *model* as the kernel's tables, with the world
    placements of *frames* (frame ids; *feet* are the first of them)."""
    kind: list[int] = []
    iq: list[int] = []
    iv: list[int] = []
    parent: list[int] = []
    placement: list[np.ndarray] = []
    axis: list[tuple[float, ...]] = []
    last = {0: -1}  # a Pinocchio joint's last joint in the tables

    def add(code: int, q_index: int, v_index: int, up: int, where: np.ndarray, a: tuple[float, ...]) -> int:
        kind.append(code)
        iq.append(q_index)
        iv.append(v_index)
        parent.append(up)
        placement.append(where)
        axis.append(a)
        return len(kind) - 1

    for j in range(1, model.njoints):
        joint, name = model.joints[j], model.names[j]
        up = last[int(model.parents[j])]
        where = np.array(model.jointPlacements[j].homogeneous)
        short = str(joint.shortname())
        if short == "JointModelFreeFlyer":
            last[j] = add(lie.FREE_FLYER, joint.idx_q, joint.idx_v, up, where, (0.0, 0.0, 0.0))
        elif short == "JointModelComposite":
            composite = joint.extract()
            q_index, v_index = int(joint.idx_q), int(joint.idx_v)
            for k, (sub, sub_placement) in enumerate(zip(composite.joints, composite.jointPlacements,
                                                         strict=True)):
                code, a = _one_dof(sub, f"{name} (part {k})")
                local = np.array(sub_placement.homogeneous)
                up = add(code, q_index, v_index, up, where @ local if k == 0 else local, a)
                q_index += int(sub.nq)
                v_index += int(sub.nv)
            last[j] = up
        else:
            code, a = _one_dof(joint, name)
            last[j] = add(code, joint.idx_q, joint.idx_v, up, where, a)
    nv, n_joints = int(model.nv), len(kind)
    nv_of = {lie.FREE_FLYER: 6}
    dof_joint = np.empty(nv, dtype=np.int64)
    for k in range(n_joints):
        dof_joint[iv[k]:iv[k] + nv_of.get(kind[k], 1)] = k
    inertias = model.inertias
    body_mass = np.array([inertias[j].mass for j in range(1, model.njoints)], dtype=float)
    body_lever = np.array([inertias[j].lever for j in range(1, model.njoints)], dtype=float).reshape(-1, 3)
    for f in frames:
        if model.frames[f].parentJoint == 0:
            raise TreeError(f"frame {model.frames[f].name!r} is fixed to the world: the compiled kinematics' "
                            "frames move with the robot")
    frame_joint = np.array([last[model.frames[f].parentJoint] for f in frames], dtype=np.int64)
    frame_placement = np.array([model.frames[f].placement.homogeneous for f in frames],
                               dtype=float).reshape(-1, 4, 4)
    n_feet = len(feet)
    foot_dofs = np.zeros((n_feet, nv), dtype=np.int64)
    foot_ndofs = np.zeros(n_feet, dtype=np.int64)
    for k, f in enumerate(feet):
        joints = [model.joints[j] for j in model.supports[model.frames[f].parentJoint] if j > 0]
        dofs = sorted(v for joint in joints for v in range(joint.idx_v, joint.idx_v + joint.nv))
        foot_dofs[k, :len(dofs)] = dofs
        foot_ndofs[k] = len(dofs)
    fields: dict[str, Any] = dict(
        kind=np.array(kind, dtype=np.int64), iq=np.array(iq, dtype=np.int64), iv=np.array(iv, dtype=np.int64),
        parent=np.array(parent, dtype=np.int64), placement=np.array(placement, dtype=float),
        axis=np.array(axis, dtype=float), dof_joint=dof_joint,
        body_joint=np.array([last[j] for j in range(1, model.njoints)], dtype=np.int64),
        body_mass=body_mass, body_lever=np.ascontiguousarray(body_lever),
        fixed_moment=float(inertias[0].mass) * np.array(inertias[0].lever, dtype=float),
        total_mass=np.array([sum(float(i.mass) for i in inertias)]),
        frame_joint=frame_joint, frame_placement=frame_placement,
        origin_joint=np.array([last[j] for j in range(2, model.njoints)], dtype=np.int64),
        base_joint=int(last[1]), foot_dofs=foot_dofs, foot_ndofs=foot_ndofs,
        oMi=np.zeros((n_joints, 4, 4)), J=np.zeros((6, nv)), sub_mass=np.zeros(n_joints),
        sub_moment=np.zeros((n_joints, 3)), work=np.zeros((1, 4, 4)), work3=np.zeros((2, 3, 3)))
    record = plan_records.new_kinematics(*(fields[name] for name, _ in plan_records.KINEMATICS_FIELDS))
    return KinematicTree(record, fields)
