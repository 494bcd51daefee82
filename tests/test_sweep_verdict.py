"""The sweep's table carries each run's verdict (issue 12): the columns ``verdict``,
``first_outside`` and ``steps_outside`` are the run log's verdict, the one ``redundo
simulate``'s exit status 3 reports, and a run the verdict judges unstable is not a stable
row, with the reason in ``failure`` (real runs: a step too high for the biped's timing, a
slope steeper than the soles' friction holds)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from redundo.gait.schedule import GaitParameters
from redundo.model.robot import URDF_DIR, load_robot
from redundo.model.terrain import Terrain
from redundo.physics.statics import StaticsParameters
from redundo.scenarios import climb_step, step_prep
from redundo.sweep import OUTCOME_COLUMNS, outcome_of
from redundo.sweep.grid import SweepTask
from redundo.sweep.outcome import run_task, table_columns
from redundo.sweep.table import read_table, write_table

DATA = Path(__file__).parent / "data"


@pytest.mark.slow  # a whole scenario run
def test_an_unstable_climb_is_a_row_with_its_verdicts_first_step_outside():
    log = climb_step(load_robot("planar_biped"), gait=GaitParameters(step_height=0.25))
    outside = np.flatnonzero(log["support_margin"] < 0)
    assert outside.size > 0, "a 0.25 m step leaves the sole at the scenario's timing"
    row = outcome_of(log)
    assert {"verdict", "first_outside", "steps_outside"} <= set(OUTCOME_COLUMNS)
    assert row["verdict"] is False and row["stable"] is False and row["status"] == "unstable"
    assert row["first_outside"] == int(log["k"][outside[0]]) and row["steps_outside"] == outside.size


def test_no_static_equilibrium_on_a_slope_is_not_a_stable_row():
    """On 15 degrees with mu = 0.25 < tan 15: the CoM stays over the soles, no force holds them."""
    log = step_prep(load_robot("planar_biped"), terrain=Terrain.inclined(math.radians(15)),
                    statics=StaticsParameters(friction=0.25))
    verdict = log.header["verdict"]
    assert verdict["steps_outside"] == 0 and not verdict["equilibrium"]
    row = outcome_of(log)
    assert row["verdict"] is False and row["first_outside"] is None and row["steps_outside"] == 0
    assert row["stable"] is False and row["status"] == "unstable"
    assert "no static equilibrium" in row["failure"], row["failure"]
    assert f"k = {verdict['no_equilibrium']['k']}" in row["failure"], row["failure"]


@pytest.mark.slow  # whole scenario runs
def test_a_stable_row_a_refused_row_and_the_columns_read_back(tmp_path):
    stable = run_task(SweepTask(0, "step-prep", (), None, None, str(URDF_DIR / "planar_biped.toml"), ()))
    assert stable["verdict"] is True and stable["stable"] is True and stable["status"] == "stable"
    assert stable["first_outside"] is None and stable["steps_outside"] == 0 and stable["failure"] == ""
    refused = run_task(SweepTask(1, "step-prep", (), None, None, str(DATA / "solo8.toml"), ()))
    assert refused["status"] == "refused" and refused["verdict"] is None, "refused before the run: no verdict"
    unstable = outcome_of(climb_step(load_robot("planar_biped"), gait=GaitParameters(step_height=0.25)))
    columns = table_columns(())
    rows = [{"task": n, "task_id": f"t{n}", **{c: row.get(c) for c in OUTCOME_COLUMNS}}
            for n, row in enumerate((stable, refused, unstable))]
    for suffix in ("csv", "parquet"):
        out = write_table(tmp_path / f"t.{suffix}", rows, columns)
        back_columns, back = read_table(out)
        assert tuple(back_columns) == columns
        for row, read in zip(rows, back, strict=True):
            for key in ("verdict", "first_outside", "steps_outside"):
                assert read[key] == row[key], (suffix, key, read[key], row[key])
