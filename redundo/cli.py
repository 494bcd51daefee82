"""The ``redundo`` command.

    redundo simulate step-prep [--urdf PATH] [--spec PATH] [--solver qp|law] [--steps N]
                               [--out run.json] [--every N] [--plot fig.png]

Exit status: 0 when the run was done (whatever it shows), 1 when it could not be
done (bad URDF, spec or input: the message says which value and what is valid),
2 for a malformed command line.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import __version__
from .errors import InputError, RedundoError
from .law import SOLVERS, LawParameters

__all__ = ["main", "build_parser"]


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def build_parser() -> argparse.ArgumentParser:
    from .scenarios import SCENARIOS

    parser = argparse.ArgumentParser(
        prog="redundo",
        description="Plan and control the legs of statically stable walking robots with heavy, "
                    "redundant legs.")
    parser.add_argument("--version", action="version", version=f"redundo {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    sim = commands.add_parser(
        "simulate", help="run a scenario and write its run log, summary and plot",
        description="Run a scenario of the on-line law, print a summary table, and optionally "
                    "write the run log (--out) and the paper's figures (--plot).")
    sim.add_argument("scenario", choices=sorted(SCENARIOS), help="scenario to run")
    sim.add_argument("--urdf", type=Path, default=None,
                     help="robot URDF (default: urdf/planar_biped.urdf)")
    sim.add_argument("--spec", type=Path, default=None,
                     help="robot spec TOML (default: the .toml beside the URDF)")
    sim.add_argument("--solver", choices=SOLVERS, default="qp",
                     help="qp: ProxSuite QP with hard bounds; law: closed form of eq. 14 (default qp)")
    sim.add_argument("--steps", type=_positive_int, default=2000,
                     help="largest number of inner steps (default 2000); the run stops earlier "
                          "when stationary")
    sim.add_argument("--zeta", type=float, default=LawParameters.zeta, help="largest step gain zeta")
    sim.add_argument("--out", type=Path, default=None, help="write the run log (JSON) here")
    sim.add_argument("--every", type=_positive_int, default=1,
                     help="keep one step in N in the run log (the last is always kept)")
    sim.add_argument("--plot", type=Path, default=None, help="write the figure here (PNG/SVG/PDF)")
    sim.set_defaults(handler=_simulate)
    return parser


def check_output(path: Path | None, what: str, suffixes: tuple[str, ...] | None = None) -> None:
    """Refuse an output path before the run, so that no run is done for nothing."""
    if path is None:
        return
    if path.is_dir():
        raise InputError(f"{what} {str(path)!r} is a folder; give a file path")
    if suffixes is not None and path.suffix.lower().lstrip(".") not in suffixes:
        raise InputError(f"{what} {str(path)!r}: unknown suffix {path.suffix!r}; valid: "
                         + ", ".join("." + s for s in suffixes))
    parent = path.parent if str(path.parent) else Path(".")
    existing = parent
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise InputError(f"{what} {str(path)!r}: cannot write into {str(existing)!r}")


def _simulate(args: argparse.Namespace) -> int:
    from . import runlog
    from .plots import FIGURE_SUFFIXES
    from .robot import load_robot
    from .scenarios import get_scenario
    from .summary import summarise

    check_output(args.out, "--out")
    check_output(args.plot, "--plot", FIGURE_SUFFIXES)
    scenario = get_scenario(args.scenario)
    robot = load_robot(args.urdf, args.spec)
    log = scenario(robot, solver=args.solver, steps=args.steps,
                   parameters=LawParameters(zeta=args.zeta))
    log.header["steps_run"] = len(log.steps)
    print(summarise(log))
    if args.out is not None:
        runlog.write(args.out, log, every=args.every)
        print(f"wrote {args.out}")
    if args.plot is not None:
        from .plots import plot_run

        plot_run(robot, log, args.plot)
        print(f"wrote {args.plot}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except RedundoError as exc:
        print(f"redundo: error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:  # a file that could not be written after all (disk full, ...)
        print(f"redundo: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
