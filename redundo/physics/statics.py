"""Static equilibrium: the contact forces that hold the robot still, and the joint torques.

At a configuration q, with gravity's generalized force g(q) (Pinocchio's
``computeGeneralizedGravity``: RNEA at zero velocity and acceleration) and the forces f_c of
the contact points (:mod:`redundo.physics.contacts`: the corners of the contact soles), the
robot is in static equilibrium when

.. math::

    g(q) = S^T \\tau + \\sum_c J_c(q)^T f_c

for some joint torques tau: the base's rows (3 planar, 6 free flyer) are the Newton-Euler
equilibrium of the whole robot, g_b = sum_c (J_c^T f_c)_b, and the actuated rows give the
torques, tau = g_a - sum_c (J_c^T f_c)_a. Among the forces that hold it, one small QP per
configuration takes those of the **least effort**: the smallest contact forces, as close
to vertical as they can be,

.. math::

    \\min_f \\ \\tfrac12 \\sum_c \\frac{|f_c|^2 + w_h |f_{c,xy}|^2}{(Mg)^2}
    \\quad \\text{s.t.} \\quad g_b = \\sum_c (J_c^T f_c)_b, \\quad f_c \\in K_c,
    \\qquad w_h = 100

(f_{c,xy} a force's horizontal part; planar: its x). Gravity is vertical, and so are the
forces wherever they can be: on level soles they push (nearly) straight up, with no squeeze
between the feet, whether the soles are coplanar or not (a foot on a step, where plain least
squares would trade normal force for friction to the cone's edge: the default climb-step
uses at most 2.6 % of the cone); on a slope every corner's force
is vertical too, so that each uses the same share of its cone, tan(slope) / mu (0.54 on
15 degrees with mu = 0.5), the least share any equilibrium uses; friction beyond that only
where the equilibrium needs it. On a single sole the forces are the one wrench that holds
the robot. The torques then follow from the forces.

``objective="effort"`` takes instead the least joint torques relative to their effort
limits e_j (:mod:`redundo.physics.efforts`; M g l, the robot's weight at one mean link
length, for a joint whose limit is unknown),

.. math::

    \\min_f \\ \\tfrac12 \\sum_j (\\tau_j / e_j)^2 + \\tfrac{\\epsilon}{2} \\sum_c |f_c / Mg|^2,

with a small epsilon (1e-6) to pick, among forces giving the same torques, the smallest: it
squeezes the ground between the feet (with friction) wherever that lowers a torque, and
gives the lowest torque ratios the contacts allow.

K_c is the corner's friction cone around the ground's normal n: n . f >= 0 (the ground
pushes, it does not pull) and |f_t| <= mu n . f, with mu the spec's ``[statics] friction``;
exactly in the plane for a planar robot, and in 3D the inscribed pyramid of ``faces`` faces
(default 8), d_k . f_t <= mu cos(pi / faces) n . f: a force it accepts is inside the true
cone, and it refuses at most 1 - cos(pi / 8) = 7.6 % of the cone (a linearised cone). The
forces are the unknowns in units of the robot's weight M g, so the tolerances are relative.

The QP goes through **qpsolvers**, the backend a user's choice (``solver``, ProxSuite's
``proxqp`` by default, with ``eps_abs`` = 1e-9 M g instead of its lax default 1e-3). The
default ``proxqp`` goes instead (``direct``, the default) through ProxSuite's own dense API,
one reused warm-started problem per contact set, and takes no solver at all where the
answer is known exactly: the equality-constrained optimum when it is inside every cone, the
last answer when its data are bytes-equal (the configuration and gravity, or the CoM Jacobian
gravity comes from); and, for the least-force objective with a cone active,
it first solves the QP exactly by an active set whose answer meets every KKT condition,
ProxSuite only where that gives up (``active_set``; :mod:`redundo.physics.direct`; the
arithmetic around the solver compiled, :mod:`redundo.law.kernel.statics`; the same answers,
tests/test_statics_fast.py). Its status is always read: a QP the solver does not solve, or
whose answer does not satisfy the equilibrium and the cones to 1e-6 M g when checked here,
is **no static equilibrium** (:attr:`StaticsResult.equilibrium` false, with the solver's
status), and no force is made up: the forces and torques are then zero.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from types import ModuleType

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..model.robot import Robot
from ..model.state import Kinematics
from ..model.terrain import Terrain
from . import direct
from .contacts import ContactPoints, contact_points, sole_corners
from .direct import EXACT, ContactLayout, DirectQP, cone_matrix, equality_optimum, pyramid
from .efforts import effort_limits, joint_names

__all__ = ["StaticsParameters", "StaticsResult", "Equilibria", "Statics", "OBJECTIVES", "SOLVER_TOLERANCES",
           "GRAVITY", "HORIZONTAL_WEIGHT", "generalized_gravity"]

GRAVITY = 9.81
"""[m/s^2] Pinocchio's default gravity's magnitude (the model's own gravity is used)."""
OBJECTIVES = ("force", "effort")
HORIZONTAL_WEIGHT = 100.0
"""w_h: the weight of the forces' horizontal part in the least-force objective."""
SOLVER_TOLERANCES: dict[str, dict[str, float]] = {
    "proxqp": {"eps_abs": 1e-9, "eps_rel": 0.0},
    "osqp": {"eps_abs": 1e-9, "eps_rel": 0.0},
    "piqp": {"eps_abs": 1e-9, "eps_rel": 0.0},
    "qpalm": {"eps_abs": 1e-9, "eps_rel": 0.0},
    "daqp": {"primal_tol": 1e-9, "dual_tol": 1e-9},
    "clarabel": {"tol_feas": 1e-9, "tol_gap_abs": 1e-9, "tol_gap_rel": 0.0},
}
"""The tolerances handed to each backend, in units of the robot's weight (other backends take
their own defaults; every answer is checked here all the same)."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def generalized_gravity(com_jacobian: np.ndarray, mass: float, gravity: np.ndarray) -> np.ndarray:
    """Gravity's generalized force g(q) (nv,) from the Jacobian of the CoM of all links
    (3, nv), the total *mass* [kg] and the gravity vector (3,) [m/s^2]: the potential energy
    is U = -M gravity . c(q), so that

    .. math::

        g(q) = \\partial U / \\partial q = -M J_c(q)^T \\text{gravity}

    in the velocity coordinates J_c is written in (Pinocchio's: a free flyer's LOCAL twist,
    a composite base's own), which are those of ``computeGeneralizedGravity``'s answer
    (tests/test_statics_fast.py holds the two equal over random configurations)."""
    return com_jacobian.T @ (-mass * gravity)


@dataclass(frozen=True)
class StaticsParameters:
    """How the force QP is set up and solved (see the module doc)."""

    friction: float | None = None
    """Coulomb coefficient mu (>= 0); None: the spec's ``[statics] friction``."""
    solver: str = "proxqp"
    """the qpsolvers backend (one of ``qpsolvers.available_solvers``)."""
    objective: str = "force"
    """``force`` (the least contact forces) or ``effort`` (the least torques relative to the
    effort limits)."""
    faces: int = 8
    """faces of the 3D friction pyramid (>= 3)."""
    regularisation: float = 1e-6
    """epsilon of the effort objective, relative."""
    check: float = 1e-6
    """largest equilibrium or cone violation of an accepted answer, in units of M g."""
    direct: bool = True
    """``proxqp`` through ProxSuite's own dense API, one reused warm-started problem per
    contact set (:mod:`redundo.physics.direct`); False: through qpsolvers, like every other
    backend (the same answers, to the solver's tolerance; slower)."""
    active_set: bool = True
    """with ``direct`` and the least-force objective, a QP whose cones are active solved first
    by the exact active set (:func:`redundo.law.kernel.statics.active_set`), ProxSuite only
    where it gives up; False: ProxSuite for every such QP."""

    def __post_init__(self) -> None:
        import qpsolvers

        if self.friction is not None and (isinstance(self.friction, bool) or not isinstance(
                self.friction, (int, float)) or not math.isfinite(self.friction) or self.friction < 0):
            raise InputError(f"friction = {self.friction!r}: must be a finite number >= 0")
        if self.solver not in qpsolvers.available_solvers:
            raise InputError(f"force QP solver {self.solver!r} is not available; installed qpsolvers "
                             f"backends: {sorted(qpsolvers.available_solvers)}")
        if self.objective not in OBJECTIVES:
            raise InputError(f"force QP objective {self.objective!r}; valid: {list(OBJECTIVES)}")
        if isinstance(self.faces, bool) or not isinstance(self.faces, int) or self.faces < 3:
            raise InputError(f"friction pyramid faces = {self.faces!r}: must be an integer >= 3")
        for name in ("direct", "active_set"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"force QP {name} = {getattr(self, name)!r}: must be True or False")
        for name in ("regularisation", "check"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InputError(f"force QP {name} = {value!r}: must be a finite number > 0")


@dataclass(frozen=True, eq=False)
class StaticsResult:
    """The static equilibrium at one configuration on some contacts (see the module doc)."""

    equilibrium: bool
    """whether forces in the friction cones hold the robot still."""
    status: str
    """``solved``, or why there is no equilibrium (the solver's status, a failed check)."""
    contacts: tuple[str, ...]
    forces: np.ndarray
    """(nfeet, 3) each foot's total contact force, world [N] (zero in the air, or with no
    equilibrium)."""
    torques: np.ndarray
    """(n actuated,) joint torques [N m] (zero with no equilibrium)."""
    torque_ratio: float
    """largest |tau_j| / e_j over the joints whose limit is known (0 with no equilibrium)."""
    worst_joint: str | None
    """the joint of that ratio."""
    friction_use: float
    """largest |F_t| / (mu F_n) over the contact feet, F a foot's total force: how much of the
    friction its sole uses."""
    cop: np.ndarray
    """(3,) centre of pressure of all the contact forces on the horizontal plane through the
    contact points' mean height [m]: the CoM's ground projection in static equilibrium."""
    vertical_force: float
    """sum of the contact forces' z [N] (the robot's weight in equilibrium)."""
    point_forces: np.ndarray
    """(n points, 3) world force of each contact point [N]."""
    points: ContactPoints | None = None


@dataclass(frozen=True, eq=False)
class Equilibria:
    """The static equilibria of N configurations on one contact set (:meth:`Statics.at_many`):
    row i is configuration i's, with the fields of :class:`StaticsResult` a run logs."""

    equilibrium: np.ndarray
    """(N,) bool."""
    status: tuple[str, ...]
    """``solved``, or why there is no equilibrium."""
    torque_ratio: np.ndarray
    """(N,)."""
    friction_use: np.ndarray
    """(N,)."""
    torques: np.ndarray
    """(N, n actuated) [N m] (zero with no equilibrium)."""
    forces: np.ndarray
    """(N, nfeet, 3) each foot's total contact force, world [N] (zero in the air, or with no
    equilibrium)."""

    @classmethod
    def of(cls, results: Sequence[StaticsResult], nfeet: int, nact: int) -> Equilibria:
        """The rows of *results*, one a configuration."""
        count = len(results)
        return cls(np.array([r.equilibrium for r in results], dtype=bool), tuple(r.status for r in results),
                   np.array([r.torque_ratio for r in results], dtype=float),
                   np.array([r.friction_use for r in results], dtype=float),
                   np.array([r.torques for r in results], dtype=float).reshape(count, nact),
                   np.array([r.forces for r in results], dtype=float).reshape(count, nfeet, 3))


class _Solved(StaticsResult):
    """A solved :class:`StaticsResult` whose arrays are the blocks of the compiled statics' flat
    buffer (read-only), made when first read: a run's recorder reads two of the seven, and
    making them all cost as much as the compiled solve."""

    __slots__ = ("_layout", "_out", "_blocks", "_points")
    _layout: ContactLayout
    _out: np.ndarray
    _blocks: list[np.ndarray] | None
    _points: ContactPoints | None

    def __init__(self, layout: ContactLayout, out: np.ndarray, contacts: tuple[str, ...], ratio: float,
                 worst: str | None, use: float, tz: float):
        out.flags.writeable = False
        for name, value in (("_layout", layout), ("_out", out), ("_blocks", None), ("_points", None),
                            ("equilibrium", True), ("status", "solved"), ("contacts", contacts),
                            ("torque_ratio", ratio), ("worst_joint", worst), ("friction_use", use),
                            ("vertical_force", tz)):
            object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        return f"StaticsResult{super().__repr__()[len(type(self).__name__):]}"

    def __reduce__(self) -> tuple[type[StaticsResult], tuple[object, ...]]:  # pickled, copied: a plain one
        return StaticsResult, tuple(getattr(self, f.name) for f in fields(StaticsResult))

    def _block(self, index: int) -> np.ndarray:
        blocks = self._blocks
        if blocks is None:
            blocks = self._layout.views(self._out)
            object.__setattr__(self, "_blocks", blocks)
        return blocks[index]

    @property  # type: ignore[override]
    def forces(self) -> np.ndarray:
        return self._block(5)

    @property  # type: ignore[override]
    def torques(self) -> np.ndarray:
        return self._block(3)

    @property  # type: ignore[override]
    def cop(self) -> np.ndarray:
        return self._block(6)

    @property  # type: ignore[override]
    def point_forces(self) -> np.ndarray:
        return self._block(4)

    @property  # type: ignore[override]
    def points(self) -> ContactPoints:
        points = self._points
        if points is None:
            layout = self._layout
            n, d = layout.n, layout.dim
            points = ContactPoints(layout.point_foot, self._block(0), layout.normals, self._block(1),
                                   self._block(2).reshape(n, d, -1))
            object.__setattr__(self, "_points", points)
        return points


class Statics:
    """The force QP of one robot on one terrain (see the module doc); :meth:`at` solves it at a
    configuration. The robot's model is read at each call (a payload it carries counts)."""

    def __init__(self, robot: Robot, terrain: Terrain | None = None,
                 parameters: StaticsParameters | None = None):
        from ..model.geometry import mean_link_length

        self.robot = robot
        self.terrain = terrain or Terrain()
        self.parameters = p = parameters or StaticsParameters()
        self.friction = float(robot.spec.friction if p.friction is None else p.friction)
        self.effort = effort_limits(robot)
        known = np.isfinite(self.effort)
        self._inverse_effort = np.where(known, 1.0 / np.where(known, self.effort, 1.0), 0.0)
        self._any_effort = bool(known.any())
        self.joint_names = joint_names(robot)
        self._lever = mean_link_length(robot)
        self._data = robot.model.createData()
        self._gravity = float(np.linalg.norm(robot.model.gravity.linear))
        self._gravity_vector = np.array(robot.model.gravity.linear, dtype=float)
        """the model's gravity (nothing in redundo changes it, see :meth:`weight`)."""
        self._kernel: ModuleType | None = None
        """:mod:`redundo.law.kernel.statics`, imported at the first direct solve (it loads numba)."""
        self._tolerances = SOLVER_TOLERANCES.get(p.solver, {})
        self._corners = sole_corners(robot)
        self._direct = p.solver == "proxqp" and p.direct
        self._layouts: dict[tuple[str, ...], ContactLayout] = {}
        self.reused = 0
        """how many :meth:`at` calls returned the last result of an unchanged QP (module doc)."""
        self.unconstrained = 0
        """how many took the equality-constrained optimum, no cone active (module doc)."""
        self.active_set = 0
        """how many, a cone active, took the active set's exact answer (module doc)."""
        self.proxsuite = 0
        """how many went to ProxSuite's dense problem (``direct``)."""

    def describe(self) -> dict[str, object]:
        """The setting, for a run log's header (``statics``)."""
        p = self.parameters
        return {"friction": self.friction, "solver": p.solver, "objective": p.objective, "faces": p.faces,
                "efforts": {name: (None if not math.isfinite(e) else float(e))
                            for name, e in zip(self.joint_names, self.effort, strict=True)}}

    # ------------------------------------------------------------------ one configuration
    def at(self, q: np.ndarray, contacts: Sequence[str],
           kinematics: Kinematics | None = None) -> StaticsResult:
        """The least-effort static equilibrium at *q* on the feet *contacts* (spec names).

        *kinematics*: the feet's placements and Jacobians and the CoM Jacobian at *q*, as a
        controller's step read them (:attr:`redundo.law.controller.Readout.kinematics`); the
        ProxSuite path (``direct``) then runs no Pinocchio pass of its own, gravity's
        generalized force coming from the CoM Jacobian (:func:`generalized_gravity`). Used
        only when they are of this very *q* (the same array) on this statics' model (the
        same object), else ignored; the same answers to rounding (tests/test_statics_fast.py).

        A *q* of another size or with a value that is not finite is refused (InputError).
        """
        name = "the statics' configuration"
        array = (q if isinstance(q, np.ndarray) and q.dtype.char == "d"
                 else self.robot.check_configuration(q, name))
        if array.shape != (self.robot.nq,) or not math.isfinite(sum(array.tolist())):  # in half a microsecond
            self.robot.check_configuration(array, name)  # raises (unless a sum of finite values overflowed)
        if self._direct:
            if kinematics is not None and (kinematics.q is not q or kinematics.model is not self.robot.model):
                kinematics = None
            return self._at_direct(array, tuple(contacts), kinematics)
        robot, model, data = self.robot, self.robot.model, self._data
        q = array
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        gravity = np.array(pin.computeGeneralizedGravity(model, data, q))
        position, rotation, jacobian = self._feet(robot.feet_frames)
        points = contact_points(robot, tuple(contacts), position, rotation, jacobian, self.terrain,
                                self._corners)
        return self.solve(gravity, points, tuple(contacts))

    def at_many(self, q: Sequence[np.ndarray], contacts: Sequence[str], com_jacobian: np.ndarray,
                feet_placement: np.ndarray, feet_jacobian: np.ndarray) -> Equilibria:
        """:meth:`at` of each configuration ``q[i]`` on the same feet *contacts*, from the
        kinematics a controller read there: row i of *com_jacobian* (N, 3, nv), *feet_placement*
        (N, nfeet, 4, 4) and *feet_jacobian* (N, nfeet, 6, nv) (:class:`Kinematics`' arrays,
        stacked). The same answers as N calls of :meth:`at` in that order (the tests hold them
        equal), but for a last answer reused (:meth:`at`'s bytes-equal data), which is not looked
        for. With the ProxSuite path (``direct``) and the least-force objective, the
        configurations whose cones are all inactive are solved in one compiled loop: a run's
        kept steps, where a call of :meth:`at` each spent more in Python than in its solve."""
        count, robot = len(q), self.robot
        nfeet, nv, nact = len(robot.feet_frames), robot.nv, len(robot.actuated_v)
        com, placement, jacobian = (np.ascontiguousarray(a, dtype=float)
                                    for a in (com_jacobian, feet_placement, feet_jacobian))
        for array, shape in ((com, (3, nv)), (placement, (nfeet, 4, 4)), (jacobian, (nfeet, 6, nv))):
            if array.shape != (count, *shape):
                raise InputError(f"the statics of {count} configurations: kinematics of shape {array.shape}; "
                                 f"valid: {(count, *shape)}")
        try:
            stacked = np.array(q, dtype=float)
        except (TypeError, ValueError):  # configurations of different sizes, or not numbers
            stacked = None
        if stacked is None or stacked.shape != (count, robot.nq) or not math.isfinite(stacked.sum()):
            for i, qi in enumerate(q):  # the one that is not a configuration (unless a sum overflowed)
                robot.check_configuration(qi, f"the statics' configuration {i} (of {count})")
        contacts = tuple(contacts)
        layout = self._layout(contacts)
        if not (self._direct and self.parameters.objective == "force") or layout.n == 0 or count == 0:
            return Equilibria.of([self.at(qi, contacts, Kinematics(qi, robot.model, placement[i], jacobian[i],
                                                                   com[i])) for i, qi in enumerate(q)],
                                 nfeet, nact)
        record = layout.record if layout.record is not None else self._record(layout)
        compiled = self._compiled()
        mass = float(pin.computeTotalMass(robot.model))
        weight = mass * self._gravity
        out = np.empty((count, int(layout.offsets[-1])))
        ratio, use, worst = np.zeros(count), np.zeros(count), np.full(count, -1, dtype=np.int64)
        how = np.full(count, -1, dtype=np.int64)
        equilibrium, status = np.ones(count, dtype=bool), ["solved"] * count
        bounds = layout.offsets.tolist()
        i = 0
        while True:
            G = layout.cones  # the loop's own, made there from the points' tangents
            passes, tolerance = direct.ACTIVE_SET_PASSES + 2 * len(G), direct.ACTIVE_SET_TOLERANCE
            stop = compiled.read_and_solve_from(record, com, mass, placement, jacobian, weight, out, i, ratio,
                                                worst, use, self.parameters.active_set, G,
                                                layout.cone_tangent, passes, tolerance, self.parameters.check,
                                                how)
            solved = how[i:stop]
            self.active_set += int(np.count_nonzero(solved))
            self.unconstrained += len(solved) - int(np.count_nonzero(solved))
            if stop == count:
                break
            result = self._cone_active(layout, out[stop], weight, contacts)  # read into the record: go on
            ratio[stop], use[stop] = result.torque_ratio, result.friction_use
            if not result.equilibrium:
                equilibrium[stop], status[stop] = False, result.status
                out[stop, bounds[3]:bounds[4]] = 0.0  # no force is made up (module doc)
                out[stop, bounds[5]:bounds[6]] = 0.0
            i = stop + 1
        layout.last = None  # the record's buffers hold the last configuration's, but no result does
        return Equilibria(equilibrium, tuple(status), ratio, use, out[:, bounds[3]:bounds[4]].copy(),
                          out[:, bounds[5]:bounds[6]].reshape(count, nfeet, 3).copy())

    def _feet(self, frames: Sequence[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The feet frames' world positions, rotations and LOCAL_WORLD_ALIGNED Jacobians (after
        the joint Jacobians and frame placements are computed)."""
        model, data = self.robot.model, self._data
        position = np.array([data.oMf[f].translation for f in frames])
        rotation = np.array([data.oMf[f].rotation for f in frames])
        jacobian = np.array([pin.getFrameJacobian(model, data, f, _LWA) for f in frames])
        return position, rotation, jacobian

    def _layout(self, contacts: tuple[str, ...]) -> ContactLayout:
        layout = self._layouts.get(contacts)
        if layout is None:
            names = self.robot.spec.foot_names
            unknown = [c for c in contacts if c not in names]
            if unknown:
                raise InputError(f"contacts {list(contacts)}: {unknown} are not feet of the spec; valid: "
                                 f"{list(names)}")
            layout = ContactLayout(self.robot, contacts, self._corners, self.terrain, self.friction,
                                   self.parameters.faces)
            self._layouts[contacts] = layout
        return layout

    def _at_direct(self, q: np.ndarray, contacts: tuple[str, ...],
                   kinematics: Kinematics | None = None) -> StaticsResult:
        """:meth:`at` through ProxSuite's dense API (:mod:`redundo.physics.direct`), the arithmetic
        around it compiled (:mod:`redundo.law.kernel.statics`)."""
        robot, model, data = self.robot, self.robot.model, self._data
        layout = self._layout(contacts)
        force = self.parameters.objective == "force"
        if force:  # gravity and the contact feet's kinematics read into the contact set's record
            record = layout.record if layout.record is not None else self._record(layout)
            gravity = layout.generalized
            if kinematics is None:
                gravity[:] = pin.computeGeneralizedGravity(model, data, q)
                weight = self.weight()
                key = (q.tobytes(), gravity.tobytes(), weight)
            else:  # read with the solve, below; the CoM Jacobian (of q) and M g give gravity
                mass = float(pin.computeTotalMass(model))
                weight = mass * self._gravity
                key = (q.tobytes(), kinematics.com_jacobian.tobytes(), weight)
        else:
            if kinematics is None:
                gravity = pin.computeGeneralizedGravity(model, data, q).copy()
                weight = self.weight()
            else:
                mass = float(pin.computeTotalMass(model))
                gravity = generalized_gravity(kinematics.com_jacobian, mass, self._gravity_vector)
                weight = mass * self._gravity
            key = (q.tobytes(), gravity.tobytes(), weight)
        last = layout.last
        if last is not None and last[:3] == key:  # the same QP: the same answer (module doc)
            self.reused += 1
            return last[3]
        n, d, nb, nv = layout.n, layout.dim, robot.base_nv, robot.nv
        if n == 0:
            empty = _frozen(self._none(contacts, "no foot on the ground",
                                       layout.points(np.zeros((0, 3)), None, np.zeros((0, 6, nv)))))
            layout.last = (*key, empty)
            return empty
        if kinematics is None:
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            oMf = data.oMf
            frames = layout.frames
            placement = np.array([oMf[f].homogeneous for f in frames])
            jacobian = np.array([pin.getFrameJacobian(model, data, f, _LWA) for f in frames])
            if force:
                layout.placement[:], layout.jacobian[:] = placement, jacobian
        elif not force:  # the contact feet's rows, copied (C-contiguous, as the compiled code takes them)
            placement = kinematics.feet_placement[layout.feet]
            jacobian = kinematics.feet_jacobian[layout.feet]
        result: StaticsResult | None = None
        if force:
            compiled = self._compiled()
            out = layout.buffer()
            taken, ratio, worst, use, tz = (
                compiled.solve_contacts(record, weight, out) if kinematics is None
                else compiled.read_and_solve(record, kinematics.com_jacobian, mass, kinematics.feet_placement,
                                             kinematics.feet_jacobian, weight, out))
            if taken:  # no cone active: the QP's answer (redundo.physics.direct), its arrays the blocks of
                self.unconstrained += 1  # *out*, read-only, made when read
                joint = self.joint_names[worst] if worst >= 0 else None
                result = _Solved(layout, out, contacts, ratio, joint, use, tz)
            else:
                result = self._cone_active(layout, out, weight, contacts)
            layout.last = (*key, result)
            return result
        else:
            b = gravity[:nb] / weight
            points = layout.points_at(placement, jacobian)
            Jc = points.jacobian.reshape(n * d, nv)
            P, c = self._objective(Jc[:, nb:].T, gravity[nb:], weight, points)
            x = equality_optimum(P, c, np.ascontiguousarray(Jc[:, :nb].T), b)
            if (x is not None and math.isfinite(x.sum()) and float(np.abs(x @ Jc[:, :nb] - b).max()) <= EXACT
                    and _cone_excess(self._layout_cones(layout, points), x) <= 0.0):
                self.unconstrained += 1
                result = self._result(gravity, points, contacts, weight * x, weight, layout)
            else:  # a cone is active: ProxSuite's QP
                A = np.ascontiguousarray(Jc[:, :nb].T)
                G = self._layout_cones(layout, points)
                x, status = self._direct_qp(layout, P, c, A, b, G)
                result = self._accept(x, x is not None, status, A, b, G, gravity, weight, points, contacts,
                                      layout)
        result = _frozen(result)
        layout.last = (*key, result)
        return result

    def _cone_active(self, layout: ContactLayout, out: np.ndarray, weight: float,
                     contacts: tuple[str, ...]) -> StaticsResult:
        """The least-force QP of the kinematics read into *layout*'s record, whose optimum
        without cones was not taken (a cone is active; its points in *out*): the active set's
        exact answer, else ProxSuite's, checked (compiled, into *out*), or no equilibrium."""
        compiled, record, gravity, failed = self._compiled(), layout.record, layout.generalized, None
        n, d, nb, nv = layout.n, layout.dim, self.robot.base_nv, self.robot.nv
        assert layout.P is not None
        position, tangent, Jc, *_ = layout.views(out)
        G = self._layout_cones(layout, ContactPoints(layout.point_foot, position, layout.normals,
                                                     tangent, Jc.reshape(n, d, nv)))
        x, found = (compiled.active_set(record, G, weight, out, direct.ACTIVE_SET_PASSES + 2 * len(G),
                                        direct.ACTIVE_SET_TOLERANCE) if self.parameters.active_set
                    else (None, False))
        if found:  # the exact answer (redundo.physics.direct)
            self.active_set += 1
            status = "solved"
        else:
            x, status = self._direct_qp(layout, layout.P, np.zeros(n * d),
                                        np.ascontiguousarray(Jc[:, :nb].T), gravity[:nb] / weight, G)
        if x is None:
            failed = f"the force QP has no solution ({self.parameters.solver}: {status})"
        else:
            residual, violation, ratio, worst, use, tz = compiled.check_forces(
                record, x, G, weight, self.parameters.check, out)
            if not (residual <= self.parameters.check and violation <= self.parameters.check):
                failed = _check_failed(self.parameters.solver, status, residual, violation)
        if failed is not None:
            position, tangent, Jc, *_ = layout.blocks(out)  # read-only
            points = ContactPoints(layout.point_foot, position, layout.normals, tangent,
                                   Jc.reshape(n, d, nv))
            return _frozen(self._none(contacts, failed, points))
        return _Solved(layout, out, contacts, ratio, self.joint_names[worst] if worst >= 0 else None, use, tz)

    def _direct_qp(self, layout: ContactLayout, P: np.ndarray, c: np.ndarray, A: np.ndarray, b: np.ndarray,
                   G: np.ndarray) -> tuple[np.ndarray | None, str]:
        """The contact set's ProxSuite problem solved (:class:`~redundo.physics.direct.DirectQP`):
        x, or None and why."""
        if layout.qp is None:
            layout.qp = DirectQP(len(c), len(b), len(G))
        self.proxsuite += 1
        try:
            return layout.qp.solve(P, c, A, b, G)
        except Exception as exc:  # ProxSuite refusing its data: its message is the status
            layout.qp.reset()
            return None, f"failed: {exc}"

    def _record(self, layout: ContactLayout) -> object:
        """The compiled statics' record of *layout* (:class:`redundo.law.kernel.records.Contacts`),
        made once, with the least-force objective's P."""
        from ..law.kernel.records import new_contacts

        layout.diagonal = _force_diagonal(layout.dim, layout.n)
        layout.P = np.diag(layout.diagonal)
        layout.record = new_contacts(
            int(self.robot.base_nv), layout.feet.astype(np.int64), layout.rows_index, bool(layout.planar),
            layout.slot.astype(np.int64), layout.point_foot.astype(np.int64), layout.local,
            layout.contact_feet.astype(np.int64), layout.normal, layout.normals, layout.diagonal,
            np.ascontiguousarray(layout.directions, dtype=float), float(layout.mu_face), float(self.friction),
            EXACT, self._inverse_effort, self._any_effort, self._gravity_vector, layout.offsets,
            layout.generalized, layout.placement, layout.jacobian)
        return layout.record

    def _compiled(self) -> ModuleType:
        """:mod:`redundo.law.kernel.statics` (imported once: an import statement costs a few
        microseconds at every call)."""
        if self._kernel is None:
            from ..law.kernel import statics

            self._kernel = statics
        return self._kernel

    def _layout_cones(self, layout: ContactLayout, points: ContactPoints) -> np.ndarray:
        """The cones' G of *layout*'s points, made again only when their tangents change."""
        cone_key = points.tangent.tobytes()
        if layout.G is None or cone_key != layout.cone_key:
            layout.G, layout.cone_key = self._cones(points), cone_key
        return layout.G

    def weight(self) -> float:
        """M g of the model as it is now [N] (its masses now; its gravity's magnitude as at
        construction: nothing in redundo changes a model's gravity, and reading it costs more
        than the mass)."""
        return float(pin.computeTotalMass(self.robot.model)) * self._gravity

    def solve(self, gravity: np.ndarray, points: ContactPoints, contacts: tuple[str, ...]) -> StaticsResult:
        """The force QP for gravity's generalized force *gravity* (nv) on *points*."""
        robot = self.robot
        nb, n = robot.base_nv, len(points)
        if n == 0:
            return self._none(contacts, "no foot on the ground", points)
        d = points.dim
        weight = self.weight()
        Jc = points.jacobian.reshape(n * d, robot.nv)
        A = Jc[:, :nb].T  # equilibrium: A x = g_b / (M g), f = M g x
        b = gravity[:nb] / weight
        P, c = self._objective(Jc[:, nb:].T, gravity[nb:], weight, points)
        G = self._cones(points)
        h = np.zeros(len(G))
        import qpsolvers

        problem = qpsolvers.Problem(P, c, G, h, A, b)
        try:
            solution = qpsolvers.solve_problem(problem, self.parameters.solver, None, False,
                                               **self._tolerances)
        except Exception as exc:  # a backend that raises: its message is the status
            return self._none(contacts, f"the {self.parameters.solver} solver failed: {exc}", points)
        return self._accept(solution.x, bool(solution.found), _status(solution), A, b, G, gravity, weight,
                            points, contacts)

    def _accept(self, x: np.ndarray | None, found: bool, status: str, A: np.ndarray, b: np.ndarray,
                G: np.ndarray, gravity: np.ndarray, weight: float, points: ContactPoints,
                contacts: tuple[str, ...], layout: ContactLayout | None = None) -> StaticsResult:
        """The result of the solver's answer *x*, checked here (module doc), or no equilibrium."""
        if not found or x is None or not all(map(math.isfinite, x.tolist())):
            return self._none(contacts, f"the force QP has no solution ({self.parameters.solver}: {status})",
                              points)
        residual = float(abs(A @ x - b).max()) if len(b) else 0.0
        violation = float((G @ x).max(initial=0.0))  # h = 0
        if residual > self.parameters.check or violation > self.parameters.check:
            return self._none(contacts, _check_failed(self.parameters.solver, status, residual, violation),
                              points)
        return self._result(gravity, points, contacts, weight * x, weight, layout)

    # ------------------------------------------------------------------ the QP's pieces
    def _objective(self, Ta: np.ndarray, ga: np.ndarray, weight: float,
                   points: ContactPoints) -> tuple[np.ndarray, np.ndarray]:
        """P, c of 1/2 x^T P x + c^T x (see the module doc): Ta = (J_c^T)_a, ga = g_a."""
        m = Ta.shape[1]
        if self.parameters.objective == "force":  # |f|^2 + w_h |f_horizontal|^2, point by point
            return np.diag(_force_diagonal(points.dim, len(points))), np.zeros(m)
        scale = np.where(np.isfinite(self.effort), self.effort, weight * self._lever)
        K = (Ta * weight) / scale[:, None]
        r0 = ga / scale
        eps = self.parameters.regularisation
        return K.T @ K + eps * np.eye(m), -(K.T @ r0)

    def _cones(self, points: ContactPoints) -> np.ndarray:
        """G of G x <= 0: each point's unilateral row and its friction pyramid's faces."""
        directions, mu_face = pyramid(points.dim, self.friction, self.parameters.faces)
        return cone_matrix(points.normal, points.tangent, directions, mu_face)

    # ------------------------------------------------------------------ results
    def _none(self, contacts: tuple[str, ...], status: str, points: ContactPoints) -> StaticsResult:
        nfeet, nact = len(self.robot.feet_frames), len(self.robot.actuated_v)
        return StaticsResult(False, status, contacts, np.zeros((nfeet, 3)), np.zeros(nact), 0.0, None, 0.0,
                             np.zeros(3), 0.0, np.zeros((len(points), 3)), points)

    def _result(self, gravity: np.ndarray, points: ContactPoints, contacts: tuple[str, ...],
                f: np.ndarray, weight: float | None = None,
                layout: ContactLayout | None = None) -> StaticsResult:
        """The result of the points' forces *f* (n dim,) [N]; with a contact set's *layout*
        (:class:`~redundo.physics.direct.ContactLayout`) compiled
        (:func:`redundo.law.kernel.statics.equilibrium`), else in NumPy: the reference the
        tests hold it to (the qpsolvers path)."""
        robot = self.robot
        nb, n, d, nv, nfeet = robot.base_nv, len(points), points.dim, robot.nv, len(robot.feet_frames)
        weight = self.weight() if weight is None else weight
        Jc = points.jacobian.reshape(n * d, nv)
        if layout is not None:
            torques, world = np.empty(nv - nb), np.empty((n, 3))
            forces, cop = np.empty((nfeet, 3)), np.empty(3)
            ratio, worst, use, tz = self._compiled().equilibrium(
                gravity, nb, Jc, np.ascontiguousarray(f, dtype=float).reshape(-1), layout.rows_index,
                layout.point_foot, layout.contact_feet, layout.normal, self.friction, self._inverse_effort,
                self._any_effort, points.position, weight, torques, world, forces, cop)
            return StaticsResult(True, "solved", contacts, forces, torques, ratio,
                                 self.joint_names[worst] if worst >= 0 else None, use, cop, tz, world, points)
        f = f.reshape(n, d)
        torques = gravity[nb:] - f.reshape(-1) @ Jc[:, nb:]
        world = np.zeros((n, 3))
        world[:, ::2 if d == 2 else 1] = f
        sums = np.zeros((len(robot.feet_frames), n))
        sums[points.foot, np.arange(n)] = 1.0
        feet = np.unique(points.foot)
        nx, ny, nz = points.normal[0].tolist() if d == 3 else (points.normal[0, 0], 0.0, points.normal[0, 1])
        forces = sums @ world
        ratios = np.abs(torques) * self._inverse_effort
        worst = int(ratios.argmax()) if self._any_effort else -1
        # Coulomb's condition on each sole's resultant (its corners share it in many ways):
        # |F_t| <= mu F_n, F the foot's total force, n its ground's normal (the same under every
        # point: Terrain); a few feet, so in plain floats
        use = 0.0
        if self.friction > 0:
            least = 1e-9 * weight
            for Fx, Fy, Fz in forces[feet].tolist():
                F_n = Fx * nx + Fy * ny + Fz * nz
                if F_n > least:
                    tangential = math.sqrt((Fx - F_n * nx) ** 2 + (Fy - F_n * ny) ** 2 + (Fz - F_n * nz) ** 2)
                    use = max(use, tangential / (self.friction * F_n))
        r = points.position
        (sx, sy, sz), moments = world.sum(axis=0).tolist(), (r.T @ world).tolist()
        h = float(r[:, 2].sum()) / n
        tz = sz
        cop = np.zeros(3)
        if tz > 0:  # planar: no lateral balance, the y of the points' mean
            moment_x, moment_y = moments[1][2] - moments[2][1], moments[2][0] - moments[0][2]
            cop[0] = (h * sx - moment_y) / tz
            cop[1] = float(r[:, 1].sum()) / n if d == 2 else (moment_x + h * sy) / tz
            cop[2] = h
        return StaticsResult(True, "solved", contacts, forces, torques,
                             float(ratios[worst]) if worst >= 0 else 0.0,
                             self.joint_names[worst] if worst >= 0 else None, use, cop, tz, world, points)


def _status(solution: object) -> str:
    """The backend's own status where qpsolvers keeps it (ProxSuite's), else found or not."""
    info = getattr(solution, "extras", {}).get("info") if isinstance(getattr(solution, "extras", None),
                                                                       dict) else None
    status = getattr(info, "status", None)
    if status is not None:
        return str(getattr(status, "name", status))
    return "solved" if getattr(solution, "found", False) else "not solved"


def _check_failed(solver: str, status: str, residual: float, violation: float) -> str:
    """The status of a solver's answer that fails the check."""
    return (f"the force QP's answer fails the check ({solver}: {status}; equilibrium residual "
            f"{residual:.2e}, cone violation {violation:.2e} M g)")


def _force_diagonal(dim: int, n: int) -> np.ndarray:
    """P's diagonal of the least-force objective for *n* points of *dim* force coordinates:
    1 + w_h on each horizontal coordinate, 1 on the last one (world z)."""
    per_point = np.full(dim, 1.0 + HORIZONTAL_WEIGHT)
    per_point[-1] = 1.0
    return np.tile(per_point, n)


def _cone_excess(G: np.ndarray, x: np.ndarray) -> float:
    """max(G x): the largest of the cones' rows at *x* (<= 0 inside every cone)."""
    return float((G @ x).max(initial=-math.inf))


def _frozen(result: StaticsResult) -> StaticsResult:
    """*result* with its arrays read-only (it may be handed out again, see :meth:`Statics.at`)."""
    for value in (result.forces, result.torques, result.cop, result.point_forces):
        value.flags.writeable = False
    return result
