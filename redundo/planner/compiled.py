"""The discrete problem on the compiled engine: what every plan and every receding-horizon
tick runs (:mod:`redundo.law.kernel.planner`); :class:`~redundo.planner.problem.PlanProblem`
is its readable oracle, and tests/test_planner_compiled.py holds the two equal (cost and
gradient to 1e-9 relative).

:class:`CompiledProblem` takes the same arguments as :class:`PlanProblem` (which checks
them and stays at hand for what is computed once: the breakdown a plan file shows, the
cost of the on-line law's configurations). Its tables are the on-line law's (a
:class:`~redundo.law.controller.Controller` built for the same objective and law gives the
kernel's :class:`~redundo.law.kernel.records.Model` and the slot every configuration is
evaluated in), plus the robot's kinematic tree (:func:`redundo.law.tree.kinematic_tree`). Beyond the
reference it plans a *window* of the trajectory (:meth:`CompiledProblem.set_window`: the
receding horizon's), may let the plan choose its start (``free_start``: the first step
moves q_0 within the feet task's manifold and only the samples after it are costed), and
adds a terminal term (:meth:`CompiledProblem.set_terminal`): a quadratic pull of q_N
towards a configuration (the periodic plan, for the receding horizon) or the periodic
boundary q_N = q_start shifted by the stride, with its multiplier (an augmented
Lagrangian's, :mod:`redundo.planner.periodic`).

Only the constraint families the kernel knows are compiled (:data:`redundo.law.controller.COMPILED`,
without posture tracking); an objective with any other constraint is refused (plan it
with the reference).
"""

from __future__ import annotations

import itertools
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..law import kernel
from ..law.controller import Controller, _halfspaces, _Slot
from ..law.kernel import lie, plan_records, records
from ..law.kernel import planner as compiled
from ..law.parameters import LawParameters
from ..law.tree import TreeError, kinematic_tree
from ..model.robot import Robot
from ..objective.objective import Objective
from ..objective.support import SupportRegion
from .errors import PlanError
from .problem import CostBreakdown, PlanProblem, check_controls

__all__ = ["CompiledProblem", "CompiledRollout", "base_shift"]
_passes = itertools.count()
_announced = False
_READY = kernel.CACHE_DIR / "compiled-planner"


def base_shift(robot: Robot, stride: float) -> np.ndarray:
    """The configuration offset (nq) that moves the robot by *stride* [m] along world x: the
    base's x translation (a planar base's PX, a free flyer's x), everything else unchanged."""
    model = robot.model
    joint = model.joints[1]
    shift = np.zeros(robot.nq)
    short = str(joint.shortname())
    if short == "JointModelFreeFlyer":
        shift[joint.idx_q] = stride
        return shift
    if short == "JointModelComposite":
        composite = joint.extract()
        q_index = int(joint.idx_q)
        for sub in composite.joints:
            if str(sub.shortname()) == "JointModelPX":
                shift[q_index] = stride
                return shift
            q_index += int(sub.nq)
    raise PlanError(f"{model.name}: its base ({short}) has no translation along world x to shift a "
                    "cycle by its stride")


@dataclass(eq=False)
class CompiledRollout:
    """One forward pass of a :class:`CompiledProblem` (the controls and configurations are
    copies; the breakdown is the reference's, computed when first asked for)."""

    problem: CompiledProblem
    controls: np.ndarray
    configurations: np.ndarray
    """the plan's samples (with a free start, from the start it chose)."""
    cost: float
    terminal: float
    pass_id: int
    _breakdown: CostBreakdown | None = field(default=None, repr=False)

    @property
    def breakdown(self) -> CostBreakdown:
        """The reference's cost of these configurations (V_n, its terms, kinetic, velocity)."""
        if self._breakdown is None:
            self._breakdown = self.problem.reference.cost_of_configurations(self.configurations)
        return self._breakdown


class CompiledProblem:
    """The discrete problem of :class:`~redundo.planner.problem.PlanProblem` on the compiled
    engine (see the module doc). *capacity*: the longest window it will plan (default: the
    whole trajectory)."""

    def __init__(self, robot: Robot, objective: Objective, targets: np.ndarray,
                 supports: Sequence[SupportRegion], q0: np.ndarray, law: LawParameters | None = None,
                 corrections: int = 2, times: np.ndarray | None = None, velocity_weight: float = 1e4,
                 free_start: bool = False):
        law = law or LawParameters()
        self.reference = PlanProblem(robot, objective, targets, supports, q0, law, corrections, times,
                                     velocity_weight)
        reference = self.reference
        self.robot, self.objective, self.law = robot, objective, law
        self.corrections, self.velocity_weight = corrections, velocity_weight
        self.targets, self.supports = reference.targets, reference.supports
        self.weights, self.weights_inverse = reference.weights, reference.weights_inverse
        self._controller = Controller(robot, objective, law, solver="law")
        if self._controller._python:
            names = sorted({type(c).__name__ for c in self._controller._python})
            raise PlanError(f"the compiled planner evaluates the kernel's constraint families only; {names} "
                            "are not among them (plan with the reference, redundo.planner.problem)")
        if records.TRACKING in self._controller._family:
            raise PlanError("the compiled planner does not plan with a posture-tracking term in the "
                            "objective")
        nv, nq, m = robot.nv, robot.nq, robot.task_size
        n_samples = len(self.targets)
        halfspaces = [_halfspaces(s) for s in self.supports]
        most = max(len(h) for h in halfspaces)
        self._halfspaces = np.zeros((n_samples, most, 4))
        for n, h in enumerate(halfspaces):
            self._halfspaces[n, :len(h)] = h
        self._nhalf = np.array([len(h) for h in halfspaces], dtype=np.int64)
        self._slot = _Slot(self._controller, self._controller._capacity(most))
        # the controller's compiled kinematics (it never steps: its tables are the planner's)
        tree = self._controller._tree
        if tree is None:  # a joint the compiled kinematics do not know: building them says which
            try:
                tree = kinematic_tree(robot.model, self._controller._frames, robot.feet_frames)
            except TreeError as error:
                raise PlanError(f"the compiled planner cannot plan for this robot: {error}") from None
        self._tree = tree
        bounds = reference._bounds
        self._bounds = np.full((n_samples - 1, nv), np.inf) if bounds is None else np.array(bounds)
        self.free_start = bool(free_start)
        capacity = n_samples - 1 + int(self.free_start)
        steps = corrections + 1
        n_feet = len(robot.feet_frames)
        nterms = len(self._slot.terms)
        self._window = np.array([0, n_samples - 1, 0], dtype=np.int64)
        self._terminal_kind = np.zeros(1, dtype=np.int64)
        self._terminal_ref = np.zeros(nq)
        self._terminal_weight = np.zeros(nv)
        self._terminal_multiplier = np.zeros(nv)
        self._shift = np.zeros(nq)
        self._terminal_value = np.zeros(1)
        self._controls = np.zeros((capacity, nv))
        self._follow = np.zeros(capacity, dtype=np.bool_)
        self._reference = np.zeros((capacity + 1, nq))
        self._q = np.zeros((capacity + 1, nq))
        self._own, self._ahead = np.zeros((capacity + 1, nv)), np.zeros((capacity + 1, nv))
        # a free start plans one more sample in front: its target is the first sample's own
        if self.free_start:
            self._targets = np.vstack([self.targets[:1], self.targets])
            self._halfspaces = np.concatenate([self._halfspaces[:1], self._halfspaces])
            self._nhalf = np.concatenate([self._nhalf[:1], self._nhalf])
            self._bounds = np.vstack([np.full((1, nv), np.inf), self._bounds])
            self._window[1:] = (capacity, 1)
        else:
            self._targets = np.array(self.targets)
        fields: dict[str, Any] = dict(
            kin=self._tree.record, slot=self._slot.record, corrections=int(corrections),
            targets=self._targets, halfspaces=self._halfspaces, nhalf=self._nhalf, bounds=self._bounds,
            velocity_weight=float(velocity_weight if reference._bounds is not None else 0.0),
            weights=self.weights, window=self._window,
            terminal_kind=self._terminal_kind, terminal_ref=self._terminal_ref,
            terminal_weight=self._terminal_weight, terminal_multiplier=self._terminal_multiplier,
            shift=self._shift, terminal_value=self._terminal_value,
            controls=self._controls, follow=self._follow, reference=self._reference,
            q=self._q, V=np.zeros(capacity + 1), terms=np.zeros((capacity + 1, nterms)),
            grad=np.zeros((capacity + 1, nv)), motion=np.zeros((capacity, nv)), kinetic=np.zeros(capacity),
            velocity=np.zeros(capacity), velocity_grad=np.zeros((capacity, nv)),
            sub_q=np.zeros((capacity, steps, nq)), sub_v=np.zeros((capacity, steps, nv)),
            sub_e=np.zeros((capacity, steps, m)), sub_J=np.zeros((capacity, steps, m, nv)),
            sub_L=np.zeros((capacity, steps, m, m)), sub_jac=np.zeros((capacity, steps, n_feet, 6, nv)),
            sub_damping=np.zeros((capacity, steps, 2)), sub_left=np.zeros((capacity, steps, m)),
            sub_right=np.zeros((capacity, steps, nv)), scratch=np.zeros((8, nv)), scratch_m=np.zeros((4, m)),
            work=np.zeros((lie.WORK, 3, 3)), work6=np.zeros((6, 6)), hess_work=np.zeros((4, 3, 6)),
            alphas=np.zeros((3, m)), betas=np.zeros((3, nv)), scales=np.zeros(3),
        )
        self._V, self._kinetic, self._velocity = fields["V"], fields["kinetic"], fields["velocity"]
        self._record = plan_records.new_plan(*(fields[name] for name, _ in plan_records.PLAN_FIELDS))
        self._q0 = reference.q0.copy()
        self._last_pass = -1
        _announce()

    # ------------------------------------------------------------------ sizes
    @property
    def horizon(self) -> int:
        """N: the steps of the current window (with a free start, its first step included)."""
        return int(self._window[1])

    @property
    def control_shape(self) -> tuple[int, int]:
        return (self.horizon, self.robot.nv)

    @property
    def q0(self) -> np.ndarray:
        return self._q0

    @property
    def first(self) -> int:
        """The trajectory sample the window starts at."""
        return int(self._window[0])

    def set_start(self, q0: np.ndarray) -> None:
        """The configuration the forward pass starts from (with a free start: the one its first
        step moves within the feet task's manifold)."""
        self._q0 = self.robot.check_configuration(q0, "q0").copy()

    def check_controls(self, controls: np.ndarray) -> np.ndarray:
        return check_controls(controls, self.control_shape)

    # ------------------------------------------------------------------ window and terminal
    def set_window(self, first: int, horizon: int, q0: np.ndarray) -> None:
        """Plan trajectory samples first .. first + horizon from *q0* (no free start)."""
        if self.free_start:
            raise InputError("a problem with a free start plans its whole trajectory")
        total = len(self.targets) - 1
        if isinstance(first, bool) or not isinstance(first, (int, np.integer)) or \
                isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or \
                not (0 <= first and 1 <= horizon and first + horizon <= total):
            raise InputError(f"window of {horizon!r} steps from sample {first!r}: need 0 <= first, "
                             f"1 <= horizon and first + horizon <= {total}")
        self._window[:] = (first, horizon, 0)
        self._q0 = self.robot.check_configuration(q0, "q0").copy()

    def set_terminal(self, kind: str, weights: np.ndarray | None = None, reference: np.ndarray | None = None,
                     multiplier: np.ndarray | None = None, shift: np.ndarray | None = None) -> None:
        """The terminal term (module doc): *kind* ``none``, ``fixed`` (a pull towards
        *reference*) or ``periodic`` (q_N = q_start + *shift*, with *multiplier*); *weights*
        (nv) the quadratic's diagonal."""
        kinds = {"none": plan_records.NONE, "fixed": plan_records.FIXED, "periodic": plan_records.PERIODIC}
        if kind not in kinds:
            raise InputError(f"terminal term {kind!r}; valid: {list(kinds)}")
        nv, nq = self.robot.nv, self.robot.nq

        def vector(value: np.ndarray | None, size: int, what: str) -> np.ndarray:
            v = np.zeros(size) if value is None else np.asarray(value, dtype=float)
            if v.shape != (size,) or not np.all(np.isfinite(v)):
                raise InputError(f"terminal {what} of shape {v.shape}: need {size} finite numbers")
            return v

        self._terminal_weight[:] = vector(weights, nv, "weights")
        self._terminal_multiplier[:] = vector(multiplier, nv, "multiplier")
        if kind == "fixed":
            if reference is None:
                raise InputError("a fixed terminal term needs its reference configuration")
            self._terminal_ref[:] = self.robot.check_configuration(reference, "terminal reference")
        self._shift[:] = vector(shift, nq, "shift")
        self._terminal_kind[0] = kinds[kind]

    def model_changed(self) -> None:
        """The robot model's inertias changed (a payload): read its masses and CoMs again."""
        model = self.robot.model
        self._tree.masses_changed(model)
        self._controller._lever[:] = model.inertias[1].lever  # the chassis-only CoM's lever (its tables)

    # ------------------------------------------------------------------ passes
    def _forward(self) -> CompiledRollout:
        self._q[0] = self._q0
        cost = float(compiled.forward(self._record))
        if self._last_pass < 0:
            _mark_compiled()
        pass_id = next(_passes)
        self._last_pass = pass_id
        n = self.horizon
        if not np.isfinite(cost):
            raise PlanError(f"the cost is not finite ({cost!r}): a configuration left the region where the "
                            "kinematics and penalties are defined")
        counted = int(self._window[2])  # a free start's first configuration is not part of the plan
        return CompiledRollout(self, self._controls[:n].copy(), self._q[counted:n + 1].copy(), cost,
                               float(self._terminal_value[0]), pass_id)

    def rollout(self, controls: np.ndarray) -> CompiledRollout:
        """The forward pass for *controls* (N, nv)."""
        u = self.check_controls(controls)
        n = self.horizon
        self._controls[:n] = u
        self._follow[:n] = False
        return self._forward()

    def rollout_following(self, configurations: np.ndarray, steps: np.ndarray | None = None,
                          controls: np.ndarray | None = None) -> CompiledRollout:
        """A forward pass whose controls steer towards *configurations* (N + 1, nq), u_n =
        W (q*_{n+1} (-) q_n) (:meth:`PlanProblem.rollout_following`); with *steps* (N bools)
        only those steps follow, the others take *controls*."""
        n = self.horizon
        target = np.asarray(configurations, dtype=float)
        if target.shape != (n + 1, self.robot.nq) or not np.all(np.isfinite(target)):
            raise InputError(f"configurations to follow of shape {target.shape}: need finite "
                             f"({n + 1}, {self.robot.nq})")
        self._reference[:n + 1] = target
        if steps is None:
            self._follow[:n] = True
        else:
            self._follow[:n] = np.asarray(steps, dtype=bool)
            self._controls[:n] = self.check_controls(np.zeros((n, self.robot.nv)) if controls is None
                                                     else controls)
        return self._forward()

    def gradient(self, rollout: CompiledRollout, adjoint: str = "exact") -> np.ndarray:
        """dC/du (N, nv) at *rollout* by the exact adjoint, or eq. 6's direction (``paper``)."""
        if adjoint not in ("exact", "paper"):
            raise InputError(f"adjoint {adjoint!r}; valid: ['exact', 'paper']")
        if rollout.pass_id != self._last_pass:  # another pass overwrote what the backward pass reads
            self.rollout(rollout.controls)
        n = self.horizon
        grad = np.zeros((n, self.robot.nv))
        if adjoint == "exact":
            compiled.backward(self._record, self._own, self._ahead, grad)
        else:
            compiled.paper_backward(self._record, grad)
        return grad

    def evaluate(self, controls: np.ndarray) -> tuple[float, np.ndarray]:
        """(C(u), dC/du) by one forward and one exact backward pass."""
        rollout = self.rollout(controls)
        return rollout.cost, self.gradient(rollout)

    def cost(self, controls: np.ndarray) -> float:
        return self.rollout(controls).cost

    def cost_of_configurations(self, configurations: np.ndarray) -> CostBreakdown:
        """The reference's cost of any q_0 .. q_N of the whole trajectory."""
        return self.reference.cost_of_configurations(configurations)

    def sample_costs(self) -> np.ndarray:
        """V_n plus the stage terms of the step reaching it, for each sample of the last pass."""
        n = self.horizon
        out = self._V[:n + 1].copy()
        out[1:] += self._kinetic[:n] + self._velocity[:n]
        return out


def _announce() -> None:
    """Say on stderr, once per process, that the planner's kernel is being compiled."""
    global _announced
    if not _announced and not _READY.exists():
        _announced = True
        print("redundo: compiling the planner for this machine (once, about a minute; cached in "
              f"{kernel.CACHE_DIR})", file=sys.stderr, flush=True)


def _mark_compiled() -> None:
    if not _READY.exists():
        try:
            _READY.parent.mkdir(parents=True, exist_ok=True)
            _READY.touch()
        except OSError:  # a read-only cache: numba falls back to its own locations
            pass
