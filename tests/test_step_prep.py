"""The paper's first simulation, measured as the issue asks, on the biped and its variants."""

from __future__ import annotations

import numpy as np
import pytest

from redundo.io.runlog import RunLog
from redundo.law.parameters import LawParameters, StepStatus, Target
from redundo.law.reference import RedundancyLaw
from redundo.model.biped import BipedParameters, write_biped
from redundo.model.robot import Robot, load_robot
from redundo.model.state import compute_state
from redundo.objective.objective import default_objective
from redundo.scenarios import step_prep
from redundo.summary import entry_step

VARIANTS = {
    "default": None,
    "links x1.5": BipedParameters(link_length=0.375),
    "legs x2 heavier": BipedParameters(link_mass=2.0),
    "four links per leg": BipedParameters(links_per_leg=4),
}


@pytest.fixture(scope="module", params=list(VARIANTS))
def robot(request, tmp_path_factory) -> Robot:
    params = VARIANTS[request.param]
    if params is None:
        return load_robot()
    urdf, _ = write_biped(params, tmp_path_factory.mktemp("variant"), "variant")
    return load_robot(urdf)


@pytest.fixture(scope="module")
def runs(robot: Robot) -> dict[str, RunLog]:
    """The run with each solver, and with the QP sent to ProxSuite at every step."""
    logs = {solver: step_prep(robot, solver=solver) for solver in ("qp", "law")}
    logs["proxsuite"] = step_prep(robot, solver="qp", parameters=LawParameters(qp_shortcut=False))
    return logs


@pytest.mark.slow  # whole scenario runs
@pytest.mark.parametrize("solver", ["qp", "law"])
def test_com_enters_the_stance_sole_and_stays(runs, solver):
    log = runs[solver]
    assert log.steps[0]["com_margin"] < 0, "the stance must start with the CoM outside the left sole"
    k_in = entry_step(log)
    assert k_in is not None and k_in <= 100, f"CoM entered the sole (for good) at k = {k_in}, want <= 100"
    assert log.final["com_margin"] > 0
    assert log.final["support"]["contacts"] == ["left"]


@pytest.mark.parametrize("solver", ["qp", "law"])
def test_feet_are_tracked(runs, solver):
    errors = np.array(runs[solver].column("feet_error"))
    assert errors.max() < 1e-3, f"largest feet error {errors.max():.3g} m"
    assert errors[-1] < 1e-6, f"final feet error {errors[-1]:.3g} m"


@pytest.mark.parametrize("solver", ["qp", "law"])
def test_run_ends_stationary_and_centred(runs, solver):
    log = runs[solver]
    assert log.header["stationary"], f"not stationary after {len(log.steps)} steps"
    ng = np.array(log.column("null_gradient"))
    assert ng[-1] < 1e-6 * ng.max(), f"final null gradient {ng[-1]:.3g}, largest {ng.max():.3g}"
    tilt0, tilt1 = log.steps[0]["tilt"][0], log.final["tilt"][0]
    assert abs(tilt1) < abs(tilt0) / 5, f"tilt {tilt0:.4f} -> {tilt1:.4f} rad"
    lo, hi = log.header["ranges"]["height"]
    mid = 0.5 * (lo + hi)
    h0, h1 = log.steps[0]["height"], log.final["height"]
    assert lo < h1 < hi
    assert abs(h1 - mid) < abs(h0 - mid), f"height {h0:.4f} -> {h1:.4f} m, middle {mid:.4f} m"


@pytest.mark.parametrize("solver", ["qp", "law"])
def test_penalty_never_increases_once_inside(runs, solver):
    log = runs[solver]
    k_in = entry_step(log)
    total = np.array(log.penalty("total"))[k_in:]
    rise = np.diff(total) / np.abs(total[:-1])
    assert rise.max() <= 1e-6, f"V rose by {rise.max():.3g} (relative) at k = {k_in + int(rise.argmax())}"
    com = log.penalty("com")
    assert com[-1] < com[k_in], f"V_G {com[k_in]:.4g} at entry, {com[-1]:.4g} at the end"


@pytest.mark.parametrize("other", ["law", "proxsuite"])
def test_solvers_agree_over_the_whole_run(runs, other):
    qp, law = np.array(runs["qp"].column("q")), np.array(runs[other].column("q"))
    assert qp.shape == law.shape, f"runs of {len(qp)} and {len(law)} steps"
    assert np.abs(qp - law).max() < 1e-6
    assert set(runs[other].column("status")) == {"ok"}, "no hard bound should be active in step-prep"


def test_qp_step_equals_closed_form_along_the_run(robot, runs):
    """From each of a sample of the run's configurations, both solvers give the same step."""
    log = runs["qp"]
    objective = default_objective(robot)
    target_task = np.array(log.steps[0]["feet_target"])
    from redundo.objective.support import Interval

    sup = log.steps[0]["support"]
    target = Target(target_task, Interval(sup["lo"], sup["hi"], tuple(sup["contacts"])))
    law = RedundancyLaw(robot, objective, LawParameters(qp_shortcut=False), solver="qp")
    shortcut = RedundancyLaw(robot, objective, LawParameters(), solver="qp")
    checked = 0
    for step in log.steps[:: max(1, len(log.steps) // 15)]:
        state = compute_state(robot, np.array(step["q"]))
        penalty = objective.evaluate(state, target)
        analysis = law.analyse(state, target, penalty)
        for zeta in (0.1 * step["zeta"], step["zeta"]):
            dq_qp, status = law.solve_qp(analysis, zeta, state.q)
            assert status is StepStatus.OK
            dq_law = law.solve_closed_form(analysis, zeta)
            assert np.abs(dq_qp - dq_law).max() < 1e-8, f"ProxSuite, k = {step['k']}, zeta = {zeta}"
            dq_kkt, status = shortcut.solve_qp(analysis, zeta, state.q)
            assert status is StepStatus.OK
            assert np.abs(dq_kkt - dq_qp).max() < 1e-8, f"KKT shortcut, k = {step['k']}, zeta = {zeta}"
            checked += 1
    assert checked >= 10
