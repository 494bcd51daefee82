"""The benchmark runs at a tiny size so that it cannot rot (no timing is asserted)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from redundo.bench import FORMAT, markdown, read_result, run, support_centre, table
from redundo.cli import main
from redundo.errors import InputError
from redundo.objective.support import Interval, Polygon

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_benchmark_runs_and_reports_every_figure_per_robot():
    result = run(steps=3, repeats=2, links=(3, 4))
    assert result["format"] == FORMAT and set(result["robots"]) == {"biped", "solo12", "talos_legs"}
    for name, robot in result["robots"].items():
        for key in ("floor", "redundo_qp", "redundo_qp_proxsuite", "redundo_law", "reference_qp", "breakdown",
                    "pink", "ratios"):
            assert key in robot, (name, key)
        assert set(robot["breakdown"]) == {"kernel_evaluate", "kernel_first_trial", "step", "python_rest"}
        assert robot["redundo_qp"]["n"] == 3 * 2 and robot["breakdown"]["step"]["n"] == 3 * 2
        assert robot["floor"]["floor"]["n"] >= 3 * 2, "at least one QP per step is replayed"
        ratios = robot["ratios"]
        over_floor = ratios["redundo_qp_over_floor"]
        assert over_floor["of_medians"] == pytest.approx(
            robot["redundo_qp"]["median_us"] / robot["floor"]["floor"]["median_us"], rel=1e-12)
        assert over_floor["round_min"] <= over_floor["ratio"] <= over_floor["round_max"]
        assert result["ratios"][name]["redundo_qp_over_floor"] == over_floor["ratio"]
        if robot["pink"]["daqp"]:
            pink = ratios["pink_daqp_over_redundo_qp"]["ratio"]
            daqp, ours = robot["pink"]["daqp"]["median_us"], robot["redundo_qp"]["median_us"]
            assert ratios["pink_daqp_over_redundo_qp"]["of_medians"] == pytest.approx(daqp / ours, rel=1e-12)
            assert ratios["pink_over_redundo_qp"]["ratio"] <= pink
    assert result["robots"]["solo12"]["nv"] == 18 and result["robots"]["talos_legs"]["task_rows"] == 12
    assert set(result["variants"]) == {"3", "4"} and result["variants"]["4"]["nv"] == 11
    assert result["machine"]["load_average"] and result["seconds"] > 0
    text = table(result)
    assert "floor: both" in text and "TALOS's legs" in text and "Pink (its faster solver)" in text


def test_pink_holds_the_feet_and_moves_the_com_towards_the_support():
    """Pink's problem is a real one: its feet stay put (the hard rows) while the CoM moves."""
    pytest.importorskip("pink")
    import numpy as np

    from redundo.bench import _problem, pink_run
    from redundo.model.robot import URDF_DIR, load_robot
    from redundo.model.state import compute_state

    robot = load_robot(spec=URDF_DIR / "solo12.toml")
    q0, target = _problem(robot)
    seen: list[np.ndarray] = []
    pink_run(robot, 20, "daqp", lambda q: seen.append(q.copy()))()
    assert len(seen) == 20
    first, last = compute_state(robot, q0), compute_state(robot, seen[-1])
    assert np.max(np.abs(last.task - target.task)) < 1e-6, "the feet rows are hard equalities"
    centre = support_centre(target.support)
    assert np.linalg.norm(last.com[:2] - centre) < 0.1 * np.linalg.norm(first.com[:2] - centre)


def test_support_centre():
    assert support_centre(Interval(-1.0, 3.0)).tolist() == [1.0, 0.0]
    assert support_centre(Polygon([[0, 0], [2, 0], [2, 1], [0, 1]])).tolist() == [1.0, 0.5]


@pytest.mark.slow  # the benchmark
def test_bench_command_writes_json_and_its_markdown(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--steps", "2", "--repeats", "1", "--robots", "biped", "--json", str(out)]) == 0
    document = json.loads(out.read_text())
    assert document["steps"] == 2 and set(document["robots"]) == {"biped"} and "ratios" in document
    assert "redundo, qp" in capsys.readouterr().out
    assert main(["bench", "--markdown", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.strip() == markdown(read_result(out)) and "| **redundo qp / floor** |" in printed


def test_bench_refuses_zero_steps(capsys):
    assert main(["bench", "--steps", "0"]) == 1
    assert "--steps 0" in capsys.readouterr().err


def test_bench_refuses_an_unknown_robot():
    with pytest.raises(InputError, match="robots \\['atlas'\\]"):
        run(steps=1, repeats=1, robots=("atlas",))


def test_readme_tables_are_the_committed_result():
    """The benchmarks page's tables are `redundo bench --markdown tools/figures/bench.json`,
    the result its figures come from (regenerated with `redundo bench --json` on demand)."""
    result = read_result(ROOT / "tools" / "figures" / "bench.json")
    page = (ROOT / "docs" / "benchmarks.md").read_text()
    assert markdown(result) in page
    assert result["steps"] == 200 and result["repeats"] == 10, "the benchmarks page quotes a full run"


def test_markdown_refuses_a_file_that_is_not_a_result(tmp_path, capsys):
    bad = tmp_path / "bench.json"
    bad.write_text('{"steps": 3}')
    assert main(["bench", "--markdown", str(bad)]) == 1
    assert "no ['format', 'robots'" in capsys.readouterr().err
    bad.write_text('{"steps": 3, "floor": {}, "redundo_qp": {}}')
    assert main(["bench", "--markdown", str(bad)]) == 1
    assert "older redundo bench" in capsys.readouterr().err
