"""Spherical feet and foot-point offsets (issue 12): the spec's ``radius`` and ``offset`` per
foot. The feet task tracks the foot point (the foot frame's origin moved by ``offset``), a
trajectory gives the contact points, a ``radius`` below it; the stance stands the contacts on
the ground; both laws run the same with them; bad values are refused naming the key.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from redundo.errors import SpecError
from redundo.gait.schedule import GaitParameters, start_feet
from redundo.model.robot import URDF_DIR, load_robot
from redundo.model.spec import load_spec
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.model.task import contact_points, ground_task, task_of
from redundo.scenarios import crawl

SOLO = URDF_DIR / "solo12.toml"
ANYMAL = URDF_DIR / "anymal.toml"
SHORT = GaitParameters(samples_settle=3, samples_transfer=20, samples_swing=15)


def without_feet_sizes(robot):
    """The same robot with every foot's radius and offset 0 (the frames are the foot points)."""
    feet = tuple(replace(f, radius=0.0, offset=(0.0, 0.0, 0.0)) for f in robot.spec.feet)
    return type(robot).load(robot.urdf_path, replace(robot.spec, feet=feet))


def test_committed_specs_give_the_feet_their_spheres():
    solo, anymal = load_robot(spec=SOLO), load_robot(spec=ANYMAL)
    np.testing.assert_array_equal(solo.feet_radius, 0.016)
    np.testing.assert_array_equal(anymal.feet_radius, 0.031)
    assert all(f.offset == (0.0, 0.0, 0.02325) for f in anymal.spec.feet)
    # the collision sphere of ANYmal's URDF is where the spec says, with that radius (the
    # geometry's placement and the foot point's frame are both relative to the shank's joint)
    geometry = pin.buildGeomFromUrdf(anymal.model, str(anymal.urdf_path), pin.GeometryType.COLLISION)
    for foot, frame in zip(anymal.spec.feet, anymal.feet_frames, strict=True):
        spheres = [g for g in geometry.geometryObjects
                   if g.parentFrame == anymal.model.getFrameId(foot.frame) and hasattr(g.geometry, "radius")]
        assert len(spheres) == 1, [g.name for g in geometry.geometryObjects]
        assert spheres[0].geometry.radius == pytest.approx(foot.radius)
        np.testing.assert_allclose(spheres[0].placement.translation,
                                   anymal.model.frames[frame].placement.translation, atol=1e-12)


def test_offset_foot_point_follows_the_foot_frame():
    robot = load_robot(spec=ANYMAL)
    rng = np.random.default_rng(3)
    data = robot.model.createData()
    for _ in range(5):
        q = robot.integrate(robot.neutral(), rng.uniform(-0.5, 0.5, robot.nv))
        state = compute_state(robot, q)
        pin.framesForwardKinematics(robot.model, data, q)
        for k, foot in enumerate(robot.spec.feet):
            frame = data.oMf[robot.model.getFrameId(foot.frame)]
            np.testing.assert_allclose(state.feet_position[k], frame.act(np.array(foot.offset)), atol=1e-12)
        # the feet task's Jacobian is that of the offset point: finite differences
        eps = 1e-7
        for j in range(robot.nv):
            dq = np.zeros(robot.nv)
            dq[j] = eps
            fd = (compute_state(robot, robot.integrate(q, dq)).task
                  - compute_state(robot, robot.integrate(q, -dq)).task) / (2 * eps)
            np.testing.assert_allclose(state.task_jacobian[:, j], fd, atol=1e-6)


@pytest.mark.parametrize("spec", [SOLO, ANYMAL], ids=["solo12", "anymal"])
def test_stance_puts_the_spheres_on_the_ground(spec):
    robot = load_robot(spec=spec)
    plain = without_feet_sizes(robot)
    for ground in (0.0, 0.2):
        state = compute_state(robot, stance(robot, tilt=0.0, ground=ground))
        np.testing.assert_allclose(state.feet_position[:, 2], ground + robot.feet_radius, atol=1e-12)
        np.testing.assert_allclose(contact_points(robot, state.feet_position)[:, 2], ground, atol=1e-12)
        np.testing.assert_allclose(start_feet(robot, ground)[:, 2], ground, atol=1e-12)
        np.testing.assert_allclose(state.task, ground_task(robot, state.feet_position[:, :2], ground),
                                   atol=1e-12)
    # the same posture as with the frames on the ground, the base raised so that each foot's
    # sphere touches it: by the radius less the offset's height in the world (ANYmal: the
    # sphere's centre 0.02325 m above the frame along the shank, its bottom 0.031 m below that)
    q, q_plain = stance(robot, tilt=0.0), stance(plain, tilt=0.0)
    np.testing.assert_allclose(q[robot.actuated_q], q_plain[plain.actuated_q], atol=1e-9)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    for foot, radius in zip(robot.spec.feet, robot.feet_radius, strict=True):
        lift = (data.oMf[robot.model.getFrameId(foot.frame)].rotation @ np.array(foot.offset))[2]
        assert q[2] - q_plain[2] == pytest.approx(radius - lift, abs=1e-9), foot.name


def test_task_of_is_the_inverse_of_contact_points():
    robot = load_robot(spec=SOLO)
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, (4, 3))
    task = task_of(robot.spec, points)
    np.testing.assert_allclose(task.reshape(4, 3), points + [0, 0, 0.016], atol=1e-15)
    np.testing.assert_allclose(contact_points(robot, task.reshape(4, 3)), points, atol=1e-15)


@pytest.mark.slow  # whole scenario runs
def test_crawl_with_spherical_offset_feet_is_the_same_on_both_laws():
    from gait_checks import measure
    from test_engine import assert_same_run, both
    from test_gaits_runs import assert_stable

    robot = load_robot(spec=ANYMAL)
    compiled, reference = both(crawl, robot, gait=SHORT, cycles=1)
    assert_same_run(compiled, reference, "crawl on ANYmal, offset spherical feet")
    assert_stable(measure(compiled, robot), "crawl on ANYmal, offset spherical feet")


def edited(tmp_path: Path, old: str, new: str) -> Path:
    text = SOLO.read_text()
    assert old in text
    path = tmp_path / "solo12.toml"
    path.write_text(text.replace(old, new, 1))
    return path


FIRST = 'frame = "FL_FOOT"\nsole = "point"\nradius = 0.016                 # [m]'


@pytest.mark.parametrize("new,pattern", [
    ('frame = "FL_FOOT"\nsole = "point"\nradius = -0.01', r"feet\[0\]: radius = -0.01: must be >= 0"),
    ('frame = "FL_FOOT"\nsole = "point"\nradius = nan', r"feet\[0\]: radius = nan: must be a finite number"),
    ('frame = "FL_FOOT"\nsole = "point"\nradius = "big"',
     r"feet\[0\]: radius = 'big': must be a finite number"),
    ('frame = "FL_FOOT"\nsole = "segment"\nlength = 0.1\nradius = 0.01',
     r"feet\[0\]: radius = 0.01 with sole = 'segment': a spherical foot touches the ground at one point"),
    ('frame = "FL_FOOT"\nsole = "point"\noffset = [0.0, 0.1]',
     r"feet\[0\]: offset = \[0.0, 0.1\]: must be a list \[x, y, z\]"),
    ('frame = "FL_FOOT"\nsole = "point"\noffset = [0.0, inf, 0.0]',
     r"feet\[0\]: offset\[1\] = inf: must be a finite number"),
])
def test_bad_feet_sizes_are_refused_by_the_spec(tmp_path, new, pattern):
    with pytest.raises(SpecError, match=pattern):
        load_spec(edited(tmp_path, FIRST, new))


@pytest.mark.parametrize("new,pattern", [
    ('frame = "FL_FOOT"\nsole = "point"\nradius = 0.5',
     r"foot 'FL': radius = 0.5 \(0.5 m\): must be shorter than its leg 'FL', 0.\d+ m from hip to foot "
     r"frame 'FL_FOOT'"),
    ('frame = "FL_FOOT"\nsole = "point"\noffset = [0.0, 0.0, -3.0]',
     r"foot 'FL': offset = \[0.0, 0.0, -3.0\] \(3 m\): must be shorter than its leg 'FL'"),
])
def test_feet_sizes_longer_than_the_leg_are_refused(tmp_path, new, pattern):
    with pytest.raises(SpecError, match=pattern):
        load_robot(spec=edited(tmp_path, FIRST, new))
