"""The step's change bound (LawParameters.max_step_change): |dq_k - dq_{k-1}| <= c as hard
bounds of the step's QP, in the reference law and the compiled controller.

- the parameter is validated (a clear error naming the value);
- :func:`redundo.law.qp.change_box` by hand: the intersection, and the position box winning
  where the two do not meet;
- a climb-step whose bound binds: the bound holds between consecutive inner steps of the log,
  and from the same state (reset, then two steps: the second bounded by the first) both laws
  take the same steps, statuses and q_next within 1e-12 (the engine test's per-step check: a
  whole run with QP-solved steps parts by ProxSuite's tolerance);
- a bound too wide to bind changes nothing: the same run, bit for bit.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from redundo.errors import InputError
from redundo.gait.schedule import GaitParameters, climb_step_trajectory
from redundo.law.controller import Controller
from redundo.law.parameters import LawParameters
from redundo.law.qp import change_box
from redundo.law.reference import ReferenceController
from redundo.objective import gait_objective
from redundo.scenarios import climb_step
from redundo.scenarios.gait_scenarios import start_feet, with_velocity_bound
from redundo.simulation.trajectory import samples_of

SHORT = GaitParameters(samples_settle=3, samples_settle_end=3, samples_transfer=20, samples_swing=15)
CHANGE = 1e-3


@pytest.mark.parametrize("bad", [0.0, -1e-3, float("nan"), float("inf"), True, "0.1"])
def test_the_bound_is_validated(bad):
    with pytest.raises(InputError, match=rf"max_step_change = {bad!r}: must be a finite number > 0"):
        LawParameters(max_step_change=bad)


def test_change_box_by_hand():
    lb, ub = np.array([-1.0, -1.0, -0.1, 0.0]), np.array([1.0, 1.0, 0.0, 0.1])
    previous = np.array([0.5, -2.0, 0.3, -0.3])
    lo, hi = change_box(lb, ub, previous, 0.2)
    # [0.3, 0.7] inside; [-2.2, -1.8] below lb: fixed at lb; [0.1, 0.5] above ub = 0: fixed at 0;
    # [-0.5, -0.1] below lb = 0: fixed at 0
    assert lo.tolist() == pytest.approx([0.3, -1.0, 0.0, 0.0])
    assert hi.tolist() == pytest.approx([0.7, -1.0, 0.0, 0.0])
    same = change_box(lb, ub, previous, None)
    assert same[0] is lb and same[1] is ub


def bounded(biped):
    return replace(with_velocity_bound(None, SHORT), max_step_change=CHANGE)


@pytest.mark.slow  # a whole scenario run
def test_the_bound_holds_in_a_run(biped):
    log = climb_step(biped, gait=SHORT, parameters=bounded(biped))
    q = log["q"]
    dq = np.diff(q, axis=0)  # the planar biped's q is Euclidean: q_{k+1} - q_k is the step
    status = log.column("status")
    change = np.abs(np.diff(dq, axis=0)).max(axis=1)
    # after a refused step (dq = 0, solver_failed) the next one starts from rest
    checked = [k for k in range(len(change)) if "solver_failed" not in (status[k], status[k + 1])]
    assert len(checked) > 0.9 * len(change)
    worst = max(change[k] for k in checked)
    assert worst <= CHANGE * (1 + 1e-9), f"|dq_k - dq_k-1| = {worst} > {CHANGE}"
    assert np.abs(dq[0]).max() <= CHANGE * (1 + 1e-9)  # the first step is from rest
    at_bound = sum(change[k] >= CHANGE * (1 - 1e-9) for k in checked)
    assert at_bound >= 50, f"the bound binds at only {at_bound} steps: the test would not test it"


@pytest.mark.slow  # a whole scenario run
def test_both_laws_take_the_same_bounded_steps(biped):
    parameters = bounded(biped)
    trajectory, terrain = climb_step_trajectory(biped, start_feet(biped), SHORT)
    log = climb_step(biped, gait=SHORT, parameters=parameters)
    targets = [target for target, _ in samples_of(biped, trajectory)]
    objective = gait_objective(biped, terrain)
    ours, theirs = Controller(biped, objective, parameters), ReferenceController(biped, objective, parameters)
    binding = 0
    for step in log.steps[::7]:
        target = targets[step["i"]]
        results = []
        for law in (ours, theirs):
            law.reset(np.array(step["q"]))
            results.append((law.step(target), law.step(target)))  # the second is bounded by the first
        (a1, a2), (b1, b2) = results
        for a, b in ((a1, b1), (a2, b2)):
            assert a.status is b.status, (step["k"], a.status, b.status)
            gap = np.max(np.abs(a.q_next - b.q_next))
            assert gap <= 1e-12, (step["k"], gap)
        assert np.abs(a1.dq).max() <= CHANGE * (1 + 1e-9)
        change = np.abs(a2.dq - a1.dq).max()
        assert change <= CHANGE * (1 + 1e-9) or a2.status == "solver_failed"
        binding += change >= CHANGE * (1 - 1e-9)
    assert binding >= 10, f"only {binding} second steps at the bound: the test would not test it"


@pytest.mark.slow  # whole scenario runs
def test_a_bound_that_never_binds_changes_nothing(biped):
    free = with_velocity_bound(None, SHORT)
    wide = replace(free, max_step_change=10.0)
    a, b = climb_step(biped, gait=SHORT, parameters=free), climb_step(biped, gait=SHORT, parameters=wide)
    assert a.column("status") == b.column("status")
    assert np.array_equal(a["q"], b["q"])
    r = climb_step(biped, gait=SHORT, parameters=wide, engine="reference")
    from test_engine import assert_same_run  # the same statuses (but a tie at a bound), q to 1e-9

    assert_same_run(b, r, "climb-step with a change bound that never binds")
