"""The on-line law for real time: q in, the next q out, one compiled call per configuration.

:class:`Controller` is the law of :mod:`redundo.law.reference` (same analysis, step control,
QP and statuses; tests/test_controller.py holds the two equal) on the hot path: every run of
redundo goes through it. Per configuration it tries, one call into :mod:`redundo.law.kernel`
computes the kinematics (the world joint Jacobians, the placements of the feet, chassis and
hip frames, the CoM with its Jacobian, and for the gait's terrain term the joint origins, for
the chassis-only CoM the base's placement: the compiled twin of Pinocchio's passes,
:mod:`redundo.law.tree`), the feet task, every compiled constraint family's rows, the
penalty, grad V, the analysis and the gain; once the target is known, the task step, the
bound-free minimiser and the QP's box. A step's usual case is one call: that direction and,
when the minimiser is strictly inside the box (it is then the step), q (+) dq and the whole
evaluation there (:func:`~redundo.law.kernel.step.first_trial`); the step control then only
tests it. (With ``kinematics="pinocchio"``, or a joint the compiled kinematics do not know, the
kinematics are Pinocchio's passes, read into preallocated records before the call, and each
piece is its own call.) ProxSuite (:class:`~redundo.law.qp.BoundedQP`) only when that minimiser
is not strictly inside the box.

The compiled families are those of :mod:`redundo.objective` (CoM in the support region,
the chassis-only CoM, chassis tilt and height, joint sectors, leg incidence, terrain
clearance, posture tracking, joint torques on one sole), each with its weight; any other
constraint (a user's own,
through the contract of :mod:`redundo.objective.base`) is evaluated in Python beside them,
from a :class:`~redundo.model.state.KinematicState` built from the same Pinocchio pass (such
an objective runs Pinocchio's passes).

    controller = Controller(robot)
    controller.reset(q0)
    for target in targets:
        step = controller.step(target)      # step.q_next is now controller.q

Each step evaluates V at its q_next (the step control needs it), so the next step starts
from there without another Pinocchio pass. On a robot whose configuration is measured at
every tick, call ``reset(q_measured)`` before ``step``: one more pass per tick.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numba import types as nb_types

from ..errors import InputError
from ..model.robot import Robot
from ..model.state import Kinematics, KinematicState, compute_state, state_from_data
from ..objective.base import Constraint, penalty_kind
from ..objective.chassis import ChassisHeight, ChassisTilt
from ..objective.com import CenterOfMassInSupport, ChassisCenterOfMassInSupport
from ..objective.incidence import LegIncidence
from ..objective.joints import JointSectors
from ..objective.objective import Objective, default_objective
from ..objective.support import Interval, Polygon, SupportRegion
from ..objective.terrain import TerrainClearance, leg_point_pairs
from ..objective.torque import JointTorques
from ..objective.tracking import PostureTracking
from ..physics.single_support import support_passes, wrench_components
from . import kernel
from .kernel import lie, records
from .kernel import step as compiled
from .parameters import SOLVERS, LawParameters, StepStatus, Target
from .qp import BoundedQP, box_tables
from .step_control import control
from .tree import KinematicTree, TreeError, kinematic_tree

__all__ = ["Controller", "ControlStep", "Evaluation", "COMPILED", "KINEMATICS"]

KINEMATICS = ("compiled", "pinocchio")
"""Where a configuration's kinematics come from: the compiled kinematic tree
(:mod:`redundo.law.tree`, inside the kernel's evaluation; Pinocchio's passes when the
robot has a joint it does not know, or the objective a Python constraint, which reads
Pinocchio's data), or Pinocchio's passes always."""

COMPILED: dict[type, int] = {
    CenterOfMassInSupport: records.COM, ChassisCenterOfMassInSupport: records.CHASSIS_COM,
    ChassisTilt: records.TILT, ChassisHeight: records.HEIGHT, JointSectors: records.JOINTS,
    LegIncidence: records.INCIDENCE, TerrainClearance: records.TERRAIN, PostureTracking: records.TRACKING,
    JointTorques: records.TORQUE,
}
"""The constraint classes the kernel evaluates (the first of each class in an objective;
any other constraint, or a second one of a class, is evaluated in Python)."""


class ControlStep(NamedTuple):
    """One step of the controller: what was done at q and what it led to (immutable; a
    named tuple, which costs a fifth of a frozen dataclass to build)."""

    q: np.ndarray
    dq: np.ndarray
    q_next: np.ndarray
    penalty: float
    """V at q."""
    next_penalty: float
    """V at q_next (same target)."""
    feet_error: float
    """largest per-foot position error at q [m]."""
    null_gradient: float
    """|P grad V| at q."""
    zeta: float
    """gain used (after step control; 0 when no step was taken)."""
    status: StepStatus
    backtracks: int
    damping: float
    """mu^2 of the damped least squares (0: the task imposed exactly)."""


@dataclass(frozen=True)
class Evaluation:
    """The objective and the feet task at the controller's current configuration (copies)."""

    q: np.ndarray
    total: float
    terms: dict[str, float]
    gradient: np.ndarray
    task: np.ndarray
    task_jacobian: np.ndarray


class Readout(NamedTuple):
    """What a run log records of the current configuration (views of the controller's
    buffers: copy what you keep, the next step overwrites them)."""

    q: np.ndarray
    com: np.ndarray
    """(3,) CoM of all links [m]."""
    chassis_com: np.ndarray | None
    """(3,) the chassis body's CoM [m] (with the chassis-only CoM term only)."""
    tilt: np.ndarray
    """pitch (planar) or roll, pitch [rad]."""
    height: float
    """chassis origin z minus the feet's mean z [m]."""
    task: np.ndarray
    terms: np.ndarray
    """each term's V, in the order of ``Controller.terms``."""
    total: float
    clearance: float | None
    """the legs' smallest distance to the terrain [m] (with the terrain term only)."""
    kinematics: Kinematics | None = None
    """the feet's placements and Jacobians and the CoM Jacobian at q, for a reader of the same
    configuration that would otherwise run Pinocchio again (the run's statics); None when the
    configuration's kinematics are not all read (an evaluation that failed)."""


def _frame_masks(model: pin.Model, joints: Sequence[int], nv: int) -> np.ndarray:
    """(k, nv): which velocity coordinates move each of the joints (their supports)."""
    masks = np.zeros((len(joints), nv), dtype=np.bool_)
    for k, joint_id in enumerate(joints):
        for joint in model.supports[joint_id]:
            if joint > 0:
                j = model.joints[joint]
                masks[k, j.idx_v:j.idx_v + j.nv] = True
    return masks


def _typed(value: Any, kind: Any) -> Any:
    """A record field's value as its declared numba type wants it: an array C-contiguous and
    writeable (a read-only or strided view would be another type, hence another compilation;
    the array itself when it already is, so that the controller's buffers are shared),
    Pinocchio's own views as they are, scalars as Python's."""
    if isinstance(kind, nb_types.Array):
        if kind.layout == "F":
            return value
        dtype = np.bool_ if kind.dtype == nb_types.boolean else kind.dtype.name
        return np.require(value, dtype=dtype, requirements=["C_CONTIGUOUS", "WRITEABLE", "ALIGNED"])
    if kind == nb_types.boolean:
        return bool(value)
    if kind == nb_types.int64:
        return int(value)
    return float(value)


def _halfspaces(support: SupportRegion) -> np.ndarray:
    """A support region's CoM inequalities as rows (normal x, normal y, offset, half-width)."""
    if isinstance(support, Interval):
        h = support.half_width
        return np.array([[-1.0, 0.0, -support.hi, h], [1.0, 0.0, support.lo, h]])
    if isinstance(support, Polygon):
        normals, offsets, half = support.halfspaces()
        return np.ascontiguousarray(np.column_stack([normals, offsets, half]), dtype=float)
    raise InputError(f"support region {support!r}: the controller takes an Interval or a Polygon")


class _Slot:
    """One configuration's kinematics and evaluation: numpy buffers and their record."""

    def __init__(self, controller: Controller, capacity: int):
        c = controller
        self.model = c._model
        nv, m, nq = c.robot.nv, c.robot.task_size, c.robot.nq
        k, nj = len(c._frames), c._n_joints
        self.H = np.zeros((k, 4, 4))
        self.jac = np.zeros((k, 6, nv))
        self.com = np.zeros(3)
        self.jcom = np.zeros((3, nv))
        self.joint_origin = np.zeros((nj, 3))
        self.joint_jac = np.zeros((nj, 3, nv))
        self.base_H = np.eye(4)
        self.base_jac = np.zeros((3, nv))
        self.posture = np.zeros(nq)
        self.posture_r = np.zeros(nv)
        self.posture_jac = np.zeros((nv, nv))
        self.task = np.zeros(m)
        self.task_jac = np.zeros((m, nv))
        self.gradient = np.zeros(nv)
        self.terms = np.zeros(max(1, len(c.terms)))
        self.tilt = np.zeros(2)
        self.height = np.zeros(1)
        self.chassis_com = np.zeros(3)
        self.clearance = np.zeros(1)
        self.JW = np.zeros((m, nv))
        self.L = np.zeros((m, m))
        self.null_direction = np.zeros(nv)
        self.range_gradient = np.zeros(nv)
        self.X = np.zeros((m, nv))
        self.static_gravity = np.zeros(nv)
        self.contact_map = np.zeros((nv, len(wrench_components(c.robot))))
        self.static_derivative = np.zeros((nv, nv))
        self.torque_on = np.zeros(1, dtype=np.bool_)
        n_feet = len(c.robot.feet_frames)
        self.feet_H, self.feet_jac = self.H[:n_feet], self.jac[:n_feet]
        """the feet frames' rows of H and jac (their first rows), for :attr:`Readout.kinematics`."""
        self.resize(capacity, nv)
        self.q = np.zeros(nq)
        """the configuration (read-only), a view of :attr:`qk`, the array the kernel is given."""
        self.qk = self.q
        self.state: KinematicState | None = None
        """the full state, for the Python constraints (built only when there are some)."""
        self.fresh = False
        """new kinematics whose Jacobians are not yet computed from data.J."""
        self.evaluated_for: tuple[Any, Any] | None = None
        """(support, posture) this slot's V was evaluated for."""
        self.ok, self.total, self.sigma = False, math.nan, -1.0
        self.damping, self.zeta, self.null_norm = 0.0, 0.0, 0.0

    def resize(self, capacity: int, nv: int) -> None:
        self.s = np.zeros(capacity)
        self.ds = np.zeros((capacity, nv))
        self.curvature = np.zeros(capacity)
        self.row_term = np.zeros(capacity, dtype=np.int64)
        self.row_weight = np.zeros(capacity)
        self.row_quadratic = np.zeros(capacity, dtype=np.bool_)
        self.record = records.new_slot(*(getattr(self, name) for name, _ in records.SLOT_FIELDS))
        """the kernel's view of this slot (its first field the controller's Model record)."""


class _Trial(NamedTuple):
    dq: np.ndarray
    status: StepStatus
    slot: _Slot
    total: float
    slope: float
    task_slope: float


class Controller:
    """The redundancy law on the hot path (see the module doc).

    *objective* defaults to eq. 13 for the robot's spec; *solver* is ``"qp"`` (hard bounds,
    ProxSuite when one is active) or ``"law"`` (the closed form, no bounds); *kinematics*
    one of :data:`KINEMATICS` (the same law either way, to rounding).
    """

    def __init__(self, robot: Robot, objective: Objective | None = None,
                 parameters: LawParameters | None = None, solver: str = "qp", *,
                 kinematics: str = "compiled"):
        if solver not in SOLVERS:
            raise InputError(f"solver {solver!r}; valid: {list(SOLVERS)}")
        if kinematics not in KINEMATICS:
            raise InputError(f"kinematics {kinematics!r}; valid: {list(KINEMATICS)}")
        self.robot = robot
        self.objective = objective or default_objective(robot)
        self.parameters = p = parameters or LawParameters()
        self.solver = solver
        nv, m = robot.nv, robot.task_size
        if m > nv:
            raise InputError(f"the feet task has {m} rows for nv = {nv}: no redundancy left")
        self.weights = p.weight_vector(nv)
        self.terms: tuple[str, ...] = self.objective.terms
        """the objective's terms, in the order of :attr:`Readout.terms`."""
        self._data = robot.model.createData()
        """the controller's own Pinocchio data: nothing else moves it between a configuration's
        passes and its evaluation."""
        self._frames = (*robot.feet_frames, robot.chassis_frame, *(leg.hip_frame for leg in robot.legs))
        self._n_joints = robot.model.njoints - 2
        self._split(self.objective)
        self._derive_frames()
        self._tree: KinematicTree | None = None
        """the compiled kinematics (:mod:`redundo.law.tree`), or None: Pinocchio's passes."""
        if kinematics == "compiled" and not self._python:
            try:
                self._tree = kinematic_tree(robot.model, self._frames, robot.feet_frames)
            except TreeError:
                pass  # a joint the compiled kinematics do not know: Pinocchio's passes
        self._one_call = self._tree is not None and self._torques is None and not (
            self._tracking and robot.nq != robot.nv)
        """whether a step's first trial is made in the call that gives its direction (the
        compiled kinematics; not with the torque's or a Lie group posture's Pinocchio passes)."""
        self._shortcut = solver == "law" or p.qp_shortcut
        """whether a bound-free minimiser strictly inside the box is the step."""
        self._work = np.zeros((lie.WORK, 3, 3))
        self._task_step, self._free, self._e = np.zeros(nv), np.zeros(nv), np.zeros(m)
        self._lb, self._ub = np.full(nv, -np.inf), np.full(nv, np.inf)
        self._previous = np.zeros(nv)
        """the last step taken (the step's change bound, ``max_step_change``)."""
        self._model, self._lever = self._tables()
        self._slots = [_Slot(self, self._capacity(4)) for _ in range(3)]
        self._current: _Slot | None = None
        self._support: SupportRegion | None = None
        self._support_rows = np.zeros((0, 4))
        self._rows = self._capacity(0)
        """the rows the compiled families give for the support's half-spaces (made with them)."""
        self._qp = BoundedQP(self.weights, m, p)
        kernel.announce_first_use()

    # ------------------------------------------------------------ set-up
    def _split(self, objective: Objective) -> None:
        """Which constraints the kernel evaluates (by family) and which Python does."""
        self._family: dict[int, Constraint] = {}
        self._python: list[Constraint] = []
        for c in objective.constraints:
            family = COMPILED.get(type(c))
            if family is None or family in self._family:
                self._python.append(c)
            else:
                self._family[family] = c
        terrain = self._family.get(records.TERRAIN)
        self._points = leg_point_pairs(self.robot) if terrain is not None else []
        torques = self._family.get(records.TORQUE)
        self._torques = torques if isinstance(torques, JointTorques) else None
        self._torque_data = self.robot.model.createData() if self._torques is not None else None
        self._tracking = records.TRACKING in self._family
        self._chassis_com = records.CHASSIS_COM in self._family
        self._n_feet, self._position_rows = len(self.robot.feet_frames), 2 if self.robot.planar else 3

    def _derive_frames(self) -> None:
        """Which frames the kernel derives from the base's placement instead of reading them
        from Pinocchio (each read costs about a microsecond): a frame on the base body (the
        chassis, usually) and the hip of a leg whose first joint is a revolute joint on the
        base body (its origin, the hip's position, moves with the base alone; only positions
        of the hips are used). Everything else is read."""
        model = self.robot.model
        n = len(self._frames)
        self._source = np.full(n, -1, dtype=np.int64)
        self._offset = np.zeros((n, 4, 4))
        hips = {leg.hip_frame: leg.joint_ids[0] for leg in self.robot.legs}
        for i, f in enumerate(self._frames):
            if i < len(self.robot.feet_frames):
                continue
            frame = model.frames[f]
            if frame.parentJoint == 1:
                self._source[i], self._offset[i] = 0, frame.placement.homogeneous
            elif f in hips:
                joint = hips[f]
                revolute = model.joints[joint].shortname().startswith(("JointModelR",))
                if model.parents[joint] == 1 and revolute and np.allclose(frame.placement.translation, 0.0):
                    self._source[i], self._offset[i] = 0, model.jointPlacements[joint].homogeneous
        self._read_frames = [(i, f) for i, f in enumerate(self._frames) if self._source[i] < 0]

    def _capacity(self, support_rows: int) -> int:
        """Rows the compiled families give for a support of *support_rows* half-spaces."""
        robot, f = self.robot, self._family
        tilt = 2 if robot.planar else 4
        sizes = {records.COM: support_rows, records.CHASSIS_COM: support_rows, records.TILT: tilt,
                 records.HEIGHT: 2, records.JOINTS: 2 * len(getattr(f.get(records.JOINTS), "q_indices", ())),
                 records.INCIDENCE: 2 * len(robot.legs), records.TRACKING: robot.nv,
                 records.TORQUE: 2 * len(robot.actuated_v),
                 records.TERRAIN: len(self._points) * (1 + len(self._terrain_pieces()))}
        return sum(n for family, n in sizes.items() if family in f)

    def _terrain_pieces(self) -> list[tuple[float, float]]:
        terrain = self._family.get(records.TERRAIN)
        return terrain.terrain.pieces() if isinstance(terrain, TerrainClearance) else []

    def _tables(self) -> tuple[records.Model, np.ndarray]:
        robot, p, objective, f = self.robot, self.parameters, self.objective, self._family
        nv = robot.nv
        term_index = {t: k for k, t in enumerate(self.terms)}
        family_term = np.full(len(records.FAMILIES), -1, dtype=np.int64)
        for family, c in f.items():
            family_term[family] = term_index[c.term]
        term_weight = np.array([objective.weight(t) for t in self.terms] or [0.0], dtype=float)

        def interval(family: int) -> tuple[float, float]:
            c = f.get(family)
            return (float(c.lo), float(c.hi)) if c is not None else (0.0, 1.0)  # type: ignore[attr-defined]

        joints = f.get(records.JOINTS)
        if isinstance(joints, JointSectors):
            joint_index = np.column_stack([joints.q_indices, joints.v_indices])
            joint_range = np.column_stack([joints.lower, joints.upper])
        else:
            joint_index, joint_range = np.zeros((0, 2)), np.zeros((0, 2))
        nj = self._n_joints
        index = {("joint", j): j - 2 for j in range(2, robot.model.njoints)}
        index.update({("foot", k): nj + k for k in range(len(robot.feet_frames))})
        point_a = np.array([index[a] for a, _ in self._points], dtype=np.int64)
        point_b = np.array([index[b] for _, b in self._points], dtype=np.int64)
        terrain = f.get(records.TERRAIN)
        pieces = self._terrain_pieces()
        tracking = f.get(records.TRACKING)
        box_index, box_range, max_step = box_tables(robot, p)
        penalty = objective.penalty
        pa, pb, pc = penalty.coefficients
        lever = np.array(robot.model.inertias[1].lever, dtype=float)
        tilt, height = interval(records.TILT), interval(records.HEIGHT)
        incidence = f.get(records.INCIDENCE)
        n_legs = len(robot.legs)
        incidence_lo, incidence_hi = ((np.array(incidence.lo), np.array(incidence.hi))  # type: ignore[attr-defined]
                                      if incidence is not None else (np.zeros(n_legs), np.ones(n_legs)))
        data = self._data
        fields: dict[str, Any] = dict(
            nv=int(nv), n_feet=int(len(robot.feet_frames)), planar=bool(robot.planar),
            J=data.J, Jcom=data.Jcom, com=data.com[0],
            frame_masks=_frame_masks(robot.model, [robot.model.frames[fr].parentJoint for fr in self._frames],
                                     nv),
            frame_source=self._source, frame_offset=self._offset,
            task_rows=np.ascontiguousarray(robot.task_rows, dtype=np.int64),
            leg_foot=np.ascontiguousarray(robot.leg_feet, dtype=np.int64),
            winv=1.0 / self.weights, sigma_threshold=float(p.sigma_min), damping_max=float(p.damping),
            zeta_max=float(p.zeta), gain_safety=float(p.gain_safety), max_null_step=float(p.max_null_step),
            exponent=float(penalty.exponent), kappa=float(penalty.kappa),
            pa=float(pa), pb=float(pb), pc=float(pc),
            family_term=family_term, term_weight=term_weight,
            tilt_lo=tilt[0], tilt_hi=tilt[1], height_lo=height[0], height_hi=height[1],
            incidence_lo=np.ascontiguousarray(incidence_lo, dtype=float),
            incidence_hi=np.ascontiguousarray(incidence_hi, dtype=float),
            joint_index=np.ascontiguousarray(joint_index, dtype=np.int64),
            joint_range=np.ascontiguousarray(joint_range, dtype=float),
            use_box=bool(self.solver == "qp"), joint_limits=bool(p.joint_limits), max_step=float(max_step),
            box_index=box_index, box_range=box_range,
            max_change=float(p.max_step_change) if p.max_step_change is not None else 0.0,
            previous=self._previous,
            joint_masks=_frame_masks(robot.model, list(range(2, robot.model.njoints)), nv),
            point_a=point_a, point_b=point_b,
            ground=float(terrain.terrain.ground) if isinstance(terrain, TerrainClearance) else 0.0,
            ground_slope=float(terrain.terrain.slope) if isinstance(terrain, TerrainClearance) else 0.0,
            step_edge=np.array([e for e, _ in pieces], dtype=float),
            step_top=np.array([t for _, t in pieces], dtype=float),
            terrain_scale=float(terrain.scale) if isinstance(terrain, TerrainClearance) else 1.0,
            base_mask=_frame_masks(robot.model, [1], nv)[0], lever=lever,
            tracking_root=(np.ascontiguousarray(tracking.root, dtype=float)
                           if isinstance(tracking, PostureTracking) else np.ones(nv)),
            euclidean=bool(robot.nq == robot.nv),
            base_nv=int(robot.base_nv),
            torque_effort=(np.ascontiguousarray(self._torques.effort, dtype=float)
                           if self._torques is not None else np.ones(len(robot.actuated_v))),
            e=self._e, task_step=self._task_step, free=self._free, lb=self._lb, ub=self._ub,
        )
        return records.new_model(*(_typed(fields[name], kind) for name, kind in records.MODEL_FIELDS)), lever

    # ------------------------------------------------------------ kinematics and V
    def _kinematics(self, slot: _Slot, q: np.ndarray) -> None:
        """A new configuration *q* in *slot*. With the compiled kinematics, the next
        :meth:`_evaluate` computes them; otherwise the Pinocchio passes at *q*, read into *slot*:
        the only Pinocchio calls of a configuration (``data.J`` is read by the next
        :meth:`_evaluate`, which must follow)."""
        if self._tree is not None:
            self._hold(slot, q)
            slot.state, slot.fresh, slot.evaluated_for = None, True, None
            return
        model, data = self.robot.model, self._data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.jacobianCenterOfMass(model, data, False)  # into data.com[0], data.Jcom (read by the kernel)
        oMf, H = data.oMf, slot.H
        for i, f in self._read_frames:
            H[i] = oMf[f].homogeneous
        if self._points:
            oMi, origin = data.oMi, slot.joint_origin
            for j in range(self._n_joints):
                origin[j] = oMi[j + 2].translation
        if self._chassis_com or len(self._read_frames) < len(self._frames):
            slot.base_H[:] = data.oMi[1].homogeneous
        self._hold(slot, q)
        slot.state = state_from_data(self.robot, slot.q, data) if self._python else None
        slot.fresh = True
        slot.evaluated_for = None

    @staticmethod
    def _hold(slot: _Slot, q: np.ndarray) -> None:
        """*q*, a new array of the controller's own, as *slot*'s configuration: ``slot.qk`` is
        q, what the kernel's calls are given (writable: one array type in every call, where a
        read-only one would compile each function a second time), ``slot.q`` a read-only view
        of it, what the controller hands out (the configuration a slot describes is not to be
        moved)."""
        view = q.view()
        view.flags.writeable = False
        slot.qk, slot.q = q, view

    def _evaluate(self, slot: _Slot, target: Target) -> None:
        """V, grad V and the analysis at *slot*'s kinematics, for *target*'s support (and posture)."""
        support = target.support
        if support is not self._support and support != self._support:
            self._support_rows = _halfspaces(support)
            self._rows = self._capacity(len(self._support_rows))
            self._support = support
        if self._tracking:
            if target.posture is None:
                raise InputError("the objective tracks a posture but the target has none: give "
                                 "Target(..., posture=q_hat)")
            slot.posture[:] = target.posture
            if self.robot.nq != self.robot.nv:
                model = self.robot.model
                root = self._model_root
                slot.posture_r[:] = root * pin.difference(model, target.posture, slot.q)
                slot.posture_jac[:] = root[:, None] * pin.dDifference(model, target.posture, slot.q,
                                                                      pin.ArgumentPosition.ARG1)
        if self._torques is not None:  # the static torque's passes, when the target is one sole
            foot = self._torques.foot(target)
            slot.torque_on[0] = foot is not None
            if foot is not None:
                assert self._torque_data is not None
                slot.static_gravity[:], slot.contact_map[:], slot.static_derivative[:] = support_passes(
                    self.robot, slot.q, foot, self._torque_data)
        try:
            result = self._kernel_evaluate(slot, target)
        except ZeroDivisionError:
            # A degenerate or overflowed configuration (a foot at its hip, positions of 1e20 m):
            # the compiled kernel raises where numpy gives inf or NaN. Not usable: the step is
            # refused, as the reference refuses its non-finite V (the slot stays fresh, so
            # that a later evaluation starts again from Pinocchio's data).
            slot.ok, slot.total, slot.sigma, slot.damping, slot.zeta, slot.null_norm = (
                False, math.nan, -1.0, 0.0, 0.0, 0.0)
            slot.evaluated_for = (support, target.posture)
            return
        slot.ok, slot.total, slot.sigma, slot.damping, slot.zeta, slot.null_norm = result
        slot.fresh = False
        slot.evaluated_for = (support, target.posture)

    def _first_trial(self, current: _Slot, target: Target, exact: StepStatus) -> Any:
        """A step's direction and first trial (gain ``current.zeta``) in one compiled call
        (:func:`redundo.law.kernel.step.first_trial`, the compiled kinematics): False when
        the current configuration's inputs are not finite (the step is refused); None when a
        division by zero stopped the trial's evaluation (the step is made again the usual way,
        which refuses that trial); else (feet error, g . free, (J_W+ J)^T g . free, inside,
        (made, trial)): made when the bound-free minimiser is the step, trial None when its
        configuration or V is not finite (as ``trial_at`` gives it)."""
        assert self._tree is not None
        slot = self._spare(current, None)
        self._ensure(slot, self._rows)
        if self._tracking:
            slot.posture[:] = target.posture
        q_next, dq = np.empty(self.robot.nq), np.empty(self.robot.nv)
        slot.evaluated_for = None  # its buffers are about to change
        try:
            done, error, g_free, r_free, inside, ok, total, sigma, damping, zeta, null_norm = (
                compiled.first_trial(self._tree.record, current.record, slot.record, current.qk, target.task,
                                     current.total, current.zeta, self._support_rows, self._shortcut, dq,
                                     q_next, self._work))
        except ZeroDivisionError:
            return None
        if done != compiled.EVALUATED:
            if done == compiled.REFUSED:
                return False
            return error, g_free, r_free, inside, (done == compiled.UNUSABLE, None)
        self._hold(slot, q_next)
        slot.state, slot.fresh = None, False
        slot.evaluated_for = (target.support, target.posture)
        slot.ok, slot.total, slot.sigma = ok, total, sigma
        slot.damping, slot.zeta, slot.null_norm = damping, zeta, null_norm
        trial = _Trial(dq, exact, slot, total, g_free, r_free) if math.isfinite(total) else None
        return error, g_free, r_free, inside, (True, trial)

    def _kernel_evaluate(self, slot: _Slot, target: Target) -> tuple[bool, float, float, float, float, float]:
        """The kernel's evaluation of *slot* (with the Python constraints' rows, if any):
        (ok, V, sigma, mu^2, zeta, |P g|)."""
        if self._python:
            extra = [(c, *c.evaluate(slot.state, target)) for c in self._python]  # type: ignore[arg-type]
            rows = self._rows + sum(len(v) for _, v, _ in extra)
            self._ensure(slot, rows)
            n = compiled.rows(slot.record, slot.qk, self._support_rows, slot.fresh)
            term_index = {t: k for k, t in enumerate(self.terms)}
            for c, values, jacobian in extra:
                k = len(values)
                slot.s[n:n + k] = values
                slot.ds[n:n + k] = jacobian
                slot.row_term[n:n + k] = term_index[c.term]
                slot.row_weight[n:n + k] = self.objective.weight(c.term)
                slot.row_quadratic[n:n + k] = penalty_kind(c) == "quadratic"
                n += k
            return compiled.finish(slot.record, n)  # type: ignore[no-any-return]
        self._ensure(slot, self._rows)
        if self._tree is not None:
            *result, _ = compiled.evaluate_tree(self._tree.record, slot.record, slot.qk, self._support_rows,
                                                slot.fresh)
        else:
            *result, _ = compiled.evaluate(slot.record, slot.qk, self._support_rows, slot.fresh)
        return tuple(result)  # type: ignore[return-value]

    @property
    def _model_root(self) -> np.ndarray:
        tracking = self._family[records.TRACKING]
        assert isinstance(tracking, PostureTracking)
        return tracking.root

    def _ensure(self, slot: _Slot, rows: int) -> None:
        if rows > len(slot.s):
            slot.resize(rows, self.robot.nv)

    def _spare(self, current: _Slot, keep: _Slot | None) -> _Slot:
        for slot in self._slots:
            if slot is not current and slot is not keep:
                return slot
        raise AssertionError("three slots hold at most two busy ones")  # pragma: no cover

    def _current_slot(self) -> _Slot:
        if self._current is None:
            raise InputError("the controller has no configuration yet: call reset(q) first")
        return self._current

    def _ready(self, target: Target) -> _Slot:
        """The current slot, evaluated for *target* (a support equal to the last one, rebuilt
        by the caller each tick, is the same region: nothing is evaluated again)."""
        slot = self._current_slot()
        done = slot.evaluated_for
        if done is None or (done[0] is not target.support and done[0] != target.support) \
                or done[1] is not target.posture:
            self._evaluate(slot, target)
        return slot

    # ------------------------------------------------------------ public
    def reset(self, q: np.ndarray) -> None:
        """Start (or restart) at configuration *q* (checked: its size, finite values, unit
        quaternions; see :meth:`redundo.model.robot.Robot.check_configuration`), with no warm
        start kept from before and no step before it (from rest: the step's change bound)."""
        q = np.array(self.robot.check_configuration(q), dtype=float)
        self._qp.reset()
        self._previous[:] = 0.0  # from rest
        for slot in self._slots:
            slot.evaluated_for = None
        slot = self._slots[0]
        self._kinematics(slot, q)
        self._current = slot

    def model_changed(self) -> None:
        """The robot model's inertias changed (a payload): read them again at the current q."""
        self._lever[:] = self.robot.model.inertias[1].lever
        if self._tree is not None:
            self._tree.masses_changed(self.robot.model)
        slot = self._current_slot()
        for other in self._slots:
            other.evaluated_for = None
        self._kinematics(slot, np.array(slot.q))

    @property
    def q(self) -> np.ndarray:
        """The current configuration (read-only: :meth:`reset` moves it)."""
        return self._current_slot().q

    def evaluate(self, target: Target | SupportRegion) -> Evaluation:
        """V, its terms and gradient, and the feet task at the current q, for *target* (a
        support region alone is a target whose task is the current one)."""
        if isinstance(target, SupportRegion):
            target = Target(self._current_slot().task.copy() if self._current_slot().evaluated_for
                            else self.state().task, target)
        slot = self._ready(target)
        terms = {t: float(v) for t, v in zip(self.terms, slot.terms, strict=False)}
        return Evaluation(slot.q.copy(), float(slot.total), terms, slot.gradient.copy(), slot.task.copy(),
                          slot.task_jac.copy())

    def readout(self, target: Target) -> Readout:
        """What a run log records at the current q for *target* (see :class:`Readout`)."""
        slot = self._ready(target)
        # not fresh: the kernel has read this configuration's Jacobians (slot.jac, slot.jcom)
        kinematics = (None if slot.fresh
                      else Kinematics(slot.q, self.robot.model, slot.feet_H, slot.feet_jac, slot.jcom))
        return Readout(slot.q, slot.com, slot.chassis_com if self._chassis_com else None, slot.tilt[:1 if
                       self.robot.planar else 2], float(slot.height[0]), slot.task, slot.terms, slot.total,
                       float(slot.clearance[0]) if self._points else None, kinematics)

    def feet_error(self, target: Target) -> float:
        """The largest per-foot position error at the current q for *target* [m]."""
        slot = self._ready(target)  # its arrays, not its record: a record costs ~0.7 us a call
        return compiled.feet_error_of(slot.task, target.task, self._n_feet, self._position_rows)

    def state(self) -> KinematicState:
        """The full :class:`~redundo.model.state.KinematicState` at the current q (for logs and
        plots; it runs the Pinocchio passes again)."""
        return compute_state(self.robot, self._current_slot().q)

    def step(self, target: Target) -> ControlStep:
        """One step of the law from the current q towards *target*, with step control
        (as :meth:`redundo.law.reference.RedundancyLaw.step`)."""
        current = self._ready(target)
        if target.task.shape != current.task.shape:
            raise InputError(f"feet target has {target.task.size} entries; this robot's task has "
                             f"{current.task.size}")
        damping, zeta0 = current.damping, current.zeta
        task_step, free = self._task_step, self._free
        exact = StepStatus.OK if damping == 0 else StepStatus.DAMPED
        # the first trial (gain zeta0) is made here, in the call that gives the direction,
        # when the kinematics are compiled and the bound-free minimiser is the step
        made = self._first_trial(current, target, exact) if self._one_call and current.ok else None
        premade: tuple[bool, _Trial | None] = (False, None)
        if made is None:
            if not (current.ok and compiled.finite_inputs(current.total, current.gradient, current.task_jac,
                                                          current.task)):
                # M was not positive definite (a non-finite Jacobian), or V overflowed: refused
                return self._failed(current, 0, math.nan)
            feet_error, g_free, r_free, inside0 = compiled.direction(current.record, current.qk, target.task,
                                                                     zeta0)
        elif made is False:
            return self._failed(current, 0, math.nan)
        else:
            feet_error, g_free, r_free, inside0, premade = made
        first = [True]

        def trial_at(zeta: float, keep: _Trial | None) -> _Trial | None:
            if first[0]:  # gain zeta0
                first[0] = False
                if premade[0]:
                    return premade[1]
                dq_free, slope, task_slope, inside = free.copy(), g_free, r_free, inside0
            else:
                dq_free = task_step + zeta * current.null_direction
                slope = task_slope = math.nan
                inside = (compiled.strictly_inside(dq_free, self._lb, self._ub) if self.solver == "qp"
                          else compiled.all_finite(dq_free))
            dq, status = self._solve(current, dq_free, inside, zeta, damping, exact)
            if dq is None or not compiled.all_finite(dq):
                return None
            if dq is not dq_free or slope != slope:
                with np.errstate(over="ignore", invalid="ignore"):
                    slope, task_slope = float(current.gradient @ dq), float(current.range_gradient @ dq)
            slot = self._spare(current, None if keep is None else keep.slot)
            self._kinematics(slot, pin.integrate(self.robot.model, current.q, dq))  # q (+) dq
            self._evaluate(slot, target)
            if not (math.isfinite(slot.total) and compiled.all_finite(slot.qk)):
                return None  # an overflow at q (+) dq: never taken
            return _Trial(dq, status, slot, slot.total, slope, task_slope)

        trial, zeta, backtracks, failed = control(current.total, zeta0, trial_at, self.parameters)
        if trial is None:
            return self._failed(current, backtracks, feet_error)
        self._previous[:] = trial.dq
        status = trial.status
        if failed and status in (StepStatus.OK, StepStatus.BOUND_ACTIVE):
            status = StepStatus.LINE_SEARCH_FAILED
        self._current = trial.slot
        kernel.mark_compiled()
        return ControlStep(current.q, trial.dq, trial.slot.q, current.total, trial.total, feet_error,
                           current.null_norm, zeta, status, backtracks, damping)

    def _failed(self, current: _Slot, backtracks: int, feet_error: float) -> ControlStep:
        self._previous[:] = 0.0  # no step taken
        return ControlStep(current.q, np.zeros(self.robot.nv), current.q, current.total, current.total,
                           feet_error, current.null_norm, 0.0, StepStatus.SOLVER_FAILED, backtracks,
                           current.damping)

    def _solve(self, current: _Slot, free: np.ndarray, inside: bool, zeta: float, damping: float,
               exact: StepStatus) -> tuple[np.ndarray | None, StepStatus]:
        """dq for gain *zeta* (RedundancyLaw.solve and solve_qp): the bound-free minimiser
        (status *exact*), shortened to the velocity bounds, or the QP."""
        if self.solver == "law":
            return (free, exact) if inside else (None, StepStatus.SOLVER_FAILED)
        if inside:
            if self.parameters.qp_shortcut:
                return free, exact
        else:
            alpha = compiled.shortening(current.record, current.qk, free)
            if alpha > 0.0:
                return alpha * free, StepStatus.BOUND_ACTIVE if damping == 0 else StepStatus.DAMPED
        return self._qp.solve(current.task_jac, self._e, zeta * current.gradient, self._lb, self._ub, damping,
                              current.q)
