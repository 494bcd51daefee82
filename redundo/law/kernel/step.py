"""The kernel's entry points: one step's evaluation and, once its target is known, its
direction (compiled twins of :meth:`redundo.law.reference.RedundancyLaw.step`'s pieces).

A step of :class:`redundo.law.controller.Controller` calls :func:`evaluate_tree` at each
configuration it tries (the compiled kinematics of :mod:`.kinematics` then the evaluation;
with Pinocchio's passes instead, :func:`evaluate`, or :func:`rows` then, after the Python
constraints' rows, :func:`finish`), and :func:`direction` once per target. With the compiled
kinematics, :func:`first_trial` does a step's usual case in one call: the direction and, when
the bound-free minimiser is the step, the trial configuration and its evaluation (each call
from Python costs about a microsecond, most of it to pass the records).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .analysis import backward, forward, prepare
from .chassis import chassis_readout, height_rows, tilt_rows
from .com import chassis_com, chassis_com_rows, com_rows
from .frames import frame_jacobians, point_jacobians
from .incidence import incidence_rows
from .joints import joint_rows
from .kinematics import center_of_mass, frame_placements, joint_origins, placements
from .lie import integrate
from .penalty import penalty
from .records import CHASSIS_COM, COM, HEIGHT, INCIDENCE, JOINTS, TERRAIN, TILT, TORQUE, TRACKING
from .task import feet_task
from .terrain import terrain_rows
from .torque import torque_rows
from .tracking import tracking_rows

__all__ = ["rows", "finish", "evaluate", "read_tree", "evaluate_tree", "direction", "first_trial", "REFUSED",
           "DIRECTION", "UNUSABLE", "EVALUATED", "feet_error", "feet_error_of", "bounds", "shortening",
           "strictly_inside", "all_finite"]


@njit(cache=True)
def _read(model, slot):  # type: ignore[no-untyped-def]
    """What a new configuration's Pinocchio passes give the slot: the CoM and its Jacobian,
    the derived frames' placements, the frames' (and points') Jacobians."""
    J = model.J
    for r in range(3):
        slot.com[r] = model.com[r]
        for j in range(J.shape[1]):
            slot.jcom[r, j] = model.Jcom[r, j]
    H, source, offset, base = slot.H, model.frame_source, model.frame_offset, slot.base_H
    for f in range(source.shape[0]):
        if source[f] == 0:
            for r in range(3):
                for c in range(4):
                    acc = base[r, 3] if c == 3 else 0.0
                    for k in range(3):
                        acc += base[r, k] * offset[f, k, c]
                    H[f, r, c] = acc
            H[f, 3, 0] = H[f, 3, 1] = H[f, 3, 2] = 0.0
            H[f, 3, 3] = 1.0
    frame_jacobians(J, H, model.frame_masks, slot.jac)


@njit(cache=True)
def rows(slot, q, support, fresh):  # type: ignore[no-untyped-def]
    """The slot's kinematics when *fresh* (new Pinocchio passes at q: :func:`_read`), the feet
    task, the chassis readouts and every compiled family's rows; returns the number of rows."""
    model = slot.model
    J = model.J
    present = model.family_term >= 0
    if fresh:
        _read(model, slot)
        if present[TERRAIN]:
            point_jacobians(J, slot.joint_origin, model.joint_masks, slot.joint_jac)
        if present[CHASSIS_COM]:
            chassis_com(model, slot, J)
    feet_task(model, slot)
    chassis_readout(model, slot)
    row = 0
    if present[COM]:
        row = com_rows(model, slot, support, row)
    if present[CHASSIS_COM]:
        row = chassis_com_rows(model, slot, support, row)
    if present[TILT]:
        row = tilt_rows(model, slot, row)
    if present[HEIGHT]:
        row = height_rows(model, slot, row)
    if present[JOINTS]:
        row = joint_rows(model, slot, q, row)
    if present[INCIDENCE]:
        row = incidence_rows(model, slot, row)
    if present[TERRAIN]:
        row = terrain_rows(model, slot, row)
    if present[TRACKING]:
        row = tracking_rows(model, slot, q, row)
    if present[TORQUE]:
        row = torque_rows(model, slot, row)
    return row


@njit(cache=True)
def finish(slot, nrows):  # type: ignore[no-untyped-def]
    """V, grad V and the analysis from the first *nrows* rows: (ok, V, sigma, mu^2, zeta, |P g|)
    (:func:`redundo.law.kernel.analysis.prepare`; V is NaN when not ok)."""
    model = slot.model
    total = penalty(model, slot, nrows)
    ok, sigma, damping, zeta, null_norm = prepare(model, slot, nrows)
    if not ok:
        total = np.nan
    return ok, total, sigma, damping, zeta, null_norm


@njit(cache=True)
def read_tree(kin, slot, q):  # type: ignore[no-untyped-def]
    """What :func:`_read` gives the slot after Pinocchio's passes, from the compiled
    kinematics of *kin* (:class:`~.plan_records.Kinematics`, :mod:`redundo.law.tree`) at q:
    every frame's placement and Jacobian, the CoM and its Jacobian, the joint origins and
    the base's placement, the points' Jacobians and the chassis CoM when their families are on."""
    model = slot.model
    placements(kin, q)
    frame_placements(kin, slot.H.shape[0], slot.H)
    frame_jacobians(kin.J, slot.H, model.frame_masks, slot.jac)
    center_of_mass(kin, slot.com, slot.jcom)
    joint_origins(kin, slot.joint_origin, slot.base_H)
    if model.family_term[TERRAIN] >= 0:
        point_jacobians(kin.J, slot.joint_origin, model.joint_masks, slot.joint_jac)
    if model.family_term[CHASSIS_COM] >= 0:
        chassis_com(model, slot, kin.J)


@njit(cache=True)
def evaluate_tree(kin, slot, q, support, fresh):  # type: ignore[no-untyped-def]
    """:func:`evaluate` with the kinematics of a *fresh* configuration from :func:`read_tree`
    (no Pinocchio passes before it)."""
    if fresh:
        read_tree(kin, slot, q)
    nrows = rows(slot, q, support, False)
    ok, total, sigma, damping, zeta, null_norm = finish(slot, nrows)
    return ok, total, sigma, damping, zeta, null_norm, nrows


@njit(cache=True)
def evaluate(slot, q, support, fresh):  # type: ignore[no-untyped-def]
    """:func:`rows` then :func:`finish`: (ok, V, sigma, mu^2, zeta, |P g|, rows)."""
    nrows = rows(slot, q, support, fresh)
    ok, total, sigma, damping, zeta, null_norm = finish(slot, nrows)
    return ok, total, sigma, damping, zeta, null_norm, nrows


@njit(cache=True)
def bounds(model, q, lb, ub):  # type: ignore[no-untyped-def]
    """The QP's hard box on dq at q (compiled twin of :func:`redundo.law.qp.box` and
    :func:`redundo.law.qp.change_box`)."""
    nv = lb.shape[0]
    index, ranges = model.box_index, model.box_range
    for j in range(nv):
        lb[j] = -np.inf
        ub[j] = np.inf
    for k in range(index.shape[0]):
        v = index[k, 1]
        if model.joint_limits:
            qa = q[index[k, 0]]
            lb[v] = ranges[k, 0] - qa
            ub[v] = ranges[k, 1] - qa
        lb[v] = max(lb[v], -ranges[k, 2])
        ub[v] = min(ub[v], ranges[k, 2])
    for j in range(nv):
        if model.max_step > 0.0:
            lb[j] = max(lb[j], -model.max_step)
            ub[j] = min(ub[j], model.max_step)
        lb[j] = min(lb[j], 0.0)
        ub[j] = max(ub[j], 0.0)
        if model.max_change > 0.0:
            lb[j], ub[j] = _changed(lb[j], ub[j], model.previous[j], model.max_change)


@njit(cache=True)
def _changed(lo, hi, previous, change):  # type: ignore[no-untyped-def]
    """[lo, hi] intersected with previous +- change (twin of :func:`redundo.law.qp.change_box`)."""
    a = min(max(lo, previous - change), hi)
    return a, max(min(hi, previous + change), a)


@njit(cache=True)
def shortening(slot, q, x):  # type: ignore[no-untyped-def]
    """alpha such that alpha x is *x* shortened to the step bounds (the velocity bounds and
    max_step), if that is strictly inside the position box at q; 0 otherwise, or if no
    coordinate is beyond its step bound (compiled twin of :func:`redundo.law.qp.shorten`; with
    the step's change bound, strictly inside it too)."""
    model = slot.model
    nv = x.shape[0]
    index, ranges = model.box_index, model.box_range
    step = np.full(nv, np.inf)
    for k in range(index.shape[0]):
        step[index[k, 1]] = ranges[k, 2]
    alpha = np.inf
    for j in range(nv):
        if model.max_step > 0.0:
            step[j] = min(step[j], model.max_step)
        if abs(x[j]) >= step[j]:
            alpha = min(alpha, step[j] / abs(x[j]))
    if alpha == np.inf:
        return 0.0
    if model.max_change > 0.0:  # within the position box and the step's change bound
        lo = np.full(nv, -np.inf)
        hi = np.full(nv, np.inf)
        if model.joint_limits:
            for k in range(index.shape[0]):
                v, qa = index[k, 1], q[index[k, 0]]
                lo[v], hi[v] = min(ranges[k, 0] - qa, 0.0), max(ranges[k, 1] - qa, 0.0)
        for j in range(nv):
            a, b = _changed(lo[j], hi[j], model.previous[j], model.max_change)
            y = alpha * x[j]
            if not (y > a and y < b):
                return 0.0
        return alpha
    if model.joint_limits:
        for k in range(index.shape[0]):
            v, qa = index[k, 1], q[index[k, 0]]
            y = alpha * x[v]
            if not (y > min(ranges[k, 0] - qa, 0.0) and y < max(ranges[k, 1] - qa, 0.0)):
                return 0.0
    return alpha


@njit(cache=True)
def strictly_inside(x, lb, ub):  # type: ignore[no-untyped-def]
    """Whether lb < x < ub in every coordinate."""
    for j in range(x.shape[0]):
        if not (x[j] > lb[j] and x[j] < ub[j]):
            return False
    return True


@njit(cache=True)
def all_finite(x):  # type: ignore[no-untyped-def]
    """Whether every entry of x is finite."""
    for j in range(x.shape[0]):
        if not np.isfinite(x[j]):
            return False
    return True


@njit(cache=True)
def finite_inputs(total, gradient, jacobian, task):  # type: ignore[no-untyped-def]
    """The compiled twin of :func:`redundo.law.analysis.finite_inputs` (a tenth of its cost):
    whether V, grad V, the task Jacobian (2-D) and the feet task are all finite."""
    if not np.isfinite(total) or not all_finite(gradient) or not all_finite(task):
        return False
    for i in range(jacobian.shape[0]):
        for j in range(jacobian.shape[1]):
            if not np.isfinite(jacobian[i, j]):
                return False
    return True


@njit(cache=True)
def direction(slot, q, target, zeta):  # type: ignore[no-untyped-def]
    """Once the target is known: model.e = target - task, model.task_step = J_W+ e, the
    bound-free minimiser model.free = J_W+ e + zeta (-P g) (eq. 14) and, with a box, the
    QP's box at q (model.lb, model.ub). Returns (largest per-foot position error [m],
    g . free, (J_W+ J)^T g . free, whether free is strictly inside the box (without a box:
    finite))."""
    model = slot.model
    e, task_step, free, lb, ub = model.e, model.task_step, model.free, model.lb, model.ub
    JW, L = slot.JW, slot.L
    m, nv = JW.shape
    for i in range(m):
        e[i] = target[i] - slot.task[i]
    t = np.empty(m)
    a0 = np.empty(m)
    forward(L, e, t)
    backward(L, t, a0)
    g_free = 0.0
    r_free = 0.0
    for j in range(nv):
        acc = 0.0
        for i in range(m):
            acc += JW[i, j] * a0[i]
        task_step[j] = acc
        free[j] = acc + zeta * slot.null_direction[j]
        g_free += slot.gradient[j] * free[j]
        r_free += slot.range_gradient[j] * free[j]
    if model.use_box:
        bounds(model, q, lb, ub)
        inside = strictly_inside(free, lb, ub)
    else:
        inside = all_finite(free)
    return feet_error(slot, target), g_free, r_free, inside


REFUSED, DIRECTION, UNUSABLE, EVALUATED = range(4)
"""What :func:`first_trial` did: refused the step (inputs not finite), gave the direction
only (the bound-free minimiser is not the step), made a trial that is not finite, or made
and evaluated the trial."""


@njit(cache=True)
def first_trial(kin, current, trial, q, target, total, zeta, support, shortcut, dq, q_next, work):  # type: ignore[no-untyped-def]  # noqa: E501
    """A step's first trial in one call, with the compiled kinematics *kin*: whether *current*'s
    inputs are finite (:func:`finite_inputs`, V = *total*), then :func:`direction` at q for
    *target* and gain *zeta* and, when the bound-free minimiser is strictly inside the box and
    *shortcut* (it is then the step: the closed form, or the QP's shortcut), dq = that
    minimiser, q_next = q (+) dq (:func:`redundo.law.kernel.lie.integrate`, *work* its
    workspace) and *trial*'s evaluation at q_next (:func:`evaluate_tree`; not when q_next is
    not finite). Returns (what it did: :data:`REFUSED` ... :data:`EVALUATED`, feet error,
    g . free, (J_W+ J)^T g . free, inside, then at q_next when evaluated: ok, V, sigma, mu^2,
    zeta, |P g|)."""
    if not finite_inputs(total, current.gradient, current.task_jac, current.task):
        return REFUSED, np.nan, np.nan, np.nan, False, False, np.nan, -1.0, 0.0, 0.0, 0.0
    error, g_free, r_free, inside = direction(current, q, target, zeta)
    if not (inside and shortcut):
        return DIRECTION, error, g_free, r_free, inside, False, np.nan, -1.0, 0.0, 0.0, 0.0
    free = current.model.free
    for j in range(dq.shape[0]):
        dq[j] = free[j]
    integrate(kin.kind, kin.iq, kin.iv, q, dq, q_next, work)
    if not all_finite(q_next):
        return UNUSABLE, error, g_free, r_free, inside, False, np.nan, -1.0, 0.0, 0.0, 0.0
    ok, value, sigma, damping, gain, null_norm, _ = evaluate_tree(kin, trial, q_next, support, True)
    return EVALUATED, error, g_free, r_free, inside, ok, value, sigma, damping, gain, null_norm


@njit(cache=True)
def feet_error_of(task, target, n_feet, position_rows):  # type: ignore[no-untyped-def]
    """The largest per-foot position error of *target* - *task* [m] (the first *position_rows*
    rows of each of the *n_feet* feet's blocks: x, z planar; x, y, z in 3D)."""
    per_foot = task.shape[0] // n_feet
    worst = 0.0
    for f in range(n_feet):
        acc = 0.0
        for r in range(position_rows):
            x = target[f * per_foot + r] - task[f * per_foot + r]
            acc += x * x
        worst = max(worst, acc)
    return np.sqrt(worst)


@njit(cache=True)
def feet_error(slot, target):  # type: ignore[no-untyped-def]
    """:func:`feet_error_of` the slot's task (slot.task) [m]."""
    model = slot.model
    return feet_error_of(slot.task, target, model.n_feet, 2 if model.planar else 3)
