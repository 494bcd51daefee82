"""redundo as a user installs it: the wheel, what it puts in site-packages, the bundled robots
by name, and the command and the README's library example run from folders that hold nothing
of the repository."""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

import redundo
from redundo.errors import InputError
from redundo.model.robot import URDF_DIR, bundled_robots, load_robot

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_package_list_is_complete():
    """pyproject.toml lists the packages (the bundled robots need a mapping that automatic
    discovery cannot give): every folder of redundo/ that is a package must be in the list."""
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "redundo").rglob("__init__.py")}
    assert found | {"redundo.urdf"} == listed, (found ^ listed)
    assert PYPROJECT["tool"]["setuptools"]["package-dir"] == {"redundo.urdf": "urdf"}


def test_the_version_is_written_once():
    assert "version" not in PYPROJECT["project"] and "version" in PYPROJECT["project"]["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "redundo.__version__"}
    assert re.fullmatch(r"\d+\.\d+\.\d+", redundo.__version__)


def test_setuptools_floor_takes_an_spdx_licence():
    # project.license as an SPDX string (PEP 639) needs setuptools >= 77
    assert PYPROJECT["project"]["license"] == "BSD-3-Clause"
    assert "setuptools>=77" in PYPROJECT["build-system"]["requires"]
    assert PYPROJECT["project"]["license-files"] == ["LICENSE"]
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")


def test_bundled_robots_load_by_name():
    assert bundled_robots() == ("anymal", "planar_biped", "solo12", "talos_legs")
    assert URDF_DIR.resolve() == (ROOT / "urdf").resolve()  # editable install: the repository's urdf/
    sizes = {name: (robot.nq, robot.nv, len(robot.spec.feet)) for name in bundled_robots()
             for robot in [load_robot(name)]}
    assert sizes == {"anymal": (19, 18, 4), "planar_biped": (9, 9, 2), "solo12": (19, 18, 4),
                     "talos_legs": (19, 18, 2)}
    assert load_robot("planar_biped").urdf_path == load_robot().urdf_path


def test_an_unknown_name_is_refused_with_the_bundled_ones():
    with pytest.raises(InputError) as info:
        load_robot("solo13")
    message = str(info.value)
    assert "'solo13'" in message
    for name in bundled_robots():
        assert name in message
    with pytest.raises(InputError, match="bundled robot's name"):
        load_robot("solo12", spec=URDF_DIR / "solo12.toml")


def test_a_path_is_not_a_name(tmp_path):
    """A string with a folder or a suffix is a path, as before: a missing file says so."""
    from redundo.errors import URDFError

    with pytest.raises(URDFError, match="does not exist"):
        load_robot(str(tmp_path / "solo12"))
    with pytest.raises(URDFError, match="does not exist"):
        load_robot("solo12.urdf")


def _readme_example() -> str:
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    assert len(blocks) == 1, "the README shows one library example"
    return blocks[0]


@pytest.mark.slow
def test_wheel_installed_in_a_fresh_venv_runs_from_anywhere(tmp_path):
    """Build the wheel, install it (not editable) into a new venv, look at what it put in
    site-packages, then run the command and the README's example from empty folders."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"

    def run(*argv: str | Path, cwd: Path = tmp_path, timeout: int = 900) -> str:
        done = subprocess.run([str(a) for a in argv], cwd=cwd, env=env, capture_output=True, text=True,
                              timeout=timeout)
        assert done.returncode == 0, f"{' '.join(map(str, argv))} failed ({done.returncode}):\n" \
                                     f"{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
        return done.stdout

    # Built from a copy of the sources: pip builds in the tree it is given (its build/ and
    # redundo.egg-info), which in the repository is shared with the tests running beside it.
    source = tmp_path / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "dist", "out", "*.egg-info", "__pycache__", ".*_cache", ".hypothesis",
        ".bench"))
    wheels = tmp_path / "wheels"
    run(sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--wheel-dir", wheels, source)
    (wheel,) = wheels.glob("redundo-*.whl")
    assert wheel.name == f"redundo-{redundo.__version__}-py3-none-any.whl"
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
    tops = {n.split("/")[0] for n in names}
    assert tops == {"redundo", f"redundo-{redundo.__version__}.dist-info"}, tops
    for name in ("planar_biped.urdf", "planar_biped.toml", "solo12.toml", "talos_legs.toml"):
        assert f"redundo/urdf/{name}" in names, name
    assert f"redundo-{redundo.__version__}.dist-info/licenses/LICENSE" in names
    assert not any(n.startswith(("redundo/tests", "redundo/tools")) for n in names)

    venv = tmp_path / "venv"
    run(sys.executable, "-m", "venv", venv)
    python = venv / "bin" / "python"
    run(python, "-m", "pip", "install", "--quiet", wheel)
    site = Path(run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])").strip())
    record = (site / f"redundo-{redundo.__version__}.dist-info" / "RECORD").read_text().splitlines()
    installed = {line.split(",")[0] for line in record}
    inside = {p.split("/")[0] for p in installed if not p.startswith("..")}
    assert inside == {"redundo", f"redundo-{redundo.__version__}.dist-info"}, inside
    assert {p for p in installed if p.startswith("..")} == {"../../../bin/redundo"}
    where = run(python, "-c", "import redundo.model.robot as r; print(r.URDF_DIR)").strip()
    assert Path(where) == site / "redundo" / "urdf"

    empty = tmp_path / "empty"
    empty.mkdir()
    out = run(venv / "bin" / "redundo", "simulate", "step-prep", "--robot", "solo12", cwd=empty)
    assert "step-prep on solo (nq=19, nv=18)" in out and "statuses:" in out
    assert list(empty.iterdir()) == []

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "example.py").write_text(_readme_example())
    run(python, "example.py", cwd=elsewhere)


@pytest.mark.parametrize(("module", "loads"), [("redundo", False), ("redundo.io.runlog", False),
                                               ("redundo.summary", False), ("redundo.physics.statics", False),
                                               ("redundo.viewer", False), ("redundo.planner", False),
                                               ("redundo.planner.planfile", False), ("redundo.sweep", False),
                                               ("redundo.sweep.table", False), ("redundo.law.kernel", True)])
def test_numba_is_loaded_only_when_the_compiled_law_is_used(module, loads):
    """``import redundo`` and the modules that read or show runs, plans and sweep tables do not
    load numba (issue 11: it costs about 0.4 s a process); the statics load it when they first
    solve; the kernel does (the check can fail)."""
    code = f"import sys, {module}\nprint('numba' in sys.modules)\n"
    printed = subprocess.run([sys.executable, "-c", code], check=True, timeout=300, capture_output=True,
                             text=True).stdout.split()
    assert printed[-1] == str(loads), (module, printed)


def test_the_command_line_is_built_without_numba():
    """Building ``redundo``'s parser (every command, ``--help`` included, reads it) loads
    neither the compiled law nor numba: ``redundo view``, ``redundo plan --help`` and the
    like do not pay for them. The sweep's scenario choices, read from the command line's
    table, are the scenarios it can run."""
    code = ("import sys, redundo.cli as cli\ncli.build_parser()\nprint('numba' in sys.modules)\n")
    printed = subprocess.run([sys.executable, "-c", code], check=True, timeout=300, capture_output=True,
                             text=True).stdout.split()
    assert printed[-1] == "False", printed
    from redundo.cli import build_parser
    from redundo.scenarios import SCENARIOS

    commands = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    sweep = commands.choices["sweep"]
    scenario = next(a for a in sweep._actions if a.dest == "scenario")
    assert sorted(scenario.choices) == sorted(SCENARIOS)


def test_the_kernel_compile_command_compiles_the_statics_beside_or_after_the_law(monkeypatch, capsys):
    """``python -m redundo.law.kernel`` compiles the statics in a second process; where that
    process fails, it says so and compiles them itself, and ends as compiled (exit 0). An
    unknown argument is refused (exit 2). (Run here with the kernel cached: fast.)"""
    from redundo.law.kernel import __main__ as compile_command

    assert compile_command.main(["--everything"]) == 2
    assert "unknown arguments ['--everything']" in capsys.readouterr().err
    popen = subprocess.Popen
    started = []

    def failing(command, **kwargs):  # the helper process: one that fails at once
        started.append(command)
        script = "import sys; print('no statics here', file=sys.stderr); sys.exit(3)"
        return popen([sys.executable, "-c", script], **kwargs)

    monkeypatch.setattr(compile_command.subprocess, "Popen", failing)
    assert compile_command.main([]) == 0
    captured = capsys.readouterr()
    assert started and started[0][1:] == ["-m", "redundo.law.kernel", "--statics"]
    assert "the statics' compile beside the law's failed (status 3); compiling them here" in captured.err
    assert "no statics here" in captured.err and "the on-line law is compiled" in captured.out
