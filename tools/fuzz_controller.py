#!/usr/bin/env python3
"""A seeded fuzz of the on-line controller: random, hostile and far-away inputs.

    python tools/fuzz_controller.py                          # 10^5 steps per robot
    nice -n 19 python tools/fuzz_controller.py --steps 1000000 --json fuzz.json   # the long run

Per robot (the paper's biped and Solo-12 by default) it runs episodes until ``--steps``
steps are made, on two :class:`redundo.law.controller.Controller` (solvers ``qp`` and
``law``, in turn) kept from episode to episode: each episode resets one at a configuration
of one of :data:`CONFIGURATIONS` and steps it 1 to 60 times towards targets of one of
:data:`TARGETS`, changing target now and then. One episode in :data:`LOG_EVERY` records
its steps as a run does (:class:`redundo.simulation.recorder.Recorder`; a non-finite value
stops it, as it stops a run) and writes its run log, which must read back whole with
finite values. One in :data:`FRESH_EVERY` checks that ``reset`` forgets everything: after
all the episodes before, the kept controller steps from the stance exactly as a new one.

It counts, and reports: the steps and their statuses, every exception (each must be a
:class:`redundo.errors.RedundoError`: the others are listed with their tracebacks), every
NaN or inf in a step's q, dq or q_next or in the controller's q, the run logs written and
read back, the fresh-start checks, and the largest time of one ``step`` call [s] with what
it was given: its wall-clock time (which holds the waits of a loaded machine) and the most
CPU time one call took. The exit status is 1 when anything but RedundoErrors was raised, a
non-finite value was seen, a run log did not read back or a reset controller differed from
a new one. The test suite runs the same fuzz, 10^5 steps per robot
(tests/test_hostile_fuzz.py).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import traceback
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from redundo.errors import RedundoError  # noqa: E402
from redundo.io import runlog  # noqa: E402
from redundo.law.controller import Controller  # noqa: E402
from redundo.law.parameters import StepStatus, Target  # noqa: E402
from redundo.model.robot import URDF_DIR, Robot, load_robot  # noqa: E402
from redundo.objective.support import Interval, Polygon, SupportRegion  # noqa: E402
from redundo.scenarios.step_prep import step_prep_problem  # noqa: E402
from redundo.simulation.recorder import Recorder, RunStopped, Sample  # noqa: E402

ROBOTS = {"biped": None, "solo12": URDF_DIR / "solo12.toml"}
"""robot name -> spec (None: the default biped)."""
CONFIGURATIONS = ("stance", "sectors", "beyond", "far", "drift", "bad_unit", "non_finite", "non_numeric",
                  "shape")
TARGETS = ("stance", "near", "far", "very_far", "support", "non_finite", "size")
LOG_EVERY = 10
"""one episode in LOG_EVERY writes its run log and reads it back."""
FRESH_EVERY = 100
"""one episode in FRESH_EVERY compares the kept controller, reset, with a new one."""


@dataclass
class Report:
    """What a fuzz of one robot saw."""

    robot: str
    seed: int
    steps: int = 0
    episodes: int = 0
    statuses: Counter[str] = field(default_factory=Counter)
    refused: Counter[str] = field(default_factory=Counter)
    """RedundoError class name -> how many times (a refused reset, target or step)."""
    unexpected: list[str] = field(default_factory=list)
    """tracebacks of every exception that is not a RedundoError."""
    non_finite: list[str] = field(default_factory=list)
    """where a NaN or inf was seen in q, dq or q_next."""
    logs_written: int = 0
    logs_stopped: int = 0
    """run logs of episodes a non-finite value stopped (the steps before it written)."""
    log_failures: list[str] = field(default_factory=list)
    fresh_checks: int = 0
    poisoned: list[str] = field(default_factory=list)
    """fresh-start checks where the reset controller stepped otherwise than a new one."""
    largest_step: float = 0.0
    """[s] the longest single step() call (wall clock: on a loaded machine it holds the waits)."""
    largest_step_case: str = ""
    largest_step_cpu: float = 0.0
    """[s] the most CPU time one step() call took (this process's, all threads)."""
    largest_step_cpu_case: str = ""
    first_step_cpu: float = 0.0
    """[s] the CPU time of the run's first step() call (it may compile the kernel)."""
    largest_later_step_cpu: float = 0.0
    """[s] the most CPU time one step() call took after the first."""
    largest_later_step_cpu_case: str = ""
    configurations: Counter[str] = field(default_factory=Counter)
    targets: Counter[str] = field(default_factory=Counter)
    seconds: float = 0.0

    @property
    def handled(self) -> bool:
        return not (self.unexpected or self.non_finite or self.log_failures or self.poisoned)

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        for key in ("statuses", "refused", "configurations", "targets"):
            out[key] = dict(getattr(self, key))
        out["handled"] = self.handled
        return out


class _Draw:
    """The fuzz's inputs for one robot, from a seeded generator."""

    def __init__(self, robot: Robot, rng: np.random.Generator):
        self.robot, self.rng = robot, rng
        problem = step_prep_problem(robot)
        self.q0, self.target = problem.q0, problem.target
        self.lower, self.upper = robot.joint_lower, robot.joint_upper

    def magnitude(self) -> float:
        """10^k, k uniform in [1, 300]: from 10 m to 1e300."""
        return float(10.0 ** self.rng.uniform(1.0, 300.0))

    def configuration(self, kind: str) -> Any:
        robot, rng = self.robot, self.rng
        q = self.q0.copy()
        actuated = robot.actuated_q
        width = self.upper - self.lower
        if kind == "sectors":
            q[actuated] = rng.uniform(self.lower, self.upper)
            q[:3] += rng.normal(0.0, 0.1, 3)
        elif kind == "beyond":
            q[actuated] = rng.uniform(self.lower - width, self.upper + width)
            q[:3] += rng.normal(0.0, 10.0, 3)
        elif kind == "far":
            q[int(rng.integers(0, 3))] = self.magnitude() * rng.choice([-1.0, 1.0])
        for _, start, size in robot.unit_blocks:
            if kind in ("beyond", "far"):
                unit = rng.normal(size=size)
                q[start:start + size] = unit / np.linalg.norm(unit)
            elif kind == "drift":  # accepted: normalised within the tolerance
                q[start:start + size] *= 1.0 + rng.uniform(-1e-3, 1e-3) * 10.0 ** -rng.uniform(0, 6)
            elif kind == "bad_unit":
                q[start:start + size] *= rng.choice([0.0, 1.01, 5.0, -3.0, 1e300])
        if kind == "bad_unit" and not robot.unit_blocks:
            q[int(rng.integers(0, len(q)))] = 1e300  # a planar robot has no unit part: far instead
        if kind == "non_finite":
            q[int(rng.integers(0, len(q)))] = rng.choice([np.nan, np.inf, -np.inf])
        elif kind == "non_numeric":
            values: list[Any] = list(q)
            values[int(rng.integers(0, len(values)))] = rng.choice(["x", "1.0", None, b"\x00", {"q": 1}])
            return values
        elif kind == "shape":
            return np.zeros(int(rng.choice([0, len(q) - 1, len(q) + 1])))
        return q

    def support(self) -> SupportRegion:
        rng = self.rng
        scale = float(10.0 ** rng.uniform(-12, 6))
        centre = rng.normal(0.0, 1.0, 2) * float(10.0 ** rng.uniform(-3, 3))
        if isinstance(self.target.support, Interval):
            return Interval(float(centre[0] - scale), float(centre[0] + scale))
        points = centre + scale * rng.normal(size=(int(rng.integers(1, 6)), 2))
        return Polygon(points)

    def target_of(self, kind: str) -> Target:
        rng, base = self.rng, self.target
        task = np.array(base.task)
        if kind == "near":
            task += rng.normal(0.0, 0.05, task.shape)
        elif kind == "far":
            direction = rng.normal(size=task.shape)
            task += 10.0 * direction / np.linalg.norm(direction)
        elif kind == "very_far":
            task[int(rng.integers(0, len(task)))] += self.magnitude() * rng.choice([-1.0, 1.0])
        elif kind == "non_finite":
            task[int(rng.integers(0, len(task)))] = np.nan
        elif kind == "size":
            task = np.zeros(len(task) + int(rng.choice([-1, 1])))
        return Target(task, self.support() if kind == "support" else base.support)


def _finite(*arrays: np.ndarray) -> bool:
    return all(bool(np.all(np.isfinite(a))) for a in arrays)


def _check_log(path: Path) -> str | None:
    """None if the run log at *path* reads back with every number finite, else why not."""
    log = runlog.read(path)
    text = path.read_text()
    document = json.loads(text)  # the strict reader: no NaN or Infinity literals pass
    stack: list[Any] = [document]
    while stack:
        value = stack.pop()
        if isinstance(value, float) and not math.isfinite(value):
            return f"{path.name}: a non-finite number"
        if isinstance(value, dict):
            stack.extend(value.values())
        elif isinstance(value, list):
            stack.extend(value)
    for step in log.steps:
        if not _finite(np.asarray(step["q"], dtype=float)):
            return f"{path.name}: step {step['k']} has a non-finite q"
    return None


def fuzz(robot_name: str, steps: int, seed: int = 0, log_every: int = LOG_EVERY,
         progress: Callable[[Report], None] | None = None) -> Report:
    """Fuzz the controller of *robot_name* (a key of :data:`ROBOTS`) for *steps* steps."""
    robot = load_robot(spec=ROBOTS[robot_name])
    rng = np.random.default_rng(seed)
    draw = _Draw(robot, rng)
    report = Report(robot_name, seed)
    controllers = {solver: Controller(robot, solver=solver) for solver in ("qp", "law")}
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="redundo-fuzz-") as folder:
        while report.steps < steps:
            solver = ("qp", "law")[report.episodes % 2]
            if report.episodes % FRESH_EVERY == FRESH_EVERY - 1:
                _fresh_check(robot, draw, controllers[solver], report)
            _episode(robot, draw, controllers[solver], report, Path(folder),
                     record=report.episodes % log_every == 0)
            report.episodes += 1
            if progress is not None and report.episodes % 1000 == 0:
                progress(report)
    report.seconds = time.perf_counter() - start
    return report


def _fresh_check(robot: Robot, draw: _Draw, controller: Controller, report: Report) -> None:
    """The kept controller, reset at the stance, steps exactly as a new one (10 steps)."""
    new = Controller(robot, solver=controller.solver)
    for c in (controller, new):
        c.reset(draw.q0)
    report.fresh_checks += 1
    for n in range(10):
        ours, theirs = controller.step(draw.target), new.step(draw.target)
        if ours.status != theirs.status or not np.array_equal(ours.q_next, theirs.q_next):
            report.poisoned.append(f"episode {report.episodes} ({controller.solver}): step {n} after reset: "
                                   f"{ours.status} vs {theirs.status} for a new controller")
            return


def _episode(robot: Robot, draw: _Draw, controller: Controller, report: Report, folder: Path,
             record: bool) -> None:
    rng = draw.rng
    solver = controller.solver
    kind = str(rng.choice(CONFIGURATIONS))
    report.configurations[kind] += 1
    recorder = Recorder(controller.terms) if record else None
    where = f"episode {report.episodes} ({solver}, q {kind})"
    try:
        controller.reset(draw.configuration(kind))
    except RedundoError as exc:
        report.refused[type(exc).__name__] += 1
        return
    except Exception:  # noqa: BLE001 - the point of the fuzz: count what is not a RedundoError
        report.unexpected.append(f"{where}: reset\n{traceback.format_exc()}")
        return
    if not _finite(controller.q):
        report.non_finite.append(f"{where}: q after reset")
    target: Target | None = None
    target_kind = ""
    stopped = False
    for n in range(int(rng.integers(1, 61))):
        if target is None or rng.random() < 0.2:
            target_kind = str(rng.choice(TARGETS))
            report.targets[target_kind] += 1
            try:
                target = draw.target_of(target_kind)
            except RedundoError as exc:
                report.refused[type(exc).__name__] += 1
                target = None
                continue
            except Exception:  # noqa: BLE001
                report.unexpected.append(f"{where}: target {target_kind}\n{traceback.format_exc()}")
                return
        case = f"{where}, step {n}, target {target_kind}"
        try:
            before = controller.readout(target) if recorder is not None and not stopped else None
            t0, c0 = time.perf_counter(), time.process_time()
            step = controller.step(target)
            elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
        except RedundoError as exc:
            report.refused[type(exc).__name__] += 1
            target = None
            continue
        except Exception:  # noqa: BLE001
            report.unexpected.append(f"{case}\n{traceback.format_exc()}")
            return
        report.steps += 1
        report.statuses[str(step.status)] += 1
        if elapsed > report.largest_step:
            report.largest_step, report.largest_step_case = elapsed, case
        if cpu > report.largest_step_cpu:
            report.largest_step_cpu, report.largest_step_cpu_case = cpu, case
        if report.steps == 1:
            report.first_step_cpu = cpu
        elif cpu > report.largest_later_step_cpu:
            report.largest_later_step_cpu, report.largest_later_step_cpu_case = cpu, case
        if not isinstance(step.status, StepStatus):
            report.unexpected.append(f"{case}: status {step.status!r}")
        if not _finite(step.q, step.dq, step.q_next, controller.q):
            report.non_finite.append(case)
        if recorder is not None and before is not None:
            try:
                recorder.record(n, Sample(0, 0.0, "fuzz"), target, before, step)
            except RunStopped:
                stopped = True
    if recorder is not None:
        _write_log(recorder, robot, report, folder, stopped, where)


def _write_log(recorder: Recorder, robot: Robot, report: Report, folder: Path, stopped: bool,
               where: str) -> None:
    """The episode's run log (the steps before a non-finite value, if one stopped it)."""
    if recorder.steps_run == 0:
        return
    path = folder / f"episode-{report.episodes}.json"
    header = {"robot": robot.model.name, "nq": robot.nq, "nv": robot.nv, "scenario": "fuzz",
              "complete": not stopped}
    try:
        runlog.write(path, recorder.log(header))
        report.logs_written += 1
        report.logs_stopped += int(stopped)
        problem = _check_log(path)
    except RedundoError as exc:
        problem = f"{type(exc).__name__}: {exc}"
    except Exception:  # noqa: BLE001
        problem = traceback.format_exc()
    if problem is not None:
        report.log_failures.append(f"{where}: {problem}")
    path.unlink(missing_ok=True)


def summary(report: Report) -> str:
    lines = [f"{report.robot} (seed {report.seed}): {report.steps} steps in {report.episodes} episodes, "
             f"{report.seconds:.1f} s",
             "  statuses: " + ", ".join(f"{k} {v}" for k, v in sorted(report.statuses.items())),
             "  refused (RedundoError): " + (", ".join(f"{k} {v}" for k, v in sorted(report.refused.items()))
                                             or "none"),
             f"  not RedundoError: {len(report.unexpected)}; NaN/inf in q: {len(report.non_finite)}; "
             f"run logs "
             f"{report.logs_written} written ({report.logs_stopped} stopped at a non-finite value), "
             f"{len(report.log_failures)} unreadable; reset = new controller in "
             f"{report.fresh_checks - len(report.poisoned)} of {report.fresh_checks} checks",
             f"  largest step: {report.largest_step * 1e3:.2f} ms wall clock ({report.largest_step_case}); "
             f"{report.largest_step_cpu * 1e3:.2f} ms of CPU ({report.largest_step_cpu_case})",
             f"  first step {report.first_step_cpu * 1e3:.2f} ms of CPU (it may compile the kernel); "
             f"after it, largest {report.largest_later_step_cpu * 1e3:.2f} ms of CPU "
             f"({report.largest_later_step_cpu_case})"]
    for text in (report.unexpected + report.non_finite + report.log_failures + report.poisoned)[:5]:
        lines.append("  ! " + text.replace("\n", "\n    "))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    parser.add_argument("--steps", type=int, default=100_000, help="steps per robot (default 10^5)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robots", default=",".join(ROBOTS), help=f"comma-separated, of {list(ROBOTS)}")
    parser.add_argument("--json", type=Path, default=None, help="write the reports here")
    args = parser.parse_args(argv)
    names = [n for n in args.robots.split(",") if n]
    unknown = [n for n in names if n not in ROBOTS]
    if unknown or args.steps < 1:
        parser.error(f"robots {unknown}: valid {list(ROBOTS)}" if unknown else "--steps must be >= 1")
    reports = []
    for name in names:
        def progress(r: Report) -> None:
            print(f"  {r.robot}: {r.steps} steps, largest {r.largest_step * 1e3:.1f} ms", flush=True)

        report = fuzz(name, args.steps, args.seed, progress=progress)
        print(summary(report), flush=True)
        reports.append(report)
    if args.json is not None:
        runlog.write_json_atomic(args.json, {"reports": [r.to_dict() for r in reports]})
        print(f"wrote {args.json}")
    return 0 if all(r.handled for r in reports) else 1


if __name__ == "__main__":
    sys.exit(main())
