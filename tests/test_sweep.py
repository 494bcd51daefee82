"""Sweeps (issue 7): a scenario over URDF variants, one table, locally or on Dask.

- a small sweep of the biped (legs light and heavy, each planned with the CoM of all
  links and of the chassis alone) finds where massless-leg planning fails and redundo
  does not (the 66-variant sweep of the README is ``tools/sweep_massless.py``);
- the same sweep on a real ``dask.distributed`` cluster started here (a LocalCluster of
  two worker processes) gives the same table as the local run, timing columns aside;
- bad input: a grid with unknown parameters (and other malformed grids), an unreachable
  Dask scheduler: clear errors before any run; a sweep interrupted half-way (SIGINT to
  the command) keeps the rows it finished, and ``--resume`` runs only the others.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from redundo.model.robot import URDF_DIR
from redundo.sweep import (
    VOLATILE_COLUMNS,
    GridError,
    SchedulerError,
    cell_categories,
    load_grid,
    plot_stable_region,
    read_table,
    run_sweep,
    run_task,
)
from redundo.sweep.table import journal_path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "tools" / "examples" / "sweep_massless.toml"
# meshcat and distributed import pyzmq's and tornado's deprecated APIs: their warnings, not ours.
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

SMALL = """
format = 1
[grid]
leg_mass_ratio = [0.1, 0.7]
link_length = [0.3]
massless_legs = [false, true]
[scenario]
strides = 1
samples_transfer = 25
samples_swing = 20
"""


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


def deterministic(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in row.items() if k not in VOLATILE_COLUMNS} for row in rows]


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> Path:
    return write(tmp_path_factory.mktemp("sweep") / "small.toml", SMALL)


@pytest.fixture(scope="module")
def local_run(small, tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "small.csv"
    result = run_sweep(load_grid(small, "walk"), out, jobs=2)
    return out, result


# --------------------------------------------------------------------------- the grid
def test_example_grid_has_the_readme_sweep():
    grid = load_grid(EXAMPLE, "walk")
    assert len(grid) == 132 and grid.columns == ("leg_mass_ratio", "link_length", "massless_legs")
    assert len({task.task_id for task in grid.tasks}) == 132
    assert [task.index for task in grid.tasks] == list(range(132))
    for task in grid.tasks:
        variant = dict(task.variant)
        values = dict(task.values)
        legs = 2 * variant["links_per_leg"] * variant["link_mass"]
        total = legs + variant["chassis_mass"]
        assert total == pytest.approx(10.0) and legs / total == pytest.approx(values["leg_mass_ratio"])
        assert variant["link_length"] == values["link_length"]
        assert dict(task.options) == {"strides": 1, "massless_legs": values["massless_legs"]}
    assert load_grid(EXAMPLE, "walk").tasks[5].task_id == grid.tasks[5].task_id, "ids are stable"


def test_grid_of_robots(tmp_path):
    path = write(tmp_path / "robots.toml", f"""
        format = 1
        robots = ["{URDF_DIR / 'planar_biped.urdf'}", {{spec = "{URDF_DIR / 'solo12.toml'}"}}]
        [grid]
        lift = ["FL", "HR"]
        [scenario]
        steps = 5
    """)
    grid = load_grid(path, "step-prep")
    assert grid.columns == ("robot", "lift") and len(grid) == 4
    row = run_task(grid.tasks[0])
    assert row["robot_name"] == "planar_biped" and row["status"] == "error"
    assert "foot to lift 'FL'; valid: ['left', 'right']" in row["failure"], "a bad task is a row, not a stop"
    row = run_task(grid.tasks[3])
    assert row["robot_name"] == "solo" and row["steps"] == 5 and row["status"] in ("stable", "unstable")


@pytest.mark.parametrize("text,pattern", [
    ("format = 1\n[grid]\nleg_lenght = [0.2, 0.3]\n",
     r"unknown grid parameter 'leg_lenght'; valid: variant parameters \['link_length', 'link_mass', "
     r".*'leg_mass_ratio'\] or 'walk' options \[.*'massless_legs', .*'strides'"),
    ("format = 1\n[variant]\nlinks = 3\n", r"unknown variant parameter 'links'; valid: \['link_length'"),
    ("format = 1\n[scenario]\ncycles = 2\n", r"'walk' has no option 'cycles'; its options: \["),
    ("format = 1\n[scenario]\nstrides = 1.5\n", r"strides = 1\.5: must be an integer"),
    ("format = 1\n[scenario]\nsolver = 'osqp'\n", r"solver = 'osqp'; valid: \['qp', 'law'\]"),
    ("format = 1\n[scenario]\nmassless_legs = 1\n", r"massless_legs = 1: must be true or false"),
    ("format = 1\n[grid]\nlink_length = [0.2, -0.1]\n",
     r"combination link_length=-0\.1: variant \{'link_length': -0\.1\}: biped parameter link_length=-0\.1"),
    ("format = 1\n[grid]\nleg_mass_ratio = [0.5, 1.2]\n",
     r"leg_mass_ratio = 1\.2: must be a number in \(0, 1\)"),
    ("format = 1\n[variant]\nlink_mass = 2.0\n[grid]\nleg_mass_ratio = [0.5]\n",
     r"leg_mass_ratio sets link_mass and chassis_mass: give it or \['link_mass'\], not both"),
    ("format = 1\n[grid]\nlink_length = []\n", r"grid\.link_length = \[\]: must be a non-empty list"),
    ("format = 1\n[grid]\nlink_length = [0.2, 0.2]\n",
     r"grid\.link_length = \[0\.2, 0\.2\]: repeats a value"),
    ("format = 1\nrobots = ['missing.urdf']\n", r"robots\[0\]: urdf file '.*missing\.urdf' does not exist"),
    ("format = 2\n", r"format = 2; this redundo reads grid format 1"),
    ("format = 1\nstrides = 2\n", r"unknown key\(s\) \['strides'\]; valid: \['format', 'variant', 'grid'"),
    ("format = 1\n[grid\n", r"is not valid TOML"),
], ids=["unknown-grid", "unknown-variant", "unknown-option", "int", "solver", "bool", "bad-variant",
        "ratio", "ratio-clash", "empty", "repeat", "missing-robot", "format",
        "top-level", "toml"])
def test_bad_grids(tmp_path, text, pattern):
    with pytest.raises(GridError, match=pattern):
        load_grid(write(tmp_path / "grid.toml", text), "walk")


def test_robots_with_variant_parameters_are_refused(tmp_path):
    path = write(tmp_path / "grid.toml", f"format = 1\nrobots = ['{URDF_DIR / 'planar_biped.urdf'}']\n"
                                         "[grid]\nlink_length = [0.3]\n")
    with pytest.raises(GridError, match=r"variant parameters \['link_length'\] do not apply to a list of"):
        load_grid(path, "walk")
    with pytest.raises(GridError, match=r"grid file '.*nowhere\.toml' does not exist"):
        load_grid(tmp_path / "nowhere.toml", "walk")


# ------------------------------------------------------------ the finding, and Dask
@pytest.mark.slow
def test_small_sweep_finds_where_massless_planning_fails(local_run):
    out, result = local_run
    rows = {(r["leg_mass_ratio"], r["massless_legs"]): r for r in result.rows}
    assert len(rows) == 4 and result.ran == 4
    for key, row in rows.items():
        assert row["max_feet_error"] < 1e-4 and row["steps_to_converge"] is not None, (key, row["failure"])
    assert rows[0.1, False]["stable"] and rows[0.1, True]["stable"], "light legs: both CoM models hold"
    assert rows[0.7, False]["stable"], f"heavy legs, redundo: {rows[0.7, False]['failure']}"
    heavy = rows[0.7, True]
    assert not heavy["stable"] and heavy["status"] == "unstable" and heavy["min_support_margin"] < -0.02
    assert heavy["failure"].startswith("CoM ") and "outside the contact soles" in heavy["failure"]
    assert cell_categories(result.rows, "leg_mass_ratio", "link_length") == {
        (0.1, 0.3): "both stable", (0.7, 0.3): "redundo stable, massless-leg planning not"}
    columns, back = read_table(out)
    assert tuple(columns) == result.columns and back == result.rows, "the CSV reads back exactly"
    assert not journal_path(out).exists()


@pytest.mark.slow  # a Dask cluster of two worker processes runs the grid again
def test_dask_cluster_gives_the_same_table(small, local_run, tmp_path):
    from distributed import LocalCluster

    _, local = local_run
    out = tmp_path / "small.parquet"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        result = run_sweep(load_grid(small, "walk"), out, dask=cluster.scheduler_address)
    columns, back = read_table(out)
    assert tuple(columns) == local.columns
    assert deterministic(back) == deterministic(local.rows), "Dask's table differs from the local one"
    assert {row["worker"] for row in back}.isdisjoint({row["worker"] for row in local.rows})
    assert result.ran == 4


def test_unreachable_scheduler_is_a_clear_error(small, tmp_path):
    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    out = tmp_path / "never.csv"
    address = f"tcp://127.0.0.1:{port}"
    with pytest.raises(SchedulerError, match=rf"cannot reach the Dask scheduler at '{address}' within 1 s"):
        run_sweep(load_grid(small, "walk"), out, dask=address, dask_timeout=1.0)
    with pytest.raises(SchedulerError, match=r"Dask scheduler address 'localhost': missing port number"):
        run_sweep(load_grid(small, "walk"), out, dask="localhost")
    assert not out.exists() and not journal_path(out).exists(), "nothing written for a sweep never run"


# --------------------------------------------------------------------- interruption
@pytest.mark.slow  # the sweep command in its own process, run twice
def test_interrupted_sweep_keeps_its_rows_and_resumes(tmp_path):
    """SIGINT half-way: the command stops its workers, writes the rows it finished and says
    so in one line (exit status 130); --resume runs only the others."""
    grid = write(tmp_path / "grid.toml", """
        format = 1
        [grid]
        leg_mass_ratio = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
        [scenario]
        massless_legs = true
        strides = 1
        samples_transfer = 25
        samples_swing = 20
        steps = 300
    """)
    out = tmp_path / "table.csv"
    argv = [sys.executable, "-m", "redundo.cli", "sweep", "walk", "--grid", str(grid), "--out", str(out),
            "--jobs", "2"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    journal = journal_path(out)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if journal.exists() and len(journal.read_text().splitlines()) >= 3:  # header + 2 rows
            break
        time.sleep(0.05)
    assert process.poll() is None, f"the sweep ended before it could be interrupted:\n{process.stderr.read()}"
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=30)
    assert process.returncode == 130, f"exit {process.returncode}\n{stdout}\n{stderr}"
    assert "redundo: interrupted: " in stderr and "--resume" in stderr, stderr
    _, kept = read_table(out)
    done = int(stderr.split("interrupted: ", 1)[1].split(" of ", 1)[0])
    assert 2 <= done < 8 and len(kept) == done, (done, len(kept))
    assert [r["task"] for r in kept] == sorted(r["task"] for r in kept)
    assert not journal.exists(), "the journal is folded into the table"
    resumed = subprocess.run([*argv, "--resume", "--quiet"], capture_output=True, text=True, env=env,
                             timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert f"; {8 - done} run now;" in resumed.stdout, resumed.stdout
    _, rows = read_table(out)
    assert [r["task"] for r in rows] == list(range(8))
    by_id = {r["task_id"]: r for r in rows}
    assert all(by_id[r["task_id"]] == r for r in kept), "the rows kept are the interrupted run's"


@pytest.mark.slow  # a sweep
def test_plot_of_the_stable_region(local_run, tmp_path):
    _, result = local_run
    path = plot_stable_region(result.rows, "leg_mass_ratio", "link_length", tmp_path / "region.png")
    assert path.stat().st_size > 5_000
    rows = [{"a": a, "b": b, "stable": a < 2, "status": "stable" if a < 2 else "refused"}
            for a in (1, 2) for b in (0.1, 0.2)]
    assert cell_categories(rows, "a", "b") == {(1, 0.1): "stable", (1, 0.2): "stable", (2, 0.1): "refused",
                                               (2, 0.2): "refused"}
    from redundo.sweep import SweepError

    with pytest.raises(SweepError, match=r"plot axis 'c' is not a column of the table"):
        cell_categories(rows, "a", "c")
