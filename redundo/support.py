"""Support regions: where the centre of mass projection must fall.

A region is built from the feet *targets* of the current sample and their soles, so
it is fixed during the inner loop: the CoM constraint's Jacobian is the CoM's alone.
A region hands the CoM constraint its inequalities (normalised as the penalty
expects, s < 0 inside) and tells the signed margin of a point (positive inside).

The planar biped's region is an :class:`Interval` along x: in double support the
convex hull of both soles, in single support the stance sole. A convex polygon for
3D robots fits the same two methods.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .spec import Spec

__all__ = ["SupportRegion", "Interval", "support_from_feet"]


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


def support_from_feet(spec: Spec, feet_targets: np.ndarray, contacts: Sequence[str]) -> SupportRegion:
    """The support region of the feet in *contacts*, at their target positions.

    *feet_targets* is (nfeet, 3) world positions, in the spec's feet order.
    """
    names = spec.foot_names
    unknown = [c for c in contacts if c not in names]
    if not contacts or unknown:
        raise InputError(f"contacts {list(contacts)}: each must be one of the spec's feet {list(names)}")
    feet_targets = np.asarray(feet_targets, dtype=float)
    if feet_targets.shape != (len(names), 3) or not np.all(np.isfinite(feet_targets)):
        raise InputError(f"feet targets of shape {feet_targets.shape}: need finite ({len(names)}, 3)")
    if spec.base != "planar":
        raise InputError("support polygons for 3D robots are not available yet: "
                         f"base = {spec.base!r}; valid here: 'planar'")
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
