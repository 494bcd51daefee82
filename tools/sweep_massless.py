#!/usr/bin/env python3
"""Where massless-leg planning fails and redundo does not: a sweep of the paper's biped.

Runs ``redundo sweep walk`` over tools/examples/sweep_massless.toml (the legs' share of
the mass x the link length, each variant planned with the CoM of all links and of the
chassis alone), writes the table and the stable-region figure, and prints, for each
link length, the lightest legs with which massless-leg planning loses static stability.

    python tools/sweep_massless.py [--jobs N | --dask ADDRESS] [--out out/sweep-massless.csv]
                                   [--plot tools/figures/sweep-massless.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from redundo.errors import RedundoError  # noqa: E402
from redundo.sweep import load_grid, plot_stable_region, run_sweep  # noqa: E402
from redundo.sweep.plot import cell_categories  # noqa: E402

GRID = ROOT / "tools" / "examples" / "sweep_massless.toml"


def finding(rows: list[dict]) -> str:
    """The table as text: per link length, each model's stable leg mass ratios."""
    cells = cell_categories(rows, "leg_mass_ratio", "link_length")
    lines = [f"{'link length [m]':>16}  {'massless-leg planning fails from leg mass ratio':>48}  "
             f"{'redundo stable at':>20}"]
    def runs(ratio: float, length: float, massless: bool) -> list[dict]:
        return [row for row in rows if row["leg_mass_ratio"] == ratio and row["link_length"] == length
                and row["massless_legs"] is massless]

    for length in sorted({k[1] for k in cells}):
        ratios = sorted(k[0] for k in cells if k[1] == length)
        fails = [r for r in ratios if any(not row["stable"] for row in runs(r, length, True))]
        redundo = [r for r in ratios if all(row["stable"] for row in runs(r, length, False))]
        lines.append(f"{length:>16g}  {(f'{min(fails):g}' if fails else 'never'):>48}  "
                     f"{f'{len(redundo)} of {len(ratios)} ratios':>20}")
    worst = min((r for r in rows if r["massless_legs"] is True), key=lambda r: r["min_support_margin"] or 0.0)
    best = min((r for r in rows if r["massless_legs"] is False), key=lambda r: r["min_support_margin"] or 0.0)
    lines.append(f"lowest margin, massless legs: {worst['min_support_margin']:.4f} m (ratio "
                 f"{worst['leg_mass_ratio']:g}, l = {worst['link_length']:g} m); redundo: "
                 f"{best['min_support_margin']:.4f} m (ratio {best['leg_mass_ratio']:g}, "
                 f"l = {best['link_length']:g} m)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=int, default=None, help="local processes (default: every core)")
    where.add_argument("--dask", default=None, help="a Dask scheduler's address (tcp://host:8786)")
    parser.add_argument("--grid", type=Path, default=GRID,
                        help=f"grid file (default {GRID.relative_to(ROOT)})")
    parser.add_argument("--out", type=Path, default=Path("out/sweep-massless.csv"), help="the table")
    parser.add_argument("--plot", type=Path, default=None, help="write the figure here (PNG)")
    parser.add_argument("--resume", action="store_true", help="keep the rows the table already has")
    args = parser.parse_args(argv)
    try:
        grid = load_grid(args.grid, "walk")

        def progress(row: dict, done: int, total: int) -> None:
            print(f"[{done}/{total}] ratio {row['leg_mass_ratio']:g}, l {row['link_length']:g}, "
                  f"massless {row['massless_legs']}: {row['status']} ({row['seconds']:.1f} s)", flush=True)

        result = run_sweep(grid, args.out, jobs=args.jobs, dask=args.dask, resume=args.resume,
                           progress=progress)
    except RedundoError as exc:
        print(f"sweep_massless: error: {exc}", file=sys.stderr)
        return 1
    print(finding(result.rows))
    print(f"wrote {args.out}")
    if args.plot is not None:
        plot_stable_region(result.rows, "leg_mass_ratio", "link_length", args.plot,
                           title=f"walk, one stride: {len(result.rows) // 2} biped variants, two CoM models",
                           labels={"leg_mass_ratio": "legs' share of the total mass (10 kg)",
                                   "link_length": "link length l [m] (sole 0.1 m, hips 0.25 m apart)"})
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
