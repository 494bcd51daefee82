"""The stable region of a sweep in two swept parameters, as a figure.

Each cell of the figure is one (x, y) pair of the grid's values (spaced evenly, labelled
with the values). With a ``massless_legs`` axis holding both values, a cell tells how
both CoM models did there: redundo (all links) and the massless-leg model (the chassis
alone) both stable; redundo stable where the massless model is not (the finding); both
unstable; or redundo unstable or refused where the massless model is stable. Without
it, a cell is stable, unstable, or refused. Rows of other swept parameters in a cell are
combined: a cell is stable when all of its runs are.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..plots import save_figure
from .errors import SweepError

__all__ = ["plot_stable_region", "cell_categories", "COMPARE"]

COMPARE = "massless_legs"
_COMPARED = {
    "both stable": "#4e9a06",
    "redundo stable, massless-leg planning not": "#f57900",
    "both unstable": "#cc0000",
    "redundo unstable or refused, massless-leg planning stable": "#75507b",
}
_SINGLE = {"stable": "#4e9a06", "unstable": "#cc0000", "refused": "#888a85"}


def _ok(rows: Sequence[dict[str, Any]]) -> bool:
    return bool(rows) and all(r["stable"] is True for r in rows)


def _key(value: Any) -> Any:
    return (0, value) if isinstance(value, (int, float)) and not isinstance(value, bool) else (1, str(value))


def cell_categories(rows: Sequence[dict[str, Any]], x: str, y: str) -> dict[tuple[Any, Any], str]:
    """The category of every (x value, y value) cell (see the module doc)."""
    for name in (x, y):
        if not rows or name not in rows[0]:
            raise SweepError(f"plot axis {name!r} is not a column of the table; its columns: "
                             f"{list(rows[0]) if rows else []}")
    compared = bool(rows) and COMPARE in rows[0] and {r[COMPARE] for r in rows} == {True, False}
    cells: dict[tuple[Any, Any], list[dict[str, Any]]] = {}
    for row in rows:
        cells.setdefault((row[x], row[y]), []).append(row)
    out = {}
    for key, cell in cells.items():
        if compared:
            redundo = _ok([r for r in cell if r[COMPARE] is False])
            massless = _ok([r for r in cell if r[COMPARE] is True])
            out[key] = ("both stable" if redundo and massless else
                        "redundo stable, massless-leg planning not" if redundo else
                        "redundo unstable or refused, massless-leg planning stable" if massless else
                        "both unstable")
        else:
            out[key] = ("stable" if _ok(cell) else
                        "refused" if all(r["status"] == "refused" for r in cell) else "unstable")
    return out


def plot_stable_region(rows: Sequence[dict[str, Any]], x: str, y: str, path: str | Path,
                       title: str | None = None, labels: dict[str, str] | None = None) -> Path:
    """Draw the cells of :func:`cell_categories` into *path* (PNG, SVG or PDF); *labels*
    names the axes (default: the column names)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch, Rectangle

    categories = cell_categories(rows, x, y)
    colours = _COMPARED if any(c in _COMPARED for c in categories.values()) else _SINGLE
    xs = sorted({k[0] for k in categories}, key=_key)
    ys = sorted({k[1] for k in categories}, key=_key)
    fig, ax = plt.subplots(figsize=(1.2 + 0.75 * len(xs), 1.8 + 0.5 * len(ys)), constrained_layout=True)
    for (vx, vy), category in categories.items():
        corner = (xs.index(vx) - 0.5, ys.index(vy) - 0.5)
        ax.add_patch(Rectangle(corner, 1.0, 1.0, facecolor=colours[category], edgecolor="white",
                               linewidth=1.5))
    ax.set_xlim(-0.5, len(xs) - 0.5)
    ax.set_ylim(-0.5, len(ys) - 0.5)
    ax.set_xticks(range(len(xs)), [f"{v:g}" if isinstance(v, float) else str(v) for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" if isinstance(v, float) else str(v) for v in ys])
    labels = labels or {}
    ax.set_xlabel(labels.get(x, x))
    ax.set_ylabel(labels.get(y, y))
    used = [c for c in colours if c in categories.values()]
    ax.legend(handles=[Patch(facecolor=colours[c], label=c) for c in used], loc="upper center",
              bbox_to_anchor=(0.5, -0.18), ncol=1, fontsize=8, frameon=False)
    ax.set_title(title or f"stable region over {x} x {y} ({len(rows)} runs)", fontsize=10)
    return save_figure(fig, path, dpi=90)
