"""Sweeps: a scenario run over URDF variants, one table of outcomes, local or on Dask.

``redundo sweep SCENARIO --grid grid.toml`` (:mod:`redundo.sweep.command`) reads a grid
(:mod:`redundo.sweep.grid`: biped variants of the variant tool's parameters, or a list of
URDFs, times the scenario options it sweeps), runs every task on all local cores or on a
``dask.distributed`` cluster (:mod:`redundo.sweep.runner`), and writes one row per run
(:mod:`redundo.sweep.outcome`) to a CSV or Parquet table (:mod:`redundo.sweep.table`);
:mod:`redundo.sweep.plot` draws the stable region in two swept parameters.
"""

from __future__ import annotations

from .command import add_sweep_command
from .errors import GridError, SchedulerError, SweepError, SweepInterrupted
from .grid import VARIANT_PARAMETERS, Grid, SweepTask, load_grid, parse_grid, scenario_options
from .outcome import OUTCOME_COLUMNS, VOLATILE_COLUMNS, outcome_of, run_task, table_columns
from .plot import cell_categories, plot_stable_region
from .runner import DaskBackend, LocalBackend, SweepResult, run_sweep
from .table import read_table, write_table

__all__ = [
    "add_sweep_command", "SweepError", "GridError", "SchedulerError", "SweepInterrupted",
    "VARIANT_PARAMETERS", "Grid", "SweepTask", "load_grid", "parse_grid", "scenario_options",
    "OUTCOME_COLUMNS", "VOLATILE_COLUMNS", "outcome_of", "run_task", "table_columns",
    "cell_categories", "plot_stable_region", "DaskBackend", "LocalBackend", "SweepResult", "run_sweep",
    "read_table", "write_table",
]
