"""Solvers of the discrete problem: the paper's gradient method and L-BFGS (scipy).

**Gradient method** (:func:`gradient_method`), the forward-backward iteration of
section 2: forward pass for q, backward pass for the adjoint (``exact`` or ``paper``,
:mod:`redundo.planner.adjoint`), then a step u <- u - alpha g with a backtracking
(Armijo) line search on the true cost,

    C(u - alpha g) <= C(u) - c alpha |g|^2,   c = ``armijo``,

alpha halved until it holds (at most ``max_backtracks`` times) and doubled after each
accepted step. Only decreasing steps are accepted, so the cost never increases.

**L-BFGS** (:func:`lbfgs`): scipy's L-BFGS-B without bounds on the same cost and the
exact gradient, ``memory`` correction pairs.

**Stopping** (both; the result's ``status``):

- ``converged``: |g|_inf <= ``gtol``, or the cost fell by less than ``ftol`` x max(1, |C|)
  over the last ``patience`` iterations (gradient method) / one iteration (L-BFGS);
- ``iterations``: ``iterations`` done;
- ``line_search_failed``: no step along -g decreased the cost (with the paper's adjoint,
  -g stops being a descent direction near its fixed point);
- ``target_reached``: the cost went below ``target`` (to compare solvers at equal cost);
- ``interrupted``: Ctrl-C (KeyboardInterrupt): the best plan so far is returned, whole. Also
  when the signal arrived but its KeyboardInterrupt was swallowed (a library's ``__del__`` or
  C callback): each iteration (gradient method) and evaluation (L-BFGS) first asks
  :func:`redundo.signals.received`.

Each counts its forward passes (cost only, or cost then gradient) and backward passes;
an L-BFGS evaluation is one of each. Both take any :class:`Problem`: the compiled one
(:class:`redundo.planner.compiled.CompiledProblem`, what plans run on) or the reference
(:class:`redundo.planner.problem.PlanProblem`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from .. import signals
from ..errors import InputError
from .adjoint import ADJOINTS
from .errors import PlanError
from .names import METHODS
from .problem import CostBreakdown

__all__ = ["SolverParameters", "PlanResult", "gradient_method", "lbfgs", "solve", "METHODS", "Progress",
           "Problem", "Pass"]


Progress = Callable[[int, float, float], None]
"""Called with (iteration, cost, |g|_inf) before the first iteration (0) and after each."""


class Pass(Protocol):
    """A forward pass: its controls, configurations, cost and (reference) breakdown."""

    @property
    def controls(self) -> np.ndarray: ...
    @property
    def configurations(self) -> np.ndarray: ...
    @property
    def cost(self) -> float: ...
    @property
    def breakdown(self) -> CostBreakdown: ...


class Problem(Protocol):
    """What a solver needs of a problem."""

    @property
    def control_shape(self) -> tuple[int, int]: ...
    def rollout(self, controls: np.ndarray) -> Any: ...
    def gradient(self, rollout: Any, adjoint: str = "exact") -> np.ndarray: ...


@dataclass(frozen=True)
class SolverParameters:
    """Stopping and line-search parameters (see the module doc)."""

    iterations: int = 200
    gtol: float = 1e-6
    """on |dC/du|_inf [cost per unit of u]."""
    ftol: float = 1e-10
    patience: int = 5
    armijo: float = 1e-4
    max_backtracks: int = 40
    initial_step: float = 0.01
    """the gradient method's first step moves no control coordinate more than this."""
    memory: int = 20
    """L-BFGS correction pairs."""
    target: float | None = None

    def __post_init__(self) -> None:
        if isinstance(self.iterations, bool) or not isinstance(self.iterations, int) or self.iterations < 1:
            raise InputError(f"iterations = {self.iterations!r}: must be an integer >= 1")
        for name in ("gtol", "ftol"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise InputError(f"solver parameter {name} = {value!r}: must be a finite number >= 0")
        for name in ("patience", "max_backtracks", "memory"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise InputError(f"solver parameter {name} = {value!r}: must be an integer >= 1")
        if not 0 < self.armijo < 1:
            raise InputError(f"solver parameter armijo = {self.armijo!r}: must be in (0, 1)")
        if not (math.isfinite(self.initial_step) and self.initial_step > 0):
            raise InputError(f"solver parameter initial_step = {self.initial_step!r}: must be > 0")
        if self.target is not None and not math.isfinite(self.target):
            raise InputError(f"solver parameter target = {self.target!r}: must be finite")


@dataclass
class PlanResult:
    """What a solver gives: the best controls, their forward pass, and how it went."""

    method: str
    adjoint: str
    controls: np.ndarray
    rollout: Any
    """the best controls' forward pass (a :class:`Pass`)."""
    cost_history: list[float]
    """the cost before the first iteration, then after each."""
    status: str
    iterations: int
    forward_passes: int
    backward_passes: int
    seconds: float
    gradient_norm: float
    """|dC/du|_inf at the result (by the adjoint used)."""
    message: str = ""
    times: list[float] = field(default_factory=list)
    """seconds since the start at each entry of cost_history."""

    @property
    def cost(self) -> float:
        return self.rollout.cost


def _check_adjoint(adjoint: str) -> None:
    if adjoint not in ADJOINTS:
        raise InputError(f"adjoint {adjoint!r}; valid: {sorted(ADJOINTS)}")


def gradient_method(problem: Problem, controls: np.ndarray, *, adjoint: str = "exact",
                    parameters: SolverParameters | None = None,
                    progress: Progress | None = None) -> PlanResult:
    """The forward-backward gradient method (see the module doc), from *controls*."""
    _check_adjoint(adjoint)
    p = parameters or SolverParameters()
    start = time.perf_counter()
    forward = backward = 0
    rollout = problem.rollout(controls)
    forward += 1
    history, times = [rollout.cost], [0.0]
    grad = problem.gradient(rollout, adjoint)
    backward += 1
    u = rollout.controls
    gnorm = float(np.max(np.abs(grad)))
    largest = gnorm
    alpha = p.initial_step / largest if largest > 0 else 0.0
    status, message, iteration = "iterations", "", 0
    if progress is not None:
        progress(0, rollout.cost, gnorm)
    try:
        if gnorm <= p.gtol:
            status = "converged"
            message = f"|g|_inf = {gnorm:.3g} <= gtol at the start"
        while status == "iterations" and iteration < p.iterations:
            signals.raise_if_received()
            if p.target is not None and rollout.cost <= p.target:
                status, message = "target_reached", f"cost {rollout.cost:.10g} <= target {p.target:.10g}"
                break
            slope = float(np.sum(grad * grad))
            for _ in range(p.max_backtracks + 1):
                trial_u = u - alpha * grad
                try:
                    trial = problem.rollout(trial_u)
                    forward += 1
                    accepted = trial.cost <= rollout.cost - p.armijo * alpha * slope
                except PlanError:
                    forward += 1
                    accepted = False
                if accepted:
                    break
                alpha *= 0.5
            else:
                status = "line_search_failed"
                message = (f"no step along -g decreased the cost after {p.max_backtracks} halvings "
                           f"(|g|_inf = {gnorm:.3g})")
                break
            iteration += 1
            u, rollout = trial.controls, trial
            history.append(rollout.cost)  # before the gradient: an interrupt there keeps both in step
            times.append(time.perf_counter() - start)
            grad = problem.gradient(rollout, adjoint)
            backward += 1
            gnorm = float(np.max(np.abs(grad)))
            alpha *= 2.0
            if progress is not None:
                progress(iteration, rollout.cost, gnorm)
            if gnorm <= p.gtol:
                status, message = "converged", f"|g|_inf = {gnorm:.3g} <= gtol = {p.gtol:g}"
            elif len(history) > p.patience and (history[-1 - p.patience] - history[-1]
                                                <= p.ftol * max(1.0, abs(history[-1]))):
                status = "converged"
                message = f"cost fell by <= ftol x |C| over the last {p.patience} iterations"
        if status == "iterations" and p.target is not None and rollout.cost <= p.target:
            status = "target_reached"
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted after iteration {iteration}"
    return PlanResult("gradient", adjoint, rollout.controls, rollout, history, status, iteration, forward,
                      backward, time.perf_counter() - start, gnorm, message, times)


@dataclass
class _LbfgsState:
    """What the L-BFGS callbacks share: counts, the best evaluation, the history."""

    best: Any
    best_gradient: np.ndarray | None = None
    forward: int = 1
    backward: int = 0
    iteration: int = 0
    status: str = "iterations"
    message: str = ""
    history: list[float] = field(default_factory=list)
    times: list[float] = field(default_factory=list)


def lbfgs(problem: Problem, controls: np.ndarray, *, parameters: SolverParameters | None = None,
          progress: Progress | None = None) -> PlanResult:
    """scipy's L-BFGS-B (no bounds) on C with the exact gradient, from *controls*."""
    from scipy.optimize import minimize

    p = parameters or SolverParameters()
    start = time.perf_counter()
    first = problem.rollout(controls)
    shape = problem.control_shape
    run = _LbfgsState(first, history=[first.cost], times=[0.0])
    if progress is not None:
        progress(0, first.cost, math.nan)

    def evaluate(x: np.ndarray) -> tuple[float, np.ndarray]:
        signals.raise_if_received()
        run.forward += 1
        try:
            rollout = problem.rollout(x.reshape(shape))
        except PlanError:
            return math.inf, np.zeros_like(x)
        grad = problem.gradient(rollout)
        run.backward += 1
        if rollout.cost <= run.best.cost:
            run.best, run.best_gradient = rollout, grad
        return rollout.cost, grad.reshape(-1)

    def callback(intermediate_result: Any) -> None:
        cost = float(intermediate_result.fun)
        run.iteration += 1
        run.history.append(cost)
        run.times.append(time.perf_counter() - start)
        grad = run.best_gradient
        gnorm = float(np.max(np.abs(grad))) if grad is not None else math.nan
        if progress is not None:
            progress(run.iteration, cost, gnorm)
        if p.target is not None and cost <= p.target:
            run.status, run.message = "target_reached", f"cost {cost:.10g} <= target {p.target:.10g}"
            raise StopIteration
        if run.history[-2] - run.history[-1] <= p.ftol * max(1.0, abs(run.history[-1])):
            run.status, run.message = "converged", "cost fell by <= ftol x |C| in one iteration"
            raise StopIteration

    try:
        outcome = minimize(evaluate, first.controls.reshape(-1), jac=True, method="L-BFGS-B",
                           callback=callback,
                           options={"maxiter": p.iterations, "maxcor": p.memory, "gtol": p.gtol,
                                    "ftol": 0.0, "maxls": p.max_backtracks, "maxfun": 100 * p.iterations})
        if run.status == "iterations":
            text = str(outcome.message)
            upper = text.upper()
            if "PROJ" in upper or "GRADIENT" in upper:
                run.status = "converged"
            elif "ABNORMAL" in upper or "LINE SEARCH" in upper:
                run.status = "line_search_failed"
            run.message = text
    except KeyboardInterrupt:
        run.status, run.message = "interrupted", f"interrupted after iteration {run.iteration}"
    grad = run.best_gradient if run.best_gradient is not None else problem.gradient(run.best)
    return PlanResult("lbfgs", "exact", run.best.controls, run.best, run.history, run.status, run.iteration,
                      run.forward, run.backward, time.perf_counter() - start, float(np.max(np.abs(grad))),
                      run.message, run.times)


def solve(problem: Problem, controls: np.ndarray, *, method: str = "lbfgs", adjoint: str = "exact",
          parameters: SolverParameters | None = None, progress: Progress | None = None) -> PlanResult:
    """Run *method* (``gradient`` or ``lbfgs``; L-BFGS takes the exact adjoint only)."""
    if method not in METHODS:
        raise InputError(f"method {method!r}; valid: {list(METHODS)}")
    _check_adjoint(adjoint)
    if method == "lbfgs":
        if adjoint != "exact":
            raise InputError(f"adjoint {adjoint!r} with method 'lbfgs': L-BFGS needs the true gradient "
                             "(adjoint 'exact'); the paper's adjoint goes with method 'gradient'")
        return lbfgs(problem, controls, parameters=parameters, progress=progress)
    return gradient_method(problem, controls, adjoint=adjoint, parameters=parameters, progress=progress)
