"""Receding-horizon planning: the off-line planner in real time (the paper's future work).

At each trajectory sample n, from the configuration q the on-line law has reached (the end
of sample n - 1), :class:`RecedingHorizon` plans the next N samples on the compiled
problem (:class:`~redundo.planner.compiled.CompiledProblem`, window n - 1 .. n - 1 + N),
warm-started from its previous plan shifted by one sample (the controls that follow its
configurations; its last sample from the periodic plan), with at most K iterations of
L-BFGS (its first step moving no control by more than :data:`FIRST_STEP`). When a
periodic plan of the gait is given (:mod:`redundo.planner.periodic`), the window's last
configuration is pulled towards the periodic plan's at that sample,

.. math::

    T = \\tfrac12\\,\\rho_T\\,|W^{1/2} (q_N \\ominus \\hat q^{\\,per}_{n-1+N})|^2,

its stand-in for the cost beyond the horizon. The plan's first sample q_hat_1 is what the
on-line law tracks during sample n (:mod:`redundo.objective.tracking`: V + 1/2 rho
|W^{1/2} (q (-) q_hat)|^2, in its null space): the law still imposes the feet task exactly,
keeps its hard bounds, and meets a disturbance by redundancy. Sample 0 (the settle from
the stance) tracks the configuration the law alone settles in.

**The horizon.** By default, what fits the tick budget: a tick is the plan and the law's
inner steps of the sample (with their log); the inner steps' time per sample is taken from
the on-line law's own run (:attr:`~redundo.planner.setup.OnlineRun.seconds` over its samples:
its preflight and final settle included, an upper estimate), a few plans are timed when the
planner is made (:meth:`RecedingHorizon.calibrate`), and N is the horizon whose plan takes
what the inner steps leave of ``tick_budget`` at that cost per sample (at least
``shortest``). Each tick's time is kept; :meth:`RecedingHorizon.record` is the run log
header's ``mpc``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..io.runlog import RunLog
from ..model.robot import Robot
from ..simulation.trajectory import Event
from .compiled import CompiledProblem
from .errors import PlanError
from .periodic import PeriodicPlan
from .setup import OnlineRun, PlanningSetup, run_online
from .tracking import DEFAULT_TRACKING_WEIGHT

__all__ = ["MpcParameters", "RecedingHorizon", "MpcRun", "run_mpc", "Lbfgs", "FIRST_STEP"]

FIRST_STEP = 0.01
"""the largest change of any control by a step taken without curvature information."""


@dataclass(frozen=True)
class MpcParameters:
    """The receding horizon's parameters (see the module doc)."""

    horizon: int | None = None
    """N, samples planned at each tick; None: what fits ``tick_budget``."""
    iterations: int = 5
    """K: L-BFGS iterations per tick at most."""
    tick_budget: float = 0.008
    """[s] the whole tick (its plan and the sample's inner steps) the default horizon is
    chosen for (module doc): a fifth under a 10 ms tick, for the machine's noise."""
    tracking_weight: float = DEFAULT_TRACKING_WEIGHT
    """rho of the law's pull towards the plan's first sample."""
    terminal_weight: float = 1000.0
    """rho_T of the pull of the window's end towards the periodic plan."""
    memory: int = 8
    """L-BFGS correction pairs."""
    shortest: int = 5
    longest: int = 400

    def __post_init__(self) -> None:
        def integer(name: str, value: Any, least: int) -> None:
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise InputError(f"mpc parameter {name} = {value!r}: must be an integer >= {least}")

        if self.horizon is not None:
            integer("horizon", self.horizon, 1)
        integer("iterations", self.iterations, 1)
        integer("memory", self.memory, 1)
        integer("shortest", self.shortest, 1)
        integer("longest", self.longest, self.shortest)
        for name in ("tick_budget", "tracking_weight"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InputError(f"mpc parameter {name} = {value!r}: must be a finite number > 0")
        value = self.terminal_weight
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or value < 0:
            raise InputError(f"mpc parameter terminal_weight = {value!r}: must be a finite number >= 0")


class Lbfgs:
    """The correction pairs of one tick's L-BFGS and its two-loop recursion. (Pairs kept
    from tick to tick, shifted with the window, made the closed loop worse: a pair of
    another window's controls, at other configurations, misleads more than it helps.)"""

    def __init__(self, memory: int):
        self.memory = memory
        self.pairs: list[tuple[np.ndarray, np.ndarray, float]] = []

    def add(self, s: np.ndarray, y: np.ndarray) -> None:
        sy = float(np.vdot(s, y))
        if sy > 1e-12 * math.sqrt(float(np.vdot(s, s)) * float(np.vdot(y, y))):
            self.pairs.append((s, y, 1.0 / sy))
            del self.pairs[:-self.memory]

    def direction(self, g: np.ndarray) -> np.ndarray:
        """-H g by the two-loop recursion."""
        q = g.copy()
        alphas = []
        for s, y, rho in reversed(self.pairs):
            alpha = rho * float(np.vdot(s, q))
            q -= alpha * y
            alphas.append(alpha)
        if self.pairs:
            s, y, rho = self.pairs[-1]
            q *= 1.0 / (rho * float(np.vdot(y, y)))
        for (s, y, rho), alpha in zip(self.pairs, reversed(alphas), strict=True):
            beta = rho * float(np.vdot(y, q))
            q += (alpha - beta) * s
        return -q


class RecedingHorizon:
    """The receding horizon of the module doc, on *setup*'s trajectory; *settled* is the
    configuration the law alone settles in at sample 0 (the start of every plan)."""

    def __init__(self, robot: Robot, setup: PlanningSetup, settled: np.ndarray,
                 periodic: PeriodicPlan | None = None, parameters: MpcParameters | None = None,
                 inner: float = 0.0):
        if isinstance(inner, bool) or not isinstance(inner, (int, float)) or not math.isfinite(inner) \
                or inner < 0:
            raise InputError(f"inner = {inner!r}: the inner steps' time per sample must be a finite number "
                             ">= 0 [s]")
        self.inner = float(inner)
        """[s] what a tick spends besides its plan, per sample (module doc)."""
        self.robot, self.setup, self.periodic = robot, setup, periodic
        self.parameters = p = parameters or MpcParameters()
        self.settled = robot.check_configuration(settled, "settled configuration").copy()
        self.problem = CompiledProblem(robot, setup.objective(robot), setup.targets(robot), setup.supports,
                                       self.settled, setup.law, 2, setup.trajectory.t)
        self.samples = len(setup.trajectory)
        self.calibration: dict[str, float] = {}
        self.ticks: list[float] = []
        """[s] per sample: its plan and the law's inner steps (from one plan to the next)."""
        self.plan_times: list[float] = []
        self.evaluations: list[int] = []
        self._called: float | None = None
        self._previous: tuple[int, np.ndarray] | None = None
        self._last_posture = self.settled
        self._periodic_valid = self._where_periodic_applies()
        self.horizon = p.horizon if p.horizon is not None else self.calibrate()

    def _where_periodic_applies(self) -> np.ndarray:
        """Per sample of this trajectory, whether the periodic plan describes it: within its
        steady cycles, and the same sample of the trajectory it was planned on (phase,
        contacts, feet and CoM region; a shorter gait ends where it has its final settle)."""
        valid = np.zeros(self.samples, dtype=bool)
        periodic = self.periodic
        if periodic is None:
            return valid
        from .periodic import same_region

        mine, theirs = self.setup.trajectory, periodic.setup.trajectory
        zero = np.zeros(3)
        for k in range(min(self.samples, len(theirs), periodic.cycle.last + 1)):
            valid[k] = (k >= periodic.cycle.first and mine.phase[k] == theirs.phase[k]
                        and mine.contacts[k] == theirs.contacts[k]
                        and bool(np.allclose(mine.positions[k], theirs.positions[k], atol=1e-12))
                        and same_region(self.setup.supports[k], periodic.setup.supports[k], zero))
        return valid

    def _periodic_at(self, sample: int) -> np.ndarray | None:
        if 0 <= sample < self.samples and self._periodic_valid[sample]:
            assert self.periodic is not None
            return self.periodic.configuration_at(sample)
        return None

    # ---------------------------------------------------------------- the horizon
    def calibrate(self, window: int = 30, ticks: int = 5) -> int:
        """The default horizon: time *ticks* plans of a *window*-sample horizon as a run makes
        them (K iterations each; the first from the settled configuration, each next one a
        sample on, from the last plan's next configuration, warm started from it), and take the
        N whose plan fits what the inner steps leave of the tick budget at that cost per sample.
        (Plans repeated from the settled configuration, with no warm start, stopped after 7
        evaluations on Solo-12's crawl where a run's ticks make 9 or 10: their cost per sample
        was 0.37 ms against 0.44-0.47 ms along the plan, and the default horizon's ticks then
        ran over the budget.)"""
        p = self.parameters
        n = min(window, self.samples - 1)
        saved, self.horizon = getattr(self, "horizon", n), n
        self._previous = None
        times = []
        q = self.settled
        for first in range(min(ticks + 1, self.samples - 1)):
            start = time.perf_counter()
            q = self.plan(first, q)[1]
            if first > 0:  # the first plan (compiled or loaded) has no warm start, unlike a run's ticks
                times.append((time.perf_counter() - start) / n)
        if not times:  # a trajectory of two samples: the one plan there is
            start = time.perf_counter()
            self.plan(0, self.settled)
            times.append((time.perf_counter() - start) / n)
        self._previous, self.horizon = None, saved
        self.evaluations.clear()
        per_sample = float(np.median(times))
        fits = int(max(p.tick_budget - self.inner, 0.0) / per_sample)
        self.calibration = {"per_sample_tick": per_sample, "budget": p.tick_budget, "inner": self.inner,
                            "fits": fits}
        return max(p.shortest, min(p.longest, fits, self.samples - 1))

    # ---------------------------------------------------------------- one tick
    def _warm_reference(self, first: int, steps: int, q: np.ndarray) -> np.ndarray:
        """What the warm start follows: the previous plan shifted by one sample, then the
        periodic plan (or the previous plan's last configuration) beyond it."""
        reference = np.empty((steps + 1, self.robot.nq))
        reference[0] = q
        previous = self._previous
        for k in range(1, steps + 1):
            sample = first + k
            value = None
            if previous is not None and previous[0] <= sample < previous[0] + len(previous[1]):
                value = previous[1][sample - previous[0]]
            else:
                value = self._periodic_at(sample)
            if value is None:
                value = reference[k - 1]
            reference[k] = value
        return reference

    def plan(self, first: int, q: np.ndarray) -> np.ndarray:
        """Plan samples first .. first + N from *q* (K iterations at most); the plan's
        configurations (N + 1, nq)."""
        p, problem = self.parameters, self.problem
        steps = min(self.horizon, self.samples - 1 - first)
        problem.set_window(first, steps, q)
        reference = self._periodic_at(first + steps)
        if reference is not None and p.terminal_weight > 0:
            problem.set_terminal("fixed", weights=p.terminal_weight * problem.weights, reference=reference)
        else:
            problem.set_terminal("none")
        best = problem.rollout_following(self._warm_reference(first, steps, q))
        u, cost = best.controls, best.cost
        g = problem.gradient(best)
        evaluations = 1
        lbfgs = Lbfgs(p.memory)
        for _ in range(p.iterations):
            d = lbfgs.direction(g)
            slope = float(np.sum(g * d))
            if not slope < 0:
                d, slope = -g, -float(np.sum(g * g))
            # without curvature pairs yet, a first step that moves no control by more than
            # FIRST_STEP (as the gradient method's); then backtracking by interpolation
            largest = float(np.max(np.abs(d)))
            alpha = 1.0 if lbfgs.pairs else min(1.0, FIRST_STEP / largest) if largest > 0 else 0.0
            accepted = None
            for _ in range(12):
                try:
                    trial = problem.rollout(u + alpha * d)
                    evaluations += 1
                    if trial.cost <= cost + 1e-4 * alpha * slope:
                        accepted = trial
                        break
                    excess = trial.cost - cost - slope * alpha
                    guess = -slope * alpha * alpha / (2.0 * excess) if excess > 0 else 0.5 * alpha
                    alpha = min(max(guess, 0.1 * alpha), 0.5 * alpha)
                except PlanError:
                    evaluations += 1
                    alpha *= 0.25
            if accepted is None:
                break
            g_new = problem.gradient(accepted)
            lbfgs.add(accepted.controls - u, g_new - g)
            best, u, cost, g = accepted, accepted.controls, accepted.cost, g_new
        self.evaluations.append(evaluations)
        self._previous = (first, best.configurations)
        return best.configurations

    def posture(self, n: int, q: np.ndarray) -> np.ndarray:
        """The posture the law tracks during sample *n* from *q* (the end of sample n - 1):
        the plan's first sample (see the module doc). The run loop's posture source."""
        now = time.perf_counter()
        if self._called is not None:
            self.ticks.append(now - self._called)
        self._called = now
        if n == 0:
            return self.settled
        if n >= self.samples:  # the settling after the trajectory: hold the last plan's end
            return self._last_posture
        self._last_posture = self.plan(n - 1, q)[1]
        self.plan_times.append(time.perf_counter() - now)
        return self._last_posture

    def record(self) -> dict[str, Any]:
        """The run log header's ``mpc``: per-tick times [s] and the parameters."""
        def stats(values: list[float], name: str) -> dict[str, float]:
            a = np.asarray(values) if values else np.zeros(1)
            return {f"{name}_median": float(np.median(a)), f"{name}_p99": float(np.percentile(a, 99)),
                    f"{name}_max": float(a.max())}

        ticks = self.ticks[1:]  # the first interval is sample 0's settle, not a tick
        return {"horizon": self.horizon, "iterations": self.parameters.iterations, "ticks": len(ticks),
                **stats(ticks, "tick"), **stats(self.plan_times, "plan"),
                "evaluations_median": float(np.median(self.evaluations)) if self.evaluations else 0.0,
                "periodic": self.periodic is not None, "calibration": self.calibration,
                "parameters": asdict(self.parameters)}


@dataclass(frozen=True, eq=False)
class MpcRun:
    """A closed-loop run: the log, its end-of-sample configurations, the planner."""

    log: RunLog
    configurations: np.ndarray
    planner: RecedingHorizon
    online: OnlineRun = field(repr=False)


def run_mpc(robot: Robot, setup: PlanningSetup, *, periodic: PeriodicPlan | None = None,
            parameters: MpcParameters | None = None, online: OnlineRun | None = None, solver: str = "qp",
            final_steps: int = 2000, events: Mapping[int, Event] | None = None,
            header: dict[str, Any] | None = None, entries: list[dict[str, Any]] | None = None,
            **run: Any) -> MpcRun:
    """The on-line law on *setup*'s trajectory tracking the receding horizon's plan at every
    sample (see the module doc); *online* is the law's own run (made here if not given: its
    settled configuration at sample 0 starts every plan). The log header's ``mpc`` has the
    per-tick times."""
    parameters = parameters or MpcParameters()
    online = online or run_online(robot, setup, solver=solver)
    inner = online.seconds / len(setup.trajectory) if math.isfinite(online.seconds) else 0.0
    planner = RecedingHorizon(robot, setup, online.configurations[0], periodic, parameters, inner)

    def seen_by_the_planner(event: Event) -> Event:
        def happen(model_owner: Robot) -> None:
            event(model_owner)
            planner.problem.model_changed()  # the planner's kinematics read the new masses too
        return happen

    planned_events = {n: seen_by_the_planner(e) for n, e in (events or {}).items()}
    closed = run_online(robot, setup, solver=solver, final_steps=final_steps, postures=planner.posture,
                        tracking_weight=parameters.tracking_weight, events=planned_events, header=header,
                        entries=entries, **run)
    closed.log.header["mpc"] = planner.record()
    return MpcRun(closed.log, closed.configurations, planner, online)
