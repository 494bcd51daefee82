"""The robot x scenario table of the README and docs/robots.md (tools/robot_table.py).

The slow test regenerates the whole table from measured runs and compares it with both pages'
committed copies, character for character; the others check the pieces the table is made of
on real runs and real refusals: a refusal's short reason, a robot outside a scenario's class,
an unstable run's cell naming the verdict's first step outside, and the pages' markers.
"""

from __future__ import annotations

import importlib.util
import io
import sys
from pathlib import Path

import pytest

from redundo.gait.schedule import GaitParameters
from redundo.io import runlog
from redundo.model.robot import load_robot
from redundo.scenarios import climb_step

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / "tools" / "robot_table.py"


def _tool():
    spec = importlib.util.spec_from_file_location("robot_table", TOOL)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("robot_table", module)
    spec.loader.exec_module(module)
    return module


table = _tool()
LOADERS = {name: load for name, _, load in table.ROBOTS}
OPTIONS = {scenario: options for scenario, options, _ in table.SCENARIOS}


def committed_block(page: Path) -> str:
    text = page.read_text()
    start, end = text.index(table.BEGIN), text.index(table.END)
    return text[start:end + len(table.END)]


@pytest.mark.slow  # every scenario on every robot: a few minutes
def test_the_committed_tables_are_the_measured_ones():
    """Regenerated from the runs, not read back: the README's and docs/robots.md's blocks are
    what the runs give now (python tools/robot_table.py rewrites them)."""
    progress = io.StringIO()
    cells = table.measure(out=progress)
    measured = table.block(cells)
    for page in table.PAGES:
        assert committed_block(page) == measured, (
            f"{page.relative_to(ROOT)}: its robot table is stale; run python tools/robot_table.py\n"
            + progress.getvalue())
    outcomes = {cell.outcome for cell in cells.values()}
    assert outcomes <= {"works", "unstable", "stopped", "refused", "n/a"}
    # what the any-robot issue asks the table to show, read from the measured cells
    for robot in ("talos_legs", "hexapod", "solo12", "anymal"):
        assert cells[robot, "climb-step"].outcome == "works", cells[robot, "climb-step"]
    assert cells["talos_legs", "walk"].outcome == cells["hexapod", "tripod"].outcome == "works"
    assert cells["solo12", "crawl"].outcome == cells["anymal", "crawl"].outcome == "works"
    for scenario, _, _ in table.SCENARIOS:
        assert cells["solo8", scenario].outcome in ("refused", "n/a"), cells["solo8", scenario]
        assert cells["bolt", scenario].outcome in ("refused", "n/a"), cells["bolt", scenario]


def test_solo8_and_bolt_cells_give_the_preflights_reason_shortened():
    assert table.run_cell(LOADERS["solo8"], "walk", OPTIONS["walk"]) == table.Cell(
        "refused", "refused: 2 joints a leg, 3 task rows (x, y, z)")
    assert table.run_cell(LOADERS["bolt"], "step-prep", OPTIONS["step-prep"]) == table.Cell(
        "refused", "refused: stands on FL, FR (stance): a segment")
    assert table.run_cell(LOADERS["bolt"], "walk", OPTIONS["walk"]) == table.Cell(
        "refused", "refused: FL swings, FR stands: a point")


def test_a_robot_outside_a_scenarios_class_is_not_run_and_says_why():
    assert table.run_cell(LOADERS["planar_biped"], "crawl", OPTIONS["crawl"]) == table.Cell(
        "n/a", "n/a: needs a 3D base, 4 feet or more")
    assert table.run_cell(LOADERS["solo12"], "tripod", OPTIONS["tripod"]) == table.Cell(
        "n/a", "n/a: FL, HR swing, FR, HL stand: a segment")
    assert table.robot_class(LOADERS["hexapod"](), "tripod") is None
    assert table.robot_class(LOADERS["solo12"](), "crawl") is None


@pytest.mark.slow  # a whole scenario run
def test_an_unstable_run_is_a_cell_naming_the_verdicts_first_step_outside(tmp_path):
    """A 0.25 m step on the paper's biped (tests/test_preflight.py: the pre-flight passes,
    the CoM leaves the sole at the scenario's timing)."""
    log = climb_step(load_robot("planar_biped"), gait=GaitParameters(step_height=0.25))
    verdict = log.header["verdict"]
    assert not verdict["stable"] and verdict["steps_outside"] > 0
    cell = table.judge(log)
    assert cell.outcome == "unstable"
    assert cell.text == (f"unstable: outside from k = {verdict['first_outside']} ({verdict['phase']}), "
                         f"{verdict['steps_outside']} steps, down to {1e3 * verdict['lowest_margin']:.1f} mm")
    assert verdict["lowest_margin"] < 0 and "down to -" in cell.text
    runlog.write(tmp_path / "climb.json", log)  # the same cell from the log read back
    assert table.judge(runlog.read(tmp_path / "climb.json")) == cell


def test_check_mode_reports_a_stale_page_and_writes_nothing(tmp_path):
    page = tmp_path / "page.md"
    text = f"# title\n\n{table.BEGIN}\nold\n{table.END}\n\nafter\n"
    page.write_text(text)
    new = f"{table.BEGIN}\nnew\n{table.END}"
    assert table.update((page,), new, check=True) == [page] and page.read_text() == text
    assert table.update((page,), new, check=False) == [page]
    assert page.read_text() == f"# title\n\n{new}\n\nafter\n"
    assert table.update((page,), new, check=True) == []
    page.write_text("no markers\n")
    with pytest.raises(SystemExit, match="no <!-- robot-table:begin -->"):
        table.update((page,), new, check=True)


def test_both_pages_hold_one_marked_table():
    for page in table.PAGES:
        text = page.read_text()
        assert text.count(table.BEGIN) == 1 and text.count(table.END) == 1, page
        rows = [line for line in committed_block(page).splitlines() if line.startswith("| ")]
        assert len(rows) == 1 + len(table.ROBOTS), page  # the heading and a row per robot
