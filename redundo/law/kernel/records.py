"""The kernel's named records: what it reads and writes, built once (numba structrefs).

- :class:`Model`: the robot, the objective and the law's parameters as tables, built when
  a :class:`~redundo.law.controller.Controller` is made (one per controller);
- :class:`Slot`: one configuration's kinematics read from Pinocchio and everything the
  kernel computes from them (the controller keeps three: the current configuration, a
  trial, the task-only trial of the step control);
- :class:`Contacts`: one contact set of the statics' force QP
  (:class:`~redundo.physics.direct.ContactLayout`): its points' layout, the objective's and
  the cones' tables, and the buffers a configuration's kinematics are read into
  (:func:`redundo.law.kernel.statics.read_contacts`).

A record is passed to a compiled function as one argument (its dispatch costs the same
whatever its number of fields); Python keeps its own references to the arrays it holds,
which it reads and writes in place (a record's fields are not meant to be read from Python).
Each record's fields and their types are listed once (:data:`MODEL_FIELDS`,
:data:`SLOT_FIELDS`); :func:`new_model` and :func:`new_slot`, compiled and cached like the
rest of the kernel, build them (numba's own structref constructor would be compiled anew in
every process).

Constraint families, by index (:data:`FAMILIES`): each has a compiled ``rows`` function in
the module of this package named like its Python definition in :mod:`redundo.objective`.
"""

from __future__ import annotations

from typing import Literal

from numba import njit, types
from numba.experimental import structref

__all__ = ["Model", "Slot", "Contacts", "MODEL_FIELDS", "SLOT_FIELDS", "CONTACTS_FIELDS", "new_model",
           "new_slot", "new_contacts", "FAMILIES", "COM", "CHASSIS_COM", "TILT", "HEIGHT", "JOINTS",
           "INCIDENCE", "TERRAIN", "TRACKING", "TORQUE"]

FAMILIES = ("com", "chassis_com", "tilt", "height", "joints", "incidence", "terrain", "tracking", "torque")
COM, CHASSIS_COM, TILT, HEIGHT, JOINTS, INCIDENCE, TERRAIN, TRACKING, TORQUE = range(len(FAMILIES))

_I, _F, _B = types.int64, types.float64, types.boolean


def _array(dtype: types.Type, ndim: int, layout: Literal["C", "F"] = "C") -> types.Array:
    return types.Array(dtype, ndim, layout)


MODEL_FIELDS: tuple[tuple[str, types.Type], ...] = (
    # sizes and kinds
    ("nv", _I), ("n_feet", _I), ("planar", _B),
    # Pinocchio's own arrays (views of the controller's pin.Data, valid after its passes;
    # Eigen's column-major layout): the world joint Jacobians, the CoM's Jacobian, the CoM
    ("J", _array(_F, 2, "F")), ("Jcom", _array(_F, 2, "F")), ("com", _array(_F, 1)),
    # the frames of each step (feet, chassis, hips): which velocity coordinates move each;
    # each read from Pinocchio (source -1) or derived from the base's placement (source 0)
    # as base_H @ frame_offset (a frame on the base body; a hip at a joint on it)
    ("frame_masks", _array(_B, 2)), ("frame_source", _array(_I, 1)), ("frame_offset", _array(_F, 3)),
    # the feet task: (frame, Jacobian row) of each task row; each leg's foot
    ("task_rows", _array(_I, 2)), ("leg_foot", _array(_I, 1)),
    # the law (LawParameters)
    ("winv", _array(_F, 1)), ("sigma_threshold", _F), ("damping_max", _F), ("zeta_max", _F),
    ("gain_safety", _F), ("max_null_step", _F),
    # the superquadric penalty and the parabola's coefficients
    ("exponent", _F), ("kappa", _F), ("pa", _F), ("pb", _F), ("pc", _F),
    # the objective: each family's term index (-1: absent) and each term's weight
    ("family_term", _array(_I, 1)), ("term_weight", _array(_F, 1)),
    # interval families
    ("tilt_lo", _F), ("tilt_hi", _F), ("height_lo", _F), ("height_hi", _F), ("incidence_lo", _array(_F, 1)),
    ("incidence_hi", _array(_F, 1)), ("joint_index", _array(_I, 2)), ("joint_range", _array(_F, 2)),
    # the QP's box (redundo.law.qp.box_tables)
    ("use_box", _B), ("joint_limits", _B), ("max_step", _F), ("box_index", _array(_I, 2)),
    ("box_range", _array(_F, 2)),
    # the step's change bound (0: none) and the step before (the controller's buffer)
    ("max_change", _F), ("previous", _array(_F, 1)),
    # the terrain: leg points as means of chain points a, b (joint origins then feet), pieces
    ("joint_masks", _array(_B, 2)), ("point_a", _array(_I, 1)), ("point_b", _array(_I, 1)),
    ("ground", _F), ("ground_slope", _F), ("step_edge", _array(_F, 1)), ("step_top", _array(_F, 1)),
    ("terrain_scale", _F),
    # the chassis body's CoM: the base joint's supports and the CoM's lever in its frame
    ("base_mask", _array(_B, 1)), ("lever", _array(_F, 1)),
    # posture tracking: W^1/2; whether q (-) q_hat is q - q_hat (else given by Pinocchio)
    ("tracking_root", _array(_F, 1)), ("euclidean", _B),
    # joint torques on one sole: the base's tangent size, each actuated joint's effort limit
    ("base_nv", _I), ("torque_effort", _array(_F, 1)),
    # one step's buffers: e, J_W+ e, the bound-free minimiser, the QP's box
    ("e", _array(_F, 1)), ("task_step", _array(_F, 1)), ("free", _array(_F, 1)), ("lb", _array(_F, 1)),
    ("ub", _array(_F, 1)),
)


@structref.register
class ModelType(types.StructRef):
    def preprocess_fields(self, fields):  # type: ignore[no-untyped-def]
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


@structref.register
class SlotType(types.StructRef):
    def preprocess_fields(self, fields):  # type: ignore[no-untyped-def]
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


@structref.register
class ContactsType(types.StructRef):
    def preprocess_fields(self, fields):  # type: ignore[no-untyped-def]
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Model(structref.StructRefProxy):
    """The static tables of one controller (fields: :data:`MODEL_FIELDS`)."""


class Slot(structref.StructRefProxy):
    """One configuration's kinematics and evaluation buffers (fields: :data:`SLOT_FIELDS`)."""


class Contacts(structref.StructRefProxy):
    """One contact set of the statics' force QP (fields: :data:`CONTACTS_FIELDS`)."""


MODEL_TYPE = ModelType(list(MODEL_FIELDS))

SLOT_FIELDS: tuple[tuple[str, types.Type], ...] = (
    # the controller's tables
    ("model", MODEL_TYPE),
    # kinematics read from Pinocchio
    ("H", _array(_F, 3)), ("jac", _array(_F, 3)), ("com", _array(_F, 1)), ("jcom", _array(_F, 2)),
    ("joint_origin", _array(_F, 2)), ("joint_jac", _array(_F, 3)), ("base_H", _array(_F, 2)),
    ("base_jac", _array(_F, 2)), ("posture", _array(_F, 1)), ("posture_r", _array(_F, 1)),
    ("posture_jac", _array(_F, 2)),
    # the feet task at this configuration
    ("task", _array(_F, 1)), ("task_jac", _array(_F, 2)),
    # every row of the objective: value, Jacobian, weighted V'', term index, weight, kind
    ("s", _array(_F, 1)), ("ds", _array(_F, 2)), ("curvature", _array(_F, 1)), ("row_term", _array(_I, 1)),
    ("row_weight", _array(_F, 1)), ("row_quadratic", _array(_B, 1)),
    # V's gradient and terms, readouts for the run log
    ("gradient", _array(_F, 1)), ("terms", _array(_F, 1)), ("tilt", _array(_F, 1)), ("height", _array(_F, 1)),
    ("chassis_com", _array(_F, 1)), ("clearance", _array(_F, 1)),
    # the analysis: J W^-1, chol(M), -P g, (J_W+ J)^T g, L^-1 J W^-1
    ("JW", _array(_F, 2)), ("L", _array(_F, 2)), ("null_direction", _array(_F, 1)),
    ("range_gradient", _array(_F, 1)), ("X", _array(_F, 2)),
    # the static torque's passes on one sole (redundo.physics.single_support.support_passes):
    # g, B, A, and whether they hold for this evaluation's target
    ("static_gravity", _array(_F, 1)), ("contact_map", _array(_F, 2)), ("static_derivative", _array(_F, 2)),
    ("torque_on", _array(_B, 1)),
)

SLOT_TYPE = SlotType(list(SLOT_FIELDS))

CONTACTS_FIELDS: tuple[tuple[str, types.Type], ...] = (
    # sizes: the base's velocity coordinates, the contact feet (in the contact set's order)
    # and their indices among all the feet, the points and their force coordinates' world rows
    ("nb", _I), ("feet", _array(_I, 1)), ("rows", _array(_I, 1)), ("planar", _B),
    # each point's foot: its slot in the contact feet, its index among all the feet; its
    # offsets along the sole's two ground tangents; the feet in contact, sorted
    ("slot", _array(_I, 1)), ("point_foot", _array(_I, 1)), ("local", _array(_F, 2)),
    ("contact_feet", _array(_I, 1)),
    # the ground's normal (3,) and in force coordinates per point (n, dim)
    ("normal", _array(_F, 1)), ("normals", _array(_F, 2)),
    # the least-force objective's diagonal, the friction pyramid's faces and coefficient,
    # Coulomb's mu, the equality optimum's largest residual taken as exact
    ("diagonal", _array(_F, 1)), ("directions", _array(_F, 2)), ("mu_face", _F), ("friction", _F),
    ("exact", _F),
    # 1 / e_j of each actuated joint (0: unknown) and whether any is known
    ("inverse_effort", _array(_F, 1)), ("any_effort", _B),
    # the model's gravity vector (3,); the output blocks' bounds in the flat buffer
    ("gravity_vector", _array(_F, 1)), ("offsets", _array(_I, 1)),
    # read per configuration: gravity's generalized force (nv,), the contact feet's
    # placements (nc, 4, 4) and LOCAL_WORLD_ALIGNED Jacobians (nc, 6, nv)
    ("generalized", _array(_F, 1)), ("placement", _array(_F, 3)), ("jacobian", _array(_F, 3)),
)

CONTACTS_TYPE = ContactsType(list(CONTACTS_FIELDS))

structref.define_boxing(ModelType, Model)
structref.define_boxing(SlotType, Slot)
structref.define_boxing(ContactsType, Contacts)


@njit(cache=True)
def new_model(nv, n_feet, planar, J, Jcom, com, frame_masks, frame_source, frame_offset, task_rows,  # type: ignore[no-untyped-def]  # noqa: E501
              leg_foot, winv, sigma_threshold, damping_max, zeta_max, gain_safety, max_null_step, exponent,
              kappa, pa, pb, pc, family_term, term_weight, tilt_lo, tilt_hi, height_lo, height_hi,
              incidence_lo, incidence_hi, joint_index, joint_range, use_box, joint_limits, max_step,
              box_index, box_range, max_change, previous, joint_masks, point_a, point_b, ground,
              ground_slope, step_edge, step_top, terrain_scale, base_mask, lever, tracking_root, euclidean,
              base_nv, torque_effort, e, task_step, free, lb, ub):
    """A :class:`Model` record from its fields, in :data:`MODEL_FIELDS`' order."""
    m = structref.new(MODEL_TYPE)
    m.nv, m.n_feet, m.planar = nv, n_feet, planar
    m.J, m.Jcom, m.com = J, Jcom, com
    m.frame_masks, m.frame_source, m.frame_offset = frame_masks, frame_source, frame_offset
    m.task_rows, m.leg_foot = task_rows, leg_foot
    m.winv, m.sigma_threshold, m.damping_max, m.zeta_max = winv, sigma_threshold, damping_max, zeta_max
    m.gain_safety, m.max_null_step = gain_safety, max_null_step
    m.exponent, m.kappa, m.pa, m.pb, m.pc = exponent, kappa, pa, pb, pc
    m.family_term, m.term_weight = family_term, term_weight
    m.tilt_lo, m.tilt_hi, m.height_lo, m.height_hi = tilt_lo, tilt_hi, height_lo, height_hi
    m.incidence_lo, m.incidence_hi = incidence_lo, incidence_hi
    m.joint_index, m.joint_range = joint_index, joint_range
    m.use_box, m.joint_limits, m.max_step, m.box_index, m.box_range = (use_box, joint_limits, max_step,
                                                                       box_index, box_range)
    m.max_change, m.previous = max_change, previous
    m.joint_masks, m.point_a, m.point_b = joint_masks, point_a, point_b
    m.ground, m.ground_slope, m.step_edge, m.step_top = ground, ground_slope, step_edge, step_top
    m.terrain_scale = terrain_scale
    m.base_mask, m.lever = base_mask, lever
    m.tracking_root, m.euclidean = tracking_root, euclidean
    m.base_nv, m.torque_effort = base_nv, torque_effort
    m.e, m.task_step, m.free, m.lb, m.ub = e, task_step, free, lb, ub
    return m


@njit(cache=True)
def new_slot(model, H, jac, com, jcom, joint_origin, joint_jac, base_H, base_jac, posture,  # type: ignore[no-untyped-def]  # noqa: E501
             posture_r, posture_jac, task, task_jac, s, ds, curvature, row_term, row_weight, row_quadratic,
             gradient, terms, tilt, height, chassis_com, clearance, JW, L, null_direction,
             range_gradient, X, static_gravity, contact_map, static_derivative, torque_on):
    """A :class:`Slot` record from its fields, in :data:`SLOT_FIELDS`' order."""
    r = structref.new(SLOT_TYPE)
    r.model = model
    r.H, r.jac, r.com, r.jcom = H, jac, com, jcom
    r.joint_origin, r.joint_jac, r.base_H, r.base_jac = joint_origin, joint_jac, base_H, base_jac
    r.posture, r.posture_r, r.posture_jac = posture, posture_r, posture_jac
    r.task, r.task_jac = task, task_jac
    r.s, r.ds, r.curvature, r.row_term, r.row_weight, r.row_quadratic = (s, ds, curvature, row_term,
                                                                         row_weight, row_quadratic)
    r.gradient, r.terms, r.tilt, r.height, r.chassis_com, r.clearance = (gradient, terms, tilt, height,
                                                                         chassis_com, clearance)
    r.JW, r.L, r.null_direction, r.range_gradient, r.X = JW, L, null_direction, range_gradient, X
    r.static_gravity, r.contact_map, r.static_derivative, r.torque_on = (static_gravity, contact_map,
                                                                         static_derivative, torque_on)
    return r


@njit(cache=True)
def new_contacts(nb, feet, rows, planar, slot, point_foot, local, contact_feet, normal, normals,  # type: ignore[no-untyped-def]  # noqa: E501
                 diagonal, directions, mu_face, friction, exact, inverse_effort, any_effort, gravity_vector,
                 offsets, generalized, placement, jacobian):
    """A :class:`Contacts` record from its fields, in :data:`CONTACTS_FIELDS`' order."""
    r = structref.new(CONTACTS_TYPE)
    r.nb, r.feet, r.rows, r.planar = nb, feet, rows, planar
    r.slot, r.point_foot, r.local, r.contact_feet = slot, point_foot, local, contact_feet
    r.normal, r.normals = normal, normals
    r.diagonal, r.directions, r.mu_face, r.friction, r.exact = diagonal, directions, mu_face, friction, exact
    r.inverse_effort, r.any_effort = inverse_effort, any_effort
    r.gravity_vector, r.offsets = gravity_vector, offsets
    r.generalized, r.placement, r.jacobian = generalized, placement, jacobian
    return r
