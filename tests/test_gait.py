"""Unit tests of the gait: terrain, feet trajectories, contact schedules, the gait
constraints, the feet-file reader, the reachability check, the payload and the joints CSV.

Real robot models throughout (the ``biped``, ``four_link_biped`` and ``solo12`` fixtures
of ``conftest.py``); nothing of redundo is mocked.

Bounds used below, from the minimum-jerk polynomial m(s) = 10 s^3 - 15 s^4 + 6 s^5:
its peak speed is 15/8 = 1.875, its peak acceleration 10/sqrt(3) ~ 5.77 and its peak
jerk 60 (at both ends). The swing's horizontal motion is m((s - lift) / (1 - 2 lift))
with lift = 0.2 (speed factor 1/0.6) and its vertical one m(2 s) (speed factor 2), so a
coordinate whose range over a swing of N samples is R moves by at most ~3.75 R / N per
sample and its second differences are at most ~23.1 R / N^2.
"""

from __future__ import annotations

import csv
import json
import math
import re

import numpy as np
import pinocchio as pin
import pytest
from helpers import aim, central_difference
from hypothesis import HealthCheck, assume, example, given, note, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from redundo.errors import InputError, ScenarioError
from redundo.gait.schedule import (
    GaitParameters,
    climb_step_trajectory,
    gait_lengths,
    hold_trajectory,
    walk_trajectory,
)
from redundo.gait.trajectory import (
    GROW,
    SHRINK,
    FeetTrajectory,
    minimum_jerk,
    read_feet_file,
    s_curve,
    swing_profile,
    target_supports,
    write_feet_csv,
)
from redundo.io.joints_csv import joint_columns, write_joints_csv
from redundo.model.geometry import leg_length, mean_link_length
from redundo.model.robot import Robot
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.model.terrain import Step, Terrain
from redundo.objective import (
    CenterOfMassInSupport,
    ChassisCenterOfMassInSupport,
    TerrainClearance,
    leg_points,
)
from redundo.objective.support import Interval
from redundo.scenarios.gait_scenarios import Payload, climb_step
from redundo.simulation.trajectory import run_trajectory

SETTINGS = settings(deadline=None, max_examples=30,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
PLANAR = ("biped", "four_link_biped")
SPEED = 4.0  # > 3.75: per-sample jump bound, in ranges per sample (module doc)
ACCEL = 24.0  # > 23.1: second-difference bound, in ranges per sample^2 (module doc)


# ----------------------------------------------------------------------------- helpers
def start_feet(robot: Robot) -> np.ndarray:
    return np.array(compute_state(robot, stance(robot, tilt=0.0)).feet_position)


def runs(trajectory: FeetTrajectory) -> list[tuple[str, int, int]]:
    """(phase, first sample, last sample) of each run of equal consecutive phase names."""
    out: list[tuple[str, int, int]] = []
    for n, name in enumerate(trajectory.phase):
        if out and out[-1][0] == name and out[-1][2] == n - 1:
            out[-1] = (name, out[-1][1], n)
        else:
            out.append((name, n, n))
    return out


def swings(trajectory: FeetTrajectory) -> list[tuple[str, int, int, int]]:
    """(phase, first, last, foot index) of every run in which one foot is off the ground."""
    out = []
    for name, a, b in runs(trajectory):
        off = [k for k, f in enumerate(trajectory.feet) if f not in trajectory.contacts[a]]
        if off:
            assert len(off) == 1, f"{name}: several feet off the ground: {off}"
            out.append((name, a, b, off[0]))
    return out


def gaits(robot: Robot) -> dict[str, tuple[FeetTrajectory, Terrain]]:
    start = start_feet(robot)
    params = GaitParameters()
    return {
        "climb": climb_step_trajectory(robot, start, params),
        "walk": walk_trajectory(robot, start, 2, params),
        "hold": (hold_trajectory(robot, start, robot.spec.foot_names[0], 0.1 * mean_link_length(robot), 5,
                                 params), Terrain.flat()),
    }


@pytest.fixture(scope="module")
def trajectories(request) -> dict[str, dict[str, tuple[FeetTrajectory, Terrain]]]:
    return {name: gaits(request.getfixturevalue(name)) for name in PLANAR}


def reference_distances(terrain: Terrain, points: np.ndarray) -> np.ndarray:
    """Signed distance of each point to the ground half-plane and to each step's quadrant
    {x >= edge, z <= top}, written from the geometry, independently of Terrain.distances."""
    rows = []
    for x, _, z in np.atleast_2d(points):
        row = [z - terrain.ground]
        top = terrain.ground
        for s in terrain.steps:
            top += s.height
            if top <= terrain.ground:
                continue
            if x < s.x or z > top:  # outside: Euclidean distance to the quadrant
                row.append(math.hypot(max(s.x - x, 0.0), max(z - top, 0.0)))
            else:  # inside: minus the distance to the nearer face
                row.append(-min(x - s.x, top - z))
        rows.append(row)
    return np.array(rows)


def kink_distance(terrain: Terrain, points: np.ndarray) -> float:
    """Smallest distance of the points to a line on which a piece's distance is not C^1
    (the edge's vertical and horizontal lines, the inside diagonal)."""
    best = math.inf
    for x, _, z in np.atleast_2d(points):
        top = terrain.ground
        for s in terrain.steps:
            top += s.height
            best = min(best, abs(x - s.x), abs(z - top))
            if x >= s.x and z <= top:
                best = min(best, abs((top - z) - (x - s.x)) / math.sqrt(2))
    return best


def near_stance(robot: Robot, v: np.ndarray) -> np.ndarray:
    return pin.integrate(robot.model, stance(robot, tilt=0.0), v)


@pytest.fixture(scope="module")
def biped_stance(biped) -> np.ndarray:
    return stance(biped, tilt=0.0)


# ======================================================================== 1. trajectories
def test_minimum_jerk_ends_and_clipping():
    s = np.array([-0.5, 0.0, 0.5, 1.0, 1.5])
    np.testing.assert_allclose(minimum_jerk(s), [0.0, 0.0, 0.5, 1.0, 1.0], atol=1e-15,
                               err_msg="minimum_jerk at -0.5, 0, 1/2, 1, 1.5")
    grid = np.linspace(0, 1, 1001)
    assert np.all(np.diff(minimum_jerk(grid)) >= 0), "minimum_jerk is not monotonic on [0, 1]"
    h = 1e-5
    for end in (0.0, 1.0):
        speed = (minimum_jerk(end + h) - minimum_jerk(end - h)) / (2 * h)
        accel = (minimum_jerk(end + h) - 2 * minimum_jerk(end) + minimum_jerk(end - h)) / h**2
        assert abs(speed) < 1e-8 and abs(accel) < 1e-3, f"s = {end}: speed {speed}, acceleration {accel}"


@settings(max_examples=300, deadline=None)
@given(s=st.floats(allow_nan=False, allow_infinity=True), ramp=st.floats(1e-3, 0.25))
@example(s=0.1, ramp=0.1).via("a branch's end")
@example(s=0.4, ramp=0.1).via("a branch's end")
@example(s=0.5, ramp=0.1).via("the middle")
def test_s_curve_of_one_number_is_the_array_s(s, ramp):
    """One number takes the branch it needs in plain floats: the array path's value, bit for bit."""
    one, many = s_curve(s, ramp), float(s_curve(np.array([s]), ramp)[0])
    assert one.shape == () and float(one) == many
    assert math.copysign(1.0, float(one)) == math.copysign(1.0, many)


@pytest.mark.parametrize("ramp", [0.1, 0.05, 0.25])
def test_s_curve_is_rest_to_rest_with_a_trapezoidal_acceleration(ramp):
    """Ends at rest, clipped, monotonic, point-symmetric; acceleration continuous, a
    trapezoid of peak 4 / (1 - 2 ramp) (the default's 5 and jerk 50 below the minimum-jerk
    polynomial's 5.77 and 60), peak speed 2."""
    np.testing.assert_allclose(s_curve([-0.5, 0.0, 0.5, 1.0, 1.5], ramp), [0.0, 0.0, 0.5, 1.0, 1.0],
                               atol=1e-15)
    h = 1e-4
    grid = np.linspace(0, 1, 10001)
    x = s_curve(grid, ramp)
    assert np.all(np.diff(x) >= 0), "s_curve is not monotonic on [0, 1]"
    np.testing.assert_allclose(x + x[::-1], 1.0, atol=1e-12, err_msg="not point-symmetric about (1/2, 1/2)")
    speed = np.gradient(x, h)
    accel = np.diff(x, 2) / h**2
    peak = 4 / (1 - 2 * ramp)
    assert speed.max() == pytest.approx(2.0, abs=1e-6)
    assert accel.max() == pytest.approx(peak, rel=1e-3) and accel.min() == pytest.approx(-peak, rel=1e-3)
    assert np.abs(np.diff(accel)).max() <= peak / ramp * h * 1.01, "the acceleration jumps"
    for end in (0.0, 1.0):
        assert abs(accel[0 if end == 0 else -1]) <= peak / ramp * h * 1.01
    if ramp == 0.1:
        jerk = np.abs(np.diff(accel)).max() / h
        assert peak < 5.77 and jerk == pytest.approx(50.0, rel=1e-3)
    with pytest.raises(InputError, match="ramp"):
        s_curve(0.5, 0.0)


P0 = np.array([-0.125, 0.04, 0.0])
P1 = np.array([0.2875, 0.04, 0.125])
APEX = 0.175


def test_swing_profile_ends_apex_and_vertical_lift():
    s = np.linspace(0, 1, 401)
    path = swing_profile(P0, P1, APEX, s)
    np.testing.assert_allclose(path[0], P0, atol=1e-15, err_msg="swing does not start at p0")
    np.testing.assert_allclose(path[-1], P1, atol=1e-15, err_msg="swing does not end at p1")
    assert path[200, 2] == pytest.approx(APEX, abs=1e-15), f"z at s = 1/2: {path[200, 2]}, apex {APEX}"
    assert path[:, 2].max() <= APEX + 1e-15, f"z overshoots the apex: {path[:, 2].max()}"
    rising, falling = s <= 0.2, s >= 0.8
    assert np.all(path[rising, 0] == P0[0]) and np.all(path[rising, 1] == P0[1]), \
        f"the foot moves horizontally while lifting: x = {path[rising, 0]}"
    assert np.all(np.diff(path[rising, 2]) > 0), "z does not increase while lifting"
    np.testing.assert_allclose(path[falling, :2], np.broadcast_to(P1[:2], (falling.sum(), 2)), atol=1e-15,
                               err_msg="the foot moves horizontally while landing")
    assert np.all(np.diff(path[falling, 2]) < 0), "z does not decrease while landing"
    assert np.all(np.diff(path[:, 0]) >= 0), "x goes backwards"
    with pytest.raises(InputError, match=r"apex z = 0\.1 below an end"):
        swing_profile(P0, P1, 0.1, s)


def test_swing_profile_continuity_and_zero_velocity_at_the_ends():
    span = np.array([abs(P1[0] - P0[0]), 0.0, APEX - min(P0[2], P1[2])])
    for n in (10, 40, 200):
        path = swing_profile(P0, P1, APEX, np.linspace(0, 1, n + 1))
        jump = np.abs(np.diff(path, axis=0)).max(axis=0)
        assert np.all(jump <= SPEED * span / n + 1e-15), f"{n} samples: jumps {jump} > {SPEED * span / n}"
    h = 1e-4
    for end in (0.0, 1.0):
        inner = end + (h if end == 0 else -h)
        a, b = swing_profile(P0, P1, APEX, np.array([end, inner]))
        velocity = np.abs(b - a) / h
        assert np.all(velocity <= 1e-5 * span.max()), f"velocity at s = {end}: {velocity}"
        # one-sided second difference over 2 h' (h' = h / 10): ~ 480 h' dz there, peak 23 dz
        a, b, c = swing_profile(P0, P1, APEX, end + (inner - end) * np.array([0.0, 0.1, 0.2]))
        acceleration = np.abs(a - 2 * b + c) / (h / 10) ** 2
        assert np.all(acceleration <= 0.01 * span.max()), f"acceleration at s = {end}: {acceleration}"


def test_swing_profile_is_c2():
    """Third differences on a fine grid over [-0.05, 1.05] stay within the jerk bound: the
    acceleration has no jump (at lift-off, s = lift, s = 1/2, s = 1 - lift, touch-down)."""
    h = 1e-3
    s = np.arange(-0.05, 1.05 + h / 2, h)
    path = swing_profile(P0, P1, APEX, s)
    third = np.abs(np.diff(path, 3, axis=0)) / h**3
    bound = np.array([60 / 0.6**3 * abs(P1[0] - P0[0]), 1e-6, 480 * (APEX - min(P0[2], P1[2]))])
    worst = third.max(axis=0)
    assert np.all(worst <= 1.1 * bound + 1e-6), \
        f"jerk {worst} > {1.1 * bound} at s = {s[third.argmax(axis=0)]}: acceleration not continuous"
    second = np.abs(np.diff(path, 2, axis=0)) / h**2
    assert np.all(second[:40] < 1e-9) and np.all(second[-40:] < 1e-9), \
        "acceleration is not zero just outside [0, 1]"


@pytest.mark.parametrize("robot_name", PLANAR)
@pytest.mark.parametrize("gait", ["climb", "walk", "hold"])
def test_generated_trajectories_are_continuous_and_smooth(trajectories, robot_name, gait):
    trajectory, _ = trajectories[robot_name][gait]
    positions = trajectory.positions
    assert np.allclose(np.diff(trajectory.t), GaitParameters().dt), "times are not every dt"
    for name, a, b, k in swings(trajectory):
        n = b - a + 1
        seg = positions[max(a - 1, 0):b + 2, k]  # with the samples just before and after
        span = seg.max(axis=0) - seg.min(axis=0)
        jump = np.abs(np.diff(seg, axis=0)).max(axis=0)
        second = np.abs(np.diff(seg, 2, axis=0)).max(axis=0)
        assert np.all(jump <= SPEED * span / n + 1e-12), \
            f"{gait} {name}: per-sample jumps {jump} > {SPEED * span / n} (range {span}, {n} samples)"
        assert np.all(second <= ACCEL * span / n**2 + 1e-12), \
            f"{gait} {name}: second differences {second} > {ACCEL * span / n**2}"
    # Everywhere else nothing moves, so the bounds hold over the whole trajectory too.
    total = np.abs(np.diff(positions, axis=0)).max()
    assert total <= SPEED * np.ptp(positions, axis=0).max() / GaitParameters().samples_swing, \
        f"{gait}: largest jump {total}"


@pytest.mark.parametrize("robot_name", PLANAR)
@pytest.mark.parametrize("gait", ["climb", "walk", "hold"])
def test_feet_in_contact_do_not_move(trajectories, robot_name, gait):
    trajectory, _ = trajectories[robot_name][gait]
    for n in range(1, len(trajectory)):
        for k, foot in enumerate(trajectory.feet):
            if foot in trajectory.contacts[n]:
                moved = np.abs(trajectory.positions[n, k] - trajectory.positions[n - 1, k]).max()
                assert moved <= 1e-12, \
                    f"{gait} sample {n} ({trajectory.phase[n]}): foot {foot} in contact moved by {moved} m"


@pytest.mark.parametrize("robot_name", PLANAR)
@pytest.mark.parametrize("gait", ["climb", "walk"])
def test_swing_rises_vertically_before_moving_horizontally(trajectories, robot_name, gait):
    trajectory, _ = trajectories[robot_name][gait]
    found = swings(trajectory)
    assert len(found) >= 2, f"{gait}: swings {found}"
    for name, a, b, k in found:
        path = trajectory.positions[a - 1:b + 1, k]  # from the last sample on the ground
        p0, p1 = path[0], path[-1]
        n = b - a + 1
        moving = np.flatnonzero(np.any(np.abs(path[:, :2] - p0[:2]) > 1e-12, axis=1))
        first = int(moving[0])
        assert first >= 0.2 * n, f"{gait} {name}: moves horizontally at swing sample {first} of {n}"
        assert np.all(np.diff(path[:first + 1, 2]) > 0), f"{gait} {name}: z does not rise before moving"
        apex = path[:, 2].max()
        assert path[first, 2] - p0[2] > 0.1 * (apex - p0[2]), \
            f"{gait} {name}: barely off the ground when it moves forward: z = {path[first, 2]}"
        arrived = np.flatnonzero(np.any(np.abs(path[:, :2] - p1[:2]) > 1e-12, axis=1))
        last = int(arrived[-1])
        assert n - last >= 0.2 * n, f"{gait} {name}: still moving horizontally at swing sample {last} of {n}"
        assert path[last, 2] - p1[2] > 0.1 * (apex - p1[2]), \
            f"{gait} {name}: already down when it stops moving forward: z = {path[last, 2]}"
        assert np.all(np.diff(path[last:, 2]) < 0), f"{gait} {name}: z does not fall after arriving"


@pytest.mark.parametrize("robot_name", PLANAR)
@pytest.mark.parametrize("clearance", [None, 0.08])
def test_climb_apex_clears_the_terrain_under_the_whole_sole(request, robot_name, clearance):
    robot = request.getfixturevalue(robot_name)
    params = GaitParameters(clearance=clearance)
    trajectory, terrain = climb_step_trajectory(robot, start_feet(robot), params)
    wanted = gait_lengths(robot, params).clearance
    for name, a, b, k in swings(trajectory):
        half = robot.spec.foot(trajectory.feet[k]).sole.length / 2
        path = trajectory.positions[a:b + 1, k]
        floor = terrain.highest_under(path[:, 0].min() - half, path[:, 0].max() + half)
        apex = path[:, 2].max()
        assert apex >= floor + wanted - 1e-12, \
            f"{name}: apex z = {apex} does not clear the terrain ({floor}) under the sole by {wanted}"
        for x, _, z in path:
            under = terrain.highest_under(x - half, x + half)
            assert z >= under - 1e-12, f"{name}: sole at x = {x}, z = {z} is below the terrain ({under})"


@pytest.mark.parametrize("robot_name", PLANAR)
def test_climb_ends_on_the_step_top(request, robot_name):
    robot = request.getfixturevalue(robot_name)
    start = start_feet(robot)
    trajectory, terrain = climb_step_trajectory(robot, start, GaitParameters())
    (step,) = terrain.steps
    assert step.height == pytest.approx(leg_length(robot) / 6), f"step {step}"
    assert step.x > start[:, 0].max(), f"step edge {step.x} not ahead of the feet {start[:, 0]}"
    for k, foot in enumerate(trajectory.feet):
        x, _, z = trajectory.positions[-1, k]
        half = robot.spec.foot(foot).sole.length / 2
        assert z == pytest.approx(terrain.ground + step.height, abs=1e-12), \
            f"{foot} ends at z = {z}: not on top"
        assert x - step.x >= half - 1e-12, f"{foot} ends at x = {x}: sole not on the top (edge {step.x})"
    assert trajectory.contacts[-1] == trajectory.feet, f"last contacts {trajectory.contacts[-1]}"


def test_walk_and_hold_end_where_asked(biped):
    start = start_feet(biped)
    stride = 0.2 * leg_length(biped)  # = 0.6 l: three equal links
    walk, terrain = walk_trajectory(biped, start, 3, GaitParameters())
    assert terrain == Terrain.flat(), f"walk terrain {terrain}"
    np.testing.assert_allclose(walk.positions[-1] - start, np.tile([3 * stride, 0, 0], (2, 1)), atol=1e-12,
                               err_msg="each foot should advance by strides x stride")
    hold = hold_trajectory(biped, start, "right", 0.03, 7, GaitParameters())
    np.testing.assert_allclose(hold.positions[-1] - start, [[0, 0, 0.03], [0, 0, 0]], atol=1e-12,
                               err_msg="left foot lifted by 0.03 m, right foot still")
    assert hold.phase[-7:] == ("hold",) * 7 and hold.contacts[-1] == ("right",), hold.phase[-8:]


# ============================================================================= 2. terrain
STAIRS = Terrain(0.02, (Step(0.2, 0.125), Step(0.45, 0.1)))


@SETTINGS
@given(x=st.floats(0.05, 0.6), z=st.floats(-0.05, 0.35))
@example(x=0.1, z=0.1)  # ahead of the first face
@example(x=0.1, z=0.3)  # beyond the first corner
@example(x=0.3, z=0.2)  # above the first top, ahead of the second face
@example(x=0.3, z=0.13)  # inside the first step, nearer its top
@example(x=0.21, z=0.03)  # inside the first step, nearer its face
@example(x=0.5, z=0.3)  # above the second top
@example(x=0.5, z=-0.03)  # under the ground's level
def test_terrain_distances_signs_values_and_gradients(x, z):
    terrain = STAIRS
    point = np.array([[x, 0.01, z]])
    assume(kink_distance(terrain, point) > 1e-6)
    d, grad = terrain.distances(point)
    expected = reference_distances(terrain, point)
    note(f"d = {d}, expected {expected}")
    assert d.shape == (1, 3) and grad.shape == (1, 3, 3), f"shapes {d.shape}, {grad.shape}"
    np.testing.assert_allclose(d, expected, atol=1e-15, err_msg=f"distances at ({x}, {z})")
    inside = [z <= terrain.ground] + [x >= s.x and z <= top for s, top in
                                      zip(terrain.steps, (0.145, 0.245), strict=True)]
    assert [bool(v <= 0) for v in d[0]] == inside, f"signs {d[0]} for inside {inside}"
    h = 1e-8
    fd = np.empty((3, 3))
    for a in range(3):
        e = np.zeros(3)
        e[a] = h
        fd[:, a] = (terrain.distances(point + e)[0][0] - terrain.distances(point - e)[0][0]) / (2 * h)
    np.testing.assert_allclose(grad[0], fd, atol=1e-4, err_msg=f"gradients at ({x}, {z})")
    np.testing.assert_allclose(np.linalg.norm(grad[0], axis=1), 1.0, atol=1e-12,
                               err_msg="a distance's gradient has unit norm")
    assert terrain.clearance(point) == pytest.approx(d.min()), "clearance is the smallest distance"


def test_terrain_heights_and_clearance():
    terrain = STAIRS
    assert terrain.height_at(0.0) == 0.02
    assert terrain.height_at(0.2 - 1e-9) == 0.02, "below the edge: the ground"
    assert terrain.height_at(0.2) == pytest.approx(0.145), "at the edge: the top"
    assert terrain.height_at(1.0) == pytest.approx(0.245)
    assert terrain.highest_under(0.0, 0.1) == 0.02
    assert terrain.highest_under(0.1, 0.25) == pytest.approx(0.145), "a range across the first edge"
    assert terrain.highest_under(0.1, 0.5) == pytest.approx(0.245), "a range across both edges"
    assert terrain.highest_under(0.3, 0.4) == pytest.approx(0.145)
    inside = np.array([[0.25, 0.0, 0.12]])  # 0.025 under the first top, 0.05 past its edge
    assert terrain.clearance(inside) == pytest.approx(-0.025, abs=1e-15), terrain.distances(inside)
    deep = np.array([[0.21, 0.0, 0.0]])  # under the ground's level: inside both pieces
    assert terrain.clearance(deep) == pytest.approx(-0.02, abs=1e-15), terrain.distances(deep)
    above = np.array([[0.1, 0.0, 0.3], [0.3, 0.0, 0.2]])
    assert terrain.clearance(above) == pytest.approx(0.055, abs=1e-15), terrain.distances(above)
    assert Terrain.with_step(0.3, 0.0).distances(above)[0].shape == (2, 1), "a zero step is no piece"


@pytest.mark.parametrize(("make", "pattern"), [
    (lambda: Step(0.2, -0.1), r"height = -0\.1"),
    (lambda: Step(float("nan"), 0.1), r"x = nan"),
    (lambda: Step(0.2, float("inf")), r"height = inf"),
    (lambda: Step("0.2", 0.1), r"x = '0\.2'"),
    (lambda: Terrain(float("nan")), r"ground = nan"),
    (lambda: Terrain(0.0, (Step(0.3, 0.1), Step(0.2, 0.1))), r"x = \[0\.3, 0\.2\].*increasing"),
    (lambda: Terrain.with_step(0.2, -0.05), r"height = -0\.05"),
])
def test_terrain_bad_input(make, pattern):
    with pytest.raises(InputError, match=pattern):
        make()


def test_terrain_non_numeric_ground():
    with pytest.raises(InputError, match="ground"):
        Terrain("0")  # type: ignore[arg-type]


# ==================================================================== 3. terrain constraint
SHIN_STEP = Terrain.with_step(-0.1, 0.2)  # just ahead of the left shin (x = -0.125, z in [0, 0.25])
# and a second, taller step just behind the right shin (x = 0.125): at the stance the leg
# points are in every region of both pieces (outside ahead of the face, outside beyond the
# corner, above the top, inside nearer the top, inside nearer the face)
SHIN_STAIRS = Terrain(0.0, (Step(-0.1, 0.2), Step(0.1, 0.3)))


@SETTINGS
@given(v=arrays(float, 9, elements=st.floats(-0.08, 0.08)))
def test_terrain_clearance_values_and_jacobian(biped, v):
    q = near_stance(biped, v)
    state = compute_state(biped, q)
    points, _ = leg_points(state, biped)
    assume(kink_distance(SHIN_STAIRS, points) > 1e-4)
    scale = 0.05
    constraint = TerrainClearance(biped, SHIN_STAIRS, scale)
    support = Interval(-0.2, 0.2, ("left", "right"))
    s, ds = constraint.evaluate(state, aim(support))
    # values: the leg points from Pinocchio's own placements, distances from the geometry
    model, data = biped.model, biped.model.createData()
    pin.framesForwardKinematics(model, data, q)
    own = []
    for leg in biped.legs:
        chain = [data.oMi[j].translation for j in leg.joint_ids]
        chain.append(data.oMf[biped.feet_frames[leg.foot]].translation)
        for a, b in zip(chain[:-1], chain[1:], strict=True):
            own += [a, 0.5 * (a + b)]
    own = np.array(own)
    expected = -reference_distances(SHIN_STAIRS, own).reshape(-1) / scale
    note(f"s = {s}")
    assert s.shape == (3 * len(own),) and ds.shape == (3 * len(own), biped.nv), f"{s.shape}, {ds.shape}"
    np.testing.assert_allclose(s, expected, atol=1e-12, err_msg="terrain clearance values")
    aimed = aim(support)
    fd = central_difference(biped, q, lambda qq: constraint.evaluate(compute_state(biped, qq), aimed)[0])
    np.testing.assert_allclose(ds, fd, atol=1e-6, rtol=1e-6, err_msg="terrain clearance Jacobian")


def test_terrain_clearance_sees_the_shin_in_the_step(biped, biped_stance):
    """At the stance, the step ahead of the left shin is 0.025 m from it; its right leg
    stands inside the step (0.075 m under the top): the constraint says so."""
    state = compute_state(biped, biped_stance)
    s, _ = TerrainClearance(biped, SHIN_STEP, 0.05).evaluate(state, aim(Interval(-0.2, 0.2)))
    step_rows = s[1::2]  # (point, piece) rows: piece 1 is the step
    points, _ = leg_points(state, biped)
    left_shin = int(np.argmin(np.abs(points[:, 0] + 0.125) + np.abs(points[:, 2] - 0.125)))
    assert step_rows[left_shin] == pytest.approx(-0.025 / 0.05, abs=1e-9), (points[left_shin], step_rows)
    assert step_rows.max() == pytest.approx(0.075 / 0.05, abs=1e-9), f"deepest point: {step_rows}"


# ====================================================================== 4. chassis-only CoM
@SETTINGS
@given(v=arrays(float, 9, elements=st.floats(-0.1, 0.1)), loaded=st.booleans())
def test_chassis_com_constraint_jacobian(biped, v, loaded):
    """The biped's chassis CoM is at its base joint's origin; a payload on the chassis moves
    it off (a lever), which the Jacobian's rotation term must then account for."""
    q = near_stance(biped, v)
    support = Interval(-0.15, 0.1, ("left",))
    constraint = ChassisCenterOfMassInSupport()
    load = Payload(2.0, (0.12, 0.0, 0.06))
    if loaded:
        load.attach(biped)
    try:
        lever = biped.model.inertias[1].lever.copy()
        assert (np.abs(lever).max() > 0.01) == loaded, f"chassis lever {lever} (payload: {loaded})"
        def values(qq: np.ndarray) -> np.ndarray:
            return constraint.evaluate(compute_state(biped, qq), aim(support))[0]

        s, ds = constraint.evaluate(compute_state(biped, q), aim(support))
        fd = central_difference(biped, q, values)
    finally:
        load.detach(biped)
    np.testing.assert_allclose(ds, fd, atol=1e-7, rtol=1e-7, err_msg="chassis CoM constraint Jacobian")
    data = biped.model.createData()
    pin.forwardKinematics(biped.model, data, q)
    x = data.oMi[1].act(lever)[0]
    np.testing.assert_allclose(s, [(x - 0.1) / 0.125, (-0.15 - x) / 0.125], atol=1e-12,
                               err_msg="chassis CoM constraint values")


def test_chassis_com_differs_from_the_full_com(biped, biped_stance):
    model = biped.model
    masses = np.array([model.inertias[j].mass for j in range(1, model.njoints)])
    assert masses[1:].sum() / masses.sum() == pytest.approx(0.6), f"leg mass fraction of {masses}"
    q = near_stance(biped, np.array([0.0, 0.0, 0.0, 0.2, -0.1, 0.1, -0.2, 0.1, 0.0]))
    state = compute_state(biped, q)
    support = Interval(-0.05, 0.05)
    s_chassis, ds_chassis = ChassisCenterOfMassInSupport().evaluate(state, aim(support))
    s_full, ds_full = CenterOfMassInSupport().evaluate(state, aim(support))
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    legs_com = sum(model.inertias[j].mass * data.oMi[j].act(model.inertias[j].lever)
                   for j in range(2, model.njoints)) / masses[1:].sum()
    expected_shift = 0.6 * (legs_com[0] - state.chassis_com[0])
    assert abs(expected_shift) > 1e-3, f"legs CoM {legs_com} too close to the chassis CoM for this test"
    assert state.com[0] - state.chassis_com[0] == pytest.approx(expected_shift, abs=1e-12), \
        f"com {state.com}, chassis com {state.chassis_com}, legs com {legs_com}"
    np.testing.assert_allclose(s_full - s_chassis, [expected_shift / 0.05, -expected_shift / 0.05],
                               atol=1e-10, err_msg="the two constraints should differ by the legs' share")
    joints = biped.actuated_v
    assert np.all(ds_chassis[:, joints] == 0), f"chassis CoM depends on the leg joints: {ds_chassis}"
    assert np.abs(ds_full[:, joints]).max() > 0.05, f"full CoM ignores the leg joints: {ds_full}"


# ========================================================================= 5. support regions
@pytest.mark.parametrize("robot_name", PLANAR)
@pytest.mark.parametrize("gait", ["climb", "walk", "hold"])
def test_target_supports(request, trajectories, robot_name, gait):
    robot = request.getfixturevalue(robot_name)
    trajectory, _ = trajectories[robot_name][gait]
    regions = target_supports(robot.spec, trajectory)
    assert len(regions) == len(trajectory), f"{len(regions)} regions for {len(trajectory)} samples"

    def hull(n: int, feet) -> tuple[float, float]:
        lo = min(trajectory.positions[n, trajectory.feet.index(f), 0] - robot.spec.foot(f).sole.length / 2
                 for f in feet)
        hi = max(trajectory.positions[n, trajectory.feet.index(f), 0] + robot.spec.foot(f).sole.length / 2
                 for f in feet)
        return lo, hi

    seen = set()
    for name, a, b in runs(trajectory):
        kind = name.split("-")[0]
        seen.add(kind)
        for n in range(a, b + 1):
            r = regions[n]
            physical = hull(n, trajectory.contacts[n])
            assert physical[0] - 1e-12 <= r.lo < r.hi <= physical[1] + 1e-12, \
                f"{gait} {name} sample {n}: region [{r.lo}, {r.hi}] outside the support {physical}"
            grown = kind == "settle" and a > 0 and set(trajectory.stance[a - 1]) < set(trajectory.contacts[a])
            if kind in ("swing", "lift", "hold", "settle") and (not grown or n == b):
                wanted = hull(n, trajectory.stance[n])
                assert (r.lo, r.hi) == pytest.approx(wanted, abs=1e-12), \
                    f"{gait} {name} sample {n}: region [{r.lo}, {r.hi}], stance soles {wanted}"
            if kind == "settle" and (not grown or n == b):
                assert (r.lo, r.hi) == pytest.approx(hull(n, trajectory.feet), abs=1e-12), \
                    f"{gait} {name} sample {n}: settle region is not the hull of both soles"
            if grown:  # the settle after a swing grows from the last stance sole to both soles
                held = hull(n, trajectory.stance[a - 1])
                previous = regions[n - 1]
                assert r.lo <= min(previous.lo, held[0]) + 1e-12 \
                    and r.hi >= max(previous.hi, held[1]) - 1e-12, \
                    f"{gait} {name} sample {n}: region [{r.lo}, {r.hi}] does not grow from {held}"
        if kind == "transfer":
            lo = np.array([regions[n].lo for n in range(a, b + 1)])
            hi = np.array([regions[n].hi for n in range(a, b + 1)])
            # from the region the sample before held the CoM in (the settle's: every sole),
            # never jumping: per sample at most the s-curve's peak speed 2 of its leading side
            # (over GROW of the samples) and of its trailing side (over SHRINK), times the hull's width
            held, sole = hull(a, trajectory.stance[a - 1]), hull(a, trajectory.stance[a])
            full = hull(a, trajectory.contacts[a])
            assert trajectory.stance[a] != trajectory.contacts[a], f"{name}: not a transfer"
            n_samples = b - a + 1
            bound = 2.0 * (1 / GROW + 1 / SHRINK) / n_samples * (full[1] - full[0])
            jump = max(np.abs(np.diff(np.concatenate([[held[0]], lo]))).max(),
                       np.abs(np.diff(np.concatenate([[held[1]], hi]))).max())
            assert jump <= bound + 1e-12, f"{gait} {name}: the region jumps by {jump} m (bound {bound})"
            assert (lo[-1], hi[-1]) == pytest.approx(sole, abs=1e-12), \
                f"{gait} {name}: ends at [{lo[-1]}, {hi[-1]}], not on the stance sole {sole}"
    expected_kinds = {"climb": {"settle", "transfer", "swing"}, "walk": {"settle", "transfer", "swing"},
                      "hold": {"settle", "transfer", "lift", "hold"}}[gait]
    assert seen == expected_kinds, f"{gait}: phases {seen}"


def test_target_supports_bad_shrink(biped, trajectories):
    trajectory, _ = trajectories["biped"]["climb"]
    for bad in (0, -0.5, 1.5):
        with pytest.raises(InputError, match=rf"shrink = {bad!r}"):
            target_supports(biped.spec, trajectory, shrink=bad)


# ============================================================================== 6. feet files
HEADER = "t,phase,contacts,stance,left_x,left_z,right_x,right_z"


def times_error(index: int, before: str, after: str) -> str:
    """The message of times that do not increase, naming the index (NumPy 2 shows the values
    as np.float64(...): see test_times_error_shows_plain_numbers)."""
    def number(text: str) -> str:
        return rf"(?:np\.float64\()?{re.escape(text)}\)?"
    return rf"times must increase: t\[{index}\] = {number(before)}, t\[{index + 1}\] = {number(after)}"
GOOD_CSV = f"""{HEADER}
0.0,settle,left right,,-0.125,0.0,0.125,0.0
0.05,transfer-left,left+right,left,-0.125,0.0,0.125,0.0
0.1,swing-right,left,left,-0.125,0.0,0.13,0.02
"""


def good_json() -> dict:
    return {"format": 1, "kind": "redundo.feet", "feet": ["left", "right"], "samples": [
        {"t": 0.0, "phase": "settle", "contacts": ["left", "right"],
         "positions": {"left": [-0.125, 0.0], "right": [0.125, 0.0]}},
        {"t": 0.05, "phase": "transfer-left", "contacts": ["left", "right"], "stance": ["left"],
         "positions": {"left": [-0.125, 0.0], "right": [0.125, 0.0]}},
        {"t": 0.1, "phase": "swing-right", "contacts": ["left"], "stance": ["left"],
         "positions": {"left": [-0.125, 0.0], "right": [0.13, 0.02]}},
    ]}


def check_good(trajectory: FeetTrajectory) -> None:
    assert trajectory.feet == ("left", "right")
    np.testing.assert_array_equal(trajectory.t, [0.0, 0.05, 0.1], err_msg="times")
    np.testing.assert_array_equal(trajectory.positions[2], [[-0.125, 0.0, 0.0], [0.13, 0.0, 0.02]],
                                  err_msg="positions of the last sample (x, y = 0, z)")
    assert trajectory.contacts == (("left", "right"), ("left", "right"), ("left",)), trajectory.contacts
    assert trajectory.stance == (("left", "right"), ("left",), ("left",)), \
        f"stance (empty: the contacts): {trajectory.stance}"
    assert trajectory.phase == ("settle", "transfer-left", "swing-right"), trajectory.phase


def test_read_good_csv_and_json(tmp_path, biped):
    path = tmp_path / "feet.csv"
    path.write_text(GOOD_CSV)
    check_good(read_feet_file(path, biped.spec))
    path = tmp_path / "feet.json"
    path.write_text(json.dumps(good_json()))
    check_good(read_feet_file(path, biped.spec))


@pytest.mark.parametrize("gait", ["climb", "walk", "hold"])
def test_feet_csv_round_trip(tmp_path, biped, trajectories, gait):
    trajectory, _ = trajectories["biped"][gait]
    path = write_feet_csv(tmp_path / "feet.csv", trajectory, biped.spec)
    back = read_feet_file(path, biped.spec)
    np.testing.assert_array_equal(back.t, trajectory.t, err_msg="times after a round trip")
    np.testing.assert_array_equal(back.positions[:, :, [0, 2]], trajectory.positions[:, :, [0, 2]],
                                  err_msg="x and z after a round trip")
    assert np.all(back.positions[:, :, 1] == 0), "a planar file has no y: 0"
    assert (back.feet, back.contacts, back.stance, back.phase) == (
        trajectory.feet, trajectory.contacts, trajectory.stance, trajectory.phase), "schedule (round trip)"
    with path.open() as handle:
        assert next(csv.reader(handle)) == HEADER.split(","), "CSV header"


def csv_with(row2: str | None = None, header: str = HEADER, row3: str | None = None) -> str:
    rows = GOOD_CSV.splitlines()
    rows[0] = header
    if row2 is not None:
        rows[2] = row2
    if row3 is not None:
        rows[3] = row3
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize(("text", "pattern"), [
    (csv_with(header="t,phase,contacts,stance,left_x,left_z,right_x,rz"),
     r"missing columns \['right_z'\]"),
    (csv_with(header="time,phase,contacts,stance,left_x,left_x2,right_x,right_z"),
     r"missing columns \['t', 'left_z'\]"),
    (csv_with(row3="0.05,swing-right,left,left,-0.125,0.0,0.13,0.02"), times_error(1, "0.05", "0.05")),
    (csv_with(row3="0.01,swing-right,left,left,-0.125,0.0,0.13,0.02"), times_error(1, "0.05", "0.01")),
    (csv_with(row2="0.05,transfer-left,left right,left,nan,0.0,0.125,0.0"), r"row 3 left_x = 'nan'.*finite"),
    (csv_with(row2="0.05,transfer-left,left right,left,-0.125,0.0,0.125,abc"),
     r"row 3 right_z = 'abc'.*not a number"),
    (csv_with(row2="nan,transfer-left,left right,left,-0.125,0.0,0.125,0.0"), r"row 3 t = 'nan'"),
    (csv_with(row2="0.05,transfer-left,left middle,left,-0.125,0.0,0.125,0.0"),
     r"row 3 contacts: unknown feet \['middle'\]"),
    (csv_with(row2="0.05,transfer-left,left right,Left,-0.125,0.0,0.125,0.0"),
     r"row 3 stance: unknown feet \['Left'\]"),
    (csv_with(row3="0.1,swing-right,left,right,-0.125,0.0,0.13,0.02"),
     r"sample 2: stance \['right'\] must be among the contacts \['left'\]"),
    (csv_with(row3="0.1,swing-right,,,-0.125,0.0,0.13,0.02"), r"sample 2: contacts \[\]"),
    (csv_with(row3="0.1,swing-right,left,left,-0.125,0.0,0.13"), r"row 4 right_z = None"),
    ("", r"missing columns \['t', 'phase'"),
    (HEADER + "\n", r"has no samples"),
])
def test_read_bad_csv(tmp_path, biped, text, pattern):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=pattern):
        read_feet_file(path, biped.spec)


def json_with(**changes) -> dict:
    doc = good_json()
    sample = changes.pop("sample", None)
    if sample is not None:
        doc["samples"][1].update(sample)
    doc.update(changes)
    return doc


@pytest.mark.parametrize(("document", "pattern"), [
    (json_with(kind="redundo.run"), r'needs "kind": "redundo.feet" and "format": 1'),
    (json_with(format=2), r'needs "kind": "redundo.feet" and "format": 1'),
    ([1, 2], r'needs "kind"'),
    (json_with(feet=["right", "left"]), r"feet \['right', 'left'\]; this robot's are \['left', 'right'\]"),
    (json_with(samples=[]), r'non-empty "samples"'),
    (json_with(sample={"t": 0.0}), times_error(0, "0.0", "0.0")),
    (json_with(sample={"t": "soon"}), r"sample 1 t = 'soon': not a number"),
    (json_with(sample={"t": None}), r"sample 1 t = None: not a number"),
    (json_with(sample={"contacts": ["left", "middle"]}), r"sample 1 contacts: unknown feet \['middle'\]"),
    (json_with(sample={"stance": ["right"], "contacts": ["left"]}),
     r"sample 1: stance \['right'\] must be among the contacts \['left'\]"),
    (json_with(sample={"positions": {"left": [0.0, 0.0], "right": [0.1]}}),
     r"positions\.right must be \[x, z\]"),
    (json_with(sample={"positions": {"left": [0.0, 0.0]}}), r"positions\.right must be \[x, z\]"),
    (json_with(sample={"positions": {"left": [0.0, "x"], "right": [0.1, 0.0]}}), r"sample 1 left = 'x'"),
    (json_with(sample={"positions": [[0.0, 0.0], [0.1, 0.0]]}), r"positions\.left must be"),
])
def test_read_bad_json(tmp_path, biped, document, pattern):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(document))
    with pytest.raises(InputError, match=pattern):
        read_feet_file(path, biped.spec)


@pytest.mark.parametrize("document", [json_with(feet=5), json_with(sample={"contacts": 5}),
                                      json_with(sample={"stance": 5})], ids=["feet", "contacts", "stance"])
def test_read_json_with_non_list_names(tmp_path, biped, document):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(document))
    with pytest.raises(InputError):
        read_feet_file(path, biped.spec)


def test_times_error_shows_plain_numbers(tmp_path, biped):
    path = tmp_path / "bad.csv"
    path.write_text(csv_with(row3="0.01,swing-right,left,left,-0.125,0.0,0.13,0.02"))
    with pytest.raises(InputError, match=r"t\[1\] = 0\.05, t\[2\] = 0\.01"):
        read_feet_file(path, biped.spec)


def test_read_unreadable_feet_files(tmp_path, biped):
    empty = tmp_path / "empty.json"
    empty.write_text("")
    with pytest.raises(InputError, match=r"empty\.json' is not valid JSON"):
        read_feet_file(empty, biped.spec)
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81" * 10)
    with pytest.raises(InputError, match=r"binary\.csv"):
        read_feet_file(binary, biped.spec)
    with pytest.raises(InputError, match=r"missing\.csv' does not exist"):
        read_feet_file(tmp_path / "missing.csv", biped.spec)


def test_read_feet_file_3d_needs_y(tmp_path, solo12):
    feet = solo12.spec.foot_names
    header = ["t", "phase", "contacts", "stance"] + [f"{f}_{a}" for f in feet for a in ("x", "z")]
    path = tmp_path / "solo.csv"
    path.write_text(",".join(header) + "\n" + ",".join(["0", "stand", " ".join(feet), ""] + ["0"] * 8) + "\n")
    with pytest.raises(InputError, match=r"missing columns \[" + ", ".join(f"'{f}_y'" for f in feet) + r"\]"):
        read_feet_file(path, solo12.spec)
    header = ["t", "phase", "contacts", "stance"] + [f"{f}_{a}" for f in feet for a in ("x", "y", "z")]
    values = [str(v) for k in range(len(feet)) for v in (0.1 * k, 0.2 * k, 0.01 * k)]
    path.write_text(",".join(header) + "\n" + ",".join(["0", "stand", "+".join(feet), ""] + values) + "\n")
    trajectory = read_feet_file(path, solo12.spec)
    expected = [[0.1 * k, 0.2 * k, 0.01 * k] for k in range(len(feet))]
    np.testing.assert_allclose(trajectory.positions[0], expected, err_msg="3D positions (x, y, z)")
    assert trajectory.contacts == (tuple(feet),), trajectory.contacts


# ============================================================================ 7. gait inputs
@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"step_height": -0.1}, r"step_height = -0\.1"),
    ({"clearance": -0.01}, r"clearance = -0\.01"),
    ({"stride": float("nan")}, r"stride = nan"),
    ({"step_gap": -1.0}, r"step_gap = -1\.0"),
    ({"top_margin": "0.1"}, r"top_margin = '0\.1'"),
    ({"samples_swing": 0}, r"samples_swing = 0"),
    ({"samples_transfer": -3}, r"samples_transfer = -3"),
    ({"samples_settle": 2.0}, r"samples_settle = 2\.0"),
    ({"iterations": True}, r"iterations = True"),
    ({"dt": 0.0}, r"dt = 0\.0"),
    ({"dt": -0.05}, r"dt = -0\.05"),
    ({"dt": float("inf")}, r"dt = inf"),
])
def test_gait_parameters_bad_input(kwargs, pattern):
    with pytest.raises(InputError, match=pattern):
        GaitParameters(**kwargs)


def test_gait_generators_bad_input(biped, solo12):
    start = start_feet(biped)
    reach = leg_length(biped)
    with pytest.raises(InputError, match=r"stride = 1\.0 m: must be > 0 and shorter than the legs"):
        walk_trajectory(biped, start, 1, GaitParameters(stride=1.0))
    with pytest.raises(InputError, match=rf"stride = {reach!r} m"):
        walk_trajectory(biped, start, 1, GaitParameters(stride=reach))
    with pytest.raises(InputError, match=r"stride = 0\.0 m"):
        walk_trajectory(biped, start, 1, GaitParameters(stride=0.0))
    for bad in (0, -1, 1.5, True):
        with pytest.raises(InputError, match=rf"strides = {bad!r}"):
            walk_trajectory(biped, start, bad, GaitParameters())
    with pytest.raises(InputError, match=r"stance foot 'middle'; valid: \['left', 'right'\]"):
        hold_trajectory(biped, start, "middle", 0.02, 3, GaitParameters())
    with pytest.raises(InputError, match=r"gait pattern 'gallop'; valid: \['wave', 'tripod'\]"):
        walk_trajectory(solo12, start_feet(solo12), 1, GaitParameters(), pattern="gallop")


def test_climb_refuses_a_swing_into_the_step(biped):
    with pytest.raises(InputError, match=r"swing of foot 'right' at sample \d+ .* into the terrain"):
        climb_step_trajectory(biped, start_feet(biped), GaitParameters(step_gap=0.0, clearance=0.0))


# ============================================================================ 8. reachability
def test_climb_out_of_reach_names_phase_feet_and_limits(biped):
    # 0.35 m: no posture of the transfer onto the step keeps the CoM over the upper foot. (At
    # 0.25 m one exists, 6 mm inside, and the pre-flight passes; the run at the scenario's
    # timing then leaves the support, which its verdict reports.)
    gait = GaitParameters(step_height=0.35)
    trajectory, _ = climb_step_trajectory(biped, start_feet(biped), gait)
    with pytest.raises(ScenarioError) as caught:
        climb_step(biped, gait=gait)
    message = str(caught.value)
    found = re.search(r"phase '([^']+)' \(sample (\d+), t = ([\d.]+) s; feet (.*?) m\)", message)
    assert found, f"no phase / sample / feet in: {message}"
    phase, n = found.group(1), int(found.group(2))
    assert trajectory.phase[n] == phase, f"sample {n} is in {trajectory.phase[n]!r}, message says {phase!r}"
    assert float(found.group(3)) == pytest.approx(trajectory.t[n], abs=1e-3), message
    for k, foot in enumerate(trajectory.feet):
        x, _, z = trajectory.positions[n, k]
        where = f"{foot} at ({x:.3f}, {z:.3f})"
        assert where in found.group(4), f"{where} not in {message}"
    limits = re.findall(r"(\w+) at its (lower|upper) limit \((-?[\d.]+) rad\)", message)
    assert limits, f"no joint at its limit in: {message}"
    names = list(biped.model.names)[2:]
    for name, side, value in limits:
        assert name in names, f"{name} is not a joint of {names}"
        bound = (biped.joint_lower if side == "lower" else biped.joint_upper)[names.index(name)]
        assert float(value) == pytest.approx(bound, abs=1e-3), f"{name} {side} limit {value} vs {bound}"
    assert "planar_biped" in message and "0.750 m" in message, message


# ================================================================================ 9. payload
@pytest.mark.parametrize("offset", [(0.25, 0.0, 0.0), (0.1, 0.02, -0.05)])
def test_payload_shifts_the_com_and_detach_restores(biped, offset):
    model = biped.model
    q = near_stance(biped, np.array([0.01, -0.02, 0.08, 0.1, -0.1, 0.05, 0.0, 0.1, -0.1]))
    before = compute_state(biped, q)
    joint = model.frames[biped.chassis_frame].parentJoint
    saved = model.inertias[joint].copy()
    total = pin.computeTotalMass(model)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    p = data.oMf[biped.chassis_frame].act(np.array(offset))
    load = Payload(1.5, offset)
    try:
        load.attach(biped)
        after = compute_state(biped, q)
        expected = 1.5 * (p - before.com) / (total + 1.5)
        np.testing.assert_allclose(after.com - before.com, expected, atol=1e-12,
                                   err_msg=f"CoM shift of 1.5 kg at {offset} on the chassis")
        assert pin.computeTotalMass(model) == pytest.approx(total + 1.5), "mass after attach"
    finally:
        load.detach(biped)
    restored = model.inertias[joint]
    assert restored.mass == saved.mass and np.array_equal(restored.lever, saved.lever) \
        and np.array_equal(restored.inertia, saved.inertia), f"inertia after detach: {restored} vs {saved}"
    np.testing.assert_array_equal(compute_state(biped, q).com, before.com, err_msg="CoM after detach")
    load.detach(biped)  # a second detach is harmless
    assert model.inertias[joint].mass == saved.mass, "a second detach changed the model"
    assert load.to_dict() == {"mass": 1.5, "offset": list(offset)}, load.to_dict()


@pytest.mark.parametrize(("mass", "offset", "pattern"), [
    (0.0, (0, 0, 0), r"mass = 0\.0"),
    (-1.0, (0, 0, 0), r"mass = -1\.0"),
    (float("nan"), (0, 0, 0), r"mass = nan"),
    ("1", (0, 0, 0), r"mass = '1'"),
    (1.0, (0.1, 0.0), r"offset = \(0\.1, 0\.0\)"),
    (1.0, (0.1, float("inf"), 0.0), r"offset = \(0\.1, inf, 0\.0\)"),
])
def test_payload_bad_input(mass, offset, pattern):
    with pytest.raises(InputError, match=pattern):
        Payload(mass, offset)


@pytest.mark.parametrize("offset", [("a", 0.0, 0.0), None], ids=["text", "none"])
def test_payload_non_numeric_offset(offset):
    with pytest.raises(InputError, match="offset"):
        Payload(1.0, offset)  # type: ignore[arg-type]


# ============================================================================= 10. joints CSV
def test_write_joints_csv_from_a_short_run(tmp_path, biped):
    start = start_feet(biped)
    n = 5
    positions = np.repeat(start[None], n, axis=0)
    trajectory = FeetTrajectory(biped.spec.foot_names, 0.05 * np.arange(n), positions,
                                (("left", "right"),) * n,
                                (("left", "right"),) * 2 + (("left",),) * 3,
                                ("settle",) * 2 + ("transfer-left",) * 3)
    log = run_trajectory(biped, trajectory, Terrain.flat(), scenario="joints-csv-test", iterations=3,
                         final_steps=30, check=False)
    assert sorted({s["i"] for s in log.steps}) == list(range(n)), "every sample in the log"
    path = write_joints_csv(tmp_path / "joints.csv", biped, log)
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == joint_columns(biped), f"header {rows[0]}"
    assert rows[0][:4] == ["t", "base_x", "base_z", "base_pitch"] and len(rows[0]) == 1 + biped.nq, rows[0]
    body = np.array(rows[1:], dtype=float)
    assert body.shape == (n, 1 + biped.nq), f"{body.shape}: want one row per sample"
    assert np.all(np.diff(body[:, 0]) > 0), f"times {body[:, 0]}"
    np.testing.assert_array_equal(body[:, 0], trajectory.t, err_msg="times are the samples'")
    steps = log.steps
    for i in range(n):
        later = [s for s in steps if s["i"] > i]
        expected = later[0]["q"] if later else steps[-1]["q"]  # the q the sample's inner loop ended at
        np.testing.assert_array_equal(body[i, 1:], expected, err_msg=f"q at the end of sample {i}")
    assert not np.array_equal(body[0, 1:], body[-1, 1:]), "the transfer should have moved the robot"
