"""The paper's figures from a run log (matplotlib, written to a file).

- :func:`plot_run`: V_G, chassis tilt, feet error and height against the inner step
  (the paper's fig. 2 and 3), and the initial and final postures as stick figures
  with the CoM and the support region (fig. 1).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .robot import Robot
from .runlog import RunLog

__all__ = ["plot_run", "posture_segments", "FIGURE_SUFFIXES"]

FIGURE_SUFFIXES = ("png", "svg", "pdf")


def posture_segments(robot: Robot, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Segments (x, z) of the kinematic tree at *q*: joint to joint, and joint to each foot."""
    model = robot.model
    data = model.createData()  # a private data: plotting never disturbs the law's state
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    pin.updateFramePlacements(model, data)
    segments = []
    for j in range(2, model.njoints):
        a = data.oMi[model.parents[j]].translation
        b = data.oMi[j].translation
        segments.append((a[[0, 2]].copy(), b[[0, 2]].copy()))
    for fid in robot.feet_frames:
        a = data.oMi[model.frames[fid].parentJoint].translation
        b = data.oMf[fid].translation
        segments.append((a[[0, 2]].copy(), b[[0, 2]].copy()))
    return segments


def _draw_posture(ax: Any, robot: Robot, step: dict[str, Any], title: str) -> None:
    q = np.asarray(step["q"])
    for a, b in posture_segments(robot, q):
        ax.plot([a[0], b[0]], [a[1], b[1]], "-o", color="#3465a4", lw=2.5, ms=3)
    target = np.asarray(step["feet_target"])
    per_foot = len(target) // len(robot.feet_frames)
    for k, foot in enumerate(robot.spec.feet):
        x, z = target[k * per_foot], target[k * per_foot + 1]
        half = foot.sole.length / 2
        ax.plot([x - half, x + half], [z, z], color="k", lw=4, solid_capstyle="butt")
    support = step["support"]
    com = step["com"]
    inside = step["com_margin"] >= 0
    colour = "#4e9a06" if inside else "#cc0000"
    if support["kind"] == "interval":
        ax.axvspan(support["lo"], support["hi"], color=colour, alpha=0.15, lw=0)
    ax.plot([com[0]], [com[2]], marker="*", ms=14, color=colour, zorder=5, label="CoM")
    ax.plot([com[0], com[0]], [com[2], 0.0], ":", color=colour)
    ax.axhline(0.0, color="0.5", lw=1)
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")


def plot_run(robot: Robot, log: RunLog, path: str | Path) -> Path:
    """Write the step-prep figure of *log* to *path* (PNG, SVG or PDF by its suffix)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = np.array(log.column("k"))
    fig = plt.figure(figsize=(13, 8), constrained_layout=True)
    grid = fig.add_gridspec(2, 4)
    ax = fig.add_subplot(grid[0, 0])
    ax.semilogy(k, np.maximum(log.penalty("com"), 1e-300))
    ax.set_title("$V_G$ (CoM penalty)")
    ax.set_xlabel("inner step k")
    ax = fig.add_subplot(grid[0, 1])
    tilt = np.array(log.column("tilt"))
    lo, hi = log.header["ranges"]["tilt"]
    ax.plot(k, tilt)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.axhspan(lo, hi, color="0.9", zorder=0)
    ax.set_title("chassis tilt [rad]")
    ax.set_xlabel("inner step k")
    ax = fig.add_subplot(grid[0, 2])
    ax.semilogy(k, np.maximum(log.column("feet_error"), 1e-17))
    ax.set_title("feet error [m]")
    ax.set_xlabel("inner step k")
    ax = fig.add_subplot(grid[0, 3])
    lo, hi = log.header["ranges"]["height"]
    ax.plot(k, log.column("height"))
    ax.axhspan(lo, hi, color="0.9", zorder=0)
    ax.axhline(0.5 * (lo + hi), color="0.6", lw=0.8, ls="--")
    ax.set_title("chassis height [m]")
    ax.set_xlabel("inner step k")
    left = fig.add_subplot(grid[1, :2])
    right = fig.add_subplot(grid[1, 2:], sharex=left, sharey=left)
    _draw_posture(left, robot, log.steps[0], f"initial (k = {log.steps[0]['k']})")
    _draw_posture(right, robot, log.final, f"final (k = {log.final['k']})")
    fig.suptitle(f"{log.header['scenario']} - {log.header['robot']} - solver {log.header['solver']}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
