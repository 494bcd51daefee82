"""A payload the controller does not know (disturbance --unknown-payload), measured.

- the estimator (redundo.physics.estimator) from exact force-sensor readings: the mass and
  the CoM's ground projection converge geometrically, their errors falling by exactly
  1 - gamma per reading, on the planar biped and on TALOS;
- the scenario: the simulated robot carries 4 kg the controller's model does not; the true
  CoM margin goes negative (the controller does not know), recovers within a few inner
  steps, the feet stay within 1e-4 m, the estimated CoM converges to the true one, and the
  controller's model is given back its own inertias afterwards;
- the command line runs it and reports the estimate.
"""

from __future__ import annotations

import numpy as np
import pytest

from redundo.cli import main
from redundo.io.runlog import RunLog
from redundo.model.stance import stance
from redundo.physics.estimator import PayloadEstimator
from redundo.scenarios import disturbance, step_prep
from redundo.scenarios.gait_scenarios import Payload
from redundo.simulation.plant import Plant, copy_robot


@pytest.mark.parametrize("robot_name,gain", [("biped", 0.2), ("biped", 0.7), ("talos", 0.2)])
def test_the_estimate_converges_geometrically_from_exact_readings(request, robot_name, gain):
    robot = request.getfixturevalue(robot_name)
    q = stance(robot, tilt=0.0) if robot_name == "talos" else np.array(step_prep(robot).final["q"])
    contacts = robot.spec.foot_names if robot_name == "talos" else ("left",)
    true = copy_robot(robot)
    mass = 0.05 * robot.total_mass
    Payload(mass, (0.02, 0.01, 0.0)).attach(true)
    axes = 1 if robot.planar else 2  # a sagittal model has no lateral CoM to estimate
    plant = Plant(true, controller_robot=robot)
    measurement, result = plant.measure(q, contacts)
    assert result.equilibrium, "the readings are the true equilibrium's"
    estimator = PayloadEstimator(robot, gain)
    errors, masses = [], []
    n = 60
    for _ in range(n):
        estimator.update(q, measurement)
        errors.append(float(np.linalg.norm((estimator.com(q) - plant.com(q))[:axes])))
        masses.append(abs(estimator.mass - mass))
    # (the readings' own error: the force QP's, 1e-9 of the weight, about 1e-9 kg)
    assert masses[0] == pytest.approx((1 - gain) * mass, rel=1e-7)
    ratios = np.array(masses[1:5]) / np.array(masses[:4])
    assert ratios == pytest.approx(1 - gain, rel=1e-4), "the mass error falls by 1 - gamma per reading"
    early = errors[:8]
    assert np.all(np.diff(early) < 0), "the CoM estimate gets better at every reading"
    assert early[-1] <= 2 * (1 - gain) ** 7 * early[0], "as fast as the mass: (1 - gamma)^n"
    assert errors[-1] < 1e-8, errors[-1]
    assert robot.model.inertias[1].mass == pytest.approx(true.model.inertias[1].mass - mass), "untouched"


@pytest.fixture(scope="module")
def unknown(biped) -> RunLog:
    return disturbance(biped, payload=4.0, unknown_payload=True)


@pytest.mark.slow  # a whole scenario run
def test_the_controller_recovers_from_a_payload_it_does_not_know(biped, unknown):
    h = unknown.header
    assert h["parameters"]["unknown_payload"] is True
    recovery, estimate = h["recovery"], h["estimate"]
    assert recovery["lowest_margin"] < 0, "the true CoM leaves the sole: the controller does not know"
    assert recovery["recovery_steps"] is not None and recovery["recovery_steps"] <= 10, recovery
    assert unknown.final["com_margin"] > 0.01
    hold = [s for s in unknown.steps if s["phase"] in ("hold", "final")]
    assert max(s["feet_error"] for s in hold) < 1e-4, "the feet stay where they are"
    assert estimate["largest_feet_error"] < 1e-4
    assert estimate["final_error"] < 1e-6, "the estimated CoM converges to the true one"
    assert estimate["convergence_steps"] is not None and estimate["convergence_steps"] <= 60, estimate
    assert estimate["estimated_mass"] == pytest.approx(4.0, rel=1e-6)
    # before the payload: the estimate is the model (nothing to learn)
    before = [s for s in unknown.steps if s["k"] < recovery["appeared_at_k"]]
    assert max(s["com_estimate_error"] for s in before) < 1e-6
    first = next(s for s in unknown.steps if s["k"] == recovery["appeared_at_k"])
    assert first["com_estimate_error"] > 0.01 and first["estimate_margin"] > 0 > first["com_margin"], \
        "at the payload's appearance the controller believes itself inside while the robot is not"
    assert biped.model.inertias[1].mass == pytest.approx(4.0), "the controller's model is given back"
    assert biped.total_mass == pytest.approx(10.0)


@pytest.mark.slow  # whole scenario runs
def test_a_known_payload_is_learnt_faster(biped, unknown):
    known = disturbance(biped, payload=4.0)
    assert "com_estimate" not in known.steps[0]
    a, b = known.header["recovery"], unknown.header["recovery"]
    assert a["lowest_margin"] < 0 and b["lowest_margin"] <= a["lowest_margin"]
    assert a["recovery_steps"] <= b["recovery_steps"]


@pytest.mark.slow
def test_the_command_line_reports_the_estimate(tmp_path, capsys):
    out = tmp_path / "unknown.json"
    rc = main(["simulate", "disturbance", "--payload", "4", "--unknown-payload", "--steps", "200",
               "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 3, "the true CoM left the sole for a few steps: not statically stable"
    assert "payload unknown to the controller: estimated 4 kg of 4 kg" in text
    assert "recovered in" in text
