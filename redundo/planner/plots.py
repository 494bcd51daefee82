"""The planner's figure: cost against iteration, and the penalties along the trajectory.

Left: the cost after each iteration of every method given (the plan file's own
``cost_history``, or several, e.g. the benchmark's), with the on-line law's cost on the
same trajectory as a dashed line. Right: each penalty term of V_n, and the kinetic and
velocity terms of the step reaching sample n, along the trajectory, for the plan (solid)
and the on-line law (dashed).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from ..plots import save_figure
from .planfile import PlanFile

__all__ = ["plot_plan"]


def plot_plan(plan: PlanFile, path: str | Path,
              histories: Mapping[str, Sequence[float]] | None = None) -> Path:
    """Write the figure (PNG, SVG or PDF by suffix) and return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    planner = plan.header.get("parameters", {}).get("planner", {})
    if histories is None:
        label = f"{planner.get('method', '?')} ({planner.get('adjoint', '?')} adjoint)"
        histories = {label: plan.cost_history}
    terms = [t for t in plan.samples[0]["penalty"] if t != "total"] + ["kinetic", "velocity"]
    columns = 4
    rows = (len(terms) + columns - 1) // columns
    figure = plt.figure(figsize=(16, 3.2 * max(rows, 2)))
    grid = figure.add_gridspec(max(rows, 2), columns + 2)
    ax = figure.add_subplot(grid[:, :2])
    for label, history in histories.items():
        ax.plot(range(len(history)), history, label=label, lw=1.5, marker="o" if len(history) < 3 else None)
    ax.axhline(plan.online_cost, color="k", ls="--", lw=1, label=f"on-line law {plan.online_cost:.2f}")
    ax.set_xlabel("iteration")
    ax.set_ylabel("cost C")
    low = min(min(h) for h in histories.values())
    high = max(plan.online_cost, max(h[0] for h in histories.values()))
    ax.set_ylim(low - 0.05 * (high - low), high + 0.25 * (high - low))
    ax.set_title(f"{plan.header.get('scenario')}: plan {plan.cost:.2f} vs on-line {plan.online_cost:.2f}")
    ax.legend(fontsize=8)
    samples = [s["i"] for s in plan.samples]

    def values(entries: list[dict[str, object]], term: str) -> list[float]:
        if term in ("kinetic", "velocity"):
            return [float(e[term]) for e in entries]  # type: ignore[arg-type]
        return [float(e["penalty"][term]) for e in entries]  # type: ignore[index]

    for k, term in enumerate(terms):
        sub = figure.add_subplot(grid[k // columns, 2 + k % columns])
        sub.plot(samples, values(plan.samples, term), lw=1.2, label="plan")
        sub.plot(samples, values(plan.online_samples, term), lw=1.0, ls="--", label="on-line law")
        sub.set_title(term, fontsize=9)
        sub.tick_params(labelsize=7)
        if k == 0:
            sub.legend(fontsize=7)
        if k // columns == rows - 1:
            sub.set_xlabel("sample n", fontsize=8)
    figure.tight_layout()
    return save_figure(figure, path, dpi=110)
