"""Recording a run: each inner step's log entry, from what the step already computed.

A :class:`Recorder` takes, per inner step, the controller's readout of the configuration
the step starts from (:meth:`redundo.law.controller.Controller.readout`: views of its
buffers, copied here), the step's result and what the sample says (time, phase, contacts),
and keeps them as columns (:class:`redundo.io.runlog.Columns`); no
:class:`~redundo.model.state.KinematicState` is built. The keys are those of
:mod:`redundo.io.logformat`. ``every`` keeps one step in N (and always the last): the steps
it drops cost nothing but their margin in the physical support.

With a *plant* (:class:`redundo.simulation.plant.Plant`), each kept step also gets the static
equilibrium of its configuration on the sample's contacts (the statics keys: ``equilibrium``,
``torque_ratio``, ``torques``, ``contact_forces``, ``friction_use``), and the verdict says
whether one existed at every kept step. When the plant's model is not the controller's (a
payload the controller does not know), the CoM, its margins and the verdict are the plant's
true ones, and the controller's own CoM is kept as ``com_estimate``.

The statics of the kept steps are solved in batches of :data:`STATICS_BATCH` (the kinematics
each step read copied until then into the batch's stacks), those of one contact set in one
call (:meth:`redundo.simulation.plant.Plant.at_many`: one compiled loop where no cone is
active), in the order of the steps: the same answers as one call a step. One call a step,
between two controller steps, cost about twice as much as the same calls in a row (the
walk's, 30 against 14 µs), and the call alone more than its solve. A live viewer's recorder
(*entries*), one whose plant is not the controller's model, and one given ``batch=1`` solve
each step's at once; :meth:`Recorder.flush` solves the queued ones now (before the model
changes: a payload event).

A gait's recorder with a plant also logs the ZMP of each step's sample (``zmp``,
``zmp_margin``, ``zmp_offset``: :mod:`redundo.physics.zmp`) from the timed trajectory, the
end-of-sample configurations of every step run (kept or not) at the samples' times, on the
plant's model; the final settling counts as one more sample, one sample interval after the
last. A sample whose motion needs the contacts to pull (the CoM falling faster than gravity)
has no ZMP: ``zmp_exists`` 0, the other keys 0, and the header's ``zmp`` counts and names
them. A sample's ZMP needs the next sample's end, so it is computed when the log is made
(:meth:`Recorder.log`): the live entries get their ZMP keys then.
"""

from __future__ import annotations

import math
from collections.abc import Callable, MutableSequence, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..io.runlog import Columns, RunLog
from ..law.controller import ControlStep, Readout
from ..law.parameters import Target
from ..model.state import Kinematics
from ..objective.support import SupportRegion
from ..physics.zmp import timed_zmp

if TYPE_CHECKING:
    from .plant import Plant

__all__ = ["Recorder", "Sample", "RunStopped", "STATICS_BATCH"]

STATICS_BATCH = 256
"""kept steps whose statics are solved together (see the module doc)."""


@dataclass(frozen=True)
class Sample:
    """What a trajectory sample says beyond its target."""

    i: int
    t: float
    phase: str
    contacts: tuple[str, ...] = ()
    physical: SupportRegion | None = None
    """the hull of the contact soles: the physical support the verdict judges the CoM against
    (None: the target's support region)."""


class RunStopped(Exception):
    """A step gave a value that is not finite: the run stops there (internal)."""

    def __init__(self, k: int, sample: Sample, reason: str):
        super().__init__(reason)
        self.k, self.sample, self.reason = k, sample, reason


class Recorder:
    """Builds a run log's steps (see the module doc).

    *gait*: record the gait's keys (contacts, support_margin, terrain_clearance,
    feet_error_next); *massless*: also model_margin; *entries*: a list each step's
    dictionary is appended to as it is made (a live viewer's).
    """

    def __init__(self, terms: Sequence[str], *, gait: bool = False, massless: bool = False, every: int = 1,
                 entries: MutableSequence[dict[str, Any]] | None = None, plant: Plant | None = None,
                 batch: int = STATICS_BATCH):
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise InputError(f"every = {every!r}: must be an integer >= 1")
        if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
            raise InputError(f"statics batch = {batch!r}: must be an integer >= 1")
        self.terms = tuple(terms)
        self.gait, self.massless, self.every = gait, massless, every
        self.entries = entries
        keys = ["k", "i", "t", "phase", "q", "feet_target", "feet_error", "com", "support", "com_margin",
                "tilt", "height", "penalty", "null_gradient", "zeta", "backtracks", "status"]
        if gait:
            keys += ["contacts", "support_margin", "terrain_clearance", "feet_error_next"]
        if massless:
            keys.append("model_margin")
        self.plant = plant
        if plant is not None:
            keys += ["equilibrium", "torque_ratio", "torques", "contact_forces", "friction_use"]
            if plant.separate:
                keys += ["com_estimate", "estimate_margin", "com_estimate_error"]
        self._keys = tuple(keys)
        self._rows: list[list[Any]] = []
        """each kept step's values in the order of the keys (one list a step: appending each
        value to its key's list cost a dictionary look-up and a call a key)."""
        self.steps_run = 0
        self.extremes: dict[str, dict[str, Any]] = {}
        """over every step run, kept or not: the lowest of each margin and the clearance, the
        largest end-of-step feet error, each with the step (k, i, phase) where it was."""
        self._outside = 0
        self._first_outside: dict[str, Any] | None = None
        self._lowest: dict[str, Any] | None = None
        self._trace: list[tuple[int, Sample, float, tuple[float, ...]]] = []
        """each step run since the last :meth:`_fold`: k, its sample, the verdict's margin and
        the values of the keys :attr:`_trace_keys` (extremes and verdict, folded in batches:
        one comparison a key a step cost more than the margins)."""
        self._trace_keys: tuple[str, ...] = ()
        self._trace_layout = False
        """whether the steps traced have no clearance (with the number of keys: their keys)."""
        self._pending: tuple[Any, ...] | None = None
        """the last step computed, when it was not recorded (``every``)."""
        self._no_equilibrium = 0
        self._first_without: dict[str, Any] | None = None
        self._statics_checked = 0
        self._batch = 1 if entries is not None or plant is None or plant.separate else batch
        self._fold_each = self._batch == 1 and plant is not None
        """a recorder whose statics are solved step by step folds each step at once (the
        extremes' keys in the order a step makes them)."""
        self._queued: list[tuple[Any, ...]] = []
        """the kept steps whose statics are not solved yet (see the module doc)."""
        self._stacks: tuple[np.ndarray, ...] | None = None
        """their kinematics: the CoM's Jacobians, the feet's placements and Jacobians."""
        self.timed = gait and plant is not None
        """whether the log gets the ZMP keys."""
        self._ends: dict[tuple[int, bool], tuple[np.ndarray, Sample, SupportRegion, int]] = {}
        """each sample run (final: its own): its end configuration, the sample, its physical
        support and the last inner step, in the order run."""
        self._row_sample: list[tuple[int, bool]] = []
        self._entry_rows: list[dict[str, Any]] = []
        """the live entries made, which get their ZMP keys when the log is made."""
        self.without_zmp: list[dict[str, Any]] = []
        """the samples without a ZMP (the contacts would have to pull), made by :meth:`log`."""

    # ------------------------------------------------------------------ one step
    def record(self, k: int, sample: Sample, target: Target, before: Readout, step: ControlStep,
               next_error: Callable[[], float] | None = None) -> None:
        """Step *k* at sample *sample* towards *target*: *before* is the readout at the
        configuration it starts from, *next_error* gives the feet error after it (gait)."""
        finite = math.isfinite
        listed = step.q_next.tolist()  # a sum is finite only where every value is; numpy's all(isfinite):
        if not (finite(step.penalty) and finite(step.next_penalty)  # 5 x slower
                and (finite(sum(listed)) or all(map(finite, listed)))):
            raise RunStopped(k, sample, f"a value is not finite at inner step {k} (V = {step.penalty!r}, "
                                        f"V next = {step.next_penalty!r})")
        self.steps_run += 1
        support = target.support
        physical = sample.physical if sample.physical is not None else support
        if self.timed:
            self._ends[(sample.i, sample.phase == "final")] = (step.q_next, sample, physical, k)
        margins: dict[str, float] = {}
        believed = None
        if self.plant is not None and self.plant.separate:  # the truth, and what the controller believed
            believed = np.array(before.com)
            before = before._replace(com=self.plant.com(step.q))
            margins["estimate_margin"] = support.margin(believed)
            axes = 1 if self.plant.robot.planar else 2  # a sagittal model has no lateral CoM
            margins["com_estimate_error"] = float(np.linalg.norm((believed - before.com)[:axes]))
        margins["com_margin"] = margin = support.margin(before.com)
        # the verdict's margin: the CoM projection's in the contact soles' hull
        judged = margin if physical is support else physical.margin(before.com)
        if self.gait:
            margins["support_margin"] = judged
            margins["feet_error_next"] = next_error() if next_error is not None else np.nan
            if before.clearance is not None:
                margins["terrain_clearance"] = before.clearance
        if self.massless and before.chassis_com is not None:
            margins["model_margin"] = support.margin(before.chassis_com)
        values = tuple(margins.values())
        terms = before.terms.tolist()
        # a sum is finite only where every value is (NaN and the infinities carry through it)
        if not finite(step.feet_error + step.null_gradient + step.zeta + before.height + sum(values)
                      + sum(before.com.tolist()) + sum(before.tilt.tolist()) + sum(terms)):
            bad = _first_not_finite(before, step, margins)  # which one (or a sum that overflowed)
            if bad is not None:  # a log holds finite numbers only: stop here, keep the steps before
                raise RunStopped(k, sample, f"{bad} is not finite at inner step {k}")
        if len(values) != len(self._trace_keys) or (before.clearance is None) != self._trace_layout:
            self._fold()  # the margins' keys change (a key appears or goes): fold the steps before
            self._trace_keys, self._trace_layout = tuple(margins), before.clearance is None
        self._trace.append((k, sample, judged, values))
        if self._fold_each:
            self._fold()
        if k % self.every:
            self._pending = (k, sample, target, _copy(before), step, margins, believed, terms)
            return
        self._pending = None
        self._append(k, sample, target, before, step, margins, believed, terms)

    def _fold(self) -> None:
        """The steps traced since the last fold into the extremes and the verdict's count,
        as one step at a time would have put them there (each key's extreme the first step
        that reached it; the lowest margin the first that reached it, the first outside)."""
        trace, self._trace = self._trace, []
        if not trace:
            return
        values = np.array([entry[3] for entry in trace], dtype=float).reshape(len(trace), -1)
        for j, key in enumerate(self._trace_keys):
            largest = key in ("feet_error_next", "com_estimate_error")
            n = int(np.argmax(values[:, j]) if largest else np.argmin(values[:, j]))
            self._extreme(key, values[n, j], trace[n][0], trace[n][1], largest)
        judged = np.array([entry[2] for entry in trace], dtype=float)
        outside = judged < 0.0
        if outside.any():  # the CoM projection outside the contact soles' hull
            self._outside += int(outside.sum())
            if self._first_outside is None:
                k, sample, margin, _ = trace[int(np.argmax(outside))]
                self._first_outside = {"k": k, "i": sample.i, "phase": sample.phase, "margin": float(margin)}
        k, sample, margin, _ = trace[int(np.argmin(judged))]
        if self._lowest is None or margin < self._lowest["margin"]:
            self._lowest = {"k": k, "i": sample.i, "phase": sample.phase, "margin": float(margin)}

    @property
    def verdict(self) -> dict[str, Any]:
        """Whether the CoM projection (all links) stayed inside the contact soles' hull at every
        inner step run and, with a plant, whether a static equilibrium existed at every kept
        step (:mod:`redundo.io.logformat`'s ``verdict``)."""
        self._fold()
        first, lowest = self._first_outside, self._lowest
        verdict = {"stable": self._outside == 0 and lowest is not None,
                   "first_outside": None if first is None else first["k"],
                   "steps_outside": self._outside,
                   "lowest_margin": None if lowest is None else lowest["margin"],
                   "phase": (first or lowest or {}).get("phase"),
                   "sample": (first or lowest or {}).get("i")}
        if self.plant is not None:
            verdict["equilibrium"] = self._no_equilibrium == 0 and self._statics_checked > 0
            verdict["steps_without_equilibrium"] = self._no_equilibrium
            verdict["no_equilibrium"] = self._first_without
            verdict["stable"] = verdict["stable"] and verdict["equilibrium"]
        return verdict

    def _extreme(self, key: str, value: float, k: int, sample: Sample, largest: bool) -> None:
        known = self.extremes.get(key)
        if known is None or (value > known["value"] if largest else value < known["value"]):
            self.extremes[key] = {"value": float(value), "k": k, "i": sample.i, "phase": sample.phase}

    def _append(self, k: int, sample: Sample, target: Target, before: Readout, step: ControlStep,
                margins: dict[str, float], believed: np.ndarray | None, terms: list[float]) -> None:
        """The row of a kept step (*terms*: ``before.terms`` as a list)."""
        if self.timed:
            self._row_sample.append((sample.i, sample.phase == "final"))
        # in the order of the keys (__init__); q and the feet target are read-only arrays: kept
        # as they are
        row = [k, sample.i, sample.t, sample.phase, step.q, target.task, step.feet_error,
               before.com.copy(), target.support, margins["com_margin"], before.tilt.copy(),
               before.height, (before.total, *terms[:len(self.terms)]), step.null_gradient,
               step.zeta, step.backtracks, step.status._value_]  # an enum's value, without its property
        if self.gait:
            row += (sample.contacts, margins["support_margin"], margins.get("terrain_clearance", np.nan),
                    margins["feet_error_next"])
        if self.massless:
            row.append(margins.get("model_margin", np.nan))
        if self.plant is not None:
            if self._batch == 1:
                self._statics(k, sample, step.q, before.kinematics, margins, believed, row)
            else:
                self._queue(k, sample, step.q, before.kinematics, row)
        self._rows.append(row)
        if self.entries is not None:
            entry = self._columns(last=True).rows([0])[0]
            self.entries.append(entry)
            if self.timed:
                self._entry_rows.append(entry)

    def _queue(self, k: int, sample: Sample, q: np.ndarray, kinematics: Kinematics | None,
               row: list[Any]) -> None:
        """Queue a kept step's statics (see the module doc): the kinematics the controller read
        at its configuration *q* (views of its buffers) copied into the batch's stacks."""
        assert self.plant is not None
        n = len(self._queued)
        usable = kinematics is not None and kinematics.q is q and kinematics.model is self.plant.robot.model
        if usable:
            assert kinematics is not None
            if self._stacks is None:
                read = (kinematics.com_jacobian, kinematics.feet_placement, kinematics.feet_jacobian)
                self._stacks = tuple(np.empty((self._batch, *a.shape)) for a in read)
            com, placement, jacobian = self._stacks
            com[n], placement[n], jacobian[n] = (kinematics.com_jacobian, kinematics.feet_placement,
                                                 kinematics.feet_jacobian)
        self._queued.append((k, sample, q, usable, row))
        if n + 1 >= self._batch:
            self.flush()

    def flush(self) -> None:
        """Solve the statics of the kept steps queued (see the module doc), in their order: those
        of one contact set in one call (:meth:`redundo.simulation.plant.Plant.at_many`)."""
        self._fold()  # the margins' extremes first, as one step at a time makes them
        queued, self._queued = self._queued, []
        if not queued:
            return
        assert self.plant is not None
        if self._stacks is None or not all(entry[3] for entry in queued):  # a step without the kinematics
            for k, sample, q, _, row in queued:
                self._statics(k, sample, q, None, {}, None, row)
            return
        count = len(queued)
        groups: dict[tuple[str, ...], list[int]] = {}
        for n, entry in enumerate(queued):
            groups.setdefault(entry[1].contacts, []).append(n)
        com, placement, jacobian = self._stacks
        equilibrium, ratio, use = np.empty(count, dtype=bool), np.empty(count), np.empty(count)
        torques = forces = None
        status: list[str] = [""] * count
        for contacts, rows in groups.items():
            index = np.array(rows)
            found = self.plant.at_many([queued[n][2] for n in rows], contacts, com[index], placement[index],
                                       jacobian[index])
            if torques is None or forces is None:
                torques = np.empty((count, found.torques.shape[1]))
                forces = np.empty((count, found.forces[0].size))
            equilibrium[index], ratio[index] = found.equilibrium, found.torque_ratio
            use[index] = found.friction_use
            torques[index], forces[index] = found.torques, found.forces.reshape(len(rows), -1)
            for n, reason in zip(rows, found.status, strict=True):
                status[n] = reason
        assert torques is not None and forces is not None
        columns = (equilibrium.tolist(), ratio.tolist(), use.tolist(), torques, forces, status)
        for (k, sample, _, _, row), held, r, u, tau, f, reason in zip(queued, *columns, strict=True):
            row += (int(held), r, tau, f, u)
            if not held:
                self._no_equilibrium += 1
                if self._first_without is None:
                    self._first_without = {"k": k, "i": sample.i, "phase": sample.phase, "reason": reason}
        self._statics_checked += count
        if equilibrium.any():  # the largest of the batch first reached: as one call a step
            for key, value in (("torque_ratio", ratio), ("friction_use", use)):
                n = int(np.argmax(np.where(equilibrium, value, -np.inf)))
                self._extreme(key, float(value[n]), queued[n][0], queued[n][1], largest=True)

    def _statics(self, k: int, sample: Sample, q: np.ndarray, kinematics: Kinematics | None,
                 margins: dict[str, float], believed: np.ndarray | None, row: list[Any]) -> None:
        """The static equilibrium at the step's configuration *q* on the sample's contacts (from
        the kinematics the controller read there, when the readout has them and they are still
        of that configuration: the statics checks), its keys appended to *row*."""
        assert self.plant is not None
        result = self.plant.at(q, sample.contacts, kinematics)
        self._statics_checked += 1
        if not result.equilibrium:
            self._no_equilibrium += 1
            if self._first_without is None:
                self._first_without = {"k": k, "i": sample.i, "phase": sample.phase, "reason": result.status}
        row += (int(result.equilibrium), result.torque_ratio, result.torques, result.forces.reshape(-1),
                result.friction_use)
        if self.plant.separate:
            row += (believed, margins["estimate_margin"], margins["com_estimate_error"])
        if result.equilibrium:
            self._extreme("torque_ratio", result.torque_ratio, k, sample, largest=True)
            self._extreme("friction_use", result.friction_use, k, sample, largest=True)

    def finish(self) -> None:
        """Keep the last step computed if ``every`` dropped it, and solve the statics queued."""
        if self._pending is not None:
            self._append(*self._pending)
            self._pending = None
        self.flush()

    # ------------------------------------------------------------------ the log
    def _columns(self, last: bool = False) -> Columns:
        """The steps recorded as columns (*last*: the last step alone, as a one-row table)."""
        data: dict[str, Any] = {}
        rows = self._rows[-1:] if last else self._rows
        columns = zip(*rows, strict=True) if rows else ([] for _ in self._keys)
        for key, values in zip(self._keys, columns, strict=True):
            if key in ("phase", "status", "support", "contacts"):
                data[key] = list(values)
            else:
                data[key] = np.array(values, dtype=float if key not in ("k", "i", "backtracks", "equilibrium")
                                     else np.int64)
        return Columns(len(rows), data, self.terms)

    def log(self, header: dict[str, Any]) -> RunLog:
        """The run log of the steps recorded, with *header* (``steps_run`` and ``every`` set)."""
        self.finish()
        header = dict(header)
        header["steps_run"] = self.steps_run
        header["every"] = self.every
        columns = self._columns()
        if self.timed:
            self._zmp(columns)
        header["extremes"] = self.extremes
        header["verdict"] = self.verdict
        if self.timed:
            header["zmp"] = {"samples_without": len(self.without_zmp),
                             "first_without": self.without_zmp[0] if self.without_zmp else None}
        return RunLog(header, columns=columns)

    def _zmp(self, columns: Columns) -> None:
        """The ZMP keys of every row, from the samples' ends (see the module doc)."""
        assert self.plant is not None
        robot = self.plant.robot
        model = robot.model
        keys = list(self._ends)
        if not keys:
            return
        ends = [self._ends[key] for key in keys]
        times = [sample.t for _, sample, _, _ in ends]
        timed = [t for key, t in zip(keys, times, strict=True) if not key[1]]
        interval = timed[-1] - timed[-2] if len(timed) > 1 else 1.0
        times = [t + interval if key[1] else t for key, t in zip(keys, times, strict=True)]
        data = model.createData()
        heights = []
        frame = dict(zip(robot.spec.foot_names, robot.feet_frames, strict=True))
        oMf = data.oMf
        for q, sample, _, _ in ends:  # the mean height of the contact feet (0: none)
            contacts = sample.contacts
            if contacts:
                pin.framesForwardKinematics(model, data, q)
                heights.append(sum([float(oMf[frame[c]].translation[2]) for c in contacts]) / len(contacts))
            else:
                heights.append(0.0)
        found = timed_zmp(model, [q for q, _, _, _ in ends], times, heights)
        point, margin, offset, exists = {}, {}, {}, {}
        self.without_zmp = []
        for key, zmp, (_, sample, physical, k) in zip(keys, found, ends, strict=True):
            exists[key] = zmp is not None
            if zmp is None:  # the contacts would have to pull: 0 logged, the sample named
                point[key], margin[key], offset[key] = np.zeros(2), 0.0, 0.0
                self.without_zmp.append({"k": k, "i": sample.i, "phase": sample.phase})
                continue
            point[key] = zmp.point
            margin[key] = physical.margin(np.array([*zmp.point, 0.0]))
            offset[key] = zmp.offset
            self._extreme("zmp_margin", margin[key], k, sample, largest=False)
            self._extreme("zmp_offset", offset[key], k, sample, largest=True)
        rows = self._row_sample
        columns.data["zmp"] = np.array([point[key] for key in rows], dtype=float).reshape(len(rows), 2)
        columns.data["zmp_exists"] = np.array([exists[key] for key in rows], dtype=np.int64)
        columns.data["zmp_margin"] = np.array([margin[key] for key in rows], dtype=float)
        columns.data["zmp_offset"] = np.array([offset[key] for key in rows], dtype=float)
        for entry, key in zip(self._entry_rows, rows if self._entry_rows else [], strict=True):  # live ones
            entry.update(zmp=point[key].tolist(), zmp_exists=int(exists[key]), zmp_margin=float(margin[key]),
                         zmp_offset=float(offset[key]))


def _first_not_finite(before: Readout, step: ControlStep, margins: dict[str, float]) -> str | None:
    """The first value of a step's entry that is not finite (``"name = value"``), or None when
    every one is (their sum overflowed): asked by :meth:`Recorder.record` only when that sum
    is not finite, the usual case's test."""
    finite = math.isfinite
    scalars = {"feet_error": step.feet_error, "null_gradient": step.null_gradient, "zeta": step.zeta,
               "height": before.height, **margins}
    for key, value in scalars.items():
        if not finite(value):
            return f"{key} = {value!r}"
    for key, array in (("com", before.com), ("tilt", before.tilt), ("penalty", before.terms)):
        if not all(map(finite, np.asarray(array).tolist())):
            return f"{key} = {np.asarray(array).tolist()}"
    return None  # every value finite, their sum overflowed


def _copy(readout: Readout) -> Readout:
    """A readout that no later step overwrites (without its kinematics, views of buffers a later
    step reuses: the statics of a step kept for later runs its own Pinocchio passes)."""
    return Readout(readout.q, np.array(readout.com), None if readout.chassis_com is None
                   else np.array(readout.chassis_com), np.array(readout.tilt), readout.height,
                   np.array(readout.task), np.array(readout.terms), readout.total, readout.clearance)
