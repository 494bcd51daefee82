"""The ``plan`` command, and ``simulate --track``'s runner::

    redundo plan SCENARIO [--method gradient|lbfgs] [--adjoint exact|paper] [--max-iterations N]
                          [--horizon N] [--init online|zero] [--out plan.json] [--plot fig.png]
                          [--robot NAME | --urdf PATH --spec PATH] [the scenario's options]
    redundo plan walk|crawl --periodic [--max-iterations N] [--out cycle.json] [...]

It runs the on-line law on the scenario's trajectory, then the off-line planner from
there, with a progress bar on stderr (when it is a terminal), prints the plan's cost
against the on-line law's, and writes the plan file (:mod:`redundo.planner.planfile`) and
its figure (:mod:`redundo.planner.plots`). Ctrl-C during the optimisation keeps the best
plan so far and writes it whole (its header's status says ``interrupted``; exit status
130); Ctrl-C before it (while the on-line law runs) writes nothing (exit status 130
too). With ``--periodic`` (walk, crawl) it plans one steady cycle with the periodic boundary
instead (:mod:`redundo.planner.periodic`): the file holds the cycle, its header ``periodic``
says where the cycle is and how well it closes.

Each plannable scenario is a subcommand with the options of ``redundo simulate SCENARIO``
that shape its trajectory (the same names: ``--inner-iterations`` is the on-line law's
inner iterations per sample in both; ``--max-iterations`` is the optimiser's).

:func:`add_plan_command` adds the command to ``redundo``'s sub-commands;
:func:`track_run` runs ``redundo simulate SCENARIO --track plan.json``;
``python -m redundo.planner plan ...`` runs the command alone.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, TextIO

from ..arguments import (
    SCENARIO_COMMANDS,
    ExitStatus,
    HelpFormatter,
    add_robot_arguments,
    add_scenario_options,
    check_output,
    epilog,
    load_robot_of,
    positive_int,
    progress_bar,
    scenario_options,
)
from ..errors import InputError, RedundoError
from ..io.runlog import RunLog
from ..law.parameters import LawParameters
from ..model.robot import Robot
from ..signals import Interrupted
from .names import ADJOINT_NAMES, DEFAULT_TRACKING_WEIGHT, INITS, METHODS, PLANNABLE

__all__ = ["add_plan_command", "plan_command", "track_run", "mpc_run", "PlanProgress", "main"]


class PlanProgress:
    """The optimisation's progress bar (tqdm) on *stream*: iteration, cost and |g|. Shown only
    when *stream* is a terminal (a log file or a pipe gets the final summary alone)."""

    def __init__(self, total: int, label: str = "plan", stream: TextIO | None = None):
        self.bar = progress_bar(total, label, "it", stream)

    def __call__(self, iteration: int, cost: float, gradient: float) -> None:
        if iteration == 0:
            self.bar.reset()  # the optimisation starts: time it alone
        self.bar.update(max(0, iteration - self.bar.n))
        g = f"{gradient:.2e}" if math.isfinite(gradient) else "-"
        self.bar.set_postfix_str(f"cost {cost:.6f} |g| {g}", refresh=False)

    def close(self) -> None:
        self.bar.close()


def add_plan_arguments(parser: argparse.ArgumentParser, periodic: bool = False) -> None:
    """The optimiser's and the outputs' arguments of ``redundo plan SCENARIO``, on *parser*
    (with ``--periodic`` for a steady gait)."""
    group = parser.add_argument_group("the planner")
    group.add_argument("--method", choices=METHODS, default="lbfgs",
                       help="gradient: the paper's forward-backward gradient method with a line search; "
                            "lbfgs: scipy's L-BFGS on the same cost and exact gradient (default lbfgs)")
    group.add_argument("--adjoint", choices=sorted(ADJOINT_NAMES), default="exact",
                       help="exact: the discrete adjoint of the problem as implemented; paper: eq. 6, "
                            "which neglects how J^R and N depend on q (gradient method only)")
    group.add_argument("--max-iterations", type=positive_int, default=200, metavar="N",
                       help="largest number of iterations of the optimiser (default 200)")
    group.add_argument("--horizon", type=positive_int, default=None, metavar="N",
                       help="plan the trajectory's first N + 1 samples only (default: all of it)")
    group.add_argument("--init", choices=INITS, default="online",
                       help="start from the controls that follow the on-line law (default) or from u = 0")
    if periodic:
        group.add_argument("--periodic", action="store_true",
                           help="plan one steady cycle with the periodic boundary (its end is its start "
                                "shifted by the stride), to be reused for every cycle; --max-iterations is "
                                "then per augmented Lagrangian iteration (default 100)")
        group.add_argument("--compare-cycles", type=positive_int, default=None, metavar="K",
                           help="with --periodic: also plan K cycles at once (the trajectory must have "
                                "them: --strides / --cycles) and print how far K repetitions of the cycle "
                                "are from it")
    out = parser.add_argument_group("outputs")
    out.add_argument("--out", type=Path, default=None, metavar="PLAN.json", help="write the plan file here")
    out.add_argument("--plot", type=Path, default=None,
                     help="write the figure here (PNG/SVG/PDF): cost against iteration, penalties "
                          "along the trajectory for the plan and the on-line law")


_EXAMPLES = {
    "climb-step": ["redundo plan climb-step --max-iterations 20 --out out/plan.json --plot out/plan.png",
                   "redundo simulate climb-step --track out/plan.json"],
    "walk": ["redundo plan walk --strides 1 --out out/walk-plan.json",
             "redundo simulate walk --strides 1 --track out/walk-plan.json",
             "redundo plan walk --periodic --out out/walk-cycle.json"],
    "disturbance": ["redundo plan disturbance --out out/hold-plan.json",
                    "redundo simulate disturbance --payload 2 --track out/hold-plan.json"],
    "crawl": ["redundo plan crawl --robot solo12 --horizon 40 --max-iterations 10 --out out/crawl-plan.json",
              "redundo simulate crawl --robot solo12 --track out/crawl-plan.json"],
}


def add_plan_command(commands: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``plan`` to ``redundo``'s sub-commands, one subcommand per plannable scenario (its
    handler: :func:`plan_command`)."""
    parser = commands.add_parser(
        "plan", help="the off-line optimal planner: plan a scenario's joint trajectory",
        description="Run the on-line law on a scenario's feet trajectory, then minimise the sum over "
                    "the trajectory of V(q) + 1/2 dq^T W dq over the null-space controls (the paper's "
                    "off-line phase), and compare the plan's cost with the on-line law's. Ctrl-C keeps "
                    "the best plan so far. Each scenario has its own options: redundo plan SCENARIO "
                    "--help.",
        epilog=epilog([_EXAMPLES[name][0] for name in PLANNABLE]), formatter_class=HelpFormatter)
    scenarios = parser.add_subparsers(dest="scenario", metavar="SCENARIO", required=True)
    for name in PLANNABLE:
        scenario = SCENARIO_COMMANDS[name]
        sub = scenarios.add_parser(name, help=scenario.summary,
                                   description=f"Plan {name}: {scenario.description}",
                                   epilog=epilog(_EXAMPLES[name]), formatter_class=HelpFormatter)
        add_scenario_options(sub, scenario.plan_options, f"{name} options (as for simulate {name})")
        add_robot_arguments(sub)
        add_plan_arguments(sub, periodic=name in ("walk", "crawl"))
        sub.set_defaults(handler=plan_command)


def plan_command(args: argparse.Namespace) -> int:
    """Run ``redundo plan`` (0 when done, 130 when interrupted; bad input raises a RedundoError)."""
    from ..plots import FIGURE_SUFFIXES
    from .plan import make_plan
    from .planfile import from_dict, write_plan
    from .plots import plot_plan
    from .solvers import SolverParameters

    check_output(args.out, "--out")
    check_output(args.plot, "--plot", FIGURE_SUFFIXES)
    if args.method == "lbfgs" and args.adjoint != "exact":
        raise InputError(f"--adjoint {args.adjoint} with --method lbfgs: L-BFGS needs the exact gradient; "
                         "the paper's adjoint goes with --method gradient")
    options = scenario_options(args.scenario, args)
    robot = load_robot_of(args)
    if getattr(args, "periodic", False):
        return _periodic_command(args, robot, options)
    if getattr(args, "compare_cycles", None) is not None:
        raise InputError("--compare-cycles applies with --periodic only")
    bar = PlanProgress(args.max_iterations, label=f"plan {args.scenario} ({args.method}, {args.adjoint})")
    print(f"plan {args.scenario}: running the on-line law on the trajectory ...", file=sys.stderr, flush=True)
    try:
        plan = make_plan(robot, args.scenario, gait=options["gait"], strides=options.get("strides", 2),
                         cycles=options.get("cycles", 2), horizon=args.horizon, method=args.method,
                         adjoint=args.adjoint, init=args.init,
                         solver=SolverParameters(iterations=args.max_iterations), progress=bar)
    except KeyboardInterrupt:
        bar.close()
        raise Interrupted("before the optimisation started (while the on-line law ran): no plan yet, "
                          "nothing written") from None  # redundo exits 130
    bar.close()
    result = plan.result
    figures = plan.summary()
    print(f"{args.scenario} on {robot.model.name}: {len(plan.setup.trajectory)} samples, "
          f"{args.method} ({args.adjoint} adjoint), {result.iterations} iterations, "
          f"{result.forward_passes} forward / {result.backward_passes} backward passes, "
          f"{result.seconds:.1f} s: {result.status}" + (f" ({result.message})" if result.message else ""))
    print(f"  cost: plan {figures['cost']:.6f}, on-line law {figures['online_cost']:.6f} "
          f"({figures['gain']:.4f} lower, {figures['gain_percent']:.2f} %)")
    print(f"  largest feet error {figures['largest_feet_error']:.3g} m, lowest CoM margin "
          f"{figures['lowest_com_margin']:.4g} m")
    document = plan.document()
    if args.out is not None:
        write_plan(args.out, document)
        print(f"wrote {args.out}")
    if args.plot is not None:
        plot_plan(from_dict(document, str(args.out or "<plan>")), args.plot)
        print(f"wrote {args.plot}")
    if result.status == "interrupted":
        print("interrupted: " + ("the best plan so far is written" if args.out is not None
                                 else "no --out given, nothing written"), file=sys.stderr)
        return ExitStatus.INTERRUPTED
    return ExitStatus.DONE


def _periodic_command(args: argparse.Namespace, robot: Robot, options: dict[str, Any]) -> int:
    """``redundo plan walk --periodic``: one steady cycle with the periodic boundary."""
    from .periodic import PERIODIC_SCENARIOS, make_periodic_plan
    from .planfile import write_plan

    if args.scenario not in PERIODIC_SCENARIOS:
        raise InputError(f"--periodic plans a steady gait's cycle: {list(PERIODIC_SCENARIOS)}, not "
                         f"{args.scenario!r}")
    if args.method != "lbfgs" or args.horizon is not None or args.plot is not None or args.init != "online":
        raise InputError("--periodic takes L-BFGS from the on-line law over one cycle: --method, --horizon, "
                         "--init and --plot do not apply")
    print(f"plan {args.scenario} --periodic: running the on-line law, then the cycle ...", file=sys.stderr,
          flush=True)
    iterations = args.max_iterations if args.max_iterations != 200 else 100
    plan = make_periodic_plan(robot, args.scenario, gait=options["gait"], strides=options.get("strides", 2),
                              cycles=options.get("cycles", 2), iterations=iterations)
    cycle = plan.cycle
    gain = plan.online_cost.total - plan.cost
    print(f"{args.scenario} on {robot.model.name}: the steady cycle is samples {cycle.first}.."
          f"{cycle.first + cycle.samples} ({cycle.samples} steps, stride {cycle.stride[0]:.4g} m, "
          f"{cycle.count} in the trajectory); "
          f"{len(plan.outer)} augmented Lagrangian iterations, {plan.seconds:.1f} s")
    print(f"  end of cycle - (start + stride): {plan.residual:.2e} (|.|_inf)")
    print(f"  cost of the cycle: plan {plan.cost:.6f}, on-line law {plan.online_cost.total:.6f} "
          f"({gain:.4f} lower, {100 * gain / plan.online_cost.total:.3f} %)")
    interrupted = plan.result.status == "interrupted"
    if args.compare_cycles is not None and not interrupted:
        from .periodic import compare_cycles

        comparison = compare_cycles(plan, args.compare_cycles)
        print(f"  {comparison.cycles} cycles: the cycle repeated {comparison.repeated_cost:.6f}, planned at "
              f"once {comparison.whole_cost:.6f} ({comparison.whole.iterations} L-BFGS iterations, "
              f"{comparison.whole.status}): {comparison.gap_percent:+.4f} %; on-line law "
              f"{comparison.online_cost:.6f}")
    if args.out is not None:
        write_plan(args.out, plan.document())
        print(f"wrote {args.out}")
    if interrupted:
        print("interrupted: " + ("the cycle planned so far is written" if args.out is not None
                                 else "no --out given, nothing written"), file=sys.stderr)
        return ExitStatus.INTERRUPTED
    return ExitStatus.DONE


def track_run(plan_path: str | Path, robot: Robot, scenario: str, options: dict[str, Any], *,
              solver: str = "qp", steps: int = 2000, parameters: LawParameters | None = None,
              weight: float = DEFAULT_TRACKING_WEIGHT, entries: list[dict[str, Any]] | None = None,
              **run: Any) -> RunLog:
    """``redundo simulate SCENARIO --track PLAN``: the on-line law with a cost on the distance
    to the plan, on the trajectory the plan was made for.

    *options* are the scenario's keyword arguments as the command line builds them
    (``gait``, ``strides``, ``payload``, ``payload_offset``, ``massless_legs``); they must
    give the plan's trajectory. For ``disturbance`` the payload appears at the first held
    sample, as in the scenario. *run*: the runner's options (``every``, ``progress``). Returns the
    run log (its header's ``track`` names the plan).
    """
    from ..model.geometry import mean_link_length
    from ..scenarios.gait_scenarios import Payload, recovery_of
    from .planfile import read_plan
    from .setup import scenario_setup
    from .tracking import track_plan

    if scenario not in PLANNABLE:
        raise InputError(f"--track applies to the scenarios {list(PLANNABLE)}, not {scenario!r}")
    if options.get("massless_legs"):
        raise InputError("--massless-legs does not apply with --track (the plan's CoM has the legs)")
    plan = read_plan(plan_path)
    made = plan.header.get("parameters", {}).get("scenario", {})
    setup = scenario_setup(robot, scenario, gait=options.get("gait"), parameters=parameters,
                           strides=int(options.get("strides") or 2),
                           cycles=int(options.get("cycles") or 2),
                           horizon=made.get("horizon") if isinstance(made, dict) else None)
    header: dict[str, Any] = {}
    if scenario != "disturbance":
        return track_plan(robot, plan, setup, weight=weight, solver=solver, final_steps=steps,
                          entries=entries, **run).log
    assert setup.disturbance is not None
    l = mean_link_length(robot)
    offset = options.get("payload_offset") or (1.0 * l, 0.0, 0.0)
    load = Payload(float(options.get("payload") or 1.0), offset)
    appear = int(setup.disturbance["hold_sample"])
    header = {"payload": load.to_dict(), "payload_sample": appear}
    try:
        log = track_plan(robot, plan, setup, weight=weight, solver=solver, final_steps=steps,
                         events={appear: load.attach}, header=header, entries=entries, **run).log
    finally:
        load.detach(robot)
    k_appear = next(s["k"] for s in log.steps if s["i"] == appear)
    log.header["recovery"] = recovery_of(log, k_appear)
    return log


def mpc_run(robot: Robot, scenario: str, options: dict[str, Any], *, solver: str = "qp", steps: int = 2000,
            parameters: LawParameters | None = None, horizon: int | None = None, iterations: int = 5,
            entries: list[dict[str, Any]] | None = None, stream: TextIO | None = None, **run: Any) -> RunLog:
    """``redundo simulate SCENARIO --mpc [--mpc-horizon N] [--mpc-iterations K]``: the on-line
    law tracking the receding horizon's plan (:mod:`redundo.planner.mpc`) on the scenario's
    trajectory. For a steady gait (walk, crawl) its periodic cycle is planned first
    (:mod:`redundo.planner.periodic`) and gives the terminal cost and the warm start's tail.
    *options* as for :func:`track_run`; *run*: the runner's options (``every``, ``progress``).
    Returns the run log (header ``mpc``: the per-tick times)."""
    from .mpc import MpcParameters, run_mpc
    from .periodic import PERIODIC_SCENARIOS, make_periodic_plan
    from .setup import run_online, scenario_setup

    if scenario not in PLANNABLE:
        raise InputError(f"--mpc applies to the scenarios {list(PLANNABLE)}, not {scenario!r}")
    if options.get("massless_legs"):
        raise InputError("--massless-legs does not apply with --mpc (the planner's CoM has the legs)")
    if scenario == "disturbance":
        raise InputError("--mpc plans a feet trajectory without a payload; the disturbance scenario's "
                         "payload is not part of it (use redundo.planner.mpc.run_mpc with events)")
    stream = stream if stream is not None else sys.stderr
    mpc = MpcParameters(horizon=horizon, iterations=iterations)
    setup = scenario_setup(robot, scenario, gait=options.get("gait"), parameters=parameters,
                           strides=int(options.get("strides") or 2), cycles=int(options.get("cycles") or 2))
    print(f"{scenario} --mpc: the on-line law alone (its settled start) ...", file=stream, flush=True)
    online = run_online(robot, setup, solver=solver, final_steps=steps)
    periodic = None
    if scenario in PERIODIC_SCENARIOS:
        print(f"{scenario} --mpc: planning the steady cycle (periodic) ...", file=stream, flush=True)
        periodic = make_periodic_plan(robot, scenario, gait=options.get("gait"),
                                      strides=int(options.get("strides") or 2),
                                      cycles=int(options.get("cycles") or 2), online=online)
    print(f"{scenario} --mpc: the closed loop ...", file=stream, flush=True)
    closed = run_mpc(robot, setup, periodic=periodic, parameters=mpc, online=online, solver=solver,
                     final_steps=steps, entries=entries, **run)
    from .setup import problem_of

    problem = problem_of(robot, setup, online.configurations[0])
    record = closed.log.header["mpc"]
    record["closed_loop_cost"] = problem.cost_of_configurations(closed.configurations).total
    record["online_cost"] = problem.cost_of_configurations(online.configurations).total
    if periodic is not None:
        record["periodic_residual"] = periodic.residual
    return closed.log


def main(argv: list[str] | None = None) -> int:
    """``python -m redundo.planner plan ...``: the ``plan`` command alone."""
    parser = argparse.ArgumentParser(prog="redundo", description="The off-line optimal planner.",
                                     formatter_class=HelpFormatter)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    add_plan_command(commands)
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except RedundoError as exc:
        print(f"redundo: error: {exc}", file=sys.stderr)
        return ExitStatus.FAILED
    except OSError as exc:
        print(f"redundo: error: {exc}", file=sys.stderr)
        return ExitStatus.FAILED
