"""Support regions: where the centre of mass projection must fall.

A region is built from the feet *targets* of the current sample and their soles, so
it is fixed during the inner loop: the CoM constraint's Jacobian is the CoM's alone.
A region hands the CoM constraint its inequalities (normalised as the penalty
expects, s < 0 inside) and tells the signed margin of a point (positive inside).

- Planar robots: an :class:`Interval` of world x. In double support the convex hull of
  both soles, in single support the stance sole.
- 3D robots: a :class:`Polygon`, the convex hull of the contact feet's soles projected
  on the ground (world x-y; height is along gravity, world z). A sole is a
  ``"rectangle"`` (length along the foot frame's x, width along its y), a ``"segment"``
  (length along x) or a ``"point"``, centred on the foot point, turned by the foot's
  orientation when it is given (axis-aligned with the world otherwise).

**The polygon's inequalities.** One per edge: with n_i the edge's inward unit normal
and d_i(p) = n_i . (p - v_i) the signed distance of the CoM projection p to the edge's
line (> 0 inside)::

    s_i = -d_i(p) / h_i,    h_i = max_j n_i . (v_j - v_i) / 2,

h_i being half the polygon's width across that edge. As for an interval (which is the
1D case: two edges, h the half-width), s_i = 0 on the edge, s_i = -1 halfway across
the polygon, whatever its size, and ds_i/dq = -n_i^T J_xy / h_i from the CoM Jacobian's
x-y rows. ``margin`` is the signed Euclidean distance of p to the polygon's boundary:
inside, the distance to the nearest edge (min_i d_i); outside, minus the distance to
the polygon.

**Degenerate regions** (no area: two point feet, collinear point contacts, one point
foot), a hull narrower than :data:`WIDTH_TOLERANCE` in some direction: the region is
then a segment (its two farthest points) or a point. A CoM can at best be *on* it, a state
with no static stability margin, so ``margin`` is minus the distance to the segment (the
point): never positive, 0 on it. The CoM constraint asks for the CoM projection within
``band`` (default :data:`DEGENERATE_BAND`, 5 mm) of it: its inequalities are those of the
rectangle around the segment, ``band`` to each side across it and beyond each end (the square
of half-width ``band`` around a point, which a segment's tends to as it shortens), the
"vertices" its ``to_dict`` gives and the viewer draws. (Without the ends, two point feet 1e-8 m
apart left the CoM a rectangle 1e-8 m long, its constraint's half-width 5e-9 m.)
Nothing raises for a degenerate region: it is documented and reported
(``degenerate`` = ``"segment"`` or ``"point"`` in :meth:`Polygon.to_dict`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.spec import Foot, Spec

__all__ = ["SupportRegion", "Interval", "Polygon", "support_from_feet", "SupportMemo", "sole_points",
           "convex_hull", "region_from_dict", "DEGENERATE_BAND", "WIDTH_TOLERANCE"]

DEGENERATE_BAND = 0.005
"""[m] a degenerate region's CoM constraint: within this distance of the segment (point)."""
WIDTH_TOLERANCE = 1e-9
"""[m] a hull narrower than this in some direction has no area: a segment (or a point)."""


class SupportRegion:
    """Interface of a support region."""

    kind: str = "region"
    contacts: tuple[str, ...] = ()

    def inequalities(self, point: np.ndarray, jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Normalised s(point) < 0 inside, and ds/dq from the point's (3, nv) Jacobian."""
        raise NotImplementedError

    def margin(self, point: np.ndarray) -> float:
        """Signed distance of the point's ground projection to the boundary [m], > 0 inside."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, object]:
        raise NotImplementedError


@dataclass(frozen=True)
class Interval(SupportRegion):
    """The interval [lo, hi] of world x (planar robots)."""

    lo: float
    hi: float
    contacts: tuple[str, ...] = ()
    kind: str = "interval"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.lo) and np.isfinite(self.hi) and self.lo < self.hi):
            raise InputError(f"support interval [{self.lo!r}, {self.hi!r}]: needs finite lo < hi")

    @property
    def half_width(self) -> float:
        return 0.5 * (self.hi - self.lo)

    @property
    def middle(self) -> float:
        return 0.5 * (self.hi + self.lo)

    def inequalities(self, point: np.ndarray, jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = self.half_width
        x = point[0]
        s = np.array([(x - self.hi) / h, (self.lo - x) / h])
        ds = np.vstack([jacobian[0] / h, -jacobian[0] / h])
        return s, ds

    def margin(self, point: np.ndarray) -> float:
        x = float(point[0])
        return min(x - self.lo, self.hi - x)

    def to_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "lo": self.lo, "hi": self.hi, "contacts": list(self.contacts)}


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2D points (n, 2), counter-clockwise, first vertex the lowest x (then y),
    without repeated or collinear vertices (Andrew's monotone chain). One point or two
    give themselves (a point, a segment); so do collinear points (the segment's ends).

    The chain is built exactly (a turn that is not strictly counter-clockwise drops its
    middle point); then every vertex within rounding of its neighbours' segment is dropped:
    within 1e-12 s of it (s the points' extent, at least 1 m), so the hull moves by no more
    than that. (A coarser rule, 1e-6 s from a neighbour, cut the ends off a 1e-5 m wide
    region, its vertices 6e-7 m apart, and left points of it 2e-7 m outside the hull,
    where :class:`Polygon` counts a region as a segment only below :data:`WIDTH_TOLERANCE`.)
    (A tolerance inside the chain instead
    dropped true corners: two soles side by side, turned by 1e-12 rad, sort their back
    corners' x in another order than their y, and the near-collinear test then removed an
    outer corner, leaving a parallelogram: TALOS's step-prep margin changed from 70.7 to
    9.6 mm with a 1e-12 change of its start.)"""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        raise InputError("a convex hull needs at least one point")
    listed = pts.tolist()
    xs, ys = [x for x, _ in listed], [y for _, y in listed]
    # the extent of the points' box, whatever their order (the largest offset from the first
    # point, as before, made the hull of a hull another one: [(0, -1), (0, 1e-12), (1, 0),
    # (-1, 0)] kept (0, 1e-12), the same points starting at (-1, 0) dropped it)
    scale = max(max(xs) - min(xs), max(ys) - min(ys), 1.0)
    tol = (1e-12 * scale) ** 2  # squared distances below this: rounding
    ordered = sorted(set(map(tuple, listed)))

    if len(ordered) <= 2:
        return np.array(ordered, dtype=float)
    # each chain pops its last point while the turn o -> a -> p is not strictly counter-
    # clockwise: (a - o) x (p - o) <= 0, written out (a nested function's call a point cost
    # half the hull of a Minkowski combination's 200 points)
    lower: list[tuple[float, float]] = []
    for p in ordered:
        px, py = p
        while len(lower) >= 2:
            (ox, oy), (ax, ay) = lower[-2], lower[-1]
            if not (ax - ox) * (py - oy) - (ay - oy) * (px - ox) <= 0.0:
                break
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(ordered):
        px, py = p
        while len(upper) >= 2:
            (ox, oy), (ax, ay) = upper[-2], upper[-1]
            if not (ax - ox) * (py - oy) - (ay - oy) * (px - ox) <= 0.0:
                break
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]

    def rounding(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether *a* is within rounding of the segment o-b (see the doc)."""
        ux, uy, ax, ay = b[0] - o[0], b[1] - o[1], a[0] - o[0], a[1] - o[1]
        length2 = ux * ux + uy * uy
        t = min(max((ax * ux + ay * uy) / length2, 0.0), 1.0) if length2 > 0.0 else 0.0
        dx, dy = ax - t * ux, ay - t * uy
        return dx * dx + dy * dy <= tol

    dropped = True
    while dropped and len(hull) > 2:
        dropped = False
        for i in range(len(hull)):
            if rounding(hull[i - 1], hull[i], hull[(i + 1) % len(hull)]):
                del hull[i]
                dropped = True
                break
    if len(hull) < 2:  # every point within tolerance of one
        hull = [ordered[0], ordered[-1]]
    first = hull.index(min(hull))
    return np.array(hull[first:] + hull[:first], dtype=float)


def _edges(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inward unit normals (n, 2), offsets c_i = n_i . v_i and half-widths h_i of a convex
    counter-clockwise polygon."""
    edges = np.concatenate((vertices[1:], vertices[:1])) - vertices  # np.roll(vertices, -1, 0), faster
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    normals = np.empty_like(edges)
    normals[:, 0], normals[:, 1] = -edges[:, 1], edges[:, 0]
    normals /= lengths[:, None]
    offsets = np.einsum("ij,ij->i", normals, vertices)
    widths = (vertices @ normals.T - offsets[None, :]).max(axis=0)
    return normals, offsets, 0.5 * widths


def _distance_to_segments(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Smallest Euclidean distance of point p (2,) to the segments a[k]-b[k] (k, 2)."""
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    t = np.where(length2 > 0, np.einsum("ij,ij->i", p - a, ab) / np.where(length2 > 0, length2, 1.0), 0.0)
    closest = a + np.clip(t, 0.0, 1.0)[:, None] * ab
    return float(np.min(np.hypot(*(p - closest).T)))


class Polygon(SupportRegion):
    """The convex hull of points of world (x, y) [m] (3D robots; see the module doc).

    *points* (n, 2), n >= 1, are any points: the region is their convex hull,
    :attr:`vertices` counter-clockwise. A hull with no area is a degenerate region, a
    segment or a point, whose CoM constraint is the band of half-width *band* [m] around
    it (see the module doc).
    """

    kind = "polygon"

    def __init__(self, points: np.ndarray | Sequence[Sequence[float]], contacts: Sequence[str] = (),
                 band: float = DEGENERATE_BAND):
        pts = np.asarray(points, dtype=float) if len(points) else np.zeros((0, 2))
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0 or not np.isfinite(pts).all():
            raise InputError(f"support polygon points of shape {pts.shape}: need finite (n >= 1, 2) "
                             "world [x, y] [m]")
        if isinstance(band, bool) or not isinstance(band, (int, float)) or not math.isfinite(band) \
                or band <= 0:
            raise InputError(f"support polygon band = {band!r}: must be a finite number > 0 [m]")
        self.contacts = tuple(contacts)
        self.band = float(band)
        hull = convex_hull(pts)
        degenerate = ""
        edges = None
        if len(hull) >= 3:
            edges = _edges(hull)
            if 2.0 * float(edges[2].min()) < WIDTH_TOLERANCE:
                far = np.argmax(np.linalg.norm(hull[:, None, :] - hull[None, :, :], axis=2))
                i, j = np.unravel_index(far, (len(hull), len(hull)))
                hull = np.array(sorted([tuple(hull[i]), tuple(hull[j])]))
        if len(hull) == 2 and float(np.linalg.norm(hull[1] - hull[0])) < WIDTH_TOLERANCE:
            hull = hull[:1]
        if len(hull) == 2:
            degenerate = "segment"
            a, b = hull
            u = (b - a) / np.linalg.norm(b - a)
            n, t = np.array([-u[1], u[0]]) * self.band, u * self.band
            region = np.array([a - n - t, b - n + t, b + n + t, a + n - t])
        elif len(hull) == 1:
            degenerate = "point"
            region = hull[0] + self.band * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
        else:
            region = hull
        if region is not hull or edges is None:
            edges = _edges(region)
        self.degenerate = degenerate
        """"" for a polygon with an area, "segment" or "point" for a degenerate region."""
        self.points = hull
        """the region's own vertices (n, 2): the hull's; two (a segment) or one (a point)."""
        self.vertices = region
        """(n >= 3, 2) counter-clockwise vertices of the polygon the CoM constraint uses (the
        band around a degenerate region)."""
        self._normals, self._offsets, self._half = edges
        self._lines = list(zip(self._normals[:, 0].tolist(), self._normals[:, 1].tolist(),
                               self._offsets.tolist(), strict=True))
        for array in (self.points, self.vertices, self._normals, self._offsets, self._half):
            array.flags.writeable = False

    def __repr__(self) -> str:
        extra = f", degenerate={self.degenerate!r}, band={self.band!r}" if self.degenerate else ""
        return f"Polygon({self.points.tolist()!r}, contacts={self.contacts!r}{extra})"

    @property
    def area(self) -> float:
        """Area of the region [m^2] (0 for a degenerate one)."""
        if self.degenerate:
            return 0.0
        x, y = self.points[:, 0], self.points[:, 1]
        return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))

    @property
    def half_widths(self) -> np.ndarray:
        """h_i of every edge of :attr:`vertices` [m]: each inequality's normalisation."""
        return self._half

    def halfspaces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(normals (n, 2), offsets (n,), half-widths (n,)) of :attr:`vertices`: the CoM
        inequalities are s_i = -(normals_i . p - offsets_i) / half_i (read-only arrays)."""
        return self._normals, self._offsets, self._half

    def edge_distances(self, point: np.ndarray) -> np.ndarray:
        """d_i: signed distance of the point's projection to each edge's line of
        :attr:`vertices` [m], > 0 on the inner side."""
        p = np.asarray(point, dtype=float)[:2]
        return self._normals @ p - self._offsets

    def inequalities(self, point: np.ndarray, jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = -self.edge_distances(point) / self._half
        ds = -(self._normals @ np.asarray(jacobian)[:2]) / self._half[:, None]
        return s, ds

    def contains(self, point: np.ndarray) -> bool:
        """Whether the point's projection is in the region (on its boundary included)."""
        return self.margin(point) >= 0.0

    def margin(self, point: np.ndarray) -> float:
        if not self.degenerate:  # inside: the nearest edge's line, in plain floats (a few edges)
            x, y = float(point[0]), float(point[1])
            inner = min(nx * x + ny * y - c for nx, ny, c in self._lines)
            if inner >= 0.0:
                return inner
        p = np.asarray(point, dtype=float)[:2]
        if self.degenerate:
            a = self.points
            b = np.roll(a, -1, axis=0)
            return -_distance_to_segments(p, a, b)
        d = self.edge_distances(p)
        if np.all(d >= 0.0):
            return float(d.min())
        return -_distance_to_segments(p, self.points, np.roll(self.points, -1, axis=0))

    def shrunk_towards(self, target: Polygon, w: float) -> Polygon:
        """The region (1 - w) self + w target (a Minkowski combination), w in [0, 1].

        When *target* lies inside this region, the result holds *target* and lies inside
        this region for every w, and shrinks as w grows: the 2D form of an interval whose
        ends move linearly (``target``'s contacts and band are kept)."""
        if not 0.0 <= w <= 1.0:
            raise InputError(f"shrink weight w = {w!r}: must be in [0, 1]")
        sums = ((1.0 - w) * self.points[:, None, :] + w * target.points[None, :, :]).reshape(-1, 2)
        return Polygon(sums, target.contacts, target.band)

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {"kind": self.kind, "vertices": self.vertices.tolist(),
                                  "contacts": list(self.contacts)}
        if self.degenerate:
            out.update(degenerate=self.degenerate, points=self.points.tolist(), band=self.band)
        return out


def region_from_dict(entry: Mapping[str, Any]) -> SupportRegion:
    """The region of a ``to_dict()`` (a run log step's ``support``)."""
    if not isinstance(entry, Mapping) or "kind" not in entry:
        raise InputError(f"support {entry!r}: expected a dictionary with a \"kind\"")
    contacts = tuple(entry.get("contacts") or ())
    if entry["kind"] == "interval":
        return Interval(float(entry["lo"]), float(entry["hi"]), contacts)
    if entry["kind"] == "polygon":
        if entry.get("degenerate"):
            return Polygon(entry["points"], contacts, float(entry["band"]))
        return Polygon(entry["vertices"], contacts)
    raise InputError(f"support kind {entry['kind']!r}; valid: ['interval', 'polygon']")


def sole_points(foot: Foot) -> np.ndarray:
    """The sole's corners in the foot frame's x-y, centred on the foot point (k, 2) [m]."""
    half_l, half_w = 0.5 * foot.sole.length, 0.5 * foot.sole.width
    if foot.sole.kind == "point":
        return np.zeros((1, 2))
    if foot.sole.kind == "segment":
        return np.array([[-half_l, 0.0], [half_l, 0.0]])
    return np.array([[-half_l, -half_w], [half_l, -half_w], [half_l, half_w], [-half_l, half_w]])


def support_from_feet(spec: Spec, feet_targets: np.ndarray, contacts: Sequence[str],
                      rotations: np.ndarray | None = None, band: float = DEGENERATE_BAND) -> SupportRegion:
    """The support region of the feet in *contacts*, at their target positions.

    *feet_targets* is (nfeet, 3) world positions, in the spec's feet order. Planar robots:
    the :class:`Interval` of world x spanned by the soles. 3D robots: the :class:`Polygon`
    hull of the soles' corners projected on the ground, each sole turned by its foot's
    world orientation in *rotations* (nfeet, 3, 3) when given, axis-aligned with the
    world otherwise; *band* [m] is a degenerate region's (see the module doc).
    """
    names = spec.foot_names
    unknown = [c for c in contacts if c not in names]
    if not contacts or unknown:
        raise InputError(f"contacts {list(contacts)}: each must be one of the spec's feet {list(names)}")
    feet_targets = np.asarray(feet_targets, dtype=float)
    if feet_targets.shape != (len(names), 3) or not np.all(np.isfinite(feet_targets)):
        raise InputError(f"feet targets of shape {feet_targets.shape}: need finite ({len(names)}, 3)")
    if spec.base != "planar":
        if rotations is not None:
            rotations = np.asarray(rotations, dtype=float)
            if rotations.shape != (len(names), 3, 3) or not np.all(np.isfinite(rotations)):
                raise InputError(f"feet rotations of shape {rotations.shape}: need finite "
                                 f"({len(names)}, 3, 3)")
        corners = []
        for name in contacts:
            k = names.index(name)
            local = sole_points(spec.foot(name))
            local3 = np.column_stack([local, np.zeros(len(local))])
            world = local3 @ rotations[k].T if rotations is not None else local3
            corners.append(feet_targets[k, :2] + world[:, :2])
        return Polygon(np.vstack(corners), tuple(contacts), band)
    lo, hi = np.inf, -np.inf
    for name in contacts:
        foot = spec.foot(name)
        x = feet_targets[names.index(name), 0]
        half = 0.5 * foot.sole.length
        lo, hi = min(lo, x - half), max(hi, x + half)
    if not hi > lo:
        # point feet at one x: no interval to stand on
        raise InputError(f"contacts {list(contacts)} give an empty support interval at x = {lo:.6g}; "
                         "give the feet a sole length > 0")
    return Interval(float(lo), float(hi), tuple(contacts))


class SupportMemo:
    """:func:`support_from_feet` of one spec, each region made once: the feet in *contacts* at
    the same positions give the same region (the same object; regions are not changed once
    made). A trajectory's samples hold most of their feet still (every foot in a transfer,
    the stance feet in a swing), so its regions repeat: a Solo-12 crawl of 4 cycles (1630
    samples) built 7007 polygons (a hull and its edges each) before, and the controller's CoM
    rows anew whenever a sample's region was another object."""

    def __init__(self, spec: Spec, band: float = DEGENERATE_BAND):
        self.spec = spec
        self.band = band
        self._known: dict[tuple[tuple[str, ...], bytes], SupportRegion] = {}
        self._index = {name: k for k, name in enumerate(spec.foot_names)}
        self._shape = (len(self._index), 3)

    def __call__(self, feet_targets: np.ndarray, contacts: Sequence[str]) -> SupportRegion:
        index = self._index
        feet = np.asarray(feet_targets, dtype=float)
        if (any(c not in index for c in contacts) or feet.shape != self._shape
                or not math.isfinite(sum(feet.ravel().tolist()))):  # (or a sum of finite values overflowed)
            return support_from_feet(self.spec, feet, contacts, band=self.band)  # its error, or the region
        key = (tuple(contacts), feet[[index[c] for c in contacts]].tobytes())
        region = self._known.get(key)
        if region is None:
            region = self._known[key] = support_from_feet(self.spec, feet, contacts, band=self.band)
        return region
