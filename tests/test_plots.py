"""The figures (issue 17) and their writing (issue 13): any robot, legends, time axes, whole files.

- ``simulate crawl --spec urdf/solo12.toml --plot`` works (it crashed on the polygon support);
- a figure killed while it is written leaves no file (and an older one intact), never a
  0-byte PNG; a failing one leaves no temporary behind;
- the step-prep figure's feet-error axis starts at the smallest non-zero error;
- the summary formats vectors as vectors.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from redundo.cli import main as cli
from redundo.errors import InputError
from redundo.model.robot import URDF_DIR
from redundo.plots import save_figure, step_times
from redundo.scenarios import step_prep
from redundo.summary import summarise

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow  # a whole run and its figure
def test_simulate_crawl_plot_works(tmp_path, capsys):
    out = tmp_path / "crawl.png"
    assert cli(["simulate", "crawl", "--spec", str(URDF_DIR / "solo12.toml"), "--cycles", "1",
                "--inner-iterations", "4", "--samples-transfer", "8", "--samples-swing", "6",
                "--plot", str(out)]) == 0, capsys.readouterr().err
    data = out.read_bytes()
    assert data.startswith(PNG) and len(data) > 50_000


@pytest.mark.slow  # a whole run and its figure
def test_step_prep_figure_on_a_3d_robot(solo12, tmp_path):
    from redundo.plots import plot_run

    out = plot_run(solo12, step_prep(solo12, steps=20), tmp_path / "solo.png")
    assert out.read_bytes().startswith(PNG)


def _killed_script(target: Path) -> str:
    return textwrap.dedent(f"""
        import os, signal
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.artist import Artist
        from redundo.plots import save_figure

        class Killer(Artist):
            def draw(self, renderer):
                os.kill(os.getpid(), signal.SIGKILL)   # killed while the figure is rendered

        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1])
        ax.add_artist(Killer())
        save_figure(fig, {str(target)!r}, dpi=50)
    """)


@pytest.mark.slow  # a whole run and its figure
def test_a_figure_killed_while_written_leaves_no_partial_file(tmp_path):
    target = tmp_path / "figure.png"
    done = subprocess.run([sys.executable, "-c", _killed_script(target)], capture_output=True, timeout=120)
    assert done.returncode == -9, done.stderr.decode()
    assert not target.exists(), "a figure killed while written left a file"
    old = tmp_path / "old.png"
    old.write_bytes(PNG + b"an older figure")
    done = subprocess.run([sys.executable, "-c", _killed_script(old)], capture_output=True, timeout=120)
    assert done.returncode == -9
    assert old.read_bytes() == PNG + b"an older figure", "the older figure was damaged"


def test_a_failing_figure_leaves_nothing(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.artist import Artist

    class Broken(Artist):
        def draw(self, renderer):
            raise RuntimeError("broken artist")

    fig, ax = plt.subplots()
    ax.add_artist(Broken())
    with pytest.raises(RuntimeError, match="broken artist"):
        save_figure(fig, tmp_path / "broken.png", dpi=50)
    assert list(tmp_path.iterdir()) == []
    fig, _ = plt.subplots()
    with pytest.raises(InputError, match=r"unknown suffix '\.jpg'"):
        save_figure(fig, tmp_path / "figure.jpg", dpi=50)
    assert list(tmp_path.iterdir()) == []


def test_feet_error_axis_starts_at_the_first_non_zero_error(biped, tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from redundo import plots

    log = step_prep(biped, steps=40)
    errors = np.array(log.column("feet_error"))
    # the stance puts the feet on target by Pinocchio's kinematics, the law reads them by its
    # compiled twin: they agree to rounding
    assert errors[0] <= 1e-15 and (errors > 1e-12).any(), "setup: the feet start on target"
    kept = {}
    # keep the figure instead of writing it, to read its axes
    monkeypatch.setattr(plots, "save_figure", lambda fig, path, dpi: kept.setdefault("fig", fig) and path)
    plots.plot_run(biped, log, tmp_path / "sp.png")
    fig = kept["fig"]
    axis = next(ax for ax in fig.axes if ax.get_ylabel() == "feet error [m]")
    bottom, _ = axis.get_ylim()
    smallest = errors[errors > 0].min()
    assert smallest / 2 < bottom <= smallest, (bottom, smallest)
    assert axis.get_legend() is not None and all(ax.get_xlabel() == "inner step k" for ax in fig.axes
                                                  if ax.get_ylabel().endswith("[mm]"))
    plt.close(fig)


def test_step_times_spread_inner_steps_over_their_sample():
    steps = [{"k": k, "i": k // 4, "t": 0.1 * (k // 4)} for k in range(12)]
    times = step_times(steps)
    assert times is not None and np.allclose(times, 0.025 * np.arange(12))
    assert step_times([{"k": k, "i": 0, "t": 0.0} for k in range(5)]) is None, "no time axis"


def test_summary_formats_vectors_as_vectors(solo12):
    text = summarise(step_prep(solo12, steps=5))
    row = next(line for line in text.splitlines() if line.startswith("tilt [rad]"))
    cells = row[len("tilt [rad]"):].split()
    joined = " ".join(cells)
    assert joined.count("[") == 2 and "][" not in row and "], [" not in joined, row
    assert row[len("tilt [rad]"):].split("]")[0].count(",") == 1, row


@pytest.mark.slow  # a whole run and its figure
@pytest.mark.parametrize("robot_name", ["biped", "solo12"])
def test_gait_figure_has_the_papers_strips_against_time_postures_and_legends(request, robot_name, tmp_path,
                                                                            monkeypatch):
    """The gait figure (issue 17): margin, feet error, tilt and height strips against t [s],
    a posture panel per phase, a legend naming every leg; 3D robots also the top view."""
    import matplotlib.pyplot as plt

    from redundo import plots
    from redundo.gait.schedule import GaitParameters
    from redundo.scenarios import crawl, walk

    robot = request.getfixturevalue(robot_name)
    gait = GaitParameters(samples_settle=3, samples_transfer=10, samples_swing=8)
    log = walk(robot, strides=1, gait=gait) if robot_name == "biped" else crawl(robot, cycles=1, gait=gait)
    kept = {}
    monkeypatch.setattr(plots, "save_figure", lambda fig, path, dpi: kept.setdefault("fig", fig) and path)
    plots.plot_gait(robot, log, tmp_path / "gait.png")
    fig = kept["fig"]
    strips = {ax.get_ylabel(): ax for ax in fig.axes
              if ax.get_ylabel() in ("CoM margin [mm]", "feet error [m]", "tilt [rad]", "height [m]")}
    assert len(strips) == 4, [ax.get_ylabel() for ax in fig.axes]
    for ax in strips.values():
        assert ax.get_xlabel() == "t [s]" and ax.get_legend() is not None
        assert ax.get_xlim()[1] >= 0.9 * log.steps[-1]["t"]  # the whole run, in seconds
    panels = [ax for ax in fig.axes if ax.get_ylabel() == "z [m]" or (ax.get_xlabel() == "x [m]"
                                                                    and not ax.get_ylabel())]
    phases = {s["phase"] for s in log.steps}
    assert len(panels) >= min(len(phases), 2)
    labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert all(f"leg {leg.name}" in labels for leg in robot.spec.legs), labels
    top = [ax for ax in fig.axes if ax.get_title().startswith("top view")]
    assert len(top) == (0 if robot.planar else 1)
    if top:
        assert top[0].get_xlabel() == "x [m]" and top[0].get_ylabel() == "y [m]"
    plt.close(fig)
