"""The force QP's arithmetic around the solver, compiled (twins of :mod:`redundo.physics.direct`'s
and :mod:`redundo.physics.statics`' NumPy code).

:class:`~redundo.physics.statics.Statics` runs at every logged step of a simulation. Its
Pinocchio passes cost about 9 us a call; the array arithmetic around them (the contact
points and their Jacobians, the equality-constrained optimum, the cone check, the torques
and the feet's forces) was about 240 us of small NumPy calls. Here it is three compiled
functions:

- :func:`contact_points`: the corners of the contact soles, their tangents and Jacobians
  J_c = J_v - [r]_x J_w (:meth:`~redundo.physics.direct.ContactLayout.points`);
- :func:`least_force`: the least-force objective's equality-constrained optimum
  x = P^-1 A^T (A P^-1 A^T)^-1 b for a diagonal P (:func:`~redundo.physics.direct.equality_optimum`),
  with its equilibrium residual and the largest cone row max(G x)
  (:meth:`~redundo.physics.direct.ContactLayout.cone_excess`);
- :func:`equilibrium`: the torques, the feet's total forces, the torque ratio, the friction
  use and the CoP of given point forces (:meth:`~redundo.physics.statics.Statics._result`).

:func:`least_force_statics` runs the three for the least-force objective in one call. Its
arrays go into one flat buffer the caller makes (:data:`BLOCKS`,
:meth:`redundo.physics.direct.ContactLayout.buffer`) and hands out read-only: numba's boxing
of seven new arrays on return cost more than all the arithmetic (about 4 us an array here,
the arithmetic 7 us). A contact set's tables are one record
(:class:`~redundo.law.kernel.records.Contacts`): :func:`read_contacts` reads a
configuration's kinematics into it (gravity's generalized force from the CoM's Jacobian, the
contact feet's placements and Jacobians), :func:`solve_contacts` runs
:func:`least_force_statics` on it, and :func:`check_forces` checks a solver's answer and
gives its :func:`equilibrium`, when a cone is active (a call with two dozen arguments cost
about as much as its arithmetic).

tests/test_statics_fast.py holds the statics that use them equal to the qpsolvers path, which
keeps the NumPy code (:func:`redundo.physics.contacts.contact_points` and
``Statics._result`` without a layout).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["contact_points", "contact_points_into", "least_force", "equilibrium", "least_force_statics",
           "read_contacts", "solve_contacts", "read_and_solve", "read_and_solve_from", "cones_into",
           "check_forces", "active_set", "BLOCKS"]

BLOCKS = ("position", "tangent", "jacobian", "torques", "world", "forces", "cop")
"""The blocks of :func:`least_force_statics`' flat output buffer, in order: the points'
positions (n, 3), tangents (n, dim - 1, dim), Jacobians (n dim, nv), then the torques
(nv - nb,), the points' world forces (n, 3), the feet's forces (nfeet, 3), the CoP (3,)."""


@njit(cache=True)
def _worse(worst, value):  # type: ignore[no-untyped-def]
    """max(worst, value) with a NaN winning (numba's max drops a NaN: a NaN residual would pass
    a check as zero)."""
    return value if (value > worst or value != value) else worst


@njit(cache=True)
def contact_points(placement, jacobian, slot, local, normal, rows, planar):  # type: ignore[no-untyped-def]
    """The contact points of feet at world *placement* (nc, 4, 4: homogeneous, the rotation
    unread when *planar*) and LOCAL_WORLD_ALIGNED *jacobian* (nc, 6, nv): each point's foot *slot*
    (n,) in those feet, its offsets *local* (n, 2) along the sole's two ground tangents, the
    ground's unit *normal* (3,), the force coordinates' world *rows* (dim,). Returns the
    points' positions (n, 3), tangents (n, dim - 1, dim) and Jacobians (n dim, nv)."""
    nv = jacobian.shape[2]
    n, d = slot.shape[0], rows.shape[0]
    points = np.empty((n, 3))
    tangent = np.empty((n, d - 1, d))
    point_jacobian = np.empty((n * d, nv))
    contact_points_into(placement, jacobian, slot, local, normal, rows, planar, points, tangent,
                        point_jacobian)
    return points, tangent, point_jacobian


@njit(cache=True)
def contact_points_into(placement, jacobian, slot, local, normal, rows, planar, points, tangent,  # type: ignore[no-untyped-def]
                        point_jacobian):
    """:func:`contact_points` written into *points* (n, 3), *tangent* (n, dim - 1, dim) and
    *point_jacobian* (n dim, nv)."""
    nc, nv = jacobian.shape[0], jacobian.shape[2]
    n, d = slot.shape[0], rows.shape[0]
    nx, ny, nz = normal[0], normal[1], normal[2]
    t1 = np.empty((nc, 3))
    t2 = np.empty((nc, 3))
    for c in range(nc):
        if planar:  # the ground's direction in the sagittal plane
            hx, hy, hz = nz, 0.0, -nx
        else:  # the foot frame's x on the ground
            hx, hy, hz = placement[c, 0, 0], placement[c, 1, 0], placement[c, 2, 0]
            along = hx * nx + hy * ny + hz * nz
            hx, hy, hz = hx - along * nx, hy - along * ny, hz - along * nz
            norm = math.sqrt(hx * hx + hy * hy + hz * hz)
            if norm < 1e-9:  # a foot frame pointing its x along the normal
                hx, hy, hz = 1.0 - nx * nx, -nx * ny, -nx * nz
                norm = math.sqrt(hx * hx + hy * hy + hz * hz)
            hx, hy, hz = hx / norm, hy / norm, hz / norm
        t1[c, 0], t1[c, 1], t1[c, 2] = hx, hy, hz
        t2[c, 0] = ny * hz - nz * hy  # n x t1
        t2[c, 1] = nz * hx - nx * hz
        t2[c, 2] = nx * hy - ny * hx
    moved = np.empty(3)
    for p in range(n):
        c = slot[p]
        a, b = local[p, 0], local[p, 1]
        rx = a * t1[c, 0] + b * t2[c, 0]
        ry = a * t1[c, 1] + b * t2[c, 1]
        rz = a * t1[c, 2] + b * t2[c, 2]
        points[p, 0] = placement[c, 0, 3] + rx
        points[p, 1] = placement[c, 1, 3] + ry
        points[p, 2] = placement[c, 2, 3] + rz
        for i in range(d):
            tangent[p, 0, i] = t1[c, rows[i]]
            if not planar:
                tangent[p, 1, i] = t2[c, i]
        for j in range(nv):  # v = v_foot - r x omega
            wx, wy, wz = jacobian[c, 3, j], jacobian[c, 4, j], jacobian[c, 5, j]
            moved[0] = jacobian[c, 0, j] - (ry * wz - rz * wy)
            moved[1] = jacobian[c, 1, j] - (rz * wx - rx * wz)
            moved[2] = jacobian[c, 2, j] - (rx * wy - ry * wx)
            for i in range(d):
                point_jacobian[p * d + i, j] = moved[rows[i]]


@njit(cache=True)
def least_force(point_jacobian, nb, b, diagonal, normal, tangent, directions, mu_face):  # type: ignore[no-untyped-def]
    """The minimiser x of 1/2 x^T P x subject to A x = b alone, P = diag(*diagonal*),
    A = (J_c^T)_b (the first *nb* columns of *point_jacobian* (n dim, nv), transposed):
    x = P^-1 A^T y with (A P^-1 A^T) y = b, solved by Gaussian elimination with partial
    pivoting. Returns (x, whether that system is regular, max |A x - b|, the largest cone row
    max(G x): each point's -n.f and its pyramid's faces u_k . t f - mu' n.f)."""
    m = point_jacobian.shape[0]
    S = np.zeros((nb, nb))
    for r in range(m):
        w = 1.0 / diagonal[r]
        for i in range(nb):
            ai = point_jacobian[r, i] * w
            for k in range(nb):
                S[i, k] += ai * point_jacobian[r, k]
    y = b.copy()
    regular = True
    for col in range(nb):  # elimination, the largest pivot of the column first
        pivot = col
        for r in range(col + 1, nb):
            if abs(S[r, col]) > abs(S[pivot, col]):
                pivot = r
        if S[pivot, col] == 0.0:
            regular = False
            break
        if pivot != col:
            for k in range(nb):
                S[col, k], S[pivot, k] = S[pivot, k], S[col, k]
            y[col], y[pivot] = y[pivot], y[col]
        for r in range(col + 1, nb):
            factor = S[r, col] / S[col, col]
            if factor != 0.0:
                for k in range(col, nb):
                    S[r, k] -= factor * S[col, k]
                y[r] -= factor * y[col]
    x = np.zeros(m)
    if not regular:
        return x, False, math.inf, math.inf
    for i in range(nb - 1, -1, -1):
        acc = y[i]
        for k in range(i + 1, nb):
            acc -= S[i, k] * y[k]
        y[i] = acc / S[i, i]
    for r in range(m):
        acc = 0.0
        for i in range(nb):
            acc += point_jacobian[r, i] * y[i]
        x[r] = acc / diagonal[r]
    residual = 0.0
    for i in range(nb):
        acc = -b[i]
        for r in range(m):
            acc += point_jacobian[r, i] * x[r]
        residual = _worse(residual, abs(acc))
    d = normal.shape[1]
    excess = -math.inf
    for p in range(normal.shape[0]):
        pushing = 0.0
        for i in range(d):
            pushing += normal[p, i] * x[p * d + i]
        excess = _worse(excess, -pushing)
        for face in range(directions.shape[0]):
            along = -mu_face * pushing
            for t in range(d - 1):
                slide = 0.0
                for i in range(d):
                    slide += tangent[p, t, i] * x[p * d + i]
                along += directions[face, t] * slide
            excess = _worse(excess, along)
    return x, True, residual, excess


@njit(cache=True)
def equilibrium(gravity, nb, point_jacobian, f, rows, point_foot, contact_feet, normal,  # type: ignore[no-untyped-def]
                friction, inverse_effort, any_effort, position, weight, torques, world, forces, cop):
    """What the point forces *f* (n dim,) [N] give, written into *torques* (nv - nb,): tau =
    g_a - (J_c^T f)_a, *world* (n, 3): the points' world forces, *forces* (nfeet, 3): the
    feet's total forces, *cop* (3,): the CoP; returns (the largest |tau_j| / e_j and its joint
    (-1: no limit known), the friction use of the most used *contact_feet*' sole, the sum of
    the forces' z). *normal* (3,) is the ground's, *position* (n, 3) the points',
    *point_foot* (n,) their feet. (The arrays are the caller's, one buffer it hands out
    read-only afterwards: returning seven new arrays cost more than the arithmetic.)"""
    n, d = point_foot.shape[0], rows.shape[0]
    nv = point_jacobian.shape[1]
    for a in range(nv - nb):
        acc = gravity[nb + a]
        for r in range(n * d):
            acc -= f[r] * point_jacobian[r, nb + a]
        torques[a] = acc
    world[:] = 0.0
    forces[:] = 0.0
    for p in range(n):
        for i in range(d):
            world[p, rows[i]] = f[p * d + i]
        for i in range(3):
            forces[point_foot[p], i] += world[p, i]
    worst, ratio = -1, 0.0
    if any_effort:
        worst, ratio = 0, abs(torques[0]) * inverse_effort[0]
        for a in range(1, nv - nb):
            value = abs(torques[a]) * inverse_effort[a]
            if value > ratio:
                worst, ratio = a, value
    use = 0.0
    nx, ny, nz = normal[0], normal[1], normal[2]
    if friction > 0:
        least = 1e-9 * weight
        for foot in contact_feet:
            Fx, Fy, Fz = forces[foot, 0], forces[foot, 1], forces[foot, 2]
            F_n = Fx * nx + Fy * ny + Fz * nz
            if F_n > least:
                tangential = math.sqrt((Fx - F_n * nx) ** 2 + (Fy - F_n * ny) ** 2 + (Fz - F_n * nz) ** 2)
                use = max(use, tangential / (friction * F_n))
    total = np.zeros(3)
    moments = np.zeros((3, 3))
    h = 0.0
    mean_y = 0.0
    for p in range(n):
        for i in range(3):
            total[i] += world[p, i]
            for k in range(3):
                moments[i, k] += position[p, i] * world[p, k]
        h += position[p, 2]
        mean_y += position[p, 1]
    h /= n
    cop[:] = 0.0
    tz = total[2]
    if tz > 0:
        moment_x, moment_y = moments[1, 2] - moments[2, 1], moments[2, 0] - moments[0, 2]
        cop[0] = (h * total[0] - moment_y) / tz
        cop[1] = mean_y / n if d == 2 else (moment_x + h * total[1]) / tz
        cop[2] = h
    return ratio, worst, use, tz


@njit(cache=True)
def _block(out, offsets, k):  # type: ignore[no-untyped-def]
    """The k-th block of the flat buffer *out* (its start and end in *offsets*)."""
    return out[offsets[k]:offsets[k + 1]]


@njit(cache=True)
def least_force_statics(gravity, weight, nb, placement, jacobian, slot, local, normal, normals, rows, planar,  # type: ignore[no-untyped-def]
                        diagonal, directions, mu_face, exact, point_foot, contact_feet, friction,
                        inverse_effort, any_effort, out, offsets):
    """One call for the least-force objective: :func:`contact_points`, then :func:`least_force`
    of b = g_b / (M g) (*normals*: (n, dim) the ground's normal in force coordinates), then,
    when that optimum is the QP's answer (its residual <= *exact*, inside every cone),
    :func:`equilibrium` of its forces. Writes into the blocks of the flat buffer *out*
    (*offsets*: their bounds, :data:`BLOCKS`) the points, their tangents, their Jacobians and,
    when the optimum is taken, equilibrium's torques, world forces, feet's forces and CoP;
    returns (whether the optimum was taken, equilibrium's ratio, worst, use and tz: zero
    when it was not)."""
    n, d, nv = slot.shape[0], rows.shape[0], jacobian.shape[2]
    points = _block(out, offsets, 0).reshape((n, 3))
    tangent = _block(out, offsets, 1).reshape((n, d - 1, d))
    point_jacobian = _block(out, offsets, 2).reshape((n * d, nv))
    contact_points_into(placement, jacobian, slot, local, normal, rows, planar, points, tangent,
                        point_jacobian)
    b = np.empty(nb)
    for i in range(nb):
        b[i] = gravity[i] / weight
    x, regular, residual, excess = least_force(point_jacobian, nb, b, diagonal, normals, tangent, directions,
                                               mu_face)
    if not (regular and residual <= exact and excess <= 0.0):  # a NaN residual or excess: not taken
        return False, 0.0, -1, 0.0, 0.0
    for r in range(x.shape[0]):
        x[r] *= weight
    ratio, worst, use, tz = equilibrium(
        gravity, nb, point_jacobian, x, rows, point_foot, contact_feet, normal, friction, inverse_effort,
        any_effort, points, weight, _block(out, offsets, 3), _block(out, offsets, 4).reshape((n, 3)),
        _block(out, offsets, 5).reshape(((offsets[6] - offsets[5]) // 3, 3)), _block(out, offsets, 6))
    return True, ratio, worst, use, tz


@njit(cache=True)
def read_contacts(contacts, com_jacobian, mass, feet_placement, feet_jacobian):  # type: ignore[no-untyped-def]
    """Read a configuration's kinematics into the :class:`~redundo.law.kernel.records.Contacts`
    record *contacts*: gravity's generalized force g = -M J_com^T gravity (nv,) from the CoM's
    Jacobian *com_jacobian* (3, nv) and the total *mass*
    (:func:`redundo.physics.statics.generalized_gravity`), and the contact feet's rows of all
    the feet's placements *feet_placement* (nfeet, 4, 4) and Jacobians *feet_jacobian*
    (nfeet, 6, nv)."""
    g, gravity = contacts.generalized, contacts.gravity_vector
    w0, w1, w2 = -mass * gravity[0], -mass * gravity[1], -mass * gravity[2]
    for j in range(g.shape[0]):
        g[j] = com_jacobian[0, j] * w0 + com_jacobian[1, j] * w1 + com_jacobian[2, j] * w2
    feet = contacts.feet
    for c in range(feet.shape[0]):
        contacts.placement[c] = feet_placement[feet[c]]
        contacts.jacobian[c] = feet_jacobian[feet[c]]


@njit(cache=True)
def solve_contacts(contacts, weight, out):  # type: ignore[no-untyped-def]
    """:func:`least_force_statics` of the kinematics read into *contacts* (:func:`read_contacts`,
    or written there by the caller) for the weight M g *weight* [N], into the flat buffer *out*."""
    c = contacts
    return least_force_statics(c.generalized, weight, c.nb, c.placement, c.jacobian, c.slot, c.local,
                               c.normal, c.normals, c.rows, c.planar, c.diagonal, c.directions, c.mu_face,
                               c.exact, c.point_foot, c.contact_feet, c.friction, c.inverse_effort,
                               c.any_effort, out, c.offsets)


@njit(cache=True)
def read_and_solve(contacts, com_jacobian, mass, feet_placement, feet_jacobian, weight, out):  # type: ignore[no-untyped-def]
    """:func:`read_contacts` then :func:`solve_contacts`, in one call (a run's statics from the
    controller's kinematics: one dispatch of the compiled code less)."""
    read_contacts(contacts, com_jacobian, mass, feet_placement, feet_jacobian)
    return solve_contacts(contacts, weight, out)


@njit(cache=True)
def _same_bits(a, b):  # type: ignore[no-untyped-def]
    """Whether the vectors *a* and *b* hold the same values bit for bit (a zero's sign too)."""
    if a.shape[0] != b.shape[0]:
        return False
    for i in range(a.shape[0]):
        if not (a[i] == b[i] and math.copysign(1.0, a[i]) == math.copysign(1.0, b[i])):
            return False
    return True


@njit(cache=True)
def cones_into(normals, tangent, directions, mu_face, G):  # type: ignore[no-untyped-def]
    """:func:`redundo.physics.direct.cone_matrix` of the points' normals (n, dim) and tangents
    *tangent* (n (dim - 1) dim,: their block, flat) into *G* (n (1 + faces), n dim)."""
    n, d = normals.shape
    faces, rows = directions.shape[0], 1 + directions.shape[0]
    t = tangent.reshape((n, d - 1, d))
    G[:, :] = 0.0
    for p in range(n):
        first, column = p * rows, p * d
        for c in range(d):
            G[first, column + c] = -normals[p, c]
        for j in range(faces):
            for c in range(d):
                acc = 0.0
                for k in range(d - 1):
                    acc += directions[j, k] * t[p, k, c]
                G[first + 1 + j, column + c] = acc - mu_face * normals[p, c]


@njit(cache=True)
def read_and_solve_from(contacts, com_jacobian, mass, feet_placement, feet_jacobian, weight, out, start,  # type: ignore[no-untyped-def]
                        ratio, worst, use, active, G, cone_tangent, passes, tolerance, check, how):
    """:func:`read_and_solve` of configurations *start*, *start* + 1, ... in turn (row i of
    *com_jacobian* (N, 3, nv), *feet_placement* (N, nfeet, 4, 4), *feet_jacobian*
    (N, nfeet, 6, nv), into row i of *out* (N, size)), their ratio, worst joint and friction
    use written into row i of *ratio*, *worst*, *use*, and how each was solved into *how*
    (0: the optimum without cones, 1: the active set). Where a cone is active and *active*,
    :func:`active_set` (*passes*, *tolerance*) then :func:`check_forces` (*check*) give the
    answer, on the cones *G* of the points' tangents (made again into *G* when they are not
    *cone_tangent*'s, bit for bit, which they then become). Stops at a configuration neither
    gives (not *active*, the active set gives up, the check fails): returns its index, its
    kinematics still read into *contacts* and its points in its row of *out*, for the caller
    to go on with (the statics of a run's kept steps,
    :meth:`redundo.physics.statics.Statics.at_many`); N when none stopped it."""
    offsets = contacts.offsets
    for i in range(start, out.shape[0]):
        row = out[i]
        taken, r, w, u, _ = read_and_solve(contacts, com_jacobian[i], mass, feet_placement[i],
                                           feet_jacobian[i], weight, row)
        if not taken:
            if not active:
                return i
            tangent = row[offsets[1]:offsets[2]]
            if not _same_bits(tangent, cone_tangent):
                cones_into(contacts.normals, tangent, contacts.directions, contacts.mu_face, G)
                cone_tangent[:] = tangent
            x, found = active_set(contacts, G, weight, row, passes, tolerance)
            if not found:
                return i
            residual, violation, r, w, u, _ = check_forces(contacts, x, G, weight, check, row)
            if not (residual <= check and violation <= check):
                return i
        how[i] = 0 if taken else 1
        ratio[i], worst[i], use[i] = r, w, u
    return out.shape[0]


@njit(cache=True)
def check_forces(contacts, x, G, weight, check, out):  # type: ignore[no-untyped-def]
    """A solver's answer *x* (n dim,: the points' forces in units of M g) of the force QP whose
    points :func:`solve_contacts` wrote into *out*: its equilibrium residual max |A x - b|
    (A = (J_c^T)_b, b = g_b / (M g)) and its cones' largest row max(G x, 0); when both are
    at most *check*, :func:`equilibrium` of its forces M g x into *out*'s blocks. Returns
    (residual, violation, and equilibrium's ratio, worst, use and tz: zero when not checked)."""
    offsets, nb, g = contacts.offsets, contacts.nb, contacts.generalized
    n, d, nv = contacts.slot.shape[0], contacts.rows.shape[0], g.shape[0]
    point_jacobian = _block(out, offsets, 2).reshape((n * d, nv))
    residual = 0.0
    for i in range(nb):
        acc = 0.0
        for r in range(n * d):
            acc += point_jacobian[r, i] * x[r]
        residual = _worse(residual, abs(acc - g[i] / weight))
    violation = 0.0
    for k in range(G.shape[0]):
        acc = 0.0
        for r in range(G.shape[1]):
            acc += G[k, r] * x[r]
        violation = _worse(violation, acc)
    if not (residual <= check and violation <= check):
        return residual, violation, 0.0, -1, 0.0, 0.0
    f = np.empty(n * d)
    for r in range(n * d):
        f[r] = weight * x[r]
    c = contacts
    ratio, worst, use, tz = equilibrium(
        g, nb, point_jacobian, f, c.rows, c.point_foot, c.contact_feet, c.normal, c.friction,
        c.inverse_effort, c.any_effort, _block(out, offsets, 0).reshape((n, 3)), weight,
        _block(out, offsets, 3), _block(out, offsets, 4).reshape((n, 3)),
        _block(out, offsets, 5).reshape(((offsets[6] - offsets[5]) // 3, 3)), _block(out, offsets, 6))
    return residual, violation, ratio, worst, use, tz


@njit(cache=True)
def active_set(contacts, G, weight, out, max_iterations, tolerance):  # type: ignore[no-untyped-def]
    """The least-force QP min 1/2 x^T P x s.t. A x = b, G x <= 0 (P = diag(contacts.diagonal),
    A = (J_c^T)_b of the points :func:`solve_contacts` wrote into *out*, b = g_b / (M g)),
    solved exactly by an active set: each pass solves the equality-constrained problem of A and
    the working set's rows of G (their normal equations by Cholesky), then drops the row of the
    most negative multiplier, else adds the most violated row, else stops. The answer is
    accepted where every KKT condition holds, checked: stationarity by construction (x = P^-1
    E^T y), the multipliers of the working rows >= -*tolerance*, every row of G x <= *tolerance*
    and each working row within *tolerance* of its bound (complementarity), the equilibrium
    max |A x - b| <= ``contacts.exact``; for this strictly convex QP that makes it the one
    minimiser. Returns (x (n dim,), whether it was found: False after *max_iterations* passes,
    on a singular system, where a check fails (a system solved near its singularity; a NaN
    fails every check) or the QP is infeasible; the caller's general solver then takes over)."""
    offsets, nb, g, diagonal = contacts.offsets, contacts.nb, contacts.generalized, contacts.diagonal
    n, d, nv = contacts.slot.shape[0], contacts.rows.shape[0], g.shape[0]
    point_jacobian = _block(out, offsets, 2).reshape((n * d, nv))
    m, rows = n * d, G.shape[0]
    E = np.empty((nb + rows, m))  # A, then the working rows of G
    for i in range(nb):
        for r in range(m):
            E[i, r] = point_jacobian[r, i]
    working = np.empty(rows, dtype=np.int64)
    active = np.zeros(rows, dtype=np.bool_)
    k = 0
    x = np.zeros(m)
    S = np.empty((nb + rows, nb + rows))
    y = np.empty(nb + rows)
    for _ in range(max_iterations):
        size = nb + k
        for i in range(size):  # S = E P^-1 E^T, lower triangle
            for j in range(i + 1):
                acc = 0.0
                for r in range(m):
                    acc += E[i, r] * E[j, r] / diagonal[r]
                S[i, j] = acc
        for j in range(size):  # Cholesky, in place (a pivot not clearly positive: singular)
            acc = S[j, j]
            for p in range(j):
                acc -= S[j, p] * S[j, p]
            if not acc > 1e-14 * max(1.0, abs(S[j, j])):
                return x, False
            S[j, j] = math.sqrt(acc)
            for i in range(j + 1, size):
                acc = S[i, j]
                for p in range(j):
                    acc -= S[i, p] * S[j, p]
                S[i, j] = acc / S[j, j]
        for i in range(size):  # S y = (b, 0)
            acc = g[i] / weight if i < nb else 0.0
            for p in range(i):
                acc -= S[i, p] * y[p]
            y[i] = acc / S[i, i]
        for i in range(size - 1, -1, -1):
            acc = y[i]
            for p in range(i + 1, size):
                acc -= S[p, i] * y[p]
            y[i] = acc / S[i, i]
        for r in range(m):  # x = P^-1 E^T y
            acc = 0.0
            for i in range(size):
                acc += E[i, r] * y[i]
            x[r] = acc / diagonal[r]
        # the working rows' multipliers are -y (P x + A^T nu + G_W^T lambda = 0, y = -(nu, lambda))
        drop, lowest = -1, -tolerance
        for w in range(k):
            if -y[nb + w] < lowest:
                drop, lowest = w, -y[nb + w]
        if drop >= 0:
            active[working[drop]] = False
            for w in range(drop, k - 1):
                working[w] = working[w + 1]
                E[nb + w] = E[nb + w + 1]
            k -= 1
            continue
        add, largest, excess, slack = -1, tolerance, -math.inf, True
        for row in range(rows):
            acc = 0.0
            for r in range(m):
                acc += G[row, r] * x[r]
            excess = _worse(excess, acc)
            if active[row] and not acc >= -tolerance:  # a working row left its bound
                slack = False
            if not active[row] and acc > largest:
                add, largest = row, acc
        if add < 0:  # a KKT point, if its equations were solved (not so near a singular system)
            residual = 0.0
            for i in range(nb):
                acc = -g[i] / weight
                for r in range(m):
                    acc += E[i, r] * x[r]
                residual = _worse(residual, abs(acc))
            return x, residual <= contacts.exact and excess <= tolerance and slack
        active[add] = True
        working[k] = add
        E[nb + k] = G[add]
        k += 1
    return x, False
