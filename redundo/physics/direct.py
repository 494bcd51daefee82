"""The force QP on ProxSuite's own dense API: one problem per contact set, reused, warm started.

:class:`~redundo.physics.statics.Statics` solves its force QP at every logged step. Through
qpsolvers each solve rebuilds everything: the contact points corner by corner, the friction
pyramid's G, the objective, a new ProxSuite problem with its factorisation, cold started.
For the default backend (``proxqp``) this module keeps, per contact set (the tuple of feet on
the ground), what does not change from one step to the next:

- the **layout** of the contact points (which foot each corner belongs to, its offsets in
  the sole's own axes, which feet are in contact), so that the points, their
  Jacobians J_c = J_v - [r]_x J_w and the results are a few compiled loops
  (:mod:`redundo.law.kernel.statics`), not Python's;
- the objective's P of the least-force objective (a constant diagonal per contact set);
- the friction pyramid's G, rebuilt only when the contact normals or tangents change (a foot
  that turns about the ground's normal; on level or uniformly sloped ground never otherwise);
- one ``proxsuite.proxqp.dense.QP`` of that shape, updated with the step's data and warm
  started from the previous step's answer (the next configuration is close, so is its answer),
  keeping the preconditioner (Ruiz scaling) of its first problem: a scaling only, the stopping
  criteria are ProxSuite's on the problem itself, and recomputing it doubled a solve's cost.

Its settings are chosen here, as :data:`~redundo.physics.statics.SOLVER_TOLERANCES` chooses
qpsolvers': eps_abs = 1e-9 (in units of M g), eps_rel = 0, and eps_primal_inf =
eps_dual_inf = 1e-8 (ProxSuite 0.8's default 1e-4 has reported feasible problems with large
linear terms as primal infeasible; the law's own QP sets them alike). Its status is read at
every solve; after any answer that is not ``PROXQP_SOLVED`` the problem is rebuilt, so that no
warm start comes from a failed answer. The answer is then checked against the equilibrium and
the cones by the caller exactly as qpsolvers' is.

**A QP with an active cone, solved exactly.** For the least-force objective (P diagonal, no
linear term) a QP whose equality-constrained optimum leaves a cone (a corner that would pull,
a sole at its friction limit) goes first to an active set
(:func:`redundo.law.kernel.statics.active_set`): each pass solves the problem with the
equilibrium and a working set of cone rows as equalities, drops the row of the most negative
multiplier or adds the most violated row. It stops where no multiplier is below -1e-12, no
cone row above 1e-12 and no working row below -1e-12 (:data:`ACTIVE_SET_TOLERANCE`), and its
answer is taken where the equilibrium also holds to :data:`EXACT` (1e-10): every KKT condition
of the convex QP holds, so its answer is the QP's one minimiser, to rounding (ProxSuite's warm-started answers
differ from it by up to 2e-7 M g on the walk, daqp's dual active set by 1e-9 M g). Where it
gives up (a singular system: dependent rows, a single point in 3D; a check that fails, an
infeasible QP among them; more than :data:`ACTIVE_SET_PASSES` + 2 passes a row) ProxSuite solves
the QP. On the walk (``simulate walk
--strides 6``) all 3090 QPs with an active cone took it, each about 50 us faster than through
ProxSuite (the statics' 13 011 calls 36 -> 24 us on average).

**A QP whose answer is known.** When the configuration's bytes, the contacts, gravity's
generalized force g(q) and the weight M g are those of the previous solve on the same
contact set, the QP's data (J_c(q), g_b, the cones, the objective) is the same, so is its
answer: the previous result is returned as it is (read-only), no solver call. The model's
kinematic tree is the robot's for the whole run (a payload changes masses, which g(q) and M g
see; nothing in redundo moves a joint's placement).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import proxsuite

from ..model.robot import Robot
from ..model.terrain import Terrain
from .contacts import ContactPoints

__all__ = ["ContactLayout", "DirectQP", "PROXQP_SETTINGS", "equality_optimum", "EXACT",
           "ACTIVE_SET_TOLERANCE", "ACTIVE_SET_PASSES"]

PROXQP_SETTINGS: dict[str, float] = {"eps_abs": 1e-9, "eps_rel": 0.0, "eps_primal_inf": 1e-8,
                                     "eps_dual_inf": 1e-8}
"""The dense problem's tolerances (see the module doc)."""
MAX_ITER = 10_000
"""ProxSuite's own default outer iterations (as through qpsolvers)."""

ACTIVE_SET_TOLERANCE = 1e-12
"""The exact active set's tolerance on its KKT conditions (units of M g): the largest cone row
G x and the most negative multiplier it accepts (module doc)."""
ACTIVE_SET_PASSES = 10
"""Its passes beyond two per row of G before it gives the QP to ProxSuite."""

EXACT = 1e-10
"""largest equilibrium residual (units of M g) of an equality-constrained optimum taken as the QP's
answer (see :func:`equality_optimum`): ten times below the QP's own eps_abs."""

_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
_SOLVED_NAME = str(getattr(_SOLVED, "name", _SOLVED)).rsplit(".", 1)[-1]


def pyramid(dim: int, friction: float, faces: int) -> tuple[np.ndarray, float]:
    """The friction pyramid's face directions u_j in the tangent plane (faces, dim - 1) and its
    faces' coefficient mu' (the statics' module doc): planar, exactly |f_t| <= mu f_n."""
    if dim == 2:
        return np.array([[1.0], [-1.0]]), friction
    angles = 2 * math.pi * np.arange(faces) / faces
    return np.column_stack([np.cos(angles), np.sin(angles)]), friction * math.cos(math.pi / faces)


def cone_matrix(normal: np.ndarray, tangent: np.ndarray, directions: np.ndarray,
                mu_face: float) -> np.ndarray:
    """G of G x <= 0 for points of ground normals (n, dim) and tangents (n, dim - 1, dim): each
    point's unilateral row -n, then u_j . t - mu' n for each face, block diagonal."""
    n, d = normal.shape
    blocks = np.concatenate([-normal[:, None, :], np.einsum("jt,ntd->njd", directions, tangent)
                             - mu_face * normal[:, None, :]], axis=1)  # (n, 1 + faces, d)
    rows = blocks.shape[1]
    G = np.zeros((n, rows, n, d))
    G[np.arange(n), :, np.arange(n), :] = blocks
    return G.reshape(n * rows, n * d)


class ContactLayout:
    """What a contact set's points are, independently of the configuration (module doc): made
    once per contact set of a :class:`~redundo.physics.statics.Statics`."""

    def __init__(self, robot: Robot, contacts: tuple[str, ...], corners: list[np.ndarray], terrain: Terrain,
                 friction: float, faces: int):
        names = robot.spec.foot_names
        self.contacts = contacts
        self.planar = robot.planar
        self.feet = feet = np.array([names.index(c) for c in contacts], dtype=int)
        """(nc,) the contact feet's indices in the spec's feet, in *contacts*' order."""
        self.frames = [robot.feet_frames[k] for k in feet]
        slot = np.concatenate([np.full(len(corners[k]), s, dtype=int) for s, k in enumerate(feet)]) \
            if len(feet) else np.zeros(0, dtype=int)
        self.slot = slot
        """(n,) the index in *feet* of each point's foot."""
        self.local = (np.concatenate([corners[k] for k in feet]).astype(float) if len(feet)
                      else np.zeros((0, 2)))
        """(n, 2) each corner's offsets along the sole's two ground tangents."""
        self.point_foot = feet[slot] if len(feet) else np.zeros(0, dtype=int)
        n = self.n = len(slot)
        self.rows = rows = [0, 2] if robot.planar else [0, 1, 2]
        self.dim = d = len(rows)
        self.contact_feet = np.unique(self.point_foot)
        """the feet in contact, sorted (their totals' friction use is checked)."""
        # the ground's normal does not depend on x (Terrain)
        self.normal = np.ascontiguousarray(terrain.normal_at(0.0), dtype=float)
        self.normals = np.ascontiguousarray(np.broadcast_to(self.normal[rows], (n, d)))
        directions, self.mu_face = pyramid(d, friction, faces)
        self.directions = directions
        self.rows_index = np.array(rows, dtype=np.int64)
        """*rows* as an array (for the compiled code)."""
        nv, nb = robot.nv, robot.base_nv
        self.shapes = ((n, 3), (n, d - 1, d), (n * d, nv), (nv - nb,), (n, 3), (len(robot.feet_frames), 3),
                       (3,))
        """the shapes of the compiled statics' output blocks
        (:data:`redundo.law.kernel.statics.BLOCKS`: positions, tangents, Jacobians of the points,
        torques, the points' world forces, the feet's forces, CoP)."""
        self.offsets = np.cumsum([0, *(math.prod(shape) for shape in self.shapes)]).astype(np.int64)
        """the blocks' bounds in the flat buffer."""
        bounds = self.offsets.tolist()
        self._spans = [(bounds[k], bounds[k + 1], shape) for k, shape in enumerate(self.shapes)]
        self.generalized = np.zeros(nv)
        """gravity's generalized force at the configuration read last (the compiled statics')."""
        self.placement = np.zeros((len(feet), 4, 4))
        """the contact feet's placements read last (nc, 4, 4)."""
        self.jacobian = np.zeros((len(feet), 6, nv))
        """their LOCAL_WORLD_ALIGNED Jacobians (nc, 6, nv)."""
        self.record: Any = None
        """the compiled statics' record of this contact set
        (:class:`redundo.law.kernel.records.Contacts`: its tables and these buffers), made at
        its first least-force solve."""
        self.P: np.ndarray | None = None
        """the least-force objective's P (None until used)."""
        self.diagonal: np.ndarray | None = None
        """its diagonal."""
        self.G: np.ndarray | None = None
        """the cones' G of the points' tangents :attr:`cone_tangent` (None until made)."""
        self.cone_key = b""
        self.cones = np.zeros((n * (1 + len(self.directions)), n * d))
        """the compiled loop's G (:func:`redundo.law.kernel.statics.read_and_solve_from`), made
        there for the tangents :attr:`cone_tangent` (flat; NaN: none yet)."""
        self.cone_tangent = np.full(n * (d - 1) * d, np.nan)
        self.qp: DirectQP | None = None
        self.last: tuple[bytes, bytes, float, Any] | None = None
        """(q bytes, g bytes, M g, result) of the last solve (see the module doc)."""

    def buffer(self) -> np.ndarray:
        """A new flat buffer for the compiled statics' outputs (:attr:`shapes`)."""
        return np.empty(int(self.offsets[-1]))

    def blocks(self, out: np.ndarray) -> list[np.ndarray]:
        """The blocks of the flat buffer *out*, read-only (*out* is made so first: one flag
        for all the arrays of a result that may be handed out again)."""
        out.flags.writeable = False
        return self.views(out)

    def views(self, out: np.ndarray) -> list[np.ndarray]:
        """The blocks of the flat buffer *out*, as writeable as *out* is."""
        return [out[a:b].reshape(shape) for a, b, shape in self._spans]

    def points(self, feet_position: np.ndarray, feet_rotation: np.ndarray | None,
               feet_jacobian: np.ndarray) -> ContactPoints:
        """The points for the contact feet (in *contacts*' order) at world positions (nc, 3),
        rotations (nc, 3, 3) (None for a planar robot) and LOCAL_WORLD_ALIGNED Jacobians
        (nc, 6, nv), as :func:`~redundo.physics.contacts.contact_points` gives them (compiled:
        :func:`redundo.law.kernel.statics.contact_points`)."""
        placement = np.zeros((len(self.feet), 4, 4))
        placement[:, :3, 3] = feet_position
        if feet_rotation is not None:
            placement[:, :3, :3] = feet_rotation
        return self.points_at(placement, np.ascontiguousarray(feet_jacobian, dtype=float))

    def points_at(self, placement: np.ndarray, feet_jacobian: np.ndarray) -> ContactPoints:
        """:meth:`points` of the contact feet's homogeneous placements (nc, 4, 4)."""
        from ..law.kernel import statics as compiled

        position, tangent, jacobian = compiled.contact_points(placement, feet_jacobian, self.slot, self.local,
                                                              self.normal, self.rows_index, self.planar)
        return ContactPoints(self.point_foot, position, self.normals, tangent,
                             jacobian.reshape(self.n, self.dim, feet_jacobian.shape[2]))


class DirectQP:
    """One dense ProxSuite problem of a fixed shape, reused and warm started (see the module doc)."""

    def __init__(self, n: int, n_eq: int, n_in: int):
        self.n, self.n_eq, self.n_in = n, n_eq, n_in
        self._lower = np.full(n_in, -np.inf)
        self._upper = np.zeros(n_in)
        self.reset()

    def reset(self) -> None:
        """A new problem: no warm start from the last answer."""
        qp = proxsuite.proxqp.dense.QP(self.n, self.n_eq, self.n_in, False)
        s = qp.settings
        for name, value in PROXQP_SETTINGS.items():
            setattr(s, name, value)
        s.max_iter = MAX_ITER
        s.verbose = False
        s.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        self.qp = qp
        self.initialised = False
        self._P: np.ndarray | None = None
        self._G: np.ndarray | None = None

    def solve(self, P: np.ndarray, c: np.ndarray, A: np.ndarray, b: np.ndarray,
              G: np.ndarray) -> tuple[np.ndarray | None, str]:
        """x, and ProxSuite's status's name; None when it is not solved (then the next solve
        starts afresh)."""
        qp = self.qp
        if not self.initialised:
            qp.init(P, c, A, b, G, self._lower, self._upper)
            self.initialised = True
        else:  # the same P, G objects: the same matrices, not handed over again
            changed: dict[str, np.ndarray] = {}
            if P is not self._P:
                changed["H"] = P
            if G is not self._G:
                changed["C"] = G
            qp.update(g=c, A=A, b=b, update_preconditioner=False, **changed)
        self._P, self._G = P, G
        qp.solve()
        results = qp.results
        status = results.info.status
        x = np.array(results.x)
        if status != _SOLVED or not all(map(math.isfinite, x.tolist())):  # a few numbers: plain floats
            self.reset()
            return None, str(getattr(status, "name", status)).rsplit(".", 1)[-1]
        return x, _SOLVED_NAME


def equality_optimum(P: np.ndarray, c: np.ndarray, A: np.ndarray, b: np.ndarray,
                     diagonal: np.ndarray | None = None) -> np.ndarray | None:
    """The minimiser of 1/2 x^T P x + c^T x subject to A x = b alone (the friction cones left
    out), from its KKT system, P x + c = A^T y, A x = b (*diagonal*: P's diagonal when P is
    diagonal and c = 0, then x = P^-1 A^T (A P^-1 A^T)^-1 b); None when that system is singular.

    When this x also satisfies the cones (G x <= 0), it satisfies every KKT condition of the
    whole QP with the cones' multipliers zero, and the QP is convex (P positive definite): it is
    the QP's answer, exactly (to rounding), and no solver is needed. The caller checks A x = b
    to :data:`EXACT` and G x <= 0 before taking it."""
    try:
        if diagonal is not None:
            AD = A / diagonal  # A P^-1
            return np.linalg.solve(AD @ A.T, b) @ AD
        m, k = len(c), len(b)
        K = np.zeros((m + k, m + k))
        K[:m, :m], K[:m, m:], K[m:, :m] = P, -A.T, A
        return np.linalg.solve(K, np.concatenate([-c, b]))[:m]
    except np.linalg.LinAlgError:
        return None
