"""Plain-text summary of a run log, as the command line prints it."""

from __future__ import annotations

from typing import Any

from .runlog import RunLog, iter_status

__all__ = ["summarise", "entry_step"]


def entry_step(log: RunLog) -> int | None:
    """First k from which the CoM margin stays >= 0 to the end of the run (None if never)."""
    k_in = None
    for step in log.steps:
        if step["com_margin"] >= 0:
            if k_in is None:
                k_in = step["k"]
        else:
            k_in = None
    return k_in


def _fmt(value: Any) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:.4g}" if 1e-3 <= abs(value) < 1e5 or value == 0 else f"{value:.3e}"
    return str(value)


def summarise(log: RunLog) -> str:
    h = log.header
    first, last = log.steps[0], log.final
    rows = [
        ("feet error [m]", first["feet_error"], last["feet_error"]),
        ("CoM margin [m]", first["com_margin"], last["com_margin"]),
        ("tilt [rad]", first["tilt"], last["tilt"]),
        ("height [m]", first["height"], last["height"]),
        ("V total", first["penalty"]["total"], last["penalty"]["total"]),
    ]
    rows += [(f"  V {term}", first["penalty"][term], last["penalty"][term])
             for term in first["penalty"] if term != "total"]
    rows.append(("null gradient", first["null_gradient"], last["null_gradient"]))
    stationary = h.get("stationary")
    lines = [
        f"{h['scenario']} on {h['robot']} (nq={h['nq']}, nv={h['nv']}), solver {h['solver']}: "
        f"{h.get('steps_run', len(log.steps))} inner steps"
        + ("" if stationary is None else (", stationary" if stationary else ", NOT stationary")),
        f"{'':24}{'initial':>16}{'final':>16}",
    ]
    lines += [f"{name:24}{_fmt(a):>16}{_fmt(b):>16}" for name, a, b in rows]
    lo, hi = h["ranges"]["height"]
    lines.append(f"height range [{lo:.4g}, {hi:.4g}] m, middle {(lo + hi) / 2:.4g} m")
    k_in = entry_step(log)
    lines.append("CoM inside the support from step k = " + (str(k_in) if k_in is not None else
                                                           "never (it ends outside)"))
    lines.append("statuses: " + ", ".join(f"{k} {v}" for k, v in iter_status(log.steps).items()))
    return "\n".join(lines)
