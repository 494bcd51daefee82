"""The ``redundo`` command::

    redundo simulate SCENARIO [options]     # step-prep, climb-step, walk, disturbance, crawl
    redundo simulate feet FILE [options]    # your own feet trajectory (CSV or JSON)
    redundo view RUN.json | --robot NAME    # a run, or a robot in its stance, in a browser
    redundo plan SCENARIO [options]         # the off-line planner; simulate SCENARIO --track plan.json
    redundo sweep SCENARIO --grid grid.toml # a scenario over URDF variants, one table
    redundo variant [--links-per-leg N ...] # a variant of the paper's biped: URDF + spec
    redundo bench                           # one on-line step against the floor and Pink

Every command, and every scenario of ``simulate`` and ``plan``, has its own ``--help`` with
examples. The exit statuses are :class:`redundo.arguments.ExitStatus` (0 done, 1 could not be
done, 2 malformed command line, 3 done but not statically stable, 130 interrupted).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

from . import __version__, signals
from .arguments import (
    SCENARIO_COMMANDS,
    ExitStatus,
    HelpFormatter,
    Scenario,
    add_robot_arguments,
    add_scenario_options,
    check_output,
    epilog,
    load_robot_of,
    positive_int,
    progress_bar,
    scenario_options,
)
from .errors import InputError, RedundoError

__all__ = ["main", "build_parser"]

SOLVERS = ("qp", "law")  # redundo.law.reference.SOLVERS (a test holds them equal), without loading the law


def _add_simulate_scenario(scenarios: Any, scenario: Scenario) -> None:
    sub = scenarios.add_parser(
        scenario.name, help=scenario.summary, description=scenario.description,
        epilog=epilog(scenario.examples), formatter_class=HelpFormatter)
    if scenario.name == "feet":
        sub.add_argument("feet_file", type=Path, metavar="FILE", help="the feet trajectory (CSV or JSON)")
    add_scenario_options(sub, scenario.options, f"{scenario.name} options")
    add_robot_arguments(sub)
    law = sub.add_argument_group("the law")
    law.add_argument("--solver", choices=SOLVERS, default="qp",
                     help="qp: ProxSuite QP with hard bounds; law: closed form of eq. 14 (default qp)")
    law.add_argument("--steps", type=positive_int, default=2000, metavar="N",
                     help="largest number of inner steps of the final inner loop (default 2000); the run "
                          "stops earlier when stationary")
    law.add_argument("--zeta", type=float, default=None, metavar="Z",
                     help="largest step gain zeta (default 1)")
    statics = sub.add_argument_group("the statics",
                                     "the contact forces and joint torques logged at every step")
    statics.add_argument("--friction", type=float, default=None, metavar="MU",
                         help="Coulomb friction coefficient of the soles (default: the spec's [statics] "
                              "friction, 0.5 if it gives none)")
    statics.add_argument("--force-solver", default="proxqp", metavar="NAME",
                         help="the qpsolvers backend of the force QP (default proxqp: ProxSuite)")
    if scenario.plannable:
        law.add_argument("--track", type=Path, default=None, metavar="PLAN.json",
                         help="follow this plan (written by `redundo plan`) on-line, with a cost on the "
                              "distance to it")
    if scenario.plannable and scenario.name != "disturbance":
        law.add_argument("--mpc", action="store_true",
                         help="the receding horizon: at each sample plan the next samples from the current "
                              "configuration (walk, crawl: with their periodic cycle as terminal cost) and "
                              "track the plan's first sample on-line")
        law.add_argument("--mpc-horizon", type=positive_int, default=None, metavar="N",
                         help="with --mpc: samples planned at each tick (default: what fits the tick "
                              "budget on this machine, timed at the start)")
        law.add_argument("--mpc-iterations", type=positive_int, default=5, metavar="K",
                         help="with --mpc: L-BFGS iterations per tick at most (default 5)")
    out = sub.add_argument_group("outputs")
    out.add_argument("--out", type=Path, default=None, metavar="RUN.json",
                     help="write the run log here: JSON, or its columns in NumPy's .npz (RUN.npz: about a "
                          "fifth of the size, for long runs); both read back the same")
    out.add_argument("--every", type=positive_int, default=1, metavar="N",
                     help="keep one step in N in the run log (the last is always kept)")
    out.add_argument("--plot", type=Path, default=None, metavar="FIG.png",
                     help="write the figure here (PNG/SVG/PDF)")
    out.add_argument("--html", type=Path, default=None, metavar="PAGE.html",
                     help="write the run as one self-contained HTML page (meshcat; opens from disk)")
    out.add_argument("--joints-csv", type=Path, default=None, metavar="JOINTS.csv",
                     help="write the timed joint trajectory (one row per sample) here")
    out.add_argument("--live", action="store_true",
                     help="show each step in meshcat as it is computed (server on 127.0.0.1; open the "
                          "URL it prints), then the whole run, until Ctrl-C")
    out.add_argument("--port", type=int, default=None,
                     help="--live: web port on 127.0.0.1 (default 7000; 0: any free port)")
    sub.set_defaults(handler=_simulate, scenario=scenario.name)


def _add_variant_command(commands: Any) -> None:
    from .model.biped import BipedParameters

    parser = commands.add_parser(
        "variant", help="write a variant of the paper's planar biped: a URDF and its spec",
        description="Write a variant of the paper's planar biped (redundo.model.biped.BipedParameters; "
                    "SI units: m, kg, rad; the defaults are the paper's biped): a URDF and its spec, "
                    "every range rescaled with the leg length, so the same scenarios run on it.",
        epilog=epilog(["redundo variant --link-length 0.375 --out-dir out/variants --stem long",
                       "redundo variant --links-per-leg 4 --out-dir out/variants --stem four",
                       "redundo simulate step-prep --urdf out/variants/four.urdf",
                       "redundo variant --out-dir urdf   # (in a clone) rewrite the bundled biped"]),
        formatter_class=HelpFormatter)
    defaults = BipedParameters()
    group = parser.add_argument_group("the biped")
    for f in fields(BipedParameters):
        default = getattr(defaults, f.name)
        group.add_argument("--" + f.name.replace("_", "-"), dest=f.name, type=type(default), default=default,
                           help=f"(default {default})")
    parser.add_argument("--out-dir", type=Path, default=Path("."),
                        help="folder to write into, made if missing (default: the current folder)")
    parser.add_argument("--stem", default=None, help="file stem (default: the robot's name)")
    parser.set_defaults(handler=_variant)


def _variant(args: argparse.Namespace) -> int:
    from .model.biped import BipedParameters, write_biped

    params = BipedParameters(**{f.name: getattr(args, f.name) for f in fields(BipedParameters)})
    urdf, spec = write_biped(params, args.out_dir, args.stem)
    print(f"wrote {urdf}\nwrote {spec}")
    return ExitStatus.DONE


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="redundo", formatter_class=HelpFormatter,
        description="Plan and control the legs of statically stable walking robots with heavy, "
                    "redundant legs.",
        epilog=epilog(["redundo simulate step-prep --robot solo12 --out out/solo12.json",
                       "redundo view out/solo12.json",
                       "redundo simulate climb-step --help"]))
    parser.add_argument("--version", action="version", version=f"redundo {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    sim = commands.add_parser(
        "simulate", help="run a scenario and write its run log, summary and plot",
        description="Run a scenario of the on-line law, print a summary table, and optionally write "
                    "the run log (--out), the paper's figures (--plot), a page (--html). Each scenario "
                    "has its own options: redundo simulate SCENARIO --help.",
        epilog=epilog([s.examples[0] for s in SCENARIO_COMMANDS.values()]), formatter_class=HelpFormatter)
    scenarios = sim.add_subparsers(dest="scenario", metavar="SCENARIO", required=True)
    for scenario in SCENARIO_COMMANDS.values():
        _add_simulate_scenario(scenarios, scenario)

    from .viewer.command import add_view_command

    add_view_command(commands)

    from .planner.command import add_plan_command

    add_plan_command(commands)

    from .sweep import add_sweep_command

    add_sweep_command(commands)
    _add_variant_command(commands)

    bench = commands.add_parser(
        "bench", help="time one on-line step against the floor and Pink, side by side",
        description="Time redundo's on-line step against the floor (Pinocchio passes and a "
                    "replay of ProxSuite's QPs) and Pink's closest configuration, in one run.",
        epilog=epilog(["redundo bench --quick", "redundo bench --json bench.json",
                       "redundo bench --markdown bench.json"]), formatter_class=HelpFormatter)
    from .bench import add_arguments

    add_arguments(bench)
    bench.set_defaults(handler=_bench)
    return parser


def _bench(args: argparse.Namespace) -> int:
    from .bench import command

    return command(args)


def _simulate(args: argparse.Namespace) -> int:
    from .law.parameters import LawParameters
    from .plots import FIGURE_SUFFIXES
    from .scenarios import feet_file, get_scenario

    check_output(args.out, "--out", ("json", "npz"))
    check_output(args.plot, "--plot", FIGURE_SUFFIXES)
    check_output(args.joints_csv, "--joints-csv", ("csv",))
    check_output(args.html, "--html", ("html", "htm"))
    if args.port is not None and not args.live:
        raise InputError(f"--port {args.port} applies to --live only")
    mpc = getattr(args, "mpc", False)
    mpc_options = getattr(args, "mpc_horizon", None) is not None or getattr(args, "mpc_iterations", 5) != 5
    if not mpc and mpc_options:
        raise InputError("--mpc-horizon and --mpc-iterations apply with --mpc only")
    if mpc and getattr(args, "track", None) is not None:
        raise InputError("--mpc and --track: give one (--track follows a plan made before, --mpc plans as "
                         "it goes)")
    name = args.scenario
    scenario: Callable[..., Any] = feet_file if name == "feet" else get_scenario(name)
    options = scenario_options(name, args)
    robot = load_robot_of(args)
    parameters = None if args.zeta is None else LawParameters(zeta=args.zeta)
    from .physics.statics import StaticsParameters

    statics = StaticsParameters(friction=args.friction, solver=args.force_solver)
    with contextlib.ExitStack() as stack:
        live = None
        if args.live:
            from .viewer import LiveViewer
            from .viewer.server import DEFAULT_PORT

            live = stack.enter_context(LiveViewer(robot, port=DEFAULT_PORT if args.port is None
                                                  else args.port, announce=False))
            print(f"meshcat: open {live.url} in a browser", flush=True)  # once Ctrl-C closes it
        entries = live.steps() if live is not None else None
        run: dict[str, Any] = {"entries": entries, "every": args.every, "statics": statics}
        bar = None
        if name != "step-prep":  # a trajectory: a bar over its samples (shown on a terminal only)
            bar = stack.enter_context(progress_bar(0, name, "sample"))

            def progress(done: int, total: int) -> None:
                bar.total = total
                bar.update(done - bar.n)

            run["progress"] = progress
        if getattr(args, "track", None) is not None:
            from .planner.command import track_run

            log = track_run(args.track, robot, name, options, solver=args.solver, steps=args.steps,
                            parameters=parameters, **run)
        elif mpc:
            from .planner.command import mpc_run

            log = mpc_run(robot, name, options, solver=args.solver, steps=args.steps, parameters=parameters,
                          horizon=args.mpc_horizon, iterations=args.mpc_iterations, **run)
        else:
            log = scenario(robot, solver=args.solver, steps=args.steps, parameters=parameters, **run,
                           **options)
        if bar is not None:
            bar.close()
        signals.raise_if_received()  # a swallowed Ctrl-C: the run is abandoned whole (exit 130)
        status = _report(args, robot, log)
        if live is not None:
            served = _serve_run(live, log)
            return served if served != ExitStatus.DONE else status
    return status


def _serve_run(live: Any, log: Any) -> int:
    """After a --live run: the whole run (with its terrain) as an animation, until Ctrl-C."""
    try:  # Ctrl-C stops the server and ends the command normally
        live.show_run(log)
    except KeyboardInterrupt:
        return ExitStatus.DONE
    return int(live.serve())


def _report(args: argparse.Namespace, robot: Any, log: Any) -> ExitStatus:
    """The summary and the files a simulate command asked for, and the exit status: FAILED
    for a run that stopped before its end (the steps before are written all the same),
    UNSTABLE for one whose CoM left the contact soles' hull (its verdict), DONE otherwise."""
    from .io import runlog
    from .summary import summarise

    print(summarise(log))
    if args.joints_csv is not None:
        from .io.joints_csv import write_joints_csv

        write_joints_csv(args.joints_csv, robot, log)
        print(f"wrote {args.joints_csv}")
    if args.out is not None:
        runlog.write(args.out, log)  # the run kept one step in --every already
        print(f"wrote {args.out}")
    if args.plot is not None:
        from .plots import plot_run

        plot_run(robot, log, args.plot)
        print(f"wrote {args.plot}")
    if args.html is not None:
        from .viewer import export_html

        export_html(robot, log, args.html)
        print(f"wrote {args.html}")
    header = log.header
    if header.get("complete") is False:
        stop = header.get("stopped_at") or {}
        print(f"redundo: error: the run stopped at inner step k = {stop.get('k')} (sample {stop.get('i')}, "
              f"phase {stop.get('phase')!r}): {stop.get('reason')}; the steps before it are kept",
              file=sys.stderr)
        return ExitStatus.FAILED
    if not (header.get("verdict") or {}).get("stable", True):
        return ExitStatus.UNSTABLE
    return ExitStatus.DONE


@signals.guarded  # SIGINT or SIGTERM while the parser is built: one line, exit 130
def main(argv: list[str] | None = None) -> int:
    """Run ``redundo`` with *argv* (default: the process's arguments); returns the exit status
    (:class:`~redundo.arguments.ExitStatus`; argparse exits with 2 itself on a malformed line)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return signals.run(args.handler, args)  # SIGTERM as Ctrl-C: exit 130, one line
    except RedundoError as exc:
        print(f"redundo: error: {exc}", file=sys.stderr)
        return ExitStatus.FAILED
    except OSError as exc:  # a file that could not be written after all (disk full, ...)
        print(f"redundo: error: {exc}", file=sys.stderr)
        return ExitStatus.FAILED
    except KeyboardInterrupt:
        print("redundo: interrupted", file=sys.stderr)
        return ExitStatus.INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
