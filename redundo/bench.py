"""Time of one on-line step: redundo against the floor and against Pink, side by side.

Everything is measured in one process and one run, on three robots (the paper's planar
biped, Solo-12 and TALOS's legs, each on its own step-prep problem: from the stance, the
CoM onto the support left when the last foot lifts, the feet held), so that the ratios
are meaningful on a shared, noisy machine; absolute figures are for this machine only.
Per robot:

- floor: the Pinocchio passes of each step of a recorded step-prep run
  (``redundo.model.state.pinocchio_passes``: joint Jacobians with forward kinematics, frame
  placements, the CoM Jacobian; then each foot's frame Jacobian) and a replay of that
  run's QPs through a reused, warm-started dense ProxSuite problem with the same
  settings (eps_abs, box bounds), back to back with no other work;
- redundo: the full on-line step (:meth:`redundo.law.controller.Controller.step`:
  kinematics, every penalty term of the paper, step control, QP with hard bounds at
  eps_abs = 1e-10) with each solver, ``qp`` and ``law`` (closed form), ``qp`` with
  ProxSuite forced at every step, and the reference implementation of the same law
  (:meth:`redundo.law.RedundancyLaw.step`, which builds a full KinematicState and
  PenaltyValue per step); where the controller's step goes, part by part;
- pink: Pink's closest configuration (``solve_ik`` + ``integrate``: the feet as hard equality
  rows, the same rows as redundo's feet task (:attr:`redundo.model.robot.Robot.task_rows`:
  positions, and a sole's orientation where the spec holds it), a CoM task towards the
  centre of the support region (x-y), a posture task, configuration limits) with daqp
  and proxqp, if ``pin-pink`` is installed (``pip install -e .[bench]``);
- and, on the biped only, redundo's step on variants with 3 to 8 links per leg.

**Rounds.** Each measurement is a run of *steps* steps from the stance. The run makes
*repeats* rounds; in each round every measurement of every robot runs once, in an order
turned by one each round, so that a burst of load on the machine falls on all of them
alike; a first round, not recorded, loads every cache. Each figure is the median and
quartiles of all its steps; each ratio is the median over the rounds of that round's ratio
of the two medians, with its range over the rounds beside it.

    redundo bench [--quick] [--json bench.json] [--markdown bench.json]
    python tools/bench.py [--quick] [--json bench.json]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .errors import InputError
from .io.documents import read_document
from .io.runlog import write_json_atomic
from .law.parameters import LawParameters, Target
from .law.reference import RedundancyLaw
from .model.biped import BipedParameters, write_biped
from .model.robot import URDF_DIR, Robot, load_robot
from .model.state import compute_state, pinocchio_passes
from .objective.objective import default_objective
from .objective.support import Interval, Polygon, SupportRegion

# The compiled law (and with it numba) is imported where a measure runs: building
# ``redundo``'s parser, which reads this module's options, loads neither.

FORMAT = 2
"""The version of ``--json``'s document (2: one entry per robot under ``robots``)."""

ROBOTS: dict[str, Path | None] = {"biped": None, "solo12": URDF_DIR / "solo12.toml",
                                  "talos_legs": URDF_DIR / "talos_legs.toml"}
"""The robots the benchmark knows: name -> spec (None: the default planar biped)."""

LABELS = {"biped": "biped", "solo12": "Solo-12", "talos_legs": "TALOS's legs"}

PINK_SOLVERS = ("daqp", "proxqp")

Series = dict[str, list[int]]
"""Samples of one run of a measurement [ns], by part (``"step"`` for a whole step)."""
Measure = Callable[[], Series]
"""One run of a measurement (its set-up untimed)."""


def _stats(samples_ns: list[int]) -> dict[str, float]:
    us = sorted(s / 1000.0 for s in samples_ns)
    q = statistics.quantiles(us, n=4) if len(us) > 1 else [us[0]] * 3
    return {"median_us": statistics.median(us), "p25_us": q[0], "p75_us": q[2], "n": len(us)}


def _problem(robot: Robot) -> tuple[np.ndarray, Target]:
    """step-prep's problem: from the stance, the CoM onto the feet left when the last lifts."""
    from .scenarios.step_prep import step_prep_problem

    problem = step_prep_problem(robot)
    return problem.q0, problem.target


def support_centre(support: SupportRegion) -> np.ndarray:
    """World (x, y) of a support region's centre [m]: an interval's middle (y = 0), the mean
    of a polygon's own vertices (its centroid for a triangle or a rectangle)."""
    if isinstance(support, Interval):
        return np.array([support.middle, 0.0])
    if isinstance(support, Polygon):
        return np.asarray(support.points, dtype=float).mean(axis=0)
    raise InputError(f"support region {support!r}: the benchmark takes an Interval or a Polygon")


def record(robot: Robot, steps: int) -> list[dict[str, Any]]:
    """The QPs ProxSuite solves along a step-prep run (shortcut off), with each q."""
    q0, target = _problem(robot)
    law = RedundancyLaw(robot, default_objective(robot), LawParameters(qp_shortcut=False), "qp")
    recorded: list[dict[str, Any]] = []
    law.qp_recorder = recorded.append
    state = compute_state(robot, q0)
    penalty = None
    for _ in range(steps):
        result = law.step(state, target, penalty)
        state, penalty = result.next_state, result.next_penalty
    law.qp_recorder = None
    return recorded


def floor_run(robot: Robot, recorded: list[dict[str, Any]]) -> Measure:
    """The floor: per recorded QP, the Pinocchio passes and the feet's frame Jacobians, then
    ProxSuite on that QP (a problem per equality count, reused and warm-started)."""
    import pinocchio as pin
    from proxsuite import proxqp

    from redundo.law.qp import configure_proxqp

    model, data, feet, frame_jacobian = robot.model, robot.data, robot.feet_frames, pin.getFrameJacobian
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def once() -> Series:
        kin, qp_times, total = [], [], []
        problems: dict[int, Any] = {}
        for rec in recorded:
            A = rec["A"]
            key = 0 if A is None else A.shape[0]
            t0 = time.perf_counter_ns()
            pinocchio_passes(robot, rec["q"])
            for f in feet:
                frame_jacobian(model, data, f, world)
            t1 = time.perf_counter_ns()
            qp = problems.get(key)
            if qp is None:
                qp = proxqp.dense.QP(robot.nv, key, 0, True)
                configure_proxqp(qp.settings, rec["eps_abs"])
                qp.init(rec["H"], rec["g"], A, rec["b"], None, None, None, rec["lb"], rec["ub"])
                problems[key] = qp
            else:
                qp.update(H=rec["H"], g=rec["g"], A=A, b=rec["b"], l_box=rec["lb"], u_box=rec["ub"],
                          update_preconditioner=True)
            qp.solve()
            t2 = time.perf_counter_ns()
            kin.append(t1 - t0)
            qp_times.append(t2 - t1)
            total.append(t2 - t0)
        return {"pinocchio_passes": kin, "proxsuite_solve": qp_times, "step": total}

    return once


def controller_run(robot: Robot, solver: str, steps: int, parameters: LawParameters | None = None) -> Measure:
    """redundo's on-line step, :class:`~redundo.law.controller.Controller`, along step-prep."""
    q0, target = _problem(robot)
    from .law.controller import Controller

    controller = Controller(robot, default_objective(robot), parameters or LawParameters(), solver)

    def once() -> Series:
        times = []
        controller.reset(q0)
        for _ in range(steps):
            t0 = time.perf_counter_ns()
            controller.step(target)
            times.append(time.perf_counter_ns() - t0)
        return {"step": times}

    return once


BREAKDOWN = ("kernel_evaluate", "kernel_first_trial", "step")


def breakdown_run(robot: Robot, steps: int) -> Measure:
    """Where the controller's step goes, part by part along the same run (each part timed
    on its own at the run's configurations, its call from Python included): the compiled
    evaluation of one configuration (kinematics, V, grad V, analysis, gain), the step's one
    compiled call (its direction, q (+) dq and that evaluation at q (+) dq) and the whole step
    (the rest, Python, is the whole step minus that call)."""
    q0, target = _problem(robot)
    from .law.controller import Controller
    from .law.kernel import step as compiled

    controller = Controller(robot)
    tree = controller._tree
    assert tree is not None and controller._one_call, "the bench's robots have compiled kinematics"
    nq, nv = robot.nq, robot.nv

    def once() -> Series:
        parts: Series = {name: [] for name in BREAKDOWN}
        controller.reset(q0)
        for _ in range(steps):
            slot = controller._ready(target)
            spare = controller._spare(slot, None)
            spare.evaluated_for = None  # its buffers are overwritten here
            t0 = time.perf_counter_ns()
            compiled.evaluate_tree(tree.record, spare.record, slot.qk, controller._support_rows, True)
            t1 = time.perf_counter_ns()
            compiled.first_trial(tree.record, slot.record, spare.record, slot.qk, target.task, slot.total,
                                 slot.zeta, controller._support_rows, controller._shortcut, np.empty(nv),
                                 np.empty(nq), controller._work)
            t2 = time.perf_counter_ns()
            controller.step(target)
            t3 = time.perf_counter_ns()
            for name, dt in zip(BREAKDOWN, (t1 - t0, t2 - t1, t3 - t2), strict=True):
                parts[name].append(dt)
        return parts

    return once


def reference_run(robot: Robot, solver: str, steps: int) -> Measure:
    """The reference implementation of the same law, :meth:`RedundancyLaw.step`."""
    q0, target = _problem(robot)

    def once() -> Series:
        times = []
        law = RedundancyLaw(robot, default_objective(robot), LawParameters(), solver)
        state = compute_state(robot, q0)
        penalty = law.objective.evaluate(state, target)
        for _ in range(steps):
            t0 = time.perf_counter_ns()
            result = law.step(state, target, penalty)
            times.append(time.perf_counter_ns() - t0)
            state, penalty = result.next_state, result.next_penalty
        return {"step": times}

    return once


def pink_version() -> str | None:
    """Pink's version, or None when it is not installed."""
    try:
        import pink
    except ImportError:
        return None
    return str(getattr(pink, "__version__", "?"))


def pink_run(robot: Robot, steps: int, solver: str,
             observe: Callable[[np.ndarray], None] | None = None) -> Measure:
    """Pink's closest configuration (see the module doc): ``solve_ik`` + ``integrate`` per step
    (*observe*, if given, is called with each step's new q, untimed)."""
    import pink
    from pink.limits import ConfigurationLimit
    from pink.tasks import ComTask, FrameTask, PostureTask, Task

    class FeetRows(Task):
        """A frame task restricted to some of its rows (Pink's own frame task holds all six as
        an equality: a point foot's orientation too, which redundo's task leaves free)."""

        def __init__(self, frame: str, rows: list[int]):
            super().__init__(cost=1.0)
            self.frame = FrameTask(frame, position_cost=1.0, orientation_cost=1.0)
            self.rows = np.array(rows, dtype=int)

        def set_target_from_configuration(self, configuration: Any) -> None:
            self.frame.set_target_from_configuration(configuration)

        def compute_error(self, configuration: Any) -> np.ndarray:
            return self.frame.compute_error(configuration)[self.rows]

        def compute_jacobian(self, configuration: Any) -> np.ndarray:
            return self.frame.compute_jacobian(configuration)[self.rows]

        def __repr__(self) -> str:
            return f"FeetRows({self.frame.frame!r}, rows={self.rows.tolist()})"

    q0, target = _problem(robot)
    rows = {k: [int(r) for f, r in robot.task_rows if f == k] for k in range(len(robot.feet_frames))}
    com_target = compute_state(robot, q0).com.copy()
    com_target[:2] = support_centre(target.support)

    def once() -> Series:
        configuration = pink.Configuration(robot.model, robot.model.createData(), q0.copy())
        feet = [FeetRows(robot.model.frames[f].name, rows[k]) for k, f in enumerate(robot.feet_frames)]
        for task in feet:
            task.set_target_from_configuration(configuration)
        com = ComTask(cost=np.array([1.0, 1.0, 0.0]))  # the CoM's projection: its height is free
        com.set_target(com_target)
        posture = PostureTask(cost=1e-3)
        posture.set_target(q0)
        limits = [ConfigurationLimit(robot.model)]
        times = []
        for _ in range(steps):
            t0 = time.perf_counter_ns()
            velocity = pink.solve_ik(configuration, [com, posture], 1.0, solver=solver, limits=limits,
                                     constraints=feet)
            configuration.integrate_inplace(velocity, 1.0)
            times.append(time.perf_counter_ns() - t0)
            if observe is not None:
                observe(configuration.q)
        return {"step": times}

    return once


def _machine() -> dict[str, Any]:
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = list(os.getloadavg())
    except OSError:
        load = []
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform(), "load_average": load}


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    out = {"redundo": __version__}
    for name in ("pin", "proxsuite", "numpy", "numba", "pin-pink", "daqp", "qpsolvers"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            pass
    return out


def rounds(measures: dict[str, Measure], repeats: int) -> dict[str, list[Series]]:
    """Every measure run once per round, *repeats* rounds after one unrecorded warm-up round,
    the order turned by one each round; each measure's runs, round by round."""
    names = list(measures)
    for name in names:
        measures[name]()
    out: dict[str, list[Series]] = {name: [] for name in names}
    for r in range(repeats):
        k = r % len(names) if names else 0
        for name in names[k:] + names[:k]:
            out[name].append(measures[name]())
    return out


def _merged(runs: list[Series], part: str = "step") -> list[int]:
    return [t for run in runs for t in run[part]]


def _round_ratios(top: list[Series], bottom: list[Series]) -> list[float]:
    return [statistics.median(a["step"]) / statistics.median(b["step"]) for a, b in zip(top, bottom,
                                                                                          strict=True)]


def _ratio(top: list[Series], bottom: list[Series]) -> dict[str, float]:
    """The ratio of two measurements: the median over the rounds of each round's ratio of
    medians (the two measured in the same minute), its range, and the ratio of the medians of
    all steps."""
    per_round = _round_ratios(top, bottom)
    return {"ratio": statistics.median(per_round), "round_min": min(per_round), "round_max": max(per_round),
            "of_medians": statistics.median(_merged(top)) / statistics.median(_merged(bottom))}


def _robot_result(runs: dict[str, list[Series]], robot: Robot) -> dict[str, Any]:
    """One robot's figures and ratios from its measurements' runs."""
    floor = runs["floor"]
    out: dict[str, Any] = {
        "nv": robot.nv, "task_rows": robot.task_size,
        "floor": {"pinocchio_passes": _stats(_merged(floor, "pinocchio_passes")),
                  "proxsuite_solve": _stats(_merged(floor, "proxsuite_solve")),
                  "floor": _stats(_merged(floor))},
    }
    for name in ("redundo_qp", "redundo_qp_proxsuite", "redundo_law", "reference_qp"):
        out[name] = _stats(_merged(runs[name]))
    parts = {name: _stats(_merged(runs["breakdown"], name)) for name in BREAKDOWN}
    rest = [whole - call for run in runs["breakdown"]
            for call, whole in zip(run["kernel_first_trial"], run["step"], strict=True)]
    parts["python_rest"] = _stats(rest)
    out["breakdown"] = parts
    ours = runs["redundo_qp"]
    ratios = {"redundo_qp_over_floor": _ratio(ours, floor),
              "redundo_qp_proxsuite_over_floor": _ratio(runs["redundo_qp_proxsuite"], floor),
              "redundo_law_over_floor": _ratio(runs["redundo_law"], floor),
              "reference_qp_over_redundo_qp": _ratio(runs["reference_qp"], ours)}
    out["pink"] = {}
    for solver in PINK_SOLVERS:
        pink = runs.get(f"pink_{solver}")
        out["pink"][solver] = _stats(_merged(pink)) if pink else None
        if pink:
            ratios[f"pink_{solver}_over_redundo_qp"] = _ratio(pink, ours)
    fastest = [ratios[f"pink_{s}_over_redundo_qp"] for s in PINK_SOLVERS if out["pink"][s]]
    if fastest:
        ratios["pink_over_redundo_qp"] = min(fastest, key=lambda r: r["ratio"])
    out["ratios"] = ratios
    return out


def run(quick: bool = False, steps: int | None = None, repeats: int | None = None,
        robots: tuple[str, ...] = tuple(ROBOTS), links: tuple[int, ...] = (3, 4, 5, 6, 7, 8),
        pink: bool = True) -> dict[str, Any]:
    """Every figure of the benchmark, measured in this process, and their ratios.

    *robots* are names of :data:`ROBOTS`; *links* the biped variants' links per leg (none
    with ``()``); *pink* False leaves Pink out even when it is installed."""
    unknown = [name for name in robots if name not in ROBOTS]
    if unknown or not robots:
        raise InputError(f"robots {list(robots)}: give some of {list(ROBOTS)}")
    steps = steps or (60 if quick else 200)
    repeats = repeats or (3 if quick else 10)
    pink_installed = pink_version() is not None and pink
    loaded = {name: load_robot(spec=ROBOTS[name]) for name in robots}
    measures: dict[str, Measure] = {}
    for name, robot in loaded.items():
        own: dict[str, Measure] = {
            "floor": floor_run(robot, record(robot, steps)),
            "redundo_qp": controller_run(robot, "qp", steps),
            "redundo_qp_proxsuite": controller_run(robot, "qp", steps, LawParameters(qp_shortcut=False)),
            "redundo_law": controller_run(robot, "law", steps),
            "reference_qp": reference_run(robot, "qp", steps),
            "breakdown": breakdown_run(robot, steps),
        }
        if pink_installed:
            own.update({f"pink_{solver}": pink_run(robot, steps, solver) for solver in PINK_SOLVERS})
        measures.update({f"{name}/{key}": m for key, m in own.items()})
    variants_nv: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in links:
            r = load_robot() if n == 3 else load_robot(
                write_biped(BipedParameters(links_per_leg=n), tmp, f"l{n}")[0])
            variants_nv[str(n)] = r.nv
            measures[f"variant/{n}"] = controller_run(r, "qp", steps)
        load_before = _machine()["load_average"]
        t0 = time.perf_counter()
        runs = rounds(measures, repeats)
        seconds = time.perf_counter() - t0
    result: dict[str, Any] = {"format": FORMAT, "steps": steps, "repeats": repeats, "machine": _machine(),
                              "load_average_before": load_before, "seconds": seconds,
                              "versions": _versions(), "pink": pink_version() if pink_installed else None}
    result["robots"] = {}
    for name, robot in loaded.items():
        own_runs = {key.split("/", 1)[1]: v for key, v in runs.items() if key.startswith(f"{name}/")}
        result["robots"][name] = _robot_result(own_runs, robot)
    result["variants"] = {n: {"nv": nv, **_stats(_merged(runs[f"variant/{n}"]))}
                          for n, nv in variants_nv.items()}
    result["cost_per_dof_us"] = {
        **{f"biped_{n}": v["median_us"] / v["nv"] for n, v in result["variants"].items()},
        **{name: v["redundo_qp"]["median_us"] / v["nv"] for name, v in result["robots"].items()}}
    result["ratios"] = {name: {k: v["ratio"] for k, v in r["ratios"].items()}
                        for name, r in result["robots"].items()}
    return result


MEASURES = (("floor: Pinocchio passes and the feet's frame Jacobians", ("floor", "pinocchio_passes")),
            ("floor: ProxSuite replay of the run's QPs", ("floor", "proxsuite_solve")),
            ("floor: both", ("floor", "floor")),
            ("redundo, qp (bound-free minimiser when no bound is active)", ("redundo_qp",)),
            ("redundo, qp (ProxSuite every step)", ("redundo_qp_proxsuite",)),
            ("redundo, law (closed form)", ("redundo_law",)),
            ("reference RedundancyLaw.step, qp", ("reference_qp",)),
            ("Pink solve_ik + integrate, daqp", ("pink", "daqp")),
            ("Pink solve_ik + integrate, proxqp", ("pink", "proxqp")))
"""The rows of the tables: label, path in a robot's result."""

RATIOS = (("redundo qp / floor", "redundo_qp_over_floor"),
          ("redundo qp, ProxSuite every step / floor", "redundo_qp_proxsuite_over_floor"),
          ("redundo law / floor", "redundo_law_over_floor"),
          ("reference / redundo qp", "reference_qp_over_redundo_qp"),
          ("Pink daqp / redundo qp", "pink_daqp_over_redundo_qp"),
          ("Pink proxqp / redundo qp", "pink_proxqp_over_redundo_qp"),
          ("Pink (its faster solver) / redundo qp", "pink_over_redundo_qp"))


def _at(robot: dict[str, Any], path: tuple[str, ...]) -> dict[str, float] | None:
    value: Any = robot
    for key in path:
        value = value.get(key) if isinstance(value, dict) else None
    return value


def _us(s: dict[str, float] | None) -> str:
    return f"{s['median_us']:.1f} µs [{s['p25_us']:.1f}, {s['p75_us']:.1f}]" if s else "not installed"


def _times(r: dict[str, float] | None) -> str:
    return f"{r['ratio']:.2f} × [{r['round_min']:.2f}, {r['round_max']:.2f}]" if r else "-"


def _grid(result: dict[str, Any]) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """The benchmark's main table: columns (one per robot), rows (label, cells)."""
    robots = result["robots"]
    columns = [f"{LABELS.get(name, name)} (nv {r['nv']}, {r['task_rows']} task rows)"
               for name, r in robots.items()]
    rows = [(label, [_us(_at(r, path)) for r in robots.values()]) for label, path in MEASURES]
    rows += [(label, [_times(r["ratios"].get(key)) for r in robots.values()]) for label, key in RATIOS]
    return columns, rows


def table(result: dict[str, Any]) -> str:
    """The benchmark's figures as plain text (what ``redundo bench`` prints)."""
    columns, rows = _grid(result)
    width = max(len(label) for label, _ in rows)
    cell = max(len(c) for c in columns + [x for _, cells in rows for x in cells])
    lines = [f"one on-line step, {result['steps']} steps x {result['repeats']} rounds, median [p25, p75]; "
             "ratios: median [range] over the rounds",
             " " * width + "  " + "  ".join(f"{c:>{cell}}" for c in columns)]
    lines += [f"{label:{width}}  " + "  ".join(f"{x:>{cell}}" for x in cells) for label, cells in rows]
    for name, r in result["robots"].items():
        lines.append(f"{LABELS.get(name, name)}, redundo qp step part by part: " + ", ".join(
            f"{part} {v['median_us']:.1f} µs" for part, v in r["breakdown"].items()))
    if result["variants"]:
        lines.append("biped, links per leg (nv): " + ", ".join(
            f"{n} ({v['nv']}): {v['median_us']:.1f} µs" for n, v in result["variants"].items()))
    lines.append("cost per degree of freedom: " + ", ".join(
        f"{n} {v:.2f} µs" for n, v in result["cost_per_dof_us"].items()))
    lines.append(f"{result['seconds']:.1f} s of rounds; "
                 + load_line(result["load_average_before"], result["machine"].get("load_average") or []))
    return "\n".join(lines)


def load_line(before: list[float], after: list[float]) -> str:
    """The machine's load averages (1, 5, 15 min) before and after a measurement, as printed."""
    return (f"load average before {', '.join(f'{x:.2f}' for x in before)}, "
            f"after {', '.join(f'{x:.2f}' for x in after)}")


def read_result(path: Path) -> dict[str, Any]:
    """A benchmark result written by ``--json``."""
    result = read_document(path, "benchmark result", InputError, "json")
    if isinstance(result, dict) and "robots" not in result and "floor" in result:
        raise InputError(f"benchmark result {path}: written by an older redundo bench (one robot); "
                         "write a new one with redundo bench --json")
    missing = [k for k in ("format", "robots", "variants", "ratios")
               if not isinstance(result, dict) or k not in result]
    if missing:
        raise InputError(f"benchmark result {path}: no {missing}; write one with redundo bench --json")
    if result["format"] != FORMAT:
        raise InputError(f"benchmark result {path}: format {result['format']!r}; this redundo reads "
                         f"format {FORMAT} (write one with redundo bench --json)")
    return result


def markdown(result: dict[str, Any]) -> str:
    """The README's tables of one benchmark result (``redundo bench --markdown JSON``)."""
    columns, rows = _grid(result)
    bold = {"floor: both", "redundo, qp (bound-free minimiser when no bound is active)",
            "redundo qp / floor", "Pink (its faster solver) / redundo qp"}

    def label(text: str) -> str:
        return f"**{text}**" if text in bold else text

    lines = ["| median [p25, p75]; ratio: median [range] over the rounds | " + " | ".join(columns) + " |",
             "|---|" + "---|" * len(columns)]
    lines += [f"| {label(name)} | " + " | ".join(cells) + " |" for name, cells in rows]
    labels = {"kernel_evaluate": "a configuration's compiled kinematics, V, ∇V, analysis, gain",
              "kernel_first_trial": "the step's compiled call (direction, q ⊕ dq and its evaluation)",
              "step": "whole step", "python_rest": "the rest (Python)"}
    robots = result["robots"]
    parts = list(next(iter(robots.values()))["breakdown"])
    lines += ["", "| redundo qp step, part by part (median) | " + " | ".join(labels.get(k, k) for k in parts)
              + " |", "|---|" + "---|" * len(parts)]
    lines += [f"| {LABELS.get(name, name)} | " + " | ".join(f"{r['breakdown'][k]['median_us']:.1f} µs"
                                                            for k in parts) + " |"
              for name, r in robots.items()]
    variants = result["variants"]
    if variants:
        def cells(text: Callable[[str, dict[str, Any]], str]) -> str:
            return " | ".join(text(n, v) for n, v in variants.items())

        lines += ["", "| biped, links per leg (nv) | " + cells(lambda n, v: f"{n} ({v['nv']})") + " |",
                  "|---|" + "---|" * len(variants),
                  "| redundo qp step | " + cells(lambda n, v: f"{v['median_us']:.1f} µs") + " |",
                  "| per degree of freedom | "
                  + cells(lambda n, v: f"{v['median_us'] / v['nv']:.2f} µs") + " |"]
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true", help="fewer steps and rounds (under a minute)")
    parser.add_argument("--steps", type=int, default=None, help="steps per run (default 200, quick 60)")
    parser.add_argument("--repeats", type=int, default=None, help="rounds (default 10, quick 3)")
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS), choices=list(ROBOTS),
                        help="robots to measure (default: all)")
    parser.add_argument("--json", type=Path, default=None, help="write every figure here")
    parser.add_argument("--markdown", type=Path, default=None, metavar="JSON",
                        help="print the README's tables of a JSON written by --json, and exit")


def command(args: argparse.Namespace) -> int:
    for name in ("steps", "repeats"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise InputError(f"--{name} {value}: must be >= 1")
    if args.markdown is not None:
        print(markdown(read_result(args.markdown)))
        return 0
    result = run(args.quick, args.steps, args.repeats, tuple(args.robots))
    print(table(result))
    if args.json:
        write_json_atomic(args.json, result)
        print(f"wrote {args.json}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_arguments(parser)
    return command(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
