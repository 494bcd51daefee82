"""Robots the law cannot serve are refused before the run, with the reason (issue 12).

Solo-8 (two joints per leg for the three rows of a point foot) and Bolt (a biped on point
feet: its support is a segment, never an area) are example-robot-data's own URDFs with
specs in tests/data; each is refused through the real command with exit status 1, the
reason and what would fix it. A run that completes but leaves the support exits 3 and
its verdict names the first inner step outside.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from redundo.arguments import ExitStatus
from redundo.cli import main
from redundo.errors import ScenarioError
from redundo.io import runlog
from redundo.model.robot import load_robot
from redundo.scenarios import step_prep

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize("scenario", ["step-prep", "walk", "climb-step", "crawl"])
def test_solo8_is_refused_naming_its_legs_and_rows(scenario, tmp_path, capsys):
    out = tmp_path / "solo8.json"
    status = main(["simulate", scenario, "--spec", str(DATA / "solo8.toml"), "--out", str(out)])
    err = capsys.readouterr().err
    assert status == ExitStatus.FAILED, err
    assert "leg 'FL' has 2" in err and "3 task rows of its foot (x, y, z)" in err, err
    assert "at least 3 joints" in err and "(x, z)" in err, err
    assert not out.exists(), "a refused run writes no log"


def test_bolt_step_prep_is_refused_its_support_has_no_area(tmp_path, capsys):
    out = str(tmp_path / "b.json")
    status = main(["simulate", "step-prep", "--spec", str(DATA / "bolt.toml"), "--out", out])
    err = capsys.readouterr().err
    assert status == ExitStatus.FAILED, err
    assert "stands on ['FL', 'FR']" in err and "a segment" in err and "not an area" in err, err
    assert 'sole = "rectangle"' in err, err


@pytest.mark.parametrize("scenario", ["walk", "climb-step"])
def test_bolt_gaits_are_refused_no_gait_is_statically_stable(scenario, capsys):
    assert main(["simulate", scenario, "--spec", str(DATA / "bolt.toml")]) == ExitStatus.FAILED
    err = capsys.readouterr().err
    assert "when ['FL'] swing" in err and "a point" in err, err
    assert "no gait of this robot is statically stable" in err, err


def test_the_library_refuses_too():
    """The same refusals from the library (a ScenarioError), not only from the command."""
    with pytest.raises(ScenarioError, match=r"leg 'HR' has 2 joint\(s\)"):
        step_prep(load_robot(spec=DATA / "solo8.toml"), steps=3)
    with pytest.raises(ScenarioError, match="not an area"):
        step_prep(load_robot(spec=DATA / "bolt.toml"), steps=3)


@pytest.mark.slow  # the command on a whole run
def test_an_unstable_run_exits_3_and_names_the_first_step_outside(tmp_path, capsys):
    """A 0.25 m step: every phase's end posture exists (the pre-flight passes), but at the
    scenario's timing the CoM leaves the sole; the log is written and says where."""
    out = tmp_path / "climb.json"
    status = main(["simulate", "climb-step", "--step-height", "0.25", "--out", str(out)])
    printed = capsys.readouterr().out
    assert status == ExitStatus.UNSTABLE
    log = runlog.read(out)
    verdict = log.header["verdict"]
    outside = np.flatnonzero(log["support_margin"] < 0)
    assert not verdict["stable"] and verdict["first_outside"] == int(log["k"][outside[0]])
    assert verdict["steps_outside"] == outside.size and verdict["lowest_margin"] == pytest.approx(
        float(np.min(log["support_margin"])))
    found = re.search(r"verdict: NOT statically stable: .* at k = (\d+) \(phase '([\w-]+)'", printed)
    assert found, printed
    assert int(found.group(1)) == verdict["first_outside"] and found.group(2) == verdict["phase"]
