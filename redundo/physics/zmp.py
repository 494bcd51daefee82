"""The zero-moment point of a timed trajectory: how far from quasi-static a motion is.

redundo's law keeps the CoM's ground projection over the contact soles, which holds the
robot only while its motion is slow enough that inertia does not matter. The ZMP says how
slow that is: the point of the ground where the contact wrench that the motion needs has no
horizontal moment. At rest it is the CoM projection; inside the contact soles' hull the
soles can give that wrench (pushing, not pulling); outside it they cannot (the robot tips).

**Which dynamics.** The contact wrench comes from the centroidal momentum rate (Pinocchio's
``computeCentroidalMomentumTimeVariation``: the rate of the momentum h_G about the CoM G
of the whole multibody, world-aligned): with m the mass and g the gravity vector,

.. math::

    f = \\dot h_{lin} - m g, \\qquad n_G = \\dot h_{ang}

(the force and the moment about G the contacts must supply). This is the base rows of
RNEA with a free-flyer base, written at the CoM (tests/test_zmp.py holds the two equal). On
the horizontal plane z = h the ZMP p solves n_G + (G - p) x f = (0, 0, *):

.. math::

    p_x = G_x - \\frac{n_{G,y} + (G_z - h) f_x}{f_z}, \\qquad
    p_y = G_y + \\frac{n_{G,x} - (G_z - h) f_y}{f_z}.

h is the mean height of the contact feet (the ground, on flat ground; on a step with one
foot up, the plane halfway between the soles: the ZMP of non-coplanar contacts depends on
the plane, and the hull it is judged against is, like the CoM margin's, the vertical
projection of the soles).

**Which velocities and accelerations.** A run's timed trajectory is its end-of-sample
configurations q_n at the samples' times t_n (the law's inner steps within a sample are
its way of converging to each sample, not time). At q_n, with d+ = q_{n+1} (-) q_n and
d- = q_{n-1} (-) q_n (Pinocchio's ``difference``, in the tangent space at q_n) and h+, h-
the two intervals, the parabola through the three configurations gives

.. math::

    v_n = \\frac{h_-^2 d_+ - h_+^2 d_-}{h_+ h_- (h_+ + h_-)}, \\qquad
    a_n = \\frac{2 (h_- d_+ + h_+ d_-)}{h_+ h_- (h_+ + h_-)}

(central differences, (d+ - d-) / 2h and (d+ + d-) / h^2 on a uniform grid: exact for a
motion quadratic in time). The robot is at rest before the first sample and after the
last (d- = 0 at the first, d+ = 0 at the last, with the neighbouring interval for h).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import InputError

__all__ = ["Zmp", "zmp_at", "timed_derivatives", "timed_zmp"]


@dataclass(frozen=True)
class Zmp:
    """The ZMP of one configuration in motion."""

    point: np.ndarray
    """(x, y) on the plane z = ``height`` [m] (world)."""
    height: float
    """the plane's height [m]."""
    com: np.ndarray
    """(3,) the CoM [m]."""
    force: np.ndarray
    """(3,) the contact force the motion needs [N] (world)."""
    moment: np.ndarray
    """(3,) the contact moment about the CoM [N m] (world axes)."""

    @property
    def offset(self) -> float:
        """Distance of the ZMP to the CoM's ground projection [m]."""
        dx, dy = float(self.point[0] - self.com[0]), float(self.point[1] - self.com[1])
        return math.sqrt(dx * dx + dy * dy)  # np.linalg.norm's value, without its call


def zmp_at(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, a: np.ndarray,
           height: float) -> Zmp | None:
    """The ZMP on the plane z = *height* of configuration *q* moving at velocity *v* with
    acceleration *a* (see the module doc); None when the contacts would have to pull (f_z <= 0:
    the CoM falls faster than gravity, no ZMP)."""
    pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
    com = np.array(data.com[0])
    rate = data.dhg
    mass = float(data.mass[0])
    force = np.array(rate.linear) - mass * np.array(model.gravity.linear)
    moment = np.array(rate.angular)
    if not force[2] > 0.0:
        return None
    rise = com[2] - height
    point = np.array([com[0] - (moment[1] + rise * force[0]) / force[2],
                      com[1] + (moment[0] - rise * force[1]) / force[2]])
    return Zmp(point, float(height), com, force, moment)


def timed_derivatives(model: pin.Model, qs: Sequence[np.ndarray], ts: Sequence[float]
                      ) -> tuple[np.ndarray, np.ndarray]:
    """(v, a), each (n, nv): every configuration's velocity and acceleration from its
    neighbours in time (see the module doc), at rest before the first and after the last."""
    n = len(qs)
    t = np.asarray(ts, dtype=float)
    if t.shape != (n,) or n == 0 or not np.all(np.isfinite(t)):
        raise InputError(f"{len(t)} times for {n} configurations: need one finite time each")
    if n > 1 and not np.all(np.diff(t) > 0):
        raise InputError(f"times {t.tolist()}: must increase strictly")
    if n == 1:
        return np.zeros((1, model.nv)), np.zeros((1, model.nv))
    steps = np.diff(t)
    hp = np.append(steps, steps[-1])[:, None]  # each sample's intervals after and before it
    hm = np.insert(steps, 0, steps[0])[:, None]
    dp, dm = np.zeros((n, model.nv)), np.zeros((n, model.nv))
    for k in range(n - 1):
        dp[k] = pin.difference(model, qs[k], qs[k + 1])
        dm[k + 1] = pin.difference(model, qs[k + 1], qs[k])
    scale = hp * hm * (hp + hm)  # the arithmetic of one sample at a time, all samples at once
    return (hm * hm * dp - hp * hp * dm) / scale, 2.0 * (hm * dp + hp * dm) / scale


def timed_zmp(model: pin.Model, qs: Sequence[np.ndarray], ts: Sequence[float],
              heights: Sequence[float]) -> list[Zmp | None]:
    """The ZMP of every configuration of the timed trajectory (*qs* at times *ts*), each on
    the plane of its height in *heights* (the mean height of its contact feet); None where
    there is none (:func:`zmp_at`)."""
    if len(heights) != len(qs):
        raise InputError(f"{len(heights)} plane heights for {len(qs)} configurations: need one each")
    v, a = timed_derivatives(model, qs, ts)
    data = model.createData()
    return [zmp_at(model, data, np.asarray(q, dtype=float), v[k], a[k], float(heights[k]))
            for k, q in enumerate(qs)]
