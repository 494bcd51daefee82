"""The contact-schedule generator and its gaits, on every robot, without running the law.

Robots: the paper's planar biped, TALOS's legs (3D, rectangular soles), Solo-12 and ANYmal
(example-robot-data quadrupeds), and the hexapod and octopod of tests/data. For each gait
that a robot can do, the trajectory is checked for what a contact schedule promises: one
shift of the CoM before each swing, the feet in contact still, the swinging ones smooth and
off the terrain, the CoM's target region inside the contact soles' hull and never jumping,
every foot at its goal at the end.
"""

from __future__ import annotations

import numpy as np
import pytest
from gait_checks import robot

from redundo.errors import InputError
from redundo.gait.footholds import Footholds, sole_lengths
from redundo.gait.patterns import alternating_pattern, layout_of, leading, wave_pattern
from redundo.gait.schedule import (
    GaitParameters,
    climb_step_trajectory,
    crawl_order,
    crawl_trajectory,
    gait_lengths,
    pattern_of,
    plan_swings,
    start_feet,
    tripod_trajectory,
    walk_trajectory,
)
from redundo.gait.trajectory import GROW, SHRINK, FeetTrajectory, target_supports
from redundo.model.geometry import leg_length
from redundo.model.terrain import Terrain
from redundo.objective.support import Interval

ROBOTS = ("biped", "talos", "solo12", "anymal", "hexapod", "octopod")
PARAMS = GaitParameters(samples_settle=2, samples_transfer=12, samples_swing=10)


def gaits_of(name: str) -> dict[str, tuple[FeetTrajectory, Terrain]]:
    """Every gait the robot *name* can do, with short phases."""
    r = robot(name)
    start = start_feet(r)
    out = {"walk": walk_trajectory(r, start, 2, PARAMS), "climb": climb_step_trajectory(r, start, PARAMS)}
    if len(r.spec.feet) >= 4:
        out["crawl"] = crawl_trajectory(r, start, 1, PARAMS)
        out["climb-wave"] = climb_step_trajectory(r, start, PARAMS, pattern="wave")
    if len(r.spec.feet) >= 6:
        out["tripod"] = tripod_trajectory(r, start, 2, PARAMS)
    return out


CASES = [(name, gait) for name in ROBOTS for gait in gaits_of(name)]


@pytest.fixture(scope="module")
def generated() -> dict[tuple[str, str], tuple[FeetTrajectory, Terrain]]:
    return {(name, gait): trajectory for name in ROBOTS for gait, trajectory in gaits_of(name).items()}


def runs(trajectory: FeetTrajectory) -> list[tuple[str, int, int]]:
    """(phase, first, last sample) of each run of equal consecutive phase names."""
    out: list[tuple[str, int, int]] = []
    for n, name in enumerate(trajectory.phase):
        if out and out[-1][0] == name:
            out[-1] = (name, out[-1][1], n)
        else:
            out.append((name, n, n))
    return out


# ------------------------------------------------------------------------ layouts and patterns
@pytest.mark.parametrize(("name", "sides", "wave", "groups"), [
    ("biped", [("left", "right")], [("left",), ("right",)], [("right",), ("left",)]),
    ("talos", [("left",), ("right",)], [("left",), ("right",)], [("left",), ("right",)]),
    ("solo12", [("HL", "FL"), ("HR", "FR")], [("HL",), ("FL",), ("HR",), ("FR",)], None),
    ("anymal", [("LH", "LF"), ("RH", "RF")], [("LH",), ("LF",), ("RH",), ("RF",)], None),
    ("hexapod", [("L3", "L2", "L1"), ("R3", "R2", "R1")],
     [("L3",), ("L2",), ("L1",), ("R3",), ("R2",), ("R1",)], [("L1", "L3", "R2"), ("L2", "R1", "R3")]),
    ("octopod", [("L4", "L3", "L2", "L1"), ("R4", "R3", "R2", "R1")],
     [(f,) for f in ("L4", "L3", "L2", "L1", "R4", "R3", "R2", "R1")],
     [("L1", "L3", "R2", "R4"), ("L2", "L4", "R1", "R3")]),
])
def test_front_hind_left_right_are_read_from_the_stance(name, sides, wave, groups):
    """Sides hind to front (a planar robot has one), the wave each side hind to front, left
    first; the alternating groups every other foot of a side, offset by one between sides."""
    r = robot(name)
    layout = layout_of(r, start_feet(r))
    assert list(layout.sides) == sides, layout.describe()
    assert list(wave_pattern(layout)) == wave
    if groups is None:
        with pytest.raises(InputError, match=r"give a support that is a segment.*no static stability"):
            pattern_of(r, layout, "tripod")
    else:
        assert sorted(alternating_pattern(layout)) == sorted(groups)
    order = crawl_order(r, layout.positions) if len(r.spec.feet) >= 4 else None
    if order is not None:
        assert order == tuple(f for (f,) in wave)


@pytest.mark.parametrize(("name", "first", "kind"), [
    ("biped", ("right",), "wave"), ("talos", ("left",), "wave"), ("solo12", ("FL",), "wave"),
    ("anymal", ("LF",), "wave"), ("hexapod", ("L1", "L3", "R2"), "tripod"),
    ("octopod", ("L1", "L3", "R2", "R4"), "tripod"),
])
def test_the_robots_own_pattern_leads_with_a_front_foot(name, first, kind):
    """walk's and climb-step's default: the alternating groups where what they leave standing
    can hold the CoM (every group's support has an area), else the wave; the cycle starts
    with the group of the front-most foot (a biped leads with its front foot)."""
    r = robot(name)
    layout = layout_of(r, start_feet(r))
    pattern = pattern_of(r, layout)
    assert pattern[0] == first, pattern
    assert (len(pattern[0]) > 1) == (kind == "tripod")
    turned = leading(wave_pattern(layout), layout)
    assert sorted(turned) == sorted(wave_pattern(layout)) and layout.front_most() in turned[0]


def test_patterns_that_cannot_be_statically_stable_are_refused():
    biped, solo = robot("biped"), robot("solo12")
    with pytest.raises(InputError, match=r"crawl \(wave gait\) is for robots with a 3D base and at least 4 "
                                         r"feet.*\(a biped walks: the scenario walk\)"):
        crawl_order(biped, start_feet(biped))
    with pytest.raises(InputError, match=r"tripod pattern on solo: when \['FL', 'HR'\] swing, the feet left "
                                         r"standing \['FR', 'HL'\] give a support that is a segment"):
        tripod_trajectory(solo, start_feet(solo), 1, PARAMS)
    with pytest.raises(InputError, match=r"crawl order \['FL', 'FR', 'HL'\]: must name each of the feet"):
        crawl_trajectory(solo, start_feet(solo), 1, PARAMS, order=("FL", "FR", "HL"))
    with pytest.raises(InputError, match=r"gait pattern 'trot'; valid: \['wave', 'tripod'\]"):
        climb_step_trajectory(solo, start_feet(solo), PARAMS, pattern="trot")


# ------------------------------------------------------------------------------ the defaults
@pytest.mark.parametrize("name", ROBOTS)
def test_lengths_default_to_fractions_of_the_leg(name):
    r = robot(name)
    L = leg_length(r)
    lengths = gait_lengths(r, GaitParameters())
    assert lengths.leg == L
    assert (lengths.clearance, lengths.step_height, lengths.step_gap, lengths.top_margin) == pytest.approx(
        (L / 15, L / 6, L / 30, L / 20), rel=1e-12)
    assert lengths.stride == pytest.approx(0.2 * L, rel=1e-12), "no robot here has feet closer than that"
    given = gait_lengths(r, GaitParameters(stride=0.01, clearance=0.02, step_height=0.03))
    assert (given.stride, given.clearance, given.step_height) == (0.01, 0.02, 0.03)


def test_the_stride_is_capped_where_a_hind_foot_steps_towards_the_next():
    """Feet of a side 0.04 m apart (a hexapod squeezed along x): the wave (hind first) and the
    tripod (the hind foot of a side with the front one) may not step further than 0.04 m; a
    biped whose front foot steps first never brings its feet closer, so is not capped."""
    hexapod = robot("hexapod")
    start = start_feet(hexapod)
    start[:, 0] *= 0.2  # hips 0.2 m apart: feet 0.04 m apart
    layout = layout_of(hexapod, start)
    for pattern in (wave_pattern(layout), pattern_of(hexapod, layout, "tripod")):
        assert gait_lengths(hexapod, GaitParameters(), start, pattern).stride == pytest.approx(0.04)
    biped = robot("biped")
    start = start_feet(biped)
    start[:, 0] *= 0.5  # soles (0.1 m) 0.025 m apart
    assert gait_lengths(biped, GaitParameters(), start).stride == pytest.approx(0.2 * leg_length(biped))


# ------------------------------------------------------------------------------- footholds
def test_footholds_skip_the_edge_zone_and_stop_at_the_goal():
    terrain = Terrain.with_step(0.5, 0.1)
    goals = np.array([[0.9, 0.1, 0.1]])
    footholds = Footholds(goals, 0.15, terrain, np.array([0.1]), gap=0.02, margin=0.05)
    x, path = np.array([0.2, 0.1, 0.0]), []
    while not footholds.at_goal(0, x):
        x = footholds.landing(0, x)
        path.append(x)
    xs = [round(float(p[0]), 12) for p in path]
    # 0.35 (sole to 0.4, before the zone [0.48, 0.55]), 0.5 would touch it: past it at 0.6, 0.75, goal
    assert xs == [0.35, 0.6, 0.75, 0.9], xs
    assert [float(p[2]) for p in path] == pytest.approx([0.0, 0.1, 0.1, 0.1])
    assert all(p[1] == 0.1 for p in path)
    assert np.array_equal(Footholds(goals, None, terrain, np.array([0.1])).landing(0, np.zeros(3)), goals[0])
    with pytest.raises(InputError, match=r"stride = -0\.1 m: must be a finite number > 0"):
        Footholds(goals, -0.1, terrain, np.array([0.1]))


def test_plan_swings_refuses_goals_it_cannot_reach():
    r = robot("biped")
    layout = layout_of(r, start_feet(r))
    backwards = Footholds(layout.positions + [[1e-3, 0, 0], [1e-3, 0, 0]], 1e-7, Terrain.flat(),
                          sole_lengths(r.spec))
    with pytest.raises(InputError, match=r"do not reach their goals in 3 cycles"):
        plan_swings(layout, wave_pattern(layout), backwards, max_cycles=3)


# --------------------------------------------------------------------------- every schedule
@pytest.mark.parametrize(("name", "gait"), CASES)
def test_each_swing_follows_a_shift_onto_the_feet_that_stay(generated, name, gait):
    trajectory, _ = generated[(name, gait)]
    feet = trajectory.feet
    phases = runs(trajectory)
    end = "settle-top" if gait.startswith("climb") else "settle"
    assert phases[0][0] == "settle" and phases[-1][0] == end
    middle = phases[1:-1]
    assert len(middle) % 2 == 0 and middle, [p[0] for p in phases]
    for (shift, a, b), (swing, c, d) in zip(middle[::2], middle[1::2], strict=True):
        group = tuple(swing[len("swing-"):].split("+"))
        staying = tuple(f for f in feet if f not in group)
        assert shift == (f"transfer-{staying[0]}" if len(staying) == 1 else f"unload-{'+'.join(group)}")
        for n in range(a, b + 1):
            assert trajectory.contacts[n] == feet and trajectory.stance[n] == staying, (n, shift)
        for n in range(c, d + 1):
            assert trajectory.contacts[n] == staying == trajectory.stance[n], (n, swing)
        assert b - a + 1 == PARAMS.samples_transfer and d - c + 1 == PARAMS.samples_swing


@pytest.mark.parametrize(("name", "gait"), CASES)
def test_feet_stand_still_and_swing_smoothly_off_the_terrain(generated, name, gait):
    """A foot in contact does not move; a swinging one moves at most 4 x its range / samples
    per sample (the minimum-jerk profile's bound, tests/test_gait.py) and its sole stays above
    the terrain under it; a swing rises before it moves forward."""
    trajectory, terrain = generated[(name, gait)]
    r = robot(name)
    positions = trajectory.positions
    for n in range(1, len(trajectory)):
        for k, foot in enumerate(trajectory.feet):
            moved = np.abs(positions[n, k] - positions[n - 1, k]).max()
            if foot in trajectory.contacts[n]:
                assert moved <= 1e-12, f"{gait} sample {n}: {foot} in contact moved by {moved} m"
    for phase, a, b in runs(trajectory):
        if not phase.startswith("swing-"):
            continue
        for foot in phase[len("swing-"):].split("+"):
            k = trajectory.feet.index(foot)
            path = positions[a - 1:b + 1, k]
            span = np.ptp(path, axis=0)
            jump = np.abs(np.diff(path, axis=0)).max(axis=0)
            assert np.all(jump <= 4.0 * span / (b - a + 1) + 1e-12), f"{gait} {phase} {foot}: jumps {jump}"
            assert path[1, 2] > path[0, 2] and np.allclose(path[1, :2], path[0, :2], atol=1e-12)
            half = r.spec.foot(foot).sole.length / 2
            for x, _, z in path:
                floor = terrain.highest_under(x - half, x + half)
                assert z >= floor - 1e-12, f"{gait} {phase}: sole in the step"


@pytest.mark.parametrize(("name", "gait"), CASES)
def test_every_foot_ends_at_its_goal(generated, name, gait):
    trajectory, terrain = generated[(name, gait)]
    r = robot(name)
    start, end = trajectory.positions[0], trajectory.positions[-1]
    np.testing.assert_allclose(end[:, 1], start[:, 1], atol=1e-12, err_msg="a foot moved sideways")
    if not gait.startswith("climb"):
        cycles = 2 if gait in ("walk", "tripod") else 1
        stride = gait_lengths(r, PARAMS).stride
        np.testing.assert_allclose(end[:, 0] - start[:, 0], cycles * stride, atol=1e-12)
        return
    (step,) = terrain.steps
    soles = sole_lengths(r.spec)
    assert step.x == pytest.approx(np.max(start[:, 0] + soles / 2) + gait_lengths(r, PARAMS).step_gap)
    np.testing.assert_allclose(end[:, 2], terrain.ground + step.height, atol=1e-12, err_msg="not on top")
    assert np.all(end[:, 0] - soles / 2 >= step.x + gait_lengths(r, PARAMS).top_margin - 1e-12)
    # every landing of the climb: the sole on one level, clear of the edge zone
    lengths = gait_lengths(r, PARAMS)
    for phase, _, b in runs(trajectory):
        if phase.startswith("swing-"):
            for foot in phase[len("swing-"):].split("+"):
                k = trajectory.feet.index(foot)
                x = trajectory.positions[b, k, 0]
                assert x + soles[k] / 2 < step.x - lengths.step_gap + 1e-12 or \
                    x - soles[k] / 2 >= step.x + lengths.top_margin - 1e-12, f"{phase} lands on the edge"


def test_a_biped_climbs_in_one_swing_a_foot_as_in_the_paper(generated):
    """The paper's fig. 4 on the planar biped: the front foot onto the step leaving room for
    the rear sole behind it, then the rear foot just past the edge; TALOS the same, side by
    side. A quadruped keeps its footprint and walks up stride by stride."""
    for name in ("biped", "talos"):
        r = robot(name)
        trajectory, terrain = generated[(name, "climb")]
        phases = [p for p, _, _ in runs(trajectory)]
        first, second = ("right", "left") if name == "biped" else ("left", "right")
        assert phases == ["settle", f"transfer-{second}", f"swing-{first}", f"transfer-{first}",
                          f"swing-{second}", "settle-top"], phases
        lengths = gait_lengths(r, PARAMS)
        edge, end = terrain.steps[0].x, trajectory.positions[-1]
        soles = sole_lengths(r.spec)
        rear = edge + lengths.top_margin + soles / 2
        if name == "biped":
            front = rear[0] + soles[0] / 2 + lengths.top_margin + soles[1] / 2
            np.testing.assert_allclose(end[:, 0], [rear[0], front], atol=1e-12)
        else:
            np.testing.assert_allclose(end[:, 0], rear, atol=1e-12)
    trajectory, _ = generated[("solo12", "climb")]
    footprint = trajectory.positions[-1, :, :2] - trajectory.positions[0, :, :2]
    assert np.allclose(footprint, footprint[0]), "the footprint is kept"
    swings = [p for p, _, _ in runs(trajectory) if p.startswith("swing-")]
    assert swings[:4] == ["swing-FL", "swing-HR", "swing-FR", "swing-HL"] and len(swings) > 8, swings


def test_a_biped_standing_wider_than_its_hips_closes_up_before_it_climbs(tmp_path):
    """A biped whose nominal stance puts its front foot ahead of its hip (three and four
    links: feet 0.356 m apart, hips 0.25 m) first brings its hind foot up on the ground, the
    top margin behind the front sole, then climbs as in the paper; the front foot's landing
    is the same. The bundled biped (feet under the hips) and TALOS do not."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from test_law_stability import BIPEDS, write_biped

    from redundo.gait.schedule import closing_swings
    from redundo.model.robot import load_robot

    r = load_robot(write_biped(tmp_path, "biped", **BIPEDS["three and four links"]))
    start = start_feet(r)
    lengths = gait_lengths(r, PARAMS)
    trajectory, terrain = climb_step_trajectory(r, start, PARAMS)
    phases = [p for p, _, _ in runs(trajectory)]
    assert phases == ["settle", "transfer-right", "swing-left", "transfer-left", "swing-right",
                      "transfer-right", "swing-left", "settle-top"], phases
    soles = sole_lengths(r.spec)
    closed = trajectory.positions[runs(trajectory)[2][2]]
    np.testing.assert_allclose(closed[0], [start[1, 0] - soles.mean() - lengths.top_margin, 0.0, start[0, 2]],
                               atol=1e-12)
    edge = terrain.steps[0].x
    rear = edge + lengths.top_margin + soles[0] / 2
    np.testing.assert_allclose(trajectory.positions[-1, :, 0],
                               [rear, rear + soles.mean() + lengths.top_margin], atol=1e-12)
    for name in ("biped", "talos"):
        b = robot(name)
        assert closing_swings(b, layout_of(b, start_feet(b)), sole_lengths(b.spec), lengths.top_margin) == []


def _points(region) -> np.ndarray:
    return np.array([[region.lo, 0.0], [region.hi, 0.0]]) if isinstance(region, Interval) else region.points


def _distance(p: np.ndarray, region) -> float:
    """Of a point (x, y) to a region [m] (0 inside)."""
    return max(0.0, -region.margin(np.array([p[0], p[1], 0.0])))


def hausdorff(a, b) -> float:
    """Between two convex regions (their vertices' distances to the other) [m]."""
    return max(max(_distance(p, b) for p in _points(a)), max(_distance(p, a) for p in _points(b)))


LONG = GaitParameters(samples_settle=2, samples_transfer=40, samples_swing=10)


@pytest.mark.parametrize(("name", "gait"), [c for c in CASES if c[1] in ("walk", "climb", "tripod")])
def test_the_com_region_lies_in_the_contact_soles_and_never_jumps(name, gait):
    """Each sample's target region is inside the hull H of its contact soles (the physical
    support). When a foot lands, the region does not jump from the stance soles' hull P to H
    (Hausdorff distance d(P, H)): over a shift of N samples no point of it moves further per
    sample than 2 (the s-curve's peak speed) x (d(P, H) / (GROW N) + d(H, S) / (SHRINK N)),
    S the new stance soles' hull (its leading side leaving P over GROW = 0.9 of the shift, its
    trailing side reaching S over SHRINK = 1 of it)."""
    from redundo.objective.support import support_from_feet

    r = robot(name)
    start = start_feet(r)
    trajectory, _ = {"walk": lambda: walk_trajectory(r, start, 1, LONG),
                     "climb": lambda: climb_step_trajectory(r, start, LONG),
                     "tripod": lambda: tripod_trajectory(r, start, 1, LONG)}[gait]()
    regions = target_supports(r.spec, trajectory)
    grown = 0
    for phase, a, b in runs(trajectory):
        for n in range(a, b + 1):
            physical = support_from_feet(r.spec, trajectory.positions[n], trajectory.contacts[n])
            worst = max(_distance(p, physical) for p in _points(regions[n]))
            assert worst <= 1e-9, f"{gait} sample {n} ({phase}): region {worst} m outside the soles"
        if a == 0 or set(trajectory.stance[a]) == set(trajectory.contacts[a]):
            continue
        feet = trajectory.positions[a]
        held = support_from_feet(r.spec, feet, trajectory.stance[a - 1])
        hull = support_from_feet(r.spec, feet, trajectory.contacts[a])
        stance = support_from_feet(r.spec, feet, trajectory.stance[a])
        jump = hausdorff(held, hull)
        bound = 2.0 * (jump / GROW + hausdorff(hull, stance) / SHRINK) / (b - a + 1)
        moves = [hausdorff(regions[n - 1], regions[n]) for n in range(a, b + 1)]
        assert max(moves) <= bound + 1e-12, f"{gait} {phase}: the region moves {max(moves)} m in a sample"
        grown += jump > 0
        assert hausdorff(regions[b], stance) <= 1e-12, f"{gait} {phase}: does not end on the stance soles"
    assert grown >= 1, "no shift after a landing was checked"
