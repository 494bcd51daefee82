"""Sweeps: a scenario run over URDF variants, one table of outcomes, local or on Dask.

``redundo sweep SCENARIO --grid grid.toml`` (:mod:`redundo.sweep.command`) reads a grid
(:mod:`redundo.sweep.grid`: biped variants of the variant tool's parameters, or a list of
URDFs, times the scenario options it sweeps), runs every task on all local cores or on a
``dask.distributed`` cluster (:mod:`redundo.sweep.runner`), and writes one row per run
(:mod:`redundo.sweep.outcome`) to a CSV or Parquet table (:mod:`redundo.sweep.table`);
:mod:`redundo.sweep.plot` draws the stable region in two swept parameters.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_exports

# loaded when first read: building ``redundo``'s parser imports .command alone
_EXPORTS = {
    "add_sweep_command": "command", "SweepError": "errors", "GridError": "errors", "SchedulerError": "errors",
    "SweepInterrupted": "errors", "VARIANT_PARAMETERS": "grid", "Grid": "grid", "SweepTask": "grid",
    "load_grid": "grid", "parse_grid": "grid", "scenario_options": "grid", "OUTCOME_COLUMNS": "outcome",
    "VOLATILE_COLUMNS": "outcome", "outcome_of": "outcome", "run_task": "outcome", "table_columns": "outcome",
    "cell_categories": "plot", "plot_stable_region": "plot", "DaskBackend": "runner",
    "LocalBackend": "runner", "SweepResult": "runner", "run_sweep": "runner", "read_table": "table",
    "write_table": "table",
}

__all__ = [
    "add_sweep_command", "SweepError", "GridError", "SchedulerError", "SweepInterrupted",
    "VARIANT_PARAMETERS", "Grid", "SweepTask", "load_grid", "parse_grid", "scenario_options",
    "OUTCOME_COLUMNS", "VOLATILE_COLUMNS", "outcome_of", "run_task", "table_columns",
    "cell_categories", "plot_stable_region", "DaskBackend", "LocalBackend", "SweepResult", "run_sweep",
    "read_table", "write_table",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, __all__)

if TYPE_CHECKING:  # for type checkers and IDEs: the same names, imported eagerly
    from .command import add_sweep_command
    from .errors import GridError, SchedulerError, SweepError, SweepInterrupted
    from .grid import VARIANT_PARAMETERS, Grid, SweepTask, load_grid, parse_grid, scenario_options
    from .outcome import OUTCOME_COLUMNS, VOLATILE_COLUMNS, outcome_of, run_task, table_columns
    from .plot import cell_categories, plot_stable_region
    from .runner import DaskBackend, LocalBackend, SweepResult, run_sweep
    from .table import read_table, write_table
