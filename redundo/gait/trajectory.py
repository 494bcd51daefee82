"""Feet trajectories and their contact schedule, as data.

A :class:`FeetTrajectory` is what a gait planner hands to redundo: for each sample
``n``, a time ``t[n]`` [s], every foot's world position ``positions[n]`` (nfeet, 3) [m],
the feet in contact with the ground (``contacts[n]``), the feet whose soles the CoM is
to be over (``stance[n]``, a subset of the contacts) and a phase name.

The CoM's target region of each sample (:func:`target_supports`): the hull of the
stance soles; during a *transfer* (a run of samples in which the stance is a strict
subset of the contacts, feet fixed), the region shrinks smoothly to the stance soles over
the whole run (:data:`SHRINK`) from the hull of all contact soles or, when a foot has just
landed, from the region of the sample before it (the stance soles' hull it had), whose
leading side leaves it over the first :data:`GROW` fraction of the run (an interval's ends
move; a 3D robot's polygon is the Minkowski combination); a settle after a swing grows from
the stance soles' hull of the sample before to every sole over the whole settle. Every
region moves with the :func:`s-curve <s_curve>`, a jerk-limited profile of lower peak
acceleration than the minimum-jerk polynomial (the CoM, pushed by a side of its region,
accelerates with it, and the ZMP's distance to the CoM projection is that acceleration times
the CoM height over g). So the CoM is always inside the region it is asked to be in, the
region is always inside the physical support, and it never jumps: a region that grew at
once when a swing foot landed (from the stance sole to both soles) drove saturated
null-space steps whose second-order drift of the feet outlasted the sample (TALOS's walk:
1.7e-6 rad of sole orientation, 1.2e-5 m at a sample's end), and one that grew over the
first fifth of the transfer moved the CoM fast enough for its ZMP to leave the soles by
0.1 m (docs/statics.md, "Quasi-static timing").

Files (``redundo simulate --feet FILE``), validated on load:

- CSV, one row per sample, a header row naming the columns ``t``, ``phase``,
  ``contacts``, ``stance`` and, per foot, ``<foot>_x``, ``<foot>_z`` (planar robots) or
  ``<foot>_x``, ``<foot>_y``, ``<foot>_z`` (3D robots); ``contacts`` and ``stance`` list
  foot names separated by spaces or ``+``. ``stance`` may be left empty: the contacts.
- JSON: ``{"format": 1, "kind": "redundo.feet", "feet": [names], "samples": [{"t": ..,
  "phase": .., "contacts": [..], "stance": [..], "positions": {"left": [x, z], ..}}]}``.

A feet file holds at most :data:`MAX_SAMPLES` samples in at most :data:`MAX_FILE_BYTES`
bytes (a run of it is some 10 inner steps per sample); a larger one is refused before it
is read (by its size) or as soon as its rows pass the count. Its numbers are finite, its
JSON nested at most :data:`redundo.io.documents.MAX_DEPTH` deep.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..io.atomic import write_atomic
from ..io.documents import read_document
from ..model.spec import Spec
from ..objective.support import Interval, Polygon, SupportMemo, SupportRegion

__all__ = ["FeetTrajectory", "minimum_jerk", "s_curve", "swing_profile", "target_supports", "read_feet_file",
           "write_feet_csv", "MAX_SAMPLES", "MAX_FILE_BYTES"]

FORMAT = 1
KIND = "redundo.feet"
MAX_SAMPLES = 50_000
"""the most samples a feet file may hold (40 min at 0.05 s; some 500 000 inner steps)."""
MAX_FILE_BYTES = 32 * 2**20
"""the largest feet file read [bytes] (50 000 samples of four 3D feet take about 10 MB)."""


def minimum_jerk(s: np.ndarray | float) -> np.ndarray:
    """10 s^3 - 15 s^4 + 6 s^5 on [0, 1], clipped: zero velocity and acceleration at both ends."""
    x = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return np.asarray(x * x * x * (10.0 + x * (-15.0 + 6.0 * x)))


RAMP = 0.1
"""The jerk ramps of :func:`s_curve`, as a fraction of its time: peak acceleration 5 and jerk 50,
both below the minimum-jerk polynomial's 5.77 and 60 (over a unit distance and time)."""


def s_curve(s: np.ndarray | float, ramp: float = RAMP) -> np.ndarray:
    """A rest-to-rest profile on [0, 1], clipped, whose acceleration is a trapezoid: it rises
    linearly over *ramp*, holds, and falls back to 0 at s = 1/2 (then the same, negated).

    Its peak acceleration is 4 / (1 - 2 ramp), its peak jerk 4 / (ramp (1 - 2 ramp)): 5 and 50
    at the default :data:`RAMP`, below the minimum-jerk polynomial's 5.77 and 60, and towards
    the bang-bang profile's 4 (the least a rest-to-rest motion can have) as ramp goes to 0;
    its peak speed 2. Zero velocity and acceleration at both ends, the acceleration continuous.
    The CoM's target regions move with it: the ZMP's distance to the CoM projection is its
    horizontal acceleration times the CoM height over g (:mod:`redundo.physics.zmp`), so it
    is the acceleration's peak that counts.
    """
    if not 0.0 < ramp <= 0.25:
        raise InputError(f"s-curve ramp = {ramp!r}: must be in (0, 1/4]")
    if type(s) is float and s == s:  # one number (a region's weight, once a sample): the branch taken
        return np.asarray(_s_curve_of(s, ramp))  # alone, in plain floats (the same value, bit for bit)
    x = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    peak = 4.0 / (1.0 - 2.0 * ramp)
    u = np.minimum(x, 1.0 - x)  # the profile is point-symmetric about (1/2, 1/2)
    rising = peak * u ** 3 / (6.0 * ramp)
    held = peak * (ramp * ramp / 6.0 + ramp * (u - ramp) / 2.0 + (u - ramp) ** 2 / 2.0)
    e = 0.5 - u
    falling = 0.5 - 2.0 * e + peak * e ** 3 / (6.0 * ramp)
    half = np.where(u <= ramp, rising, np.where(u <= 0.5 - ramp, held, falling))
    return np.asarray(np.where(x <= 0.5, half, 1.0 - half))


def _s_curve_of(s: float, ramp: float) -> float:
    """:func:`s_curve` of one number *s* (not NaN), its formulas in the same order."""
    x = min(max(s, 0.0), 1.0)
    peak = 4.0 / (1.0 - 2.0 * ramp)
    u = min(x, 1.0 - x)
    if u <= ramp:
        half = peak * u ** 3 / (6.0 * ramp)
    elif u <= 0.5 - ramp:
        half = peak * (ramp * ramp / 6.0 + ramp * (u - ramp) / 2.0 + (u - ramp) ** 2 / 2.0)
    else:
        e = 0.5 - u
        half = 0.5 - 2.0 * e + peak * e ** 3 / (6.0 * ramp)
    return half if x <= 0.5 else 1.0 - half


def swing_profile(p0: np.ndarray, p1: np.ndarray, apex: float, s: np.ndarray,
                  lift: float = 0.2) -> np.ndarray:
    """A swing foot's positions at phases s in [0, 1]: (len(s), 3).

    The foot rises to z = *apex* at s = 1/2 and comes down to p1; it moves along x (and y)
    only for s in [lift, 1 - lift], so that it leaves and reaches the ground vertically.
    Every coordinate is C^2 with zero velocity at lift-off and touch-down.
    """
    p0, p1, s = np.asarray(p0, float), np.asarray(p1, float), np.asarray(s, float)
    if not p0[2] <= apex >= p1[2]:
        raise InputError(f"swing apex z = {apex!r} below an end (z0 = {p0[2]!r}, z1 = {p1[2]!r})")
    out = np.empty((len(s), 3))
    horizontal = minimum_jerk((s - lift) / (1.0 - 2.0 * lift))
    out[:, :2] = p0[:2] + np.outer(horizontal, p1[:2] - p0[:2])
    rise = minimum_jerk(2.0 * s)
    fall = minimum_jerk(2.0 * s - 1.0)
    out[:, 2] = np.where(s <= 0.5, p0[2] + (apex - p0[2]) * rise, apex + (p1[2] - apex) * fall)
    return out


@dataclass(frozen=True)
class FeetTrajectory:
    """Sampled feet targets with their contact schedule (see the module doc)."""

    feet: tuple[str, ...]
    t: np.ndarray
    positions: np.ndarray
    contacts: tuple[tuple[str, ...], ...]
    stance: tuple[tuple[str, ...], ...]
    phase: tuple[str, ...]

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        positions = np.asarray(self.positions, dtype=float)
        n = len(t)
        if t.ndim != 1 or n == 0:
            raise InputError(f"feet trajectory times of shape {t.shape}: need at least one sample")
        if not np.all(np.isfinite(t)):
            bad = int(np.flatnonzero(~np.isfinite(t))[0])
            raise InputError(f"feet trajectory time t[{bad}] = {float(t[bad])!r}: must be finite")
        if n > 1 and not np.all(np.diff(t) > 0):
            bad = int(np.flatnonzero(np.diff(t) <= 0)[0])
            raise InputError(f"feet trajectory times must increase: t[{bad}] = {float(t[bad])!r}, "
                             f"t[{bad + 1}] = {float(t[bad + 1])!r}")
        if positions.shape != (n, len(self.feet), 3):
            raise InputError(f"feet positions of shape {positions.shape}: need ({n}, {len(self.feet)}, 3)")
        if not np.all(np.isfinite(positions)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(positions), axis=(1, 2)))[0])
            raise InputError(f"feet positions at sample {bad} (t = {float(t[bad])!r}) are not finite")
        for name, column in (("contacts", self.contacts), ("stance", self.stance), ("phase", self.phase)):
            if len(column) != n:
                raise InputError(f"feet trajectory has {n} samples but {len(column)} {name}")
        for k, (contacts, stance) in enumerate(zip(self.contacts, self.stance, strict=True)):
            unknown = [f for f in (*contacts, *stance) if f not in self.feet]
            if not contacts or not stance or unknown:
                raise InputError(f"sample {k}: contacts {list(contacts)}, stance {list(stance)}: each "
                                 f"must be a non-empty list of the feet {list(self.feet)}")
            if not set(stance) <= set(contacts):
                raise InputError(f"sample {k}: stance {list(stance)} must be among the contacts "
                                 f"{list(contacts)}")
        t.flags.writeable = False
        positions.flags.writeable = False
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "positions", positions)

    def __len__(self) -> int:
        return len(self.t)

    @classmethod
    def concatenate(cls, parts: Sequence[FeetTrajectory]) -> FeetTrajectory:
        return cls(parts[0].feet, np.concatenate([p.t for p in parts]),
                   np.concatenate([p.positions for p in parts]),
                   tuple(c for p in parts for c in p.contacts), tuple(s for p in parts for s in p.stance),
                   tuple(ph for p in parts for ph in p.phase))


def _interpolate(a: SupportRegion, b: SupportRegion, w: float) -> SupportRegion:
    """The region a fraction *w* of the way from *a* to *b*, one inside the other: an
    interval's ends move linearly; a polygon is the Minkowski combination (1 - w) a + w b
    (:meth:`redundo.objective.support.Polygon.shrunk_towards`), which holds the smaller of
    the two and lies in the larger."""
    if isinstance(a, Interval) and isinstance(b, Interval):
        return Interval(a.lo + (b.lo - a.lo) * w, a.hi + (b.hi - a.hi) * w, b.contacts)
    if isinstance(a, Polygon) and isinstance(b, Polygon):
        return a.shrunk_towards(b, min(max(w, 0.0), 1.0))
    raise InputError(f"cannot shrink a {a.kind} support region into a {b.kind} one")


GROW = 0.9
"""The fraction of a transfer after a landing by which its region has left the sole(s) the CoM
was held over (:func:`target_supports`): the side of the region that leads the CoM moves
over 0.9 of the transfer, the side that trails it over the whole transfer
(:data:`SHRINK`), so the region is wider than a sole while it moves. A side leading by a
minimum-jerk growth over the whole transfer compounded with the shrinking moved the CoM at
up to 0.49 m/s^2 on the climb-step (its ZMP 24 mm from the CoM projection); a region sliding
from one sole to the other, no wider than a sole, let a climb onto a step of 0.75 l leave
its region (docs/statics.md, "Quasi-static timing")."""

SHRINK = 1.0
"""The fraction of a transfer over which its region shrinks to the stance soles."""


def target_supports(spec: Spec, trajectory: FeetTrajectory, shrink: float = SHRINK) -> list[SupportRegion]:
    """The CoM's target region of every sample (see the module doc). A transfer's region at
    a fraction s of it is the Minkowski combination (1 - w) H + w S of the hull S of its
    stance soles and H, the hull of every contact sole, with w = c(s / shrink), c the
    :func:`s_curve`; when a foot has just landed, (1 - f) P + (f - w) H + w S, P the previous
    sample's stance soles' hull and f = max(c(s / GROW), w): the side of P that leads
    moves with f, the side of S that trails with w, each with one s-curve. A settle after
    a swing: (1 - c(s)) P + c(s) H."""
    if not 0 < shrink <= 1:
        raise InputError(f"shrink = {shrink!r}: must be in (0, 1]")
    regions: list[SupportRegion] = []
    support_from = SupportMemo(spec)
    n = len(trajectory)
    k = 0
    while k < n:
        key = (trajectory.contacts[k], trajectory.stance[k])
        end = k
        while end + 1 < n and (trajectory.contacts[end + 1], trajectory.stance[end + 1]) == key:
            end += 1
        contacts, stance = key
        before = trajectory.stance[k - 1] if k > 0 else contacts
        grows = set(before) < set(contacts)
        samples = end - k + 1
        for j in range(k, end + 1):
            feet = trajectory.positions[j]
            target = support_from(feet, stance)
            if set(stance) == set(contacts):
                if grows:  # a settle after a swing: from the region the CoM was held in, over the whole run
                    held = support_from(feet, before)
                    target = _interpolate(held, target, float(s_curve((j - k + 1) / samples)))
                regions.append(target)
                continue
            hull = support_from(feet, contacts)
            s = (j - k + 1) / samples
            w = float(s_curve((j - k + 1) / max(1.0, shrink * samples)))
            if grows:  # from the region the CoM was held in: (1 - f) P + (f - w) H + w S
                lead = max(float(s_curve(s / GROW)), w)
                if lead < 1.0:
                    held = support_from(feet, before)
                    hull = _interpolate(held, hull, (lead - w) / (1.0 - w))
            regions.append(_interpolate(hull, target, w))
        k = end + 1
    return regions


# --------------------------------------------------------------------------- files
def _names(text: str, where: str, feet: Sequence[str]) -> tuple[str, ...]:
    names = tuple(x for x in text.replace("+", " ").split() if x)
    unknown = [x for x in names if x not in feet]
    if unknown:
        raise InputError(f"{where}: unknown feet {unknown}; valid: {list(feet)}")
    return names


def _axes(spec: Spec) -> tuple[str, ...]:
    return ("x", "z") if spec.base == "planar" else ("x", "y", "z")


def _number(text: Any, where: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"{where} = {text!r}: not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{where} = {text!r}: must be finite")
    return value


def read_feet_file(path: str | Path, spec: Spec) -> FeetTrajectory:
    """Read a feet trajectory file (CSV or JSON, by suffix) for the robot of *spec*."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"feet file {str(path)!r} does not exist")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise InputError(f"feet file {str(path)!r} is {size} bytes; redundo reads feet files of at most "
                         f"{MAX_FILE_BYTES} bytes ({MAX_FILE_BYTES // 2**20} MiB, {MAX_SAMPLES} samples)")
    feet = spec.foot_names
    axes = _axes(spec)
    t, positions, contacts, stance, phase = [], [], [], [], []
    if path.suffix.lower() == ".json":
        document = read_document(path, "feet file", InputError, "json", max_bytes=MAX_FILE_BYTES)
        if not isinstance(document, dict) or document.get("kind") != KIND or document.get("format") != FORMAT:
            raise InputError(f"feet file {str(path)!r}: needs \"kind\": \"{KIND}\" and \"format\": {FORMAT}")
        if not isinstance(document.get("feet"), list) or list(document["feet"]) != list(feet):
            raise InputError(f"feet file {str(path)!r}: feet {document.get('feet')!r}; this robot's are "
                             f"{list(feet)}")
        samples = document.get("samples")
        if not isinstance(samples, list) or not samples:
            raise InputError(f"feet file {str(path)!r}: needs a non-empty \"samples\" list")
        if len(samples) > MAX_SAMPLES:
            raise InputError(f"feet file {str(path)!r} has {len(samples)} samples; at most {MAX_SAMPLES}")
        for n, sample in enumerate(samples):
            where = f"{path.name} sample {n}"
            if not isinstance(sample, dict):
                raise InputError(f"{where}: must be an object")
            missing = [k for k in ("t", "contacts", "positions") if k not in sample]
            if missing:
                raise InputError(f"{where}: missing {missing}")
            t.append(_number(sample["t"], f"{where} t"))
            phase.append(str(sample.get("phase", "")))
            for key in ("contacts", "stance"):
                if key in sample and not isinstance(sample[key], list):
                    raise InputError(f"{where}: {key} = {sample[key]!r}: must be a list of foot names")
            c = _names(" ".join(map(str, sample["contacts"])), f"{where} contacts", feet)
            s = _names(" ".join(map(str, sample.get("stance") or c)), f"{where} stance", feet)
            contacts.append(c)
            stance.append(s)
            row = []
            for foot in feet:
                xyz = sample["positions"].get(foot) if isinstance(sample["positions"], dict) else None
                if not isinstance(xyz, list) or len(xyz) != len(axes):
                    raise InputError(f"{where}: positions.{foot} must be [{', '.join(axes)}]")
                values = dict(zip(axes, (_number(v, f"{where} {foot}") for v in xyz), strict=True))
                row.append([values["x"], values.get("y", 0.0), values["z"]])
            positions.append(row)
    else:
        try:
            with path.open(newline="") as handle:
                reader = csv.DictReader(handle)
                columns = list(reader.fieldnames or [])
                needed = ["t", "phase", "contacts", "stance"] + [f"{f}_{a}" for f in feet for a in axes]
                missing = [c for c in needed if c not in columns]
                if missing:
                    raise InputError(f"feet file {str(path)!r}: missing columns {missing}; it has {columns}")
                for n, record in enumerate(reader):
                    where = f"{path.name} row {n + 2}"
                    if n >= MAX_SAMPLES:
                        raise InputError(f"feet file {str(path)!r} has more than {MAX_SAMPLES} samples "
                                         f"(row {n + 2}); redundo reads at most {MAX_SAMPLES}")
                    if None in record:  # more values than the header names
                        raise InputError(f"{where}: {len(columns) + len(record[None])} values for the "
                                         f"{len(columns)} columns {columns}")
                    t.append(_number(record["t"], f"{where} t"))
                    phase.append(record["phase"] or "")
                    c = _names(record["contacts"] or "", f"{where} contacts", feet)
                    s = _names(record["stance"] or "", f"{where} stance", feet) or c
                    contacts.append(c)
                    stance.append(s)
                    sample = []
                    for foot in feet:
                        v = {a: _number(record[f"{foot}_{a}"], f"{where} {foot}_{a}") for a in axes}
                        sample.append([v["x"], v.get("y", 0.0), v["z"]])
                    positions.append(sample)
        except UnicodeDecodeError as exc:
            raise InputError(f"feet file {str(path)!r} is not text: {exc}") from exc
        except csv.Error as exc:  # a NUL byte, a field beyond the csv module's limit
            raise InputError(f"feet file {str(path)!r} is not a CSV table: {exc}") from None
        if not t:
            raise InputError(f"feet file {str(path)!r} has no samples")
    return FeetTrajectory(tuple(feet), np.array(t), np.array(positions), tuple(contacts), tuple(stance),
                          tuple(phase))


def write_feet_csv(path: str | Path, trajectory: FeetTrajectory, spec: Spec) -> Path:
    """Write *trajectory* in the CSV feet-file format (the inverse of :func:`read_feet_file`),
    whole or not at all (:func:`redundo.io.atomic.write_atomic`)."""
    axes = _axes(spec)
    index = {"x": 0, "y": 1, "z": 2}
    text = io.StringIO(newline="")
    writer = csv.writer(text)
    writer.writerow(["t", "phase", "contacts", "stance"]
                    + [f"{f}_{a}" for f in trajectory.feet for a in axes])
    for n in range(len(trajectory)):
        writer.writerow([repr(float(trajectory.t[n])), trajectory.phase[n],
                         " ".join(trajectory.contacts[n]), " ".join(trajectory.stance[n])]
                        + [repr(float(trajectory.positions[n, k, index[a]]))
                           for k in range(len(trajectory.feet)) for a in axes])
    data = text.getvalue().encode("utf-8")
    return write_atomic(path, lambda handle: handle.write(data))
