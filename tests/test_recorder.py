"""The recorder's statics, solved in batches (redundo.simulation.recorder): the same log as one
solve a step, across contact changes, payload events (the model changing mid-run) and
``every``."""

from __future__ import annotations

import pytest

from redundo.errors import InputError
from redundo.io.runlog import RunLog
from redundo.scenarios.gait_scenarios import disturbance
from redundo.simulation import trajectory
from redundo.simulation.recorder import STATICS_BATCH, Recorder


def _same_logs(a: RunLog, b: RunLog) -> None:
    assert a.header == b.header
    assert len(a.steps) == len(b.steps)
    for key in a.steps[0]:  # a log holds finite numbers only: == is bit for bit
        assert [s[key] for s in a.steps] == [s[key] for s in b.steps], key


@pytest.mark.parametrize("every", [1, 3])
def test_batched_statics_are_each_step_s(biped, monkeypatch, every):
    """A payload appears on the chassis and is removed two samples later, in single support
    after a transfer: batches of 7 steps give the log of one solve a step, bit for bit (the
    queue is solved before each event, on the model its steps ran on)."""
    logs = {}
    for batch in (1, 7):
        monkeypatch.setattr(trajectory, "STATICS_BATCH", batch)
        logs[batch] = disturbance(biped, payload=4.0, remove_after=2, hold_samples=4, every=every)
    assert biped.total_mass == pytest.approx(10.0)
    _same_logs(logs[1], logs[7])
    loaded = [s["contact_forces"] for s in logs[7].steps if s["phase"] == "hold"]
    vertical = [sum(f[2::3]) for f in loaded]
    assert max(vertical) - min(vertical) > 0.5 * 9.81 * 4.0  # the payload's weight seen by some steps only
    assert all(s["equilibrium"] in (0, 1) for s in logs[7].steps)


def test_the_batch_is_checked():
    with pytest.raises(InputError, match=r"statics batch = 0: must be an integer >= 1"):
        Recorder(("com",), batch=0)
    with pytest.raises(InputError, match=r"statics batch = True"):
        Recorder(("com",), batch=True)
    assert STATICS_BATCH > 1


@pytest.mark.parametrize("batch", [1, 7, STATICS_BATCH])
def test_the_extremes_are_the_steps_own(biped, monkeypatch, batch):
    """The header's extremes (folded in batches) name, for every margin key, the first step of
    the lowest value (the largest, for the feet error after a step and the statics' ratios),
    and the verdict's lowest margin is the support margin's: read back from the steps."""
    from redundo.scenarios import walk

    monkeypatch.setattr(trajectory, "STATICS_BATCH", batch)
    log = walk(biped, strides=1)
    steps = log.steps
    assert log.header["steps_run"] == len(steps)  # every step kept: the extremes are the columns'
    largest = ("feet_error_next", "torque_ratio", "friction_use", "zmp_offset")
    extremes = log.header["extremes"]
    assert list(extremes)[:4] == ["com_margin", "support_margin", "feet_error_next", "terrain_clearance"]
    for key, extreme in extremes.items():
        values = [s[key] for s in steps if key not in ("torque_ratio", "friction_use") or s["equilibrium"]]
        ks = [s["k"] for s in steps if key not in ("torque_ratio", "friction_use") or s["equilibrium"]]
        best = max(values) if key in largest else min(values)
        if key.startswith("zmp"):  # one value a sample: its last step's, the extreme's step
            assert extreme["value"] == best, key
            continue
        assert (extreme["value"], extreme["k"]) == (best, ks[values.index(best)]), key
    lowest = min(s["support_margin"] for s in steps)
    verdict = log.header["verdict"]
    assert verdict["lowest_margin"] == lowest and verdict["steps_outside"] == sum(
        s["support_margin"] < 0 for s in steps)
