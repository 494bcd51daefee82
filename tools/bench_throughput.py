#!/usr/bin/env python3
"""End-to-end throughput of redundo's simulations against a baseline commit, and the cost of
logging, measured in one run.

    python tools/bench_throughput.py [--baseline 184dff8] [--repeats 3] [--in-process-repeats 5]
                                     [--scenarios walk crawl] [--json .bench/throughput/result.json]

1. **End to end.** The baseline (default 184dff8, main before the engine rewrite) is checked out
   as a git worktree in ``.bench/baseline-<commit>`` (git ignores ``.bench/``; made once). Each
   command of :data:`COMMANDS` then runs as a user runs it, the whole ``redundo`` command in a
   fresh process, alternately on the baseline and on this checkout (the one that goes first
   swapped each round), ``--repeats`` times each. Both sides use this script's Python
   environment with ``PYTHONPATH`` set to their own tree, and run in it (so ``--spec
   urdf/solo12.toml`` is each tree's own file); before timing, the script asks each side which
   ``redundo`` it imports and stops if it is not that tree's. Both trees are byte-compiled first
   (``compileall``: with ``PYTHONDONTWRITEBYTECODE`` set nothing is otherwise, and every process
   would compile every module anew). A first round, not timed, warms both up (the baseline's
   first run may compile its numba kernel) with ``--out``: the two run logs are compared, the
   statuses (their counts and step by step), the lowest and the final margins (``com_margin``,
   ``support_margin``, ``terrain_clearance``), the configurations; the largest differences are
   printed. The timed rounds run the commands as they are (no ``--out``: writing the JSON log is
   timed in process, below). Timed: each command's wall time and its CPU time (user + system,
   from ``wait4``, which the machine's load inflates less); the speed-up is the baseline's
   median over the current one's.
2. **In process.** A simulation's cost per inner step with its logging, ``run_trajectory`` on the
   same two scenarios with the preflight (``check_reachable``) off, against the bare
   ``Controller.step`` on the same targets (each step's feet target and support, read from that
   run's log, replayed from the same start by a fresh controller): the ratio per scenario, in
   CPU time of this process (wall time beside it), alternating the two ``--in-process-repeats``
   times. On a shared machine whose load comes and goes, two more estimates are printed: the
   median of each run's ratio to the bare run beside it (seconds apart), and the ratio of the
   fastest run of each (the least disturbed). The replay's configurations are compared with
   the log's, and the in-process run's with the command's, so that the three are seen to be
   the same run. Also the cost of writing that log as ``--out`` does
   (``redundo.io.runlog.write``), per inner step.

The command lines are in :data:`COMMANDS` (one entry per scenario and side: the CLI may change
between the baseline and now), the in-process set-ups in :func:`scenario_setup`. Not a test:
nothing about time is asserted; the machine's load average is printed before and after.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / ".bench"

COMMANDS: dict[str, dict[str, list[str]]] = {
    "walk": {"baseline": ["simulate", "walk", "--strides", "6"],
             "current": ["simulate", "walk", "--strides", "6"]},
    "crawl": {"baseline": ["simulate", "crawl", "--spec", "urdf/solo12.toml", "--cycles", "4"],
              "current": ["simulate", "crawl", "--spec", "urdf/solo12.toml", "--cycles", "4"]},
}
"""Each scenario's command line after ``redundo``, per side (``--out LOG`` is appended)."""

MARGINS = ("com_margin", "support_margin", "terrain_clearance")


# ---------------------------------------------------------------- the two trees
def baseline_tree(commit: str) -> Path:
    """The baseline's worktree in .bench/ (made once; checked to be at *commit*)."""
    tree = BENCH / f"baseline-{commit}"
    want = subprocess.run(["git", "-C", str(ROOT), "rev-parse", f"{commit}^{{commit}}"], check=True,
                          capture_output=True, text=True).stdout.strip()
    if not tree.exists():
        BENCH.mkdir(exist_ok=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), want], check=True)
    have = subprocess.run(["git", "-C", str(tree), "rev-parse", "HEAD"], check=True, capture_output=True,
                          text=True).stdout.strip()
    if have != want:
        raise SystemExit(f"{tree} is at {have}, not {commit} ({want}): remove it (git worktree remove) "
                         "or give another --baseline")
    return tree


def environment(tree: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(tree)
    return env


def check_code(tree: Path) -> str:
    """Which redundo a process of *tree*'s side imports (stops if it is not *tree*'s)."""
    probe = subprocess.run([sys.executable, "-c", "import redundo.cli, redundo; print(redundo.__file__)"],
                           cwd=tree, env=environment(tree), capture_output=True, text=True, check=True)
    where = Path(probe.stdout.strip()).resolve()
    if not where.is_relative_to(tree.resolve()):
        raise SystemExit(f"the side of {tree} imports {where}, not its own redundo")
    return str(where)


def compile_tree(tree: Path) -> None:
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "redundo")], check=True,
                   stdout=subprocess.DEVNULL)


# ---------------------------------------------------------------- end to end
def run_command(tree: Path, argv: list[str], log: Path | None, output: Path) -> dict[str, float]:
    """One whole ``redundo`` command in *tree* (writing its run log to *log*, if given): its wall
    and CPU time [s]."""
    redundo = Path(sys.executable).parent / "redundo"
    command = [str(redundo), *argv, *(["--out", str(log)] if log is not None else [])]
    with open(output, "w") as out:
        start = time.perf_counter()
        process = subprocess.Popen(command, cwd=tree, env=environment(tree), stdout=out,
                                   stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(process.pid, 0)
        wall = time.perf_counter() - start
        process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} in {tree} failed (exit {process.returncode}); see {output}")
    return {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime}


def _steps(path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    document = json.loads(path.read_text())
    return document["header"], document["steps"]


def _finite(values: list[Any]) -> list[float]:
    return [float(v) for v in values if v is not None and math.isfinite(float(v))]


def compare_logs(baseline: Path, current: Path) -> dict[str, Any]:
    """What the two run logs say: statuses, lowest and final margins, configurations."""
    (head_a, a), (head_b, b) = _steps(baseline), _steps(current)
    out: dict[str, Any] = {"steps": [len(a), len(b)],
                           "steps_run": [head_a.get("steps_run"), head_b.get("steps_run")],
                           "complete": [head_a.get("complete"), head_b.get("complete")],
                           "stationary": [head_a.get("stationary"), head_b.get("stationary")]}
    counts = []
    for steps in (a, b):
        count: dict[str, int] = {}
        for step in steps:
            count[step["status"]] = count.get(step["status"], 0) + 1
        counts.append(count)
    out["statuses"] = counts
    out["same_statuses"] = len(a) == len(b) and all(x["status"] == y["status"]
                                                    for x, y in zip(a, b, strict=True))
    margins: dict[str, Any] = {}
    for key in MARGINS:
        if key in a[0] and key in b[0]:
            low = [min(_finite([s[key] for s in steps]), default=math.nan) for steps in (a, b)]
            final = [float(steps[-1][key]) for steps in (a, b)]
            margins[key] = {"lowest": low, "final": final, "lowest_difference": abs(low[0] - low[1]),
                            "final_difference": abs(final[0] - final[1])}
    out["margins"] = margins
    if len(a) == len(b):
        out["largest_q_difference"] = max(max(abs(x - y) for x, y in zip(sa["q"], sb["q"], strict=True))
                                          for sa, sb in zip(a, b, strict=True))
    return out


def end_to_end(args: argparse.Namespace, baseline: Path) -> dict[str, Any]:
    trees = {"baseline": baseline, "current": ROOT}
    logs = BENCH / "throughput"
    logs.mkdir(parents=True, exist_ok=True)
    times: dict[str, dict[str, list[dict[str, float]]]] = {name: {"baseline": [], "current": []}
                                                           for name in args.scenarios}
    for r in range(-1, args.repeats):
        # round -1 warms up (caches, the baseline's kernel), unrecorded, and writes the run logs
        # compared; the timed rounds run the commands as they are, without --out
        for name in args.scenarios:
            for side in ("baseline", "current") if r % 2 == 0 else ("current", "baseline"):
                log, output = logs / f"{name}-{side}.json", logs / f"{name}-{side}.txt"
                t = run_command(trees[side], COMMANDS[name][side], log if r < 0 else None, output)
                print(f"  {f'round {r + 1}' if r >= 0 else 'warm-up with --out'}: {name} {side} "
                      f"{t['wall_s']:.2f} s (CPU {t['cpu_s']:.2f} s)", flush=True)
                if r >= 0:
                    times[name][side].append(t)
    result: dict[str, Any] = {}
    for name in args.scenarios:
        entry: dict[str, Any] = {"commands": COMMANDS[name]}
        for side in ("baseline", "current"):
            for kind in ("wall_s", "cpu_s"):
                values = [t[kind] for t in times[name][side]]
                entry[f"{side}_{kind}"] = {"median": statistics.median(values), "min": min(values),
                                           "max": max(values), "runs": values}
        for kind in ("wall_s", "cpu_s"):
            before, after = entry[f"baseline_{kind}"]["median"], entry[f"current_{kind}"]["median"]
            entry[f"speedup_{kind}"] = before / after
        entry["logs"] = compare_logs(logs / f"{name}-baseline.json", logs / f"{name}-current.json")
        result[name] = entry
    return result


# ---------------------------------------------------------------- in process
def scenario_setup(name: str) -> dict[str, Any]:
    """The robot, trajectory, terrain, parameters and iterations of a scenario as the command
    runs it (as :func:`redundo.scenarios.walk` with strides=6 and :func:`redundo.scenarios.crawl`
    on Solo-12 with cycles=4 build them, defaults otherwise)."""
    from redundo.gait.schedule import GaitParameters, crawl_order, crawl_trajectory, walk_trajectory
    from redundo.model.robot import URDF_DIR, load_robot
    from redundo.scenarios.gait_scenarios import start_feet, with_velocity_bound

    gait = GaitParameters()
    if name == "walk":
        robot = load_robot()
        trajectory, terrain = walk_trajectory(robot, start_feet(robot), 6, gait)
    elif name == "crawl":
        robot = load_robot(spec=URDF_DIR / "solo12.toml")
        start = start_feet(robot)
        trajectory, terrain = crawl_trajectory(robot, start, 4, gait, crawl_order(robot, start))
    else:
        raise SystemExit(f"scenario {name!r}; valid: {list(COMMANDS)}")
    return {"robot": robot, "trajectory": trajectory, "terrain": terrain,
            "parameters": with_velocity_bound(None, gait), "iterations": gait.iterations}


def in_process(name: str, repeats: int, command_log: Path | None) -> dict[str, Any]:
    """run_trajectory (logging, no preflight) against the bare Controller.step on its targets."""
    import numpy as np

    from redundo.io.runlog import write
    from redundo.law.controller import Controller
    from redundo.law.parameters import Target
    from redundo.objective.objective import gait_objective
    from redundo.objective.support import region_from_dict
    from redundo.simulation.trajectory import run_trajectory

    s = scenario_setup(name)
    robot = s["robot"]

    def simulate() -> Any:
        return run_trajectory(robot, s["trajectory"], s["terrain"], scenario=name, parameters=s["parameters"],
                              iterations=s["iterations"], check=False)

    log = simulate()
    steps = log.steps
    q0 = np.array(steps[0]["q"])
    targets, last = [], None
    for step in steps:  # one Target per sample, as the run holds it (same support object)
        key = (step["i"], step["phase"])
        if last is None or key != last[0]:
            last = (key, Target(np.array(step["feet_target"]), region_from_dict(step["support"])))
        targets.append(last[1])
    controller = Controller(robot, gait_objective(robot, s["terrain"], False), s["parameters"], "qp")

    def bare() -> tuple[float, float]:
        controller.reset(q0)
        step = controller.step
        wall, cpu = time.perf_counter(), time.process_time()
        for target in targets:
            step(target)
        return time.perf_counter() - wall, time.process_time() - cpu

    fresh = [simulate()]  # a log as a run leaves it (columns), for the writes

    def simulated() -> tuple[float, float]:
        wall, cpu = time.perf_counter(), time.process_time()
        fresh[0] = simulate()
        return time.perf_counter() - wall, time.process_time() - cpu

    replay = []
    controller.reset(q0)
    for target in targets:
        replay.append(controller.step(target).q.copy())
    replay_difference = max(float(np.max(np.abs(q - np.array(step["q"])))) for q, step in zip(replay, steps,
                                                                                            strict=True))
    command_difference: float | str | None = None
    if command_log is not None and command_log.exists():
        _, command_steps = _steps(command_log)
        if len(command_steps) == len(steps):
            command_difference = max(float(np.max(np.abs(np.array(a["q"]) - np.array(b["q"]))))
                                     for a, b in zip(command_steps, steps, strict=True))
        else:
            command_difference = f"{len(command_steps)} steps in the command's log, {len(steps)} here"
    def written() -> tuple[float, float]:
        with tempfile.TemporaryDirectory() as directory:
            wall, cpu = time.perf_counter(), time.process_time()
            write(Path(directory) / "run.json", fresh[0])  # its columns turned into steps, then JSON
            return time.perf_counter() - wall, time.process_time() - cpu

    runs: dict[str, list[tuple[float, float]]] = {"simulate": [], "bare": [], "write": []}
    for r in range(repeats):
        for which in ("simulate", "bare", "write") if r % 2 == 0 else ("bare", "simulate", "write"):
            runs[which].append({"simulate": simulated, "bare": bare, "write": written}[which]())
    n = len(steps)
    out: dict[str, Any] = {"inner_steps": n, "steps_run": log.header["steps_run"],
                           "replay_largest_q_difference": replay_difference,
                           "command_largest_q_difference": command_difference}
    for kind, index in (("cpu", 1), ("wall", 0)):
        sim = [t[index] for t in runs["simulate"]]
        bar = [t[index] for t in runs["bare"]]
        out[kind] = {"simulation_us_per_step": statistics.median(sim) / n * 1e6,
                     "bare_step_us": statistics.median(bar) / n * 1e6,
                     "ratio": statistics.median(sim) / statistics.median(bar),
                     "ratio_range": [min(sim) / max(bar), max(sim) / min(bar)],
                     # on a shared machine: each run against the bare run beside it (same
                     # minutes, same load), and the fastest of each (the least disturbed)
                     "paired_ratio": statistics.median(a / b for a, b in zip(sim, bar, strict=True)),
                     "minimum_ratio": min(sim) / min(bar),
                     "write_us_per_step": statistics.median(t[index] for t in runs["write"]) / n * 1e6,
                     "simulation_s": sim, "bare_s": bar}
    return out


# ---------------------------------------------------------------- report
def _seconds(entry: dict[str, float]) -> str:
    return f"{entry['median']:.2f} s [{entry['min']:.2f}, {entry['max']:.2f}]"


def print_end_to_end(result: dict[str, Any], commit: str) -> None:
    print(f"\nend to end, median [min, max] over the rounds; baseline {commit}, current {ROOT}")
    for name, entry in result.items():
        print(f"{name}: redundo {' '.join(entry['commands']['current'])}")
        for kind, label in (("wall_s", "wall"), ("cpu_s", "CPU ")):
            print(f"    {label}: baseline {_seconds(entry[f'baseline_{kind}'])}, current "
                  f"{_seconds(entry[f'current_{kind}'])} -> {entry[f'speedup_{kind}']:.2f} x faster")
        logs = entry["logs"]
        print(f"    logs: steps {logs['steps']}, statuses baseline {logs['statuses'][0]}, current "
              f"{logs['statuses'][1]}, the same step by step: {logs['same_statuses']}; complete "
              f"{logs['complete']}, stationary {logs['stationary']}")
        for key, m in logs["margins"].items():
            print(f"    {key}: lowest {m['lowest'][0]:.9g} / {m['lowest'][1]:.9g} (|difference| "
                  f"{m['lowest_difference']:.1e} m), final {m['final'][0]:.9g} / {m['final'][1]:.9g} "
                  f"(|difference| {m['final_difference']:.1e} m)")
        if "largest_q_difference" in logs:
            print(f"    largest |q difference| over the run: {logs['largest_q_difference']:.1e}")


def print_in_process(result: dict[str, Any]) -> None:
    print("\nin process: run_trajectory (logging, no preflight) per inner step against the bare "
          "Controller.step on the same targets, medians of whole runs (CPU time of this process; wall "
          "time, which the machine's load inflates, beside it)")
    for name, r in result.items():
        cpu, wall = r["cpu"], r["wall"]
        print(f"{name}: {r['inner_steps']} inner steps; CPU: simulation {cpu['simulation_us_per_step']:.1f} "
              f"µs/step, bare step {cpu['bare_step_us']:.1f} µs -> {cpu['ratio']:.2f} x "
              f"[{cpu['ratio_range'][0]:.2f}, {cpu['ratio_range'][1]:.2f}]; wall: "
              f"{wall['simulation_us_per_step']:.1f} / {wall['bare_step_us']:.1f} µs -> "
              f"{wall['ratio']:.2f} x")
        print(f"    CPU ratio of each run to the bare run beside it, median: {cpu['paired_ratio']:.2f} x; "
              f"of the fastest runs: {cpu['minimum_ratio']:.2f} x")
        print(f"    writing the log as --out does: {cpu['write_us_per_step']:.1f} µs per inner step (CPU), "
              f"{wall['write_us_per_step']:.1f} (wall)")
        print(f"    the replay's largest |q difference| from the run's log "
              f"{r['replay_largest_q_difference']:.1e}; "
              f"this run's from the command's log: {r['command_largest_q_difference']}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", default="184dff8", help="the commit to compare with (184dff8)")
    parser.add_argument("--repeats", type=int, default=3, help="end-to-end runs of each side (3)")
    parser.add_argument("--in-process-repeats", type=int, default=5, help="in-process runs of each (5)")
    parser.add_argument("--scenarios", nargs="+", default=list(COMMANDS), choices=list(COMMANDS))
    parser.add_argument("--skip-end-to-end", action="store_true", help="the in-process part only")
    parser.add_argument("--json", type=Path, default=BENCH / "throughput" / "result.json",
                        help="write every figure here (.bench/throughput/result.json)")
    args = parser.parse_args(argv)
    if args.repeats < 1 or args.in_process_repeats < 1:
        parser.error("--repeats and --in-process-repeats must be >= 1")
    sys.path.insert(0, str(ROOT))
    from redundo.bench import load_line
    from redundo.io.runlog import write_json_atomic

    report: dict[str, Any] = {"baseline": args.baseline, "load_average_before": list(os.getloadavg())}
    if not args.skip_end_to_end:
        baseline = baseline_tree(args.baseline)
        for tree in (baseline, ROOT):
            compile_tree(tree)
            print(f"{tree}: runs {check_code(tree)}", flush=True)
        report["end_to_end"] = end_to_end(args, baseline)
        print_end_to_end(report["end_to_end"], args.baseline)
    report["in_process"] = {
        name: in_process(name, args.in_process_repeats, BENCH / "throughput" / f"{name}-current.json")
        for name in args.scenarios}
    print_in_process(report["in_process"])
    report["load_average_after"] = list(os.getloadavg())
    print(load_line(report["load_average_before"], report["load_average_after"]))
    write_json_atomic(args.json, report)
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
