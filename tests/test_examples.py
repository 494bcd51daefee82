"""Every script of examples/ runs, as a user runs it: its own process, from a folder that is not
the repository, and says what it found (each example checks its own result and fails if wrong)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted(p.name for p in (ROOT / "examples").glob("*.py"))
# (arguments, a line the output must hold)
EXPECT = {
    "custom_feet_trajectory.py": ((), "right foot moved 0.0500 m"),
    "urdf_swap.py": ((), "Solo-12, front left lifts"),
    "runlog_table.py": ((), "CoM inside its target region from step 17"),
    "plan_and_track.py": ((), "tracking:"),
    "massless_legs.py": (("--plot", "massless.png"), "chassis only"),
    "payload_recovery.py": (("--offset", "0.75", "--masses", "1,32", "--resolution", "8"),
                            "largest payload recovered"),
}
# each a whole run in its own process: the quick run keeps one (the cheapest), CI runs them all
SLOW = {"massless_legs.py", "payload_recovery.py", "plan_and_track.py", "custom_feet_trajectory.py",
        "urdf_swap.py"}


def test_every_example_is_tested():
    assert set(EXAMPLES) == set(EXPECT)


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n
                                  for n in EXAMPLES])
def test_example_runs(name, tmp_path):
    argv, expected = EXPECT[name]
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(ROOT / "examples" / name), *argv], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{name} failed:\n{done.stdout[-2000:]}\n{done.stderr[-3000:]}"
    assert expected in done.stdout, done.stdout
    if "--plot" in argv:
        assert (tmp_path / argv[argv.index("--plot") + 1]).stat().st_size > 10_000
