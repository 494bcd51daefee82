"""The law keeps static stability on bipeds it was not designed for (issue 12's bipeds).

Planar bipeds written here by hand (not by redundo's generator): both hips at one point,
legs of three and four links, legs of different link counts, unequal links, a chassis whose
centre of mass is off its origin, joint axes flipped. Each climbs a step and walks with the
CoM projection (all links) inside the contact soles' hull at every inner step (the run's
verdict) and the feet on their targets at the end of every sample. The biped whose legs
have three and four links stands with its front foot 0.106 m ahead of its hip; it climbs
after a closing step (:func:`redundo.gait.schedule.closing_swings`): from its stance the
front foot's swing onto the step asked of the four-link leg more reach than it has with the
CoM over the hind sole (at best 11 mm inside, the leg straight), and the CoM left the sole
by 11 mm (117 mm at this test's faster timing). Before the law shortened its steps to the
joints' velocity bounds, the hips-at-one-point bipeds pivoted about their stance foot and
left the support by up to 0.42 m; runs were not reproducible bit for bit.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from redundo.gait.schedule import GaitParameters
from redundo.model.robot import Robot, load_robot
from redundo.scenarios import climb_step, walk
from redundo.summary import end_of_sample_errors

SECTOR = math.pi / 3  # half of each joint's sector (2 pi / 3, the paper's)


def _inertial(mass: float, length: float, com: str) -> str:
    i = mass * length * length / 12 + mass * 0.03 ** 2 / 12
    return (f'<inertial><origin xyz="{com}" rpy="0 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{mass * 0.03 ** 2 / 6}"/></inertial>')


def zigzag(n: int, crouch: float = 0.6) -> list[float]:
    """Joint angles of a crouched leg whose last link is vertical (its sole flat)."""
    if n == 1:
        return [0.0]
    angles = [-crouch] + [2 * crouch * (1 if j % 2 else -1) for j in range(1, n - 1)]
    return angles + [-sum(angles)]


def write_biped(folder: Path, name: str, *, left: list[float], right: list[float], hips: tuple[float, float],
                chassis_com: float = 0.0, flip: bool = False, link_mass: float = 1.0,
                chassis_mass: float = 4.0) -> Path:
    """A planar biped's URDF and spec: legs of the given link lengths [m], hips at these x [m],
    the chassis CoM at x = *chassis_com* [m], every joint's axis -y when *flip*."""
    sign = -1.0 if flip else 1.0
    links, joints, spec_legs = [], [], []
    links.append(f'<link name="chassis">{_inertial(chassis_mass, 0.3, f"{chassis_com} 0 0")}</link>')
    for side, lengths, hip in (("left", left, hips[0]), ("right", right, hips[1])):
        parent, origin = "chassis", f"{hip} 0 0"
        names = []
        for k, (length, angle) in enumerate(zip(lengths, zigzag(len(lengths)), strict=True), start=1):
            link, joint = f"{side}_link{k}", f"{side}_joint{k}"
            centre = sign * angle
            links.append(f'<link name="{link}">{_inertial(link_mass, length, f"0 0 {-length / 2}")}</link>')
            joints.append(f'<joint name="{joint}" type="revolute"><parent link="{parent}"/>'
                          f'<child link="{link}"/><origin xyz="{origin}" rpy="0 0 0"/>'
                          f'<axis xyz="0 {sign} 0"/>'
                          f'<limit effort="100" velocity="2.0" lower="{centre - SECTOR}" '
                          f'upper="{centre + SECTOR}"/></joint>')
            parent, origin = link, f"0 0 {-length}"
            names.append(joint)
        links.append(f'<link name="{side}_foot"/>')
        joints.append(f'<joint name="{side}_foot_joint" type="fixed"><parent link="{parent}"/>'
                      f'<child link="{side}_foot"/><origin xyz="{origin}" rpy="0 0 0"/></joint>')
        spec_legs.append((side, names))
    urdf = folder / f"{name}.urdf"
    urdf.write_text(f'<?xml version="1.0"?>\n<robot name="{name}">' + "".join(links + joints) + "</robot>\n")
    leg = min(sum(left), sum(right))
    feet = "".join(f'[[feet]]\nname = "{side}"\nframe = "{side}_foot"\nsole = "segment"\nlength = 0.1\n\n'
                   for side in ("left", "right"))
    legs = "".join(f'[[legs]]\nname = "{side}"\nfoot = "{side}"\njoints = {names}\n\n'.replace("'", '"')
                   for side, names in spec_legs)
    (folder / f"{name}.toml").write_text(
        f'format = 1\nurdf = "{name}.urdf"\nbase = "planar"\nchassis_frame = "chassis"\n\n{feet}{legs}'
        f"[ranges]\ntilt = [-0.1, 0.1]\nheight = [{0.5 * leg}, {leg}]\n"
        f"incidence = [{math.pi / 6}, {5 * math.pi / 6}]\n")
    return urdf


BIPEDS = {
    "hips at one point": dict(left=[0.25] * 3, right=[0.25] * 3, hips=(0.0, 0.0)),
    "hips at one point, four links": dict(left=[0.25] * 4, right=[0.25] * 4, hips=(0.0, 0.0)),
    "three and four links": dict(left=[0.25] * 3, right=[0.1875] * 4, hips=(-0.125, 0.125)),
    "unequal links": dict(left=[0.3, 0.25, 0.2], right=[0.3, 0.25, 0.2], hips=(-0.1, 0.1)),
    "chassis CoM ahead": dict(left=[0.25] * 3, right=[0.25] * 3, hips=(-0.125, 0.125), chassis_com=0.06),
    "flipped axes": dict(left=[0.25] * 3, right=[0.25] * 3, hips=(-0.125, 0.125), flip=True),
}
# each a whole climb: the quick run keeps one biped (flipped axes), CI runs them all
SLOW = {"hips at one point, four links", "three and four links", "unequal links", "hips at one point",
        "chassis CoM ahead"}
GAIT = GaitParameters(samples_transfer=40, samples_swing=30)


@pytest.fixture(scope="module", params=[pytest.param(k, marks=pytest.mark.slow) if k in SLOW else k
                                        for k in BIPEDS])
def handmade(request, tmp_path_factory) -> tuple[str, Robot]:
    folder = tmp_path_factory.mktemp("handmade")
    return request.param, load_robot(write_biped(folder, "biped", **BIPEDS[request.param]))


@pytest.mark.parametrize("scenario", [climb_step, walk], ids=["climb-step", "walk"])
def test_handmade_bipeds_stay_statically_stable(handmade, scenario):
    name, robot = handmade
    options = {"strides": 1} if scenario is walk else {}
    log = scenario(robot, gait=GAIT, **options)
    verdict = log.header["verdict"]
    assert verdict["stable"], f"{name}: {verdict}"
    assert np.min(log["support_margin"]) >= 0.0
    worst = max(end_of_sample_errors(log).values())
    assert worst < 1e-4, f"{name}: end-of-sample feet error {worst:.3g} m"
    tilt = float(np.max(np.abs(log["tilt"])))
    assert tilt < 0.1, f"{name}: the chassis pitched to {tilt:.3f} rad"


@pytest.mark.slow  # whole scenario runs
def test_identical_runs_give_identical_logs(handmade):
    """Bit for bit: the same configurations and statuses (ProxSuite's answers are polished)."""
    name, robot = handmade
    a, b = (walk(robot, gait=GAIT, strides=1) for _ in range(2))
    assert np.array_equal(a["q"], b["q"]) and a.column("status") == b.column("status"), name
