"""The 3D robots' support region: a convex polygon of the contact soles (issue 7).

- its margin against an independent point-in-polygon test (ray casting) and an
  independent distance to the boundary, on random polygons and points (hypothesis);
- its inequalities: one per edge, normalised (0 on the edge, -1 halfway across), all < 0
  exactly inside; the CoM constraint's Jacobian against central finite differences on
  the configuration manifold (``pin.integrate``), on Solo-12 and TALOS's legs;
- the degenerate regions (two point feet: a segment; one point foot: a point), never a
  crash; the sole geometry and orientation; the transfer's shrinking region.
"""

from __future__ import annotations

import math
import random

import numpy as np
import pinocchio as pin
import pytest
from helpers import aim
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial import ConvexHull

from redundo.errors import InputError
from redundo.gait.schedule import GaitParameters, crawl_trajectory
from redundo.gait.trajectory import target_supports
from redundo.model.robot import Robot
from redundo.model.spec import parse_spec
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.objective import CenterOfMassInSupport
from redundo.objective.support import (
    DEGENERATE_BAND,
    Polygon,
    SupportMemo,
    convex_hull,
    region_from_dict,
    support_from_feet,
)

SETTINGS = settings(deadline=None, max_examples=150, suppress_health_check=[HealthCheck.too_slow])
EPS = 1e-6

points2d = arrays(np.float64, st.tuples(st.integers(3, 9), st.just(2)),
                  elements=st.floats(-1.0, 1.0, allow_nan=False, width=64))
query = arrays(np.float64, (2,), elements=st.floats(-1.5, 1.5, allow_nan=False, width=64))


# ----------------------------------------------------------------- independent references
def ray_casting_inside(p: np.ndarray, vertices: np.ndarray) -> bool:
    """Point in polygon by counting edge crossings of a ray towards +x (any simple polygon)."""
    inside = False
    n = len(vertices)
    for i in range(n):
        (x1, y1), (x2, y2) = vertices[i], vertices[(i + 1) % n]
        if (y1 > p[1]) != (y2 > p[1]):
            x = x1 + (p[1] - y1) * (x2 - x1) / (y2 - y1)
            if x > p[0]:
                inside = not inside
    return inside


def distance_to_boundary(p: np.ndarray, vertices: np.ndarray) -> float:
    """Euclidean distance of p to the polygon's edges, one segment at a time."""
    best = math.inf
    n = len(vertices)
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        t = float(np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0))
        best = min(best, float(np.linalg.norm(p - (a + t * (b - a)))))
    return best


def _area(vertices: np.ndarray) -> float:
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


# --------------------------------------------------------------------------- margin
@SETTINGS
@given(points=points2d, p=query)
def test_margin_sign_matches_point_in_polygon(points, p):
    """margin > 0 exactly where ray casting says inside, and |margin| is the distance to the
    boundary (inside) or to the polygon (outside), on random convex hulls."""
    polygon = Polygon(points)
    assume(not polygon.degenerate and polygon.area > 1e-3)
    margin = polygon.margin(p)
    distance = distance_to_boundary(p, polygon.points)
    assume(distance > 1e-9)  # on the boundary the sign is a tie
    inside = ray_casting_inside(p, polygon.points)
    assert (margin > 0) == inside, f"margin {margin} at {p}, ray casting says inside = {inside}"
    assert abs(abs(margin) - distance) <= 1e-12, f"|margin| {abs(margin)} vs distance {distance}"
    assert polygon.contains(np.array([p[0], p[1], 5.0])) == inside, "the height must not matter"


@SETTINGS
@given(points=points2d, p=query)
def test_inequalities_are_one_per_edge_and_negative_exactly_inside(points, p):
    polygon = Polygon(points)
    assume(not polygon.degenerate and polygon.area > 1e-3)
    vertices = polygon.vertices
    jacobian = np.random.default_rng(0).normal(size=(3, 5))
    s, ds = polygon.inequalities(np.array([p[0], p[1], 0.3]), jacobian)
    assert s.shape == (len(vertices),) and ds.shape == (len(vertices), 5)
    assume(distance_to_boundary(p, vertices) > 1e-9)
    assert (np.max(s) < 0) == ray_casting_inside(p, vertices)
    # 0 on each edge's line, -1 halfway across the polygon from it, linear in between
    d = polygon.edge_distances(p)
    assert np.allclose(s, -d / polygon.half_widths, atol=1e-12)
    for i, a in enumerate(vertices):
        assert abs(polygon.inequalities(np.array([*a, 0.0]), jacobian)[0][i]) <= 1e-12
        assert abs(polygon.inequalities(np.array([*vertices[(i + 1) % len(vertices)], 0.0]),
                                        jacobian)[0][i]) <= 1e-12
        far = vertices[int(np.argmax([polygon.edge_distances(v)[i] for v in vertices]))]
        assert polygon.inequalities(np.array([*far, 0.0]), jacobian)[0][i] == pytest.approx(-2.0)
    # ds is the point's Jacobian's x-y rows through each edge's inward normal
    normals = np.array([[-(b - a)[1], (b - a)[0]] / np.linalg.norm(b - a)
                        for a, b in zip(vertices, np.roll(vertices, -1, axis=0), strict=True)])
    assert np.allclose(ds, -(normals @ jacobian[:2]) / polygon.half_widths[:, None], atol=1e-12)


@SETTINGS
@given(points=points2d, order=st.randoms(use_true_random=False))
@example(points=np.array([[0.0, -1.0], [0.0, 1e-12], [1.0, 0.0], [-1.0, 0.0]]), order=random.Random(0))
def test_hull_depends_on_the_points_not_their_order(points, order):
    """The same points in any order give the same hull, and a hull's hull is itself (the
    collinearity tolerance once scaled with the offsets from the first point: the example kept
    (0, 1e-12) in this order and dropped it starting from (-1, 0))."""
    hull = convex_hull(points)
    shuffled = points[order.sample(range(len(points)), len(points))]
    assert np.array_equal(convex_hull(shuffled), hull)
    assert np.array_equal(convex_hull(hull), hull)


def test_hull_is_counter_clockwise_without_collinear_points():
    square = [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [0.5, 0.5], [1, 0.5], [0, 0]]
    hull = convex_hull(np.array(square, dtype=float))
    assert hull.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert _area(hull) == pytest.approx(1.0)
    assert Polygon(square).margin([0.5, 0.5]) == pytest.approx(0.5)
    assert Polygon(square).margin([2.0, 0.5]) == pytest.approx(-1.0)
    assert Polygon(square).margin([2.0, 2.0]) == pytest.approx(-math.sqrt(2.0))


@pytest.mark.parametrize("turn", [0.0, 1e-12, -1e-12, 1e-10])
def test_two_soles_side_by_side_turned_by_rounding_keep_their_corners(turn):
    """Two 0.2 x 0.13 m soles side by side, each turned by *turn* about its centre (TALOS's
    stance: its soles' yaw is 1e-12 rad, not 0): the hull is the 0.2 x 0.3 m rectangle. When
    convex_hull tested collinearity with a tolerance inside its chain, 1e-12 rad sorted a sole's back corners
    by x against their y and an outer corner was dropped (area 0.034 m^2, margin 10.9 mm)."""
    c, s = math.cos(turn), math.sin(turn)
    corners = [[c * dx - s * dy, y0 + s * dx + c * dy] for y0 in (-0.085, 0.085)
               for dx, dy in ((-0.1, -0.065), (0.1, -0.065), (0.1, 0.065), (-0.1, 0.065))]
    polygon = Polygon(corners)
    assert polygon.area == pytest.approx(0.06, abs=1e-9)
    assert polygon.margin([0.0, 0.072]) == pytest.approx(0.078, abs=1e-9)
    hull = convex_hull(np.array(corners))
    assert tuple(hull[0]) == min(map(tuple, hull.tolist())), "the first vertex is the lowest (x, y)"
    assert _area(hull) > 0, "counter-clockwise"


# ------------------------------------------------------------------- degenerate regions
@pytest.mark.parametrize("points,kind", [
    ([[0.0, 0.0], [0.4, 0.3]], "segment"),               # two point feet
    ([[0.0, 0.0], [0.2, 0.1], [0.4, 0.2]], "segment"),   # three collinear point feet
    ([[0.1, -0.2]], "point"),                             # one point foot
    ([[0.1, -0.2], [0.1, -0.2]], "point"),                # two point feet at one place
], ids=["two-points", "collinear", "one-point", "coincident"])
def test_degenerate_regions_are_documented_not_crashes(points, kind):
    region = Polygon(points, ("a",))
    assert region.degenerate == kind and region.area == 0.0
    pts = np.array(points)
    # margin: minus the distance to the segment (point), never positive, 0 on it
    for p in [pts.mean(axis=0), pts[0], pts.mean(axis=0) + [0.0, 0.05], [3.0, 3.0]]:
        p = np.asarray(p, dtype=float)
        expected = (distance_to_boundary(p, region.points) if kind == "segment"
                    else float(np.linalg.norm(p - region.points[0])))
        assert region.margin(np.asarray(p)) == pytest.approx(-expected, abs=1e-15)
        assert region.margin(np.asarray(p)) <= 0.0
    # its CoM constraint: inside the band of DEGENERATE_BAND around it, finite everywhere
    s_on, ds = region.inequalities(np.array([*pts.mean(axis=0), 0.0]), np.eye(3))
    assert np.all(np.isfinite(s_on)) and np.all(np.isfinite(ds)) and np.max(s_on) < 0
    s_off, _ = region.inequalities(np.array([*(pts.mean(axis=0) + [0.0, 2 * DEGENERATE_BAND]), 0.0]),
                                   np.eye(3))
    assert np.max(s_off) > 0, "a CoM 2 bands off the segment is outside its constraint"
    along = region.points[-1] - region.points[0]
    length = float(np.linalg.norm(along))
    beyond = region.points[-1] + (0.5 * DEGENERATE_BAND / length * along if length > 0 else 0.0)
    s_end, _ = region.inequalities(np.array([*beyond, 0.0]), np.eye(3))
    assert np.max(s_end) < 0, "half a band beyond the segment's end is inside its constraint"
    entry = region.to_dict()
    assert entry["kind"] == "polygon" and entry["degenerate"] == kind and len(entry["vertices"]) == 4
    assert entry["band"] == DEGENERATE_BAND and entry["contacts"] == ["a"]
    again = region_from_dict(entry)
    assert isinstance(again, Polygon) and again.degenerate == kind
    assert np.allclose(again.vertices, region.vertices) and np.allclose(again.points, region.points)


def test_bad_polygons_are_refused():
    with pytest.raises(InputError, match=r"points of shape \(0, 2\): need finite"):
        Polygon([])
    with pytest.raises(InputError, match=r"points of shape \(2, 3\)"):
        Polygon([[0, 0, 0], [1, 1, 1]])
    with pytest.raises(InputError, match=r"need finite"):
        Polygon([[0.0, 0.0], [np.nan, 1.0], [1.0, 0.0]])
    with pytest.raises(InputError, match=r"band = 0.0: must be a finite number > 0"):
        Polygon([[0, 0]], band=0.0)
    with pytest.raises(InputError, match=r"support kind 'disc'; valid: \['interval', 'polygon'\]"):
        region_from_dict({"kind": "disc"})


# -------------------------------------------------------------------- soles and feet
def _spec(sole: dict) -> object:
    feet = [{"name": n, "frame": f"{n}_foot", **sole} for n in ("a", "b", "c")]
    return parse_spec({"format": 1, "base": "free_flyer", "chassis_frame": "base", "feet": feet,
                       "legs": [{"name": n, "foot": n, "joints": [f"{n}_j"]} for n in ("a", "b", "c")],
                       "ranges": {"tilt": [-0.1, 0.1], "height": [0.1, 0.3], "incidence": [0.5, 2.5]}})


def test_support_of_rectangle_soles_turned_with_the_feet():
    spec = _spec({"sole": "rectangle", "length": 0.2, "width": 0.1})
    feet = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    region = support_from_feet(spec, feet, ["a"])
    assert sorted(map(tuple, np.round(region.points, 12))) == [(-0.1, -0.05), (-0.1, 0.05), (0.1, -0.05),
                                                              (0.1, 0.05)]
    turn = np.stack([pin.utils.rpyToMatrix(0.0, 0.0, math.pi / 2)] * 3)
    turned = support_from_feet(spec, feet, ["a"], rotations=turn)
    assert sorted(map(tuple, np.round(turned.points, 12))) == [(-0.05, -0.1), (-0.05, 0.1), (0.05, -0.1),
                                                              (0.05, 0.1)]
    three = support_from_feet(spec, feet, ["a", "b", "c"])
    corners = np.vstack([f[:2] + np.array([[-0.1, -0.05], [0.1, -0.05], [0.1, 0.05], [-0.1, 0.05]])
                         for f in feet])
    reference = ConvexHull(corners)  # scipy's Qhull: an independent hull
    assert three.area == pytest.approx(reference.volume, rel=1e-12)
    assert sorted(map(tuple, np.round(three.points, 12))) == sorted(
        map(tuple, np.round(corners[reference.vertices], 12)))
    assert three.contacts == ("a", "b", "c") and three.margin(feet.mean(axis=0)) > 0.2
    with pytest.raises(InputError, match=r"feet rotations of shape \(3, 3\): need finite \(3, 3, 3\)"):
        support_from_feet(spec, feet, ["a"], rotations=np.eye(3))


def test_support_of_point_feet_degenerates_cleanly():
    spec = _spec({"sole": "point"})
    feet = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    assert support_from_feet(spec, feet, ["a", "b", "c"]).degenerate == "segment"
    assert support_from_feet(spec, feet, ["a", "b"]).degenerate == "segment"
    assert support_from_feet(spec, feet, ["c"]).degenerate == "point"
    feet[2, 1] = 0.5
    triangle = support_from_feet(spec, feet, ["a", "b", "c"])
    assert not triangle.degenerate and triangle.area == pytest.approx(0.25)


# -------------------------------------------------- the CoM constraint's Jacobian (FD)
def _random_configuration(robot: Robot, rng: np.random.Generator) -> np.ndarray:
    v = np.concatenate([rng.uniform(-0.03, 0.03, 3), rng.uniform(-0.1, 0.1, 3),
                        rng.uniform(-0.2, 0.2, robot.nv - 6)])
    return robot.integrate(stance(robot, tilt=0.0), v)


@pytest.mark.parametrize("robot_name", ["solo12", "talos"])
def test_polygon_constraint_jacobian_matches_finite_differences(request, robot_name):
    """ds/dq of the CoM-in-polygon constraint == central FD of s along pin.integrate, for
    the support of every foot but one (a quadruped's triangle, a humanoid's sole)."""
    robot = request.getfixturevalue(robot_name)
    rng = np.random.default_rng(11)
    constraint = CenterOfMassInSupport()
    for k in range(4):
        q = _random_configuration(robot, rng)
        state = compute_state(robot, q)
        for contacts in (robot.spec.foot_names, robot.spec.foot_names[1:]):
            support = support_from_feet(robot.spec, state.feet_position, contacts, state.feet_rotation)
            s, ds = constraint.evaluate(state, aim(support))
            assert len(s) == len(support.vertices) and ds.shape == (len(s), robot.nv)
            numeric = np.empty_like(ds)
            for i in range(robot.nv):
                step = np.zeros(robot.nv)
                step[i] = EPS
                plus = compute_state(robot, pin.integrate(robot.model, q, step))
                minus = compute_state(robot, pin.integrate(robot.model, q, -step))
                numeric[:, i] = (constraint.evaluate(plus, aim(support))[0]
                                 - constraint.evaluate(minus, aim(support))[0]) / (2 * EPS)
            err = float(np.max(np.abs(ds - numeric)))
            assert err <= 1e-6 + 1e-7 * float(np.max(np.abs(numeric))), (
                f"{robot_name} config {k} contacts {contacts}: max |ds - FD| = {err:.3e}")


# ------------------------------------------------------ the transfer's shrinking region
@SETTINGS
@given(points=points2d, weights=arrays(np.float64, (4, 9), elements=st.floats(0.0, 1.0)),
       w=st.lists(st.floats(0.0, 1.0), min_size=2, max_size=2), p=query)
@example(points=np.array([[0.0, 0.25], [0.25, 0.28125], [0.25, 0.25]]), weights=np.zeros((4, 9)),
         w=[0.0, 0.99999], p=np.zeros(2))  # a 2.5-micron triangle: a segment to convex_hull
@example(points=np.array([[0.0625, 0.0], [0.0, 1.0], [0.0, 0.0]]),
         weights=np.where(np.arange(36).reshape(4, 9) == 0, 0.0, 1.0), w=[0.0, 0.99999],
         p=np.zeros(2))  # a 1e-5 m wide region, vertices 6e-7 m apart: kept by convex_hull
def test_shrinking_polygon_holds_its_target_and_lies_in_its_hull(points, weights, w, p):
    """(1 - w) A + w B with B inside A: holds B, lies in A, and shrinks as w grows."""
    a = Polygon(points)
    # Well-conditioned hulls only: a sliver (area ~1e-9) is at the degeneracy threshold, where
    # the shrunk region may itself be classified as a segment (margin = -distance, never > 0).
    assume(not a.degenerate and a.area > 1e-4)
    mix = weights[:, :len(a.points)] + 1e-3
    b = Polygon((mix / mix.sum(axis=1, keepdims=True)) @ a.points)  # convex combinations: inside A
    w0, w1 = sorted(w)
    r0, r1 = a.shrunk_towards(b, w0), a.shrunk_towards(b, w1)
    tol = 1e-12

    def diameter(poly):
        return float(np.max(np.linalg.norm(poly.points[:, None] - poly.points[None], axis=2)))

    def near(r, w):  # a region narrower than WIDTH_TOLERANCE is a segment (w near 1 with a
        # point-like B): B is then within its width of it
        return tol + (((1 - w) * diameter(a) + w * diameter(b)) if r.degenerate else 0.0)

    for vertex in b.points:
        assert r1.margin(vertex) >= -near(r1, w1) and r0.margin(vertex) >= -near(r0, w0)
    for vertex in r1.points:
        assert r0.margin(vertex) >= -tol and a.margin(vertex) >= -tol
    assert np.allclose(a.shrunk_towards(b, 0.0).points, a.points)
    assert np.allclose(a.shrunk_towards(b, 1.0).points, b.points) or b.degenerate
    if r1.margin(p) > tol:  # inside the smaller region: inside the larger one
        assert r0.contains(p)


def test_crawl_transfer_regions_shrink_to_the_next_triangle(solo12):
    start = compute_state(solo12, stance(solo12, tilt=0.0)).feet_position
    trajectory, _ = crawl_trajectory(solo12, np.array(start), 1, GaitParameters(samples_transfer=12))
    regions = target_supports(solo12.spec, trajectory)
    n = trajectory.phase.index("unload-HL")
    unload = [k for k in range(len(trajectory)) if trajectory.phase[k] == "unload-HL"]
    four = support_from_feet(solo12.spec, trajectory.positions[n], trajectory.contacts[n])
    triangle = support_from_feet(solo12.spec, trajectory.positions[n], trajectory.stance[n])
    assert len(triangle.points) == 3 and "HL" not in triangle.contacts
    areas = [regions[k].area for k in unload]
    assert all(x >= y - 1e-15 for x, y in zip(areas, areas[1:], strict=False)), areas
    assert areas[0] < four.area and areas[-1] == pytest.approx(triangle.area)
    for k in unload:
        for vertex in triangle.points:
            assert regions[k].margin(vertex) >= -1e-12
        for vertex in regions[k].points:
            assert four.margin(vertex) >= -1e-12


# --------------------------------------------------------------------------- regions made once
@pytest.mark.parametrize("name", ["biped", "solo12"])
def test_the_memo_gives_support_from_feets_region_once_per_position(request, name):
    """SupportMemo: support_from_feet's region, the same object while the feet in contact
    stay where they are (another foot may move), a new one when one of them moves; bad
    input refused as support_from_feet refuses it."""
    robot: Robot = request.getfixturevalue(name)
    spec, names = robot.spec, robot.spec.foot_names
    feet = compute_state(robot, stance(robot)).feet_position.copy()
    memo = SupportMemo(spec)
    contacts = names[:-1]
    first = memo(feet, contacts)
    assert first.to_dict() == support_from_feet(spec, feet, contacts).to_dict()
    swung = feet.copy()
    swung[-1] += [0.05, 0.0, 0.03]  # the foot not in contact moves: the same region
    assert memo(swung, contacts) is first
    moved = feet.copy()
    moved[0, 0] += 0.01  # a contact foot moves: another region, support_from_feet's
    other = memo(moved, contacts)
    assert other is not first and other.to_dict() == support_from_feet(spec, moved, contacts).to_dict()
    assert memo(feet, names).to_dict() == support_from_feet(spec, feet, names).to_dict()
    bad = feet.copy()
    bad[0, 0] = math.nan
    with pytest.raises(InputError, match="finite"):
        memo(bad, contacts)
    with pytest.raises(InputError, match="must be one of the spec's feet"):
        memo(feet, ("nose",))


def test_a_short_segment_s_band_tends_to_a_point_s():
    """Two point feet 1e-8 m apart: the CoM's region is within 1e-8 m of the one-point square
    (not a rectangle 1e-8 m long), its constraint's half-widths about the band."""
    point, short = Polygon([[0.1, -0.2]]), Polygon([[0.1, -0.2], [0.1 + 1e-8, -0.2]])
    assert short.degenerate == "segment" and point.degenerate == "point"
    assert np.max(np.abs(short.vertices - point.vertices)) <= 1e-8 + 1e-15
    assert float(np.min(short._half)) >= DEGENERATE_BAND
