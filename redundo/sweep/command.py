"""``redundo sweep``: a scenario over URDF variants, one table of outcomes::

    redundo sweep SCENARIO --grid grid.toml [--out table.csv|table.parquet]
                           [--jobs N | --dask tcp://host:8786] [--resume]
                           [--plot region.png [--x NAME --y NAME]]

:func:`add_sweep_command` adds the command to the ``redundo`` parser's subcommands.
Bad input (a grid with unknown parameters, an unreachable Dask scheduler, a table of
another suffix) raises a :class:`~redundo.sweep.errors.SweepError` before any run; an
interruption (Ctrl-C, SIGTERM) writes the rows finished and raises
:class:`~redundo.sweep.errors.SweepInterrupted` (through ``redundo``: exit status 130 and one
line saying how many rows are kept and to go on with ``--resume``).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path
from typing import Any

from ..arguments import HelpFormatter, epilog, positive_int, progress_bar
from ..signals import graceful
from .errors import SweepError

__all__ = ["add_sweep_command", "sweep_command"]


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{value} must be > 0")
    return value


def add_sweep_command(commands: Any) -> argparse.ArgumentParser:
    """Add ``sweep`` to *commands* (an ``argparse`` subparsers object); returns its parser,
    whose ``handler`` default runs it (returning the exit status, 0 when the sweep was done)."""
    from ..arguments import SCENARIO_COMMANDS
    from .grid import VARIANT_PARAMETERS

    parser = commands.add_parser(
        "sweep", help="run a scenario over URDF variants and write one table of outcomes",
        description="Run a scenario over the robots of a grid file (biped variants: "
                    + ", ".join(VARIANT_PARAMETERS) + "; or a list of URDFs) and the scenario options "
                    "it sweeps, on every local core or on a Dask cluster, and write one row per run: "
                    "stable or not, margins, feet error, steps to converge, time, failure reason.",
        epilog="The grid format is in redundo.sweep.grid's documentation, the columns in "
               "redundo.sweep.outcome's (and on the docs' sweeps page).\n\n"
               + epilog(["redundo sweep step-prep --grid tools/examples/sweep_quick.toml --out out/quick.csv",
                         "redundo sweep walk --grid grid.toml --jobs 2 --plot out/region.png "
                         "--x leg_mass_ratio --y link_length",
                         "redundo sweep walk --grid grid.toml --dask tcp://127.0.0.1:8786 --resume"]),
        formatter_class=HelpFormatter)
    swept = sorted(name for name in SCENARIO_COMMANDS if name != "feet")  # redundo.scenarios.SCENARIOS
    parser.add_argument("scenario", choices=swept, help="scenario to run on every robot")
    parser.add_argument("--grid", type=Path, required=True, help="grid file (TOML)")
    parser.add_argument("--out", type=Path, default=None,
                        help="table to write, .csv or .parquet (default: <grid stem>.csv here)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=positive_int, default=None,
                       help="local worker processes (default: every core)")
    where.add_argument("--dask", metavar="ADDRESS", default=None,
                       help="run on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786)")
    parser.add_argument("--dask-timeout", type=_seconds, default=10.0,
                        help="seconds to wait for the Dask scheduler (default 10)")
    parser.add_argument("--resume", action="store_true",
                        help="keep the rows the table (and its journal) already holds; run the others")
    parser.add_argument("--plot", type=Path, default=None,
                        help="write the stable region in two swept parameters here (PNG/SVG/PDF)")
    parser.add_argument("--x", default=None, help="the plot's x parameter (default: the first swept)")
    parser.add_argument("--y", default=None, help="the plot's y parameter (default: the second swept)")
    parser.add_argument("--quiet", action="store_true",
                        help="no line per finished run (the progress bar, on a terminal, stays)")
    parser.set_defaults(handler=sweep_command)
    return parser  # type: ignore[no-any-return]


def _axes(columns: tuple[str, ...], x: str | None, y: str | None) -> tuple[str, str]:
    from .plot import COMPARE

    candidates = [c for c in columns if c not in (COMPARE, "solver")]
    for name in (x, y):
        if name is not None and name not in columns:
            raise SweepError(f"--x/--y {name!r} is not a swept parameter; the grid sweeps {list(columns)}")
    x = x or (candidates[0] if candidates else None)
    y = y or next((c for c in candidates if c != x), None)
    if x is None or y is None:
        raise SweepError(f"--plot needs two swept parameters (besides {COMPARE} and solver); the grid "
                         f"sweeps {list(columns)}")
    return x, y


def sweep_command(args: argparse.Namespace) -> int:
    """Run ``redundo sweep`` as parsed into *args*."""
    from ..plots import FIGURE_SUFFIXES
    from .grid import load_grid
    from .plot import plot_stable_region
    from .runner import Backend, DaskBackend, LocalBackend, run_sweep
    from .table import check_table_path

    grid = load_grid(args.grid, args.scenario)
    out = args.out if args.out is not None else Path(args.grid.stem + ".csv")
    check_table_path(out)
    if args.plot is not None:
        if args.plot.suffix.lower().lstrip(".") not in FIGURE_SUFFIXES:
            raise SweepError(f"--plot {str(args.plot)!r}: unknown suffix {args.plot.suffix!r}; valid: "
                             + ", ".join("." + s for s in FIGURE_SUFFIXES))
        x, y = _axes(grid.columns, args.x, args.y)
    backend: Backend = (DaskBackend(args.dask, args.dask_timeout) if args.dask is not None
                        else LocalBackend(args.jobs))
    print(f"sweep {args.scenario}: {len(grid)} runs over {list(grid.columns) or ['(nothing swept)']} "
          f"on {backend.describe()}", flush=True)

    # A bar on stderr when it is a terminal; the line per finished run goes to stdout through
    # the bar (so that it does not break it), or plainly when there is no bar.
    bar = progress_bar(len(grid), f"sweep {args.scenario}", "run")

    def progress(row: dict[str, Any], done: int, total: int) -> None:
        bar.update(max(0, done - bar.n))
        if args.quiet:
            return
        values = ", ".join(f"{c}={row.get(c)}" for c in grid.columns)
        margin = row.get("min_support_margin")
        detail = f", lowest margin {margin:.4g} m" if isinstance(margin, float) else ""
        bar.write(f"[{done}/{total}] {values}: {row['status']}{detail} ({row['seconds']:.1f} s)",
                  file=sys.stdout)
        sys.stdout.flush()

    try:
        with graceful():  # SIGTERM stops the sweep as Ctrl-C does (also when run without redundo.cli)
            result = run_sweep(grid, out, resume=args.resume, progress=progress, backend=backend)
    finally:
        bar.close()
    counts = Counter(row["status"] for row in result.rows)
    print(f"{len(result.rows)} rows (" + ", ".join(f"{counts[s]} {s}" for s in
                                                   ("stable", "unstable", "refused", "error") if counts[s])
          + f"); {result.ran} run now; wrote {out}")
    if args.plot is not None:
        name = grid.path.name if grid.path is not None else "grid"
        plot_stable_region(result.rows, x, y, args.plot, title=f"{args.scenario} over {name}")
        print(f"wrote {args.plot}")
    sys.stdout.flush()
    return 0
