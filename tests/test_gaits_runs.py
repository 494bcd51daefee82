"""The gaits run through the on-line law and measured (issue 12, item 1).

On every robot and gait: the CoM projection (all links) inside the contact soles' hull at
every inner step (the log's ``support_margin`` >= 0), the feet within 1e-4 m of their
targets at the end of each sample (``feet_error_next`` at its last step), TALOS's soles flat
(orientation < 1e-6 rad at the end of each sample), the joints in their sectors, the legs off
the terrain, the run stationary at its end; and what each gait is for: the body advancing
with the feet, the feet on the step's top. TALOS runs the commands a user would type
(``redundo simulate walk --spec urdf/talos_legs.toml``, ``climb-step``) at their defaults;
the others run shorter phases (30 samples a shift, 20 a swing). Each is a whole run: the
developer's quick run (``-m "not slow"``) keeps the hexapod's tripod, CI runs them all.
"""

from __future__ import annotations

import numpy as np
import pytest
from gait_checks import SPECS, Measured, measure, robot

from redundo.cli import main
from redundo.gait.schedule import GaitParameters, gait_lengths
from redundo.io import runlog
from redundo.io.runlog import RunLog
from redundo.scenarios import SCENARIOS

SHORT = GaitParameters(samples_transfer=30, samples_swing=20)


def assert_stable(m: Measured, what: str, orientation: bool = False) -> None:
    assert m.lowest_support_margin >= 0, f"{what}: CoM outside the contact soles: {m.line()}"
    assert m.verdict["stable"] and m.verdict["steps_outside"] == 0, f"{what}: verdict {m.verdict}"
    assert m.verdict["lowest_margin"] == pytest.approx(m.lowest_support_margin, abs=1e-12), m.verdict
    assert m.feet_error < 1e-4, f"{what}: {m.line()}"
    if orientation:
        assert m.orientation_error < 1e-6, f"{what}: soles not flat: {m.line()}"
    assert m.in_sectors, f"{what}: a joint left its sector"
    assert m.clearance >= 0, f"{what}: a leg in the terrain: {m.line()}"
    assert m.stationary, f"{what}: not stationary at the end"


def feet_of(log: RunLog, step: dict) -> np.ndarray:
    """The feet targets' positions (nfeet, 3) of a run log's step."""
    return np.array(step["feet_target"]).reshape(len(log.header["feet"]), -1)[:, :3]


def assert_advanced(log: RunLog, cycles: int, what: str) -> None:
    stride = log.header["parameters"]["stride"]
    first, last = feet_of(log, log.steps[0]), feet_of(log, log.final)
    np.testing.assert_allclose(last[:, 0] - first[:, 0], cycles * stride, atol=1e-12,
                               err_msg=f"{what}: every foot moves cycles x stride")
    advance = log.header["advance"]
    assert 0.9 * cycles * stride < advance < 1.1 * cycles * stride, (
        f"{what}: the body advanced {advance:.4f} m for {cycles} cycles of {stride:.4f} m")


def assert_on_top(log: RunLog, name: str) -> None:
    r = robot(name)
    step = log.header["terrain"]["steps"][0]
    feet = feet_of(log, log.final)
    soles = np.array([f.sole.length for f in r.spec.feet])
    # the feet targets are the foot points, a spherical foot's radius above its contact
    assert np.allclose(feet[:, 2], step["height"] + r.feet_radius), f"{name}: final feet z {feet[:, 2]}"
    assert np.all(feet[:, 0] - soles / 2 > step["x"]), f"{name}: final feet x {feet[:, 0]}, edge {step['x']}"


# ---------------------------------------------------------------------------------- TALOS
@pytest.fixture(scope="module")
def talos_runs(tmp_path_factory) -> dict[str, RunLog]:
    """``redundo simulate walk|climb-step --spec urdf/talos_legs.toml --out ...``, read back."""
    out = {}
    for scenario in ("walk", "climb-step"):
        path = tmp_path_factory.mktemp("talos") / f"{scenario}.json"
        assert main(["simulate", scenario, "--spec", str(SPECS["talos"]), "--out", str(path)]) == 0
        out[scenario] = runlog.read(path)
    return out


@pytest.mark.slow  # the command on a whole run
@pytest.mark.parametrize("scenario", ["walk", "climb-step"])
def test_talos_walks_and_climbs_statically_stable_with_flat_soles(talos_runs, scenario):
    log = talos_runs[scenario]
    m = measure(log, robot("talos"))
    assert_stable(m, f"TALOS {scenario}", orientation=True)
    assert m.samples == log.header["parameters"]["samples"]
    if scenario == "walk":
        assert log.header["parameters"]["pattern"] == "wave"
        assert_advanced(log, 2, "TALOS walk")
    else:
        assert_on_top(log, "talos")
        height = log.header["parameters"]["step_height"]
        assert height == pytest.approx(gait_lengths(robot("talos"), GaitParameters()).step_height)
        assert log.header["parameters"]["swings"] == 2, "a biped climbs in one swing a foot"


# ------------------------------------------------------------------------- multi-legged
@pytest.mark.parametrize(("name", "scenario", "options"), [
    pytest.param("hexapod", "crawl", {"cycles": 1}, marks=pytest.mark.slow),
    ("hexapod", "tripod", {"cycles": 1}),        # the quick run's one: whole runs, each of them
    pytest.param("hexapod", "walk", {"strides": 1}, marks=pytest.mark.slow),
    pytest.param("anymal", "crawl", {"cycles": 1}, marks=pytest.mark.slow),
    pytest.param("octopod", "crawl", {"cycles": 1}, marks=pytest.mark.slow),
    pytest.param("octopod", "walk", {"strides": 1}, marks=pytest.mark.slow),
    pytest.param("solo12", "walk", {"strides": 1}, marks=pytest.mark.slow),
])
def test_multi_legged_gaits_on_flat_ground(name, scenario, options):
    """The wave (crawl) on any number of feet, the tripods (tripod; walk's own pattern on a
    hexapod and an octopod), the crawl led by a front foot (walk on a quadruped)."""
    r = robot(name)
    log = SCENARIOS[scenario](r, gait=SHORT, **options)
    assert_stable(measure(log, r), f"{name} {scenario}")
    cycles = options.get("cycles", options.get("strides"))
    assert_advanced(log, cycles, f"{name} {scenario}")
    phases = [p for n, p in enumerate(log.column("phase")) if n == 0 or log.steps[n - 1]["phase"] != p]
    swings = [p for p in phases if p.startswith("swing-")]
    per_cycle = len(r.spec.feet) if scenario == "crawl" or name in ("solo12", "anymal") else 2
    assert len(swings) == cycles * per_cycle, swings
    if scenario == "tripod" or (scenario == "walk" and name in ("hexapod", "octopod")):
        groups = [g.split("+") for g in swings]
        assert all(len(g) == len(r.spec.feet) // 2 for g in groups), groups


@pytest.mark.slow
@pytest.mark.parametrize(("name", "pattern"), [("solo12", None), ("anymal", None), ("hexapod", None),
                                               ("hexapod", "wave")])
def test_multi_legged_robots_climb_a_step_front_feet_first(name, pattern):
    """climb-step on quadrupeds and hexapods: the step a sixth of the leg high, ahead of the
    front feet; the footprint kept, every foot walking up stride by stride, a front foot
    first."""
    r = robot(name)
    log = SCENARIOS["climb-step"](r, gait=SHORT, pattern=pattern)
    assert_stable(measure(log, r), f"{name} climb-step ({pattern or 'own'} pattern)")
    assert_on_top(log, name)
    first = next(p for p in log.column("phase") if p.startswith("swing-"))
    start = feet_of(log, log.steps[0])
    front = max(r.spec.foot_names, key=lambda f: start[r.spec.foot_names.index(f), 0])
    assert front in first[len("swing-"):].split("+"), f"{name}: first swing {first}"
