"""The README's promises: its examples run and its commands exist and work."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, re.S)


def test_python_examples_run():
    blocks = _blocks("python")
    assert blocks, "the README should show the library API"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {"__name__": "readme"})


def test_quick_start_commands_exist_and_ci_runs_the_test_command():
    quick = README.split("## Quick start", 1)[1].split("##", 1)[0]
    commands = [line.split("#")[0].strip() for line in _blocks("bash")[0].splitlines() if line.strip()]
    assert commands == ["bash tools/demo.sh", "bash tools/test.sh"], commands
    assert "bash tools/demo.sh" in quick and "bash tools/test.sh" in quick
    for script in ("tools/demo.sh", "tools/test.sh"):
        assert (ROOT / script).is_file()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "bash tools/test.sh" in ci
    demo = (ROOT / "tools" / "demo.sh").read_text()
    assert "redundo simulate step-prep" in demo and "--plot" in demo


def _shell_lines() -> list[list[str]]:
    lines = []
    for block in _blocks("bash")[1:]:
        for line in block.splitlines():
            line = line.split("#")[0].strip()
            if line:
                lines.append(shlex.split(line))
    return lines


def test_shell_examples_run(tmp_path):
    """Every command of the README after the quick start, in order, in a scratch folder
    (with a copy of the example files the README's commands name)."""
    import shutil

    shutil.copytree(ROOT / "tools" / "examples", tmp_path / "tools" / "examples")
    ran = 0
    for words in _shell_lines():
        if words[0] == ".venv/bin/redundo":
            argv = [sys.executable, "-m", "redundo", *words[1:]]
        elif words[0] == "python" and words[1].startswith("tools/") and words[1].endswith(".py"):
            argv = [sys.executable, str(ROOT / words[1]), *words[2:]]
        else:
            pytest.fail(f"the README shows a command this test does not know how to run: {words}")
        done = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, f"{' '.join(words)} failed:\n{done.stderr}"
        ran += 1
    assert ran >= 10
    assert (tmp_path / "out" / "variants" / "four.urdf").is_file()
    assert (tmp_path / "out" / "law.png").stat().st_size > 10_000


def test_readme_figures_of_the_run_are_current():
    """The README's table quotes figures of the default run: they must still be what it gives."""
    from redundo import load_robot
    from redundo.scenarios import step_prep
    from redundo.summary import entry_step

    log = step_prep(load_robot())
    assert f"from inner step {entry_step(log)} " in README
    assert f"after {len(log.steps)} steps" in README
    assert f"{log.final['tilt'][0]:.4f} rad" in README.replace("−", "-")


def test_readme_gait_figures_are_current():
    """The gait table quotes the default climb-step: its lowest margin and feet error."""
    from redundo import load_robot
    from redundo.scenarios import climb_step
    from redundo.summary import end_of_sample_errors

    log = climb_step(load_robot())
    lowest = min(s["com_margin"] for s in log.steps)
    worst = max(end_of_sample_errors(log).values())
    row = next(line for line in README.splitlines() if line.startswith("| climb-step, step 0.5 l |"))
    assert f"| {lowest:.4f} m |" in row, (lowest, row)
    assert f"| {worst:.1e} m |".replace("e-05", "e-5") in row, (worst, row)
