"""The gait scenarios measured as issue 3 asks: climb-step, walk, a hand-written feet file,
the disturbance, and what massless-leg planning gets wrong."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from redundo.cli import main
from redundo.errors import InputError
from redundo.gait.schedule import GaitParameters
from redundo.io.runlog import RunLog
from redundo.model.biped import BipedParameters, write_biped
from redundo.model.geometry import mean_link_length
from redundo.model.robot import Robot, load_robot
from redundo.scenarios import climb_step, disturbance, feet_file, walk
from redundo.summary import end_of_sample_errors

ROOT = Path(__file__).resolve().parent.parent
FEET_FILE = ROOT / "tools" / "examples" / "step_forward.csv"


def assert_statically_stable(log: RunLog, robot: Robot, what: str) -> None:
    """The checks of a gait run: margin, end-of-sample tracking, joint sectors, terrain."""
    worst = min(log.steps, key=lambda s: s["com_margin"])
    assert worst["com_margin"] >= 0, (
        f"{what}: CoM margin {worst['com_margin']:.4g} m at k = {worst['k']} ({worst['phase']})")
    physical = min(s["support_margin"] for s in log.steps)
    assert physical >= 0, f"{what}: CoM outside the contact soles by {-physical:.4g} m"
    errors = end_of_sample_errors(log)
    worst_i = max(errors, key=lambda i: errors[i])
    assert errors[worst_i] < 1e-4, (
        f"{what}: feet error {errors[worst_i]:.3g} m at the end of sample {worst_i}")
    q = np.array(log.column("q"))[:, robot.base_nq:]
    inside = np.all(q >= robot.joint_lower) and np.all(q <= robot.joint_upper)
    assert inside, f"{what}: a joint left its sector"
    clearance = min(s["terrain_clearance"] for s in log.steps)
    assert clearance >= 0, f"{what}: a leg {-clearance:.3g} m into the terrain"
    assert log.header["stationary"], f"{what}: did not end stationary"


def feet_on_top(log: RunLog) -> None:
    height = log.header["terrain"]["steps"][0]["height"]
    edge = log.header["terrain"]["steps"][0]["x"]
    target = np.array(log.final["feet_target"]).reshape(-1, 2)
    assert np.allclose(target[:, 1], height), f"final feet z {target[:, 1]} for a step of {height}"
    assert np.all(target[:, 0] > edge), f"final feet x {target[:, 0]}, step edge at {edge}"
    assert log.final["feet_error"] < 1e-6


@pytest.fixture(scope="module")
def biped() -> Robot:
    return load_robot()


_CLIMBS: dict[float, RunLog] = {}


def climb(robot: Robot, factor: float) -> RunLog:
    """climb-step on the default biped with a step of factor x l, run once per module."""
    if factor not in _CLIMBS:
        entries: list[dict] = []  # the list the run log's steps go to as they are made (--live's)
        _CLIMBS[factor] = climb_step(robot, gait=GaitParameters(step_height=factor * mean_link_length(robot)),
                                     entries=entries)
        assert _CLIMBS[factor].steps == entries and len(entries) > 1000  # each step as it was made
    return _CLIMBS[factor]


@pytest.mark.slow  # a whole scenario run
@pytest.mark.parametrize("factor", [0.5, 0.0, 0.25, 0.75])
def test_climb_step(biped, factor):
    log = climb(biped, factor)
    assert_statically_stable(log, biped, f"climb-step {factor} l")
    feet_on_top(log)
    phases = list(dict.fromkeys(log.column("phase")))
    assert phases == ["settle", "transfer-left", "swing-right", "transfer-right", "swing-left",
                      "settle-top", "final"], phases


VARIANTS = {"links x1.5": BipedParameters(link_length=0.375),
            "legs x2 heavier": BipedParameters(link_mass=2.0),
            "four links per leg": BipedParameters(links_per_leg=4)}


@pytest.mark.slow  # a whole scenario run
@pytest.mark.parametrize("name", list(VARIANTS))
def test_climb_step_on_variants(tmp_path, name):
    robot = load_robot(write_biped(VARIANTS[name], tmp_path, "variant")[0])
    log = climb_step(robot)
    assert_statically_stable(log, robot, f"climb-step on {name}")
    feet_on_top(log)


@pytest.mark.slow
def test_walk_six_strides(biped):
    log = walk(biped, strides=6)
    assert_statically_stable(log, biped, "walk")
    start = next(s for s in log.steps if s["i"] == 1)["q"][0]
    expected = 6 * log.header["parameters"]["stride"]
    advance = log.final["q"][0] - start
    assert abs(advance - expected) < 0.01, f"chassis advanced {advance:.4f} m for {expected:.4f} m of strides"


def test_hand_written_feet_file(biped, tmp_path):
    log = feet_file(biped, path=FEET_FILE, iterations=20)
    assert_statically_stable(log, biped, FEET_FILE.name)
    with FEET_FILE.open() as handle:
        rows = list(csv.DictReader(handle))
    assert len({s["i"] for s in log.steps}) == len(rows)
    last = rows[-1]
    assert np.allclose(log.final["feet_target"], [float(last[c]) for c in
                                                  ("left_x", "left_z", "right_x", "right_z")])


def test_feet_file_from_the_command_line(tmp_path, capsys):
    out, joints = tmp_path / "run.json", tmp_path / "joints.csv"
    assert main(["simulate", "feet", str(FEET_FILE), "--inner-iterations", "20", "--out", str(out),
                 "--joints-csv", str(joints)]) == 0
    assert "lowest CoM margin" in capsys.readouterr().out
    with joints.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0][:4] == ["t", "base_x", "base_z", "base_pitch"]
    times = [float(r[0]) for r in rows[1:]]
    assert times == sorted(times) and len(times) == 28


@pytest.fixture(scope="module")
def disturbed(biped) -> RunLog:
    return disturbance(biped, payload=4.0)


@pytest.mark.slow  # a whole scenario run
def test_disturbance_recovers_by_redundancy(biped, disturbed):
    recovery = disturbed.header["recovery"]
    assert recovery["lowest_margin"] < 0, "the payload should push the CoM out of the sole"
    assert recovery["recovery_steps"] is not None and recovery["recovery_steps"] <= 50, recovery
    hold = [s for s in disturbed.steps if s["phase"] in ("hold", "final")]
    assert max(s["feet_error"] for s in hold) < 1e-4, "the feet must stay where they are"
    assert disturbed.final["com_margin"] > 0
    assert biped.total_mass == pytest.approx(10.0), "the payload must be removed from the model after the run"
    assert biped.model.inertias[1].mass == pytest.approx(4.0)


@pytest.mark.slow  # whole scenario runs
def test_disturbance_recovery_steps_grow_with_the_payload(biped, disturbed):
    heavier = disturbance(biped, payload=12.0)
    a, b = disturbed.header["recovery"], heavier.header["recovery"]
    assert b["lowest_margin"] < a["lowest_margin"] < 0
    assert b["recovery_steps"] is not None and b["recovery_steps"] >= a["recovery_steps"]


@pytest.mark.slow  # whole scenario runs
@pytest.mark.parametrize("scenario", ["climb-step", "walk"])
def test_massless_legs_leave_the_support_where_redundo_does_not(biped, scenario):
    if scenario == "climb-step":
        massless, ours = climb_step(biped, massless_legs=True), climb(biped, 0.5)
    else:
        massless, ours = walk(biped, strides=1, massless_legs=True), walk(biped, strides=1)
    worst = min(massless.steps, key=lambda s: s["com_margin"])
    assert worst["com_margin"] < 0, f"{scenario}: the massless-leg gait never left its support"
    assert worst["model_margin"] >= 0, "the massless model should believe it is stable where it is not"
    assert worst["phase"].startswith(("swing", "transfer")), worst["phase"]
    assert min(s["com_margin"] for s in ours.steps) >= 0
    assert [s["feet_target"] for s in ours.steps if s["i"] == 5][0] == [
        s["feet_target"] for s in massless.steps if s["i"] == 5][0], "the same schedule"


def test_disturbance_bad_payload(biped):
    with pytest.raises(InputError, match="payload mass = nan"):
        disturbance(biped, payload=float("nan"))
    with pytest.raises(InputError, match="payload offset"):
        disturbance(biped, payload_offset=(0.1, float("inf"), 0.0))
