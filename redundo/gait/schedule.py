"""Contact schedules: one generator, and the gaits that are instances of it.

A gait is a *pattern* (the groups of feet that swing together, in order:
:mod:`redundo.gait.patterns`) and *footholds* (where each swing lands:
:mod:`redundo.gait.footholds`). :func:`plan_swings` walks the pattern, cycle after cycle,
until every foot is at its goal; :func:`contact_schedule` turns the swings into phases
and samples them into a :class:`~redundo.gait.trajectory.FeetTrajectory`:

- ``settle``: every foot stands, the CoM over all of them;
- per swing, a *shift* (every foot stands, the CoM's region moving onto the feet that
  will stay, :func:`~redundo.gait.trajectory.target_supports`: ``transfer-<foot>`` when
  one foot stays, ``unload-<feet>`` otherwise) and
  the ``swing-<feet>`` (the group in the air along :func:`~redundo.gait.trajectory.swing_profile`,
  the CoM over the others; feet of one group joined by ``+``);
- ``settle`` (``settle-top`` after a climb): every foot stands again.

The gaits: :func:`walk_trajectory` (the robot's walk, :func:`pattern_of`: a biped's
alternating steps, a quadruped's wave, a hexapod's tripods, led by a front foot),
:func:`climb_step_trajectory` (the same onto a step, a biped standing wider than its hips
closing up first: :func:`closing_swings`),
:func:`crawl_trajectory` (the classic wave gait, hind left foot first, any number of feet
>= 4), :func:`tripod_trajectory` (the alternating pattern: a hexapod's tripods), and
:func:`hold_trajectory` (stand on one foot, the others lifted).

Lengths are in metres, their defaults relative to the robot's leg length ``L`` (the
shortest leg's hip-to-foot length, :func:`~redundo.model.geometry.leg_length`) and its
foot spacing (:func:`gait_lengths`), so that a URDF swap keeps sensible proportions.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model.geometry import leg_length
from ..model.robot import Robot
from ..model.spec import Spec
from ..model.stance import stance as stance_configuration
from ..model.state import compute_state
from ..model.task import contact_points
from ..model.terrain import Terrain
from .footholds import Footholds, climb_goals, sole_lengths, step_edge, walk_goals
from .patterns import (
    Layout,
    Pattern,
    alternating_pattern,
    check_pattern,
    layout_of,
    leading,
    wave_pattern,
)
from .trajectory import FeetTrajectory, swing_profile

__all__ = ["GaitParameters", "GaitLengths", "gait_lengths", "stride_length", "Swing", "plan_swings",
           "contact_schedule", "gait_trajectory", "PATTERNS", "pattern_of", "pattern_name",
           "climb_step_trajectory", "closing_swings", "walk_trajectory", "hold_trajectory", "crawl_order",
           "crawl_trajectory",
           "tripod_trajectory"]


@dataclass(frozen=True)
class GaitParameters:
    """Parameters of a generated gait. None: the default relative to the robot (:func:`gait_lengths`)."""

    step_height: float | None = None
    """rise of the step [m] (default L / 6)."""
    stride: float | None = None
    """forward advance of each foot per swing on flat ground [m] (default 0.2 L, at most the
    clear spacing between consecutive soles of a side)."""
    clearance: float | None = None
    """swing foot sole's clearance over the terrain at the apex [m] (default L / 15)."""
    step_gap: float | None = None
    """distance of the front-most toe to the step's edge at the start [m] (default L / 30)."""
    top_margin: float | None = None
    """distance of the soles from the edge once on the step [m] (default L / 20)."""
    samples_settle: int = 2
    """samples of the first settle (its first sample runs the law until stationary)."""
    samples_settle_end: int = 28
    """samples of the settle after the last swing: the CoM's region grows over them from the
    last stance sole to every sole, slowly enough to be quasi-static (over 5 samples the CoM
    lunged, its ZMP 0.19-0.33 m outside the soles: docs/statics.md, "Quasi-static timing")."""
    samples_transfer: int = 60
    """samples of each shift of the CoM (every foot standing)."""
    samples_swing: int = 40
    iterations: int = 10
    """inner iterations per sample."""
    dt: float = 0.05
    """time between samples [s]."""

    def __post_init__(self) -> None:
        for name in ("step_height", "stride", "clearance", "step_gap", "top_margin"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                      or not math.isfinite(value) or value < 0):
                raise InputError(f"gait parameter {name} = {value!r}: must be a finite number >= 0 [m]")
        for name in ("samples_settle", "samples_settle_end", "samples_transfer", "samples_swing",
                     "iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise InputError(f"gait parameter {name} = {value!r}: must be an integer >= 1")
        if isinstance(self.dt, bool) or not isinstance(self.dt, (int, float)) or not math.isfinite(self.dt) \
                or self.dt <= 0:
            raise InputError(f"gait parameter dt = {self.dt!r}: must be a finite number > 0 [s]")


@dataclass(frozen=True)
class GaitLengths:
    """A gait's lengths for one robot [m]: the parameters given, the others defaulted."""

    leg: float
    """L: the shortest leg's hip-to-foot length."""
    stride: float
    clearance: float
    step_height: float
    step_gap: float
    top_margin: float


def start_feet(robot: Robot, ground: float = 0.0) -> np.ndarray:
    """Where every gait starts by default: the feet's contact points (nfeet, 3) in the zero-tilt
    stance."""
    state = compute_state(robot, stance_configuration(robot, tilt=0.0, ground=ground))
    return contact_points(robot, state.feet_position)


def clear_spacing(layout: Layout, soles: np.ndarray, pattern: Pattern) -> float | None:
    """The smallest gap along x [m] between consecutive soles of a side where the hind foot
    swings before the one ahead of it in *pattern* (and so steps towards it); None: no foot
    ever does."""
    group = {f: n for n, g in enumerate(pattern) for f in g}
    gaps = []
    for side in layout.sides:
        for hind, front in zip(side[:-1], side[1:], strict=True):
            if group[hind] < group[front]:
                a, b = layout.feet.index(hind), layout.feet.index(front)
                gaps.append(layout.x(front) - layout.x(hind) - 0.5 * (soles[a] + soles[b]))
    return min(gaps) if gaps else None


def gait_lengths(robot: Robot, params: GaitParameters, start: np.ndarray | None = None,
                 pattern: Pattern | None = None) -> GaitLengths:
    """The lengths of *params* for *robot* standing at *start* (default :func:`start_feet`)
    and swinging its feet in *pattern* (default the robot's own, :func:`pattern_of`: the walk's).

    Defaults, with L the shortest leg's length: stride 0.2 L, but no longer than the clear
    spacing between two consecutive soles of a side when the hind one swings first (a foot
    never lands on the next one's place); clearance L / 15; step height L / 6; step gap
    L / 30; top margin L / 20 (for legs of three equal links: 0.6, 0.2, 0.5, 0.1 and 0.15
    link lengths). The stride must be > 0 and shorter than the legs."""
    L = leg_length(robot)

    def length(name: str, default: float) -> float:
        value = getattr(params, name)
        return default if value is None else float(value)

    stride = params.stride
    if stride is None:
        start = start_feet(robot) if start is None else np.asarray(start, dtype=float)
        layout = layout_of(robot, start)
        if pattern is None:
            pattern = pattern_of(robot, layout)
        spacing = clear_spacing(layout, sole_lengths(robot.spec), pattern)
        stride = 0.2 * L if spacing is None or spacing <= 0 else min(0.2 * L, spacing)
    if not 0 < stride < L:
        raise InputError(f"stride = {stride!r} m: must be > 0 and shorter than the legs ({L:.4g} m)")
    return GaitLengths(L, float(stride), length("clearance", L / 15), length("step_height", L / 6),
                       length("step_gap", L / 30), length("top_margin", L / 20))


def stride_length(robot: Robot, params: GaitParameters, start: np.ndarray | None = None,
                  pattern: Pattern | None = None) -> float:
    """The stride of a gait on flat ground [m] (:func:`gait_lengths`)."""
    return gait_lengths(robot, params, start, pattern).stride


# --------------------------------------------------------------------------- the generator
@dataclass(frozen=True, eq=False)
class Swing:
    """One swing of a schedule: the feet of *feet* lift together and land on *landings*."""

    feet: tuple[str, ...]
    landings: np.ndarray
    """(len(feet), 3) [m]."""


def plan_swings(layout: Layout, pattern: Pattern, footholds: Footholds,
                max_cycles: int = 1000) -> list[Swing]:
    """The swings that take every foot to its goal: the pattern's groups in turn, cycle after
    cycle, each group's feet not yet at their goals landing where *footholds* says."""
    positions = np.array(layout.positions, dtype=float)
    swings: list[Swing] = []
    for _ in range(max_cycles):
        if all(footholds.at_goal(k, positions[k]) for k in range(len(layout.feet))):
            return swings
        for group in pattern:
            moving = tuple(f for f in group if not footholds.at_goal(layout.feet.index(f),
                                                                     positions[layout.feet.index(f)]))
            if not moving:
                continue
            landings = np.array([footholds.landing(layout.feet.index(f), positions[layout.feet.index(f)])
                                 for f in moving])
            for f, p in zip(moving, landings, strict=True):
                positions[layout.feet.index(f)] = p
            swings.append(Swing(moving, landings))
    raise InputError(f"the feet do not reach their goals in {max_cycles} cycles of the pattern "
                     f"{[list(g) for g in pattern]} (stride {footholds.stride!r} m)")


class _Builder:
    """Accumulates the samples of a trajectory, phase by phase."""

    def __init__(self, feet: tuple[str, ...], start: np.ndarray, dt: float):
        self.feet = feet
        self.current = np.array(start, dtype=float)
        self.dt = dt
        self.airborne: set[str] = set()
        """feet that were lifted and not put down (a hold's)."""
        self.positions: list[np.ndarray] = []
        self.contacts: list[tuple[str, ...]] = []
        self.stance: list[tuple[str, ...]] = []
        self.phase: list[str] = []

    def standing(self, but: Sequence[str] = ()) -> tuple[str, ...]:
        return tuple(f for f in self.feet if f not in self.airborne and f not in but)

    def hold(self, name: str, samples: int, stance: tuple[str, ...] | None = None) -> None:
        """*samples* with the feet still, the CoM over *stance* (default: the feet standing)."""
        contacts = self.standing()
        for _ in range(samples):
            self.positions.append(self.current.copy())
            self.contacts.append(contacts)
            self.stance.append(contacts if stance is None else stance)
            self.phase.append(name)

    def swing(self, name: str, samples: int, feet: Sequence[str], goals: np.ndarray, apexes: Sequence[float],
              clear: Callable[[str, np.ndarray], bool] | None = None, land: bool = True) -> None:
        """The feet of *feet* move together to *goals* over *samples*, each rising to its apex;
        *clear* tells whether a path keeps a sole off the terrain: that foot then rises
        longer before it moves forward, until it does. *land* = False: they stay in the air."""
        others = self.standing(feet)
        s = (np.arange(samples) + 1) / samples
        paths = []
        for foot, goal, apex in zip(feet, goals, apexes, strict=True):
            k = self.feet.index(foot)
            for lift in (0.2, 0.25, 0.3, 0.35, 0.4, 0.45):
                path = swing_profile(self.current[k], goal, apex, s, lift=lift)
                if clear is None or clear(foot, path):
                    break
            paths.append((k, path))
        for n in range(samples):
            for k, path in paths:
                self.current[k] = path[n]
            self.positions.append(self.current.copy())
            self.contacts.append(others)
            self.stance.append(others)
            self.phase.append(name)
        if not land:
            self.airborne |= set(feet)

    def build(self) -> FeetTrajectory:
        n = len(self.positions)
        return FeetTrajectory(self.feet, self.dt * np.arange(n), np.array(self.positions),
                              tuple(self.contacts), tuple(self.stance), tuple(self.phase))


def _apex(terrain: Terrain, p0: np.ndarray, p1: np.ndarray, sole: float, clearance: float) -> float:
    lo, hi = min(p0[0], p1[0]) - sole / 2, max(p0[0], p1[0]) + sole / 2
    return max(p0[2], p1[2], terrain.highest_under(lo, hi)) + clearance


def _sole_clears(terrain: Terrain, spec: Spec) -> Callable[[str, np.ndarray], bool]:
    def clear(foot: str, path: np.ndarray) -> bool:
        half = spec.foot(foot).sole.length / 2
        return all(z >= terrain.highest_under(x - half, x + half) - 1e-12 for x, _, z in path)
    return clear


def _check_swing_clears(trajectory: FeetTrajectory, terrain: Terrain, spec: Spec) -> None:
    for n in range(len(trajectory)):
        for k, foot in enumerate(trajectory.feet):
            if foot in trajectory.contacts[n]:
                continue
            x, _, z = trajectory.positions[n, k]
            half = spec.foot(foot).sole.length / 2
            floor = terrain.highest_under(x - half, x + half)
            if z < floor - 1e-12:
                raise InputError(
                    f"the swing of foot {foot!r} at sample {n} (x = {x:.4f} m, z = {z:.4f} m) would go "
                    f"into the terrain (height {floor:.4f} m under its sole): give a larger clearance "
                    "or step gap")


def _shift_name(feet: tuple[str, ...], group: tuple[str, ...]) -> str:
    staying = [f for f in feet if f not in group]
    return f"transfer-{staying[0]}" if len(staying) == 1 else f"unload-{'+'.join(group)}"


def contact_schedule(robot: Robot, start: np.ndarray, swings: Sequence[Swing], params: GaitParameters,
                     terrain: Terrain, clearance: float, end: str = "settle") -> FeetTrajectory:
    """The phases of *swings* from *start* (see the module doc), sampled every ``params.dt``."""
    spec = robot.spec
    feet = spec.foot_names
    b = _Builder(feet, start, params.dt)
    b.hold("settle", params.samples_settle)
    clear = _sole_clears(terrain, spec)
    for swing in swings:
        staying = tuple(f for f in feet if f not in swing.feet)
        b.hold(_shift_name(feet, swing.feet), params.samples_transfer, staying)
        apexes = [_apex(terrain, b.current[feet.index(f)], p, spec.foot(f).sole.length, clearance)
                  for f, p in zip(swing.feet, swing.landings, strict=True)]
        b.swing(f"swing-{'+'.join(swing.feet)}", params.samples_swing, swing.feet, swing.landings, apexes,
                clear)
    b.hold(end, params.samples_settle_end)
    trajectory = b.build()
    _check_swing_clears(trajectory, terrain, spec)
    return trajectory


def gait_trajectory(robot: Robot, start: np.ndarray, pattern: Pattern, footholds: Footholds,
                    params: GaitParameters, clearance: float, end: str = "settle") -> FeetTrajectory:
    """The schedule of *pattern* and *footholds* from *start*: :func:`plan_swings` then
    :func:`contact_schedule`."""
    layout = layout_of(robot, start)
    return contact_schedule(robot, start, plan_swings(layout, pattern, footholds), params,
                            footholds.terrain, clearance, end)


# --------------------------------------------------------------------------- the gaits
PATTERNS = ("wave", "tripod")
"""``wave``: one foot at a time (:func:`~redundo.gait.patterns.wave_pattern`); ``tripod``: the
alternating groups (:func:`~redundo.gait.patterns.alternating_pattern`)."""


def pattern_of(robot: Robot, layout: Layout, name: str | None = None) -> Pattern:
    """The pattern *name* (one of :data:`PATTERNS`) of *robot*, led by its front-most foot.

    None: the robot's own, the alternating pattern where the feet each group leaves standing
    can hold the CoM (a hexapod's tripods, an octopod's tetrapods; a biped's alternating
    steps, which are also its wave), else the wave (a quadruped's crawl): the fewest swings
    per cycle that a statically stable gait allows."""
    if name is None:
        try:
            return pattern_of(robot, layout, "tripod")
        except InputError:
            return pattern_of(robot, layout, "wave")
    if name == "wave":
        pattern = wave_pattern(layout)
    elif name == "tripod":
        pattern = alternating_pattern(layout)
    else:
        raise InputError(f"gait pattern {name!r}; valid: {list(PATTERNS)}")
    return check_pattern(robot, layout, leading(pattern, layout), name)


def pattern_name(pattern: Pattern) -> str:
    """``wave`` when *pattern* swings one foot at a time, else ``tripod``."""
    return "wave" if all(len(group) == 1 for group in pattern) else "tripod"


def _positive_int(name: str, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise InputError(f"{name} = {value!r}: must be an integer >= 1")


def _clearance(lengths: GaitLengths) -> float:
    if not lengths.clearance > 0:
        raise InputError(f"clearance = {lengths.clearance!r} m: a swing must leave the ground (> 0)")
    return lengths.clearance


def walk_trajectory(robot: Robot, start: np.ndarray, strides: int, params: GaitParameters,
                    ground: float = 0.0, pattern: str | None = None) -> tuple[FeetTrajectory, Terrain]:
    """*strides* cycles of *pattern* (default the robot's, :func:`pattern_of`) on flat ground,
    led by the front-most foot, every foot one stride forward per cycle (a biped: CoM onto
    the rear foot, the front foot forward, CoM onto it, the rear foot forward); then settle."""
    _positive_int("strides", strides)
    start = np.asarray(start, dtype=float)
    layout = layout_of(robot, start)
    groups = pattern_of(robot, layout, pattern)
    lengths = gait_lengths(robot, params, start, groups)
    terrain = Terrain.flat(ground)
    footholds = Footholds(walk_goals(start, strides * lengths.stride), lengths.stride, terrain,
                          sole_lengths(robot.spec))
    return gait_trajectory(robot, start, groups, footholds, params, lengths.clearance), terrain


def climb_step_trajectory(robot: Robot, start: np.ndarray, params: GaitParameters, ground: float = 0.0,
                          pattern: str | None = None) -> tuple[FeetTrajectory, Terrain]:
    """A step of ``step_height`` ``step_gap`` ahead of the front-most toe, climbed with
    *pattern* (default the robot's, :func:`pattern_of`) led by the front-most foot, until
    every sole stands on the top ``top_margin`` past the edge.

    A robot standing on one foot while the other swings (a biped) takes each foot onto the
    top in one swing, the feet ending together (the paper's fig. 4: CoM onto the rear foot,
    front foot onto the step, CoM onto it, rear foot onto the step, settle); a robot standing
    on several keeps its footprint and walks up stride by stride, no sole landing on the
    edge (:mod:`redundo.gait.footholds`). A biped whose feet stand wider apart than its hips
    first brings its hind foot up behind the front one on the ground (:func:`closing_swings`)."""
    start = np.asarray(start, dtype=float)
    layout = layout_of(robot, start)
    groups = pattern_of(robot, layout, pattern)
    lengths = gait_lengths(robot, params, start, groups)
    soles = sole_lengths(robot.spec)
    edge = step_edge(start, soles, lengths.step_gap)
    terrain = Terrain.with_step(edge, lengths.step_height, ground)
    one_standing = all(len(layout.feet) - len(group) == 1 for group in groups)
    goals = climb_goals(layout, soles, edge, ground + lengths.step_height, lengths.top_margin,
                        packed=one_standing)
    footholds = Footholds(goals, None if one_standing else lengths.stride, terrain, soles,
                          lengths.step_gap, lengths.top_margin)
    approach = closing_swings(robot, layout, soles, lengths.top_margin) if one_standing else []
    positions = np.array(start)
    for swing in approach:
        for foot, landing in zip(swing.feet, swing.landings, strict=True):
            positions[layout.feet.index(foot)] = landing
    swings = approach + plan_swings(layout_of(robot, positions), groups, footholds)
    return contact_schedule(robot, start, swings, params, terrain, lengths.clearance, "settle-top"), terrain


_WIDER = 1e-9
"""[m] feet further apart than their hips by more than this stand wider than the hips."""


def closing_swings(robot: Robot, layout: Layout, soles: np.ndarray, spacing: float) -> list[Swing]:
    """The swings that bring a side's feet together before a climb on one standing foot, where
    they stand wider apart (along x) than their hips: each foot, from the front, lands on the
    ground *spacing* [m] (the top margin: the feet's spacing on the top) behind the sole ahead
    of it. None where the feet stand no wider than their hips (under them), nor where a foot
    is already that near the one ahead.

    Why: the first swing of such a climb takes the front foot a sole and two margins past the
    step's edge while the CoM is held over the hind sole. Its hip, carried with the body over
    the hind foot, is then behind the landing by the swing's length plus how much wider than
    the hips the feet stand: a foot that the nominal stance puts ahead of its hip asks that
    much more reach of its leg than a foot standing under it. Three and four links of
    0.75 m, the front foot 0.106 m ahead of its hip: the CoM could be held at best 11 mm inside
    the hind sole with the swing leg straight (joints at their limits), its incidence at 30 deg
    and the chassis at its tilt bound, and the law left the sole by 11 mm (117 mm at 40 / 30
    samples); after the closing step, its lowest margin is 24 mm (21 mm at 40 / 30)."""
    from ..model.state import compute_state

    hips = compute_state(robot, robot.neutral()).hips_position[:, 0]
    hip_of = {robot.legs[k].foot: float(hips[k]) for k in range(len(robot.legs))}
    positions = np.array(layout.positions, dtype=float)
    swings: list[Swing] = []
    for side in layout.sides:
        for hind, front in reversed(list(zip(side[:-1], side[1:], strict=True))):
            a, b = layout.feet.index(hind), layout.feet.index(front)
            if a not in hip_of or b not in hip_of:
                continue
            apart = positions[b, 0] - positions[a, 0]
            if apart <= hip_of[b] - hip_of[a] + _WIDER:
                continue
            landing = positions[a].copy()
            landing[0] = positions[b, 0] - 0.5 * (soles[a] + soles[b]) - spacing
            if landing[0] <= positions[a, 0] + _WIDER:
                continue
            positions[a] = landing
            swings.append(Swing((hind,), landing[None, :]))
    return swings


def crawl_order(robot: Robot, start: np.ndarray) -> tuple[str, ...]:
    """The feet in the order of the classic wave gait: each side hind to front, the left
    side first (a quadruped: hind left, front left, hind right, front right). Front and
    hind, left and right are read from the feet's places in *start* (nfeet, 3): x ahead is
    front, world +y of the feet's centre is left. Needs a 3D base and >= 4 feet."""
    feet = robot.spec.foot_names
    if len(feet) < 4 or robot.planar:
        raise InputError(f"the crawl (wave gait) is for robots with a 3D base and at least 4 feet; "
                         f"{robot.model.name} has feet {list(feet)} and base {robot.spec.base!r} "
                         "(a biped walks: the scenario walk)")
    layout = layout_of(robot, start)
    order = tuple(f for (f,) in wave_pattern(layout))
    check_pattern(robot, layout, tuple((f,) for f in order), "wave")
    return order


def crawl_trajectory(robot: Robot, start: np.ndarray, cycles: int, params: GaitParameters,
                     order: tuple[str, ...] | None = None,
                     ground: float = 0.0) -> tuple[FeetTrajectory, Terrain]:
    """A statically stable crawl (wave gait) on flat ground, *cycles* times: for each foot in
    *order* (default :func:`crawl_order`), the CoM is moved into the support of the other
    feet with all of them on the ground (``unload-<foot>``, the region shrinking from every
    foot's polygon to theirs), then the foot swings ``gait.stride`` forward (+x) over it
    (``swing-<foot>``). One foot swings at a time; each cycle moves every foot, and the body
    with them, one stride forward."""
    _positive_int("cycles", cycles)
    start = np.asarray(start, dtype=float)
    feet = robot.spec.foot_names
    default = crawl_order(robot, start)
    order = default if order is None else tuple(order)
    if sorted(order) != sorted(feet):
        raise InputError(f"crawl order {list(order)}: must name each of the feet {list(feet)} once")
    layout = layout_of(robot, start)
    groups = check_pattern(robot, layout, tuple((f,) for f in order), "crawl")
    lengths = gait_lengths(robot, params, start, groups)
    terrain = Terrain.flat(ground)
    footholds = Footholds(walk_goals(start, cycles * lengths.stride), lengths.stride, terrain,
                          sole_lengths(robot.spec))
    return gait_trajectory(robot, start, groups, footholds, params, _clearance(lengths)), terrain


def tripod_trajectory(robot: Robot, start: np.ndarray, cycles: int, params: GaitParameters,
                      ground: float = 0.0) -> tuple[FeetTrajectory, Terrain]:
    """*cycles* cycles of the alternating pattern (a hexapod's tripod gait) on flat ground:
    the CoM onto one group's support (``unload-<group>``), the other group swings a stride
    forward, and the same the other way."""
    _positive_int("cycles", cycles)
    start = np.asarray(start, dtype=float)
    layout = layout_of(robot, start)
    groups = pattern_of(robot, layout, "tripod")
    lengths = gait_lengths(robot, params, start, groups)
    terrain = Terrain.flat(ground)
    footholds = Footholds(walk_goals(start, cycles * lengths.stride), lengths.stride, terrain,
                          sole_lengths(robot.spec))
    return gait_trajectory(robot, start, groups, footholds, params, _clearance(lengths)), terrain


def hold_trajectory(robot: Robot, start: np.ndarray, stance_foot: str, lift: float, samples: int,
                    params: GaitParameters) -> FeetTrajectory:
    """CoM onto *stance_foot*, the other feet lifted by *lift* [m] one after the other, then
    held for *samples*."""
    feet = robot.spec.foot_names
    if stance_foot not in feet:
        raise InputError(f"stance foot {stance_foot!r}; valid: {list(feet)}")
    b = _Builder(feet, start, params.dt)
    b.hold("settle", params.samples_settle)
    b.hold(f"transfer-{stance_foot}", params.samples_transfer, (stance_foot,))
    for foot in feet:
        if foot != stance_foot:
            k = feet.index(foot)
            goal = b.current[k] + np.array([0.0, 0.0, lift])
            b.swing(f"lift-{foot}", params.samples_transfer, (foot,), goal[None, :], [goal[2]], land=False)
    b.hold("hold", samples, (stance_foot,))
    return b.build()
