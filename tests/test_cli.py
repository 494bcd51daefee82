"""The ``redundo`` command: help (one subcommand per scenario, examples that parse), a real
simulate run, --robot, exit statuses (defined once, documented) and error messages."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from redundo import __version__
from redundo.arguments import SCENARIO_COMMANDS, ExitStatus
from redundo.cli import build_parser, main
from redundo.io import runlog
from redundo.planner.setup import PLANNABLE

REPO = Path(__file__).resolve().parents[1]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
SIM_OPTIONS = ("--robot", "--urdf", "--spec", "--solver", "--steps", "--zeta", "--out", "--every", "--plot",
               "--html", "--joints-csv", "--live", "--port")


def run_module(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "redundo", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def exit_code(argv: list[str]) -> int:
    """main()'s status, whether it returns it or argparse exits with it."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code) if exc.code is not None else 0


# --------------------------------------------------------------------------- help
def test_top_level_help(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: redundo")
    assert "simulate" in out and "--version" in out and "--help" in out


def help_of(argv):
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer), pytest.raises(SystemExit) as info:
        main([*argv, "--help"])
    assert info.value.code == 0
    return buffer.getvalue()


def test_simulate_help_lists_the_scenarios():
    out = help_of(["simulate"])
    assert out.startswith("usage: redundo simulate")
    for name in SCENARIO_COMMANDS:
        assert f"    {name}" in out, name
    options = out.split("examples:")[0]
    assert "--strides" not in options and "--solver" not in options  # those are the scenarios' own


def test_each_scenario_has_its_own_options():
    """`redundo simulate walk --help` shows walk's options only."""
    every = {flag for scenario in SCENARIO_COMMANDS.values() for flag in _flags(scenario.options)}
    for name, scenario in SCENARIO_COMMANDS.items():
        out = help_of(["simulate", name])
        assert out.startswith(f"usage: redundo simulate {name}")
        for option in SIM_OPTIONS:
            assert option in out, (name, option)
        own = set(_flags(scenario.options))
        for flag in own:
            assert flag in out, (name, flag)
        options = out.split("examples:")[0]
        for flag in every - own:
            assert f"{flag} " not in options and f"{flag}\n" not in options, (name, flag)
        assert ("--track" in out) == scenario.plannable, name
        assert "examples:\n  redundo simulate " + name in out and "exit status: 0 done" in out


def _flags(keys):
    from redundo.arguments import _OPTIONS

    return [_OPTIONS[key][0] for key in keys]


def _epilog_examples(text):
    block = text.split("examples:\n", 1)[1].split("\n\n", 1)[0]
    return [shlex.split(line, comments=True) for line in block.splitlines() if line.strip()]


def test_every_help_epilog_example_parses():
    """The examples in each help's epilog are command lines the parser takes."""
    helps = [[], ["simulate"], ["plan"], ["view"], ["sweep"], ["variant"], ["bench"]]
    helps += [["simulate", name] for name in SCENARIO_COMMANDS]
    helps += [["plan", name] for name in PLANNABLE]
    parsed = 0
    for argv in helps:
        for words in _epilog_examples(help_of(argv)):
            assert words[0] == "redundo", words
            if words[-1] == "--help":
                continue
            build_parser().parse_args(words[1:])  # SystemExit(2) on an option that does not exist
            parsed += 1
    assert parsed >= 25


def test_simulate_and_plan_share_option_names():
    """A name means one thing: --inner-iterations (per sample, both), --max-iterations (the
    optimiser, plan only); the old --iterations is gone from both."""
    for name in PLANNABLE:
        sim, plan = help_of(["simulate", name]), help_of(["plan", name])
        assert "--inner-iterations N" in sim and "--inner-iterations N" in plan
        assert "--max-iterations" in plan and "--max-iterations" not in sim
        assert "--iterations " not in sim and "--iterations " not in plan
    assert exit_code(["simulate", "walk", "--iterations", "20"]) == 2
    assert exit_code(["plan", "walk", "--iterations", "20"]) == 2


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"redundo {__version__}"


def test_no_command_is_a_usage_error(capsys):
    assert exit_code([]) == 2
    assert "usage: redundo" in capsys.readouterr().err


def test_parser_choices_match_the_library():
    """Every scenario of the library is a subcommand (and feet files one more); the solvers are
    the law's."""
    from redundo.arguments import _OPTIONS
    from redundo.cli import SOLVERS as CLI_SOLVERS
    from redundo.gait.schedule import PATTERNS
    from redundo.law.parameters import SOLVERS
    from redundo.planner.setup import PLANNABLE as PLANNER_SCENARIOS
    from redundo.scenarios import SCENARIOS

    assert CLI_SOLVERS == SOLVERS
    assert set(SCENARIO_COMMANDS) == set(SCENARIOS) | {"feet"}
    assert _OPTIONS["pattern"][1]["choices"] == PATTERNS
    assert {n for n, s in SCENARIO_COMMANDS.items() if s.plannable} == set(PLANNER_SCENARIOS)


def test_exit_statuses_are_defined_once_and_documented():
    """ExitStatus is the one definition; the docs' page, the module doc and every help say the same."""
    from redundo import arguments

    assert {s.name: int(s) for s in ExitStatus} == {"DONE": 0, "FAILED": 1, "USAGE": 2, "UNSTABLE": 3,
                                                     "INTERRUPTED": 130}
    page = (REPO / "docs" / "cli.md").read_text().split("## Exit statuses", 1)[1]
    table = [line for line in page.splitlines() if line.startswith("| `")]
    assert [line.split("`")[1] for line in table] == [str(int(s)) for s in ExitStatus]
    for status in ExitStatus:
        assert f"\n{int(status):<4} " in arguments.__doc__, status
    assert "exit status: 0 done; 1 could not be done" in help_of([])


# ------------------------------------------------------------------------ simulate
@pytest.mark.slow  # the command on a whole run
def test_simulate_writes_log_and_png(tmp_path, capsys):
    out, plot = tmp_path / "logs" / "run.json", tmp_path / "figs" / "fig.png"
    rc = main(["simulate", "step-prep", "--steps", "30", "--out", str(out), "--plot", str(plot)])
    assert rc == 0
    captured = capsys.readouterr()
    text = captured.out
    # the summary table
    assert "step-prep on planar_biped (nq=9, nv=9), solver qp" in text
    assert "initial" in text and "final" in text
    for row in ("feet error [m]", "CoM margin [m]", "tilt [rad]", "height [m]", "V total",
                "V com", "null gradient", "height range [0.375, 0.75] m", "statuses:"):
        assert row in text, row
    assert f"wrote {out}" in text and f"wrote {plot}" in text
    assert "Traceback" not in captured.err
    # a readable run log
    log = runlog.read(out)
    assert log.header["scenario"] == "step-prep" and log.header["solver"] == "qp"
    assert 1 <= len(log.steps) <= 30
    assert log.header["steps_run"] == len(log.steps)
    assert log.header["parameters"]["stopping"]["max_steps"] == 30
    assert f"{log.header['steps_run']} inner steps" in text
    # a non-empty PNG
    data = plot.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > 1000


def test_simulate_law_solver_and_every(tmp_path, capsys):
    out = tmp_path / "law.json"
    rc = main(["simulate", "step-prep", "--solver", "law", "--steps", "30", "--every", "4",
               "--out", str(out)])
    assert rc == 0
    assert "solver law" in capsys.readouterr().out
    log = runlog.read(out)
    assert log.header["solver"] == "law"
    assert log.header["every"] == 4
    n = log.header["steps_run"]
    expected = list(range(0, n, 4))
    if expected[-1] != n - 1:
        expected.append(n - 1)
    assert log.column("k") == expected


def test_simulate_zeta_is_recorded(tmp_path, capsys):
    out = tmp_path / "z.json"
    assert main(["simulate", "step-prep", "--steps", "3", "--zeta", "0.5", "--out", str(out)]) == 0
    assert runlog.read(out).header["parameters"]["law"]["zeta"] == 0.5


def test_simulate_without_out_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "step-prep", "--steps", "3"]) == 0
    assert "statuses:" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


def test_simulate_explicit_urdf_and_spec(tmp_path, capsys):
    urdf = tmp_path / "copy.urdf"
    spec = tmp_path / "other_name.toml"
    shutil.copy(REPO / "urdf" / "planar_biped.urdf", urdf)
    shutil.copy(REPO / "urdf" / "planar_biped.toml", spec)
    out = tmp_path / "run.json"
    assert main(["simulate", "step-prep", "--urdf", str(urdf), "--spec", str(spec), "--steps", "3",
                 "--out", str(out)]) == 0
    header = runlog.read(out).header
    assert header["urdf"]["path"] == str(urdf.resolve())
    assert header["spec"]["path"] == str(spec.resolve())


# ----------------------------------------------------------------- usage errors (2)
@pytest.mark.parametrize("argv,needle,choices", [
    (["simulate", "trot"], "invalid choice: 'trot'", ["step-prep", "climb-step", "walk", "disturbance",
                                                      "crawl"]),
    (["simulate", "step-prep", "--solver", "foo"], "invalid choice: 'foo'", ["qp", "law"]),
])
def test_unknown_choice_exits_2(tmp_path, capsys, argv, needle, choices):
    out = tmp_path / "x.json"
    assert exit_code([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert needle in err
    for choice in choices:
        assert choice in err
    assert not out.exists()


@pytest.mark.parametrize("option,value,message", [
    ("--steps", "0", "0 must be >= 1"),
    ("--steps", "-5", "-5 must be >= 1"),
    ("--steps", "ten", "'ten' is not an integer"),
    ("--every", "0", "0 must be >= 1"),
    ("--every", "1.5", "'1.5' is not an integer"),
    ("--zeta", "abc", "invalid float value: 'abc'"),
])
def test_bad_numbers_exit_2(tmp_path, capsys, option, value, message):
    out = tmp_path / "x.json"
    assert exit_code(["simulate", "step-prep", f"{option}={value}", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"argument {option}" in err and message in err
    assert not out.exists()


def test_missing_scenario_exits_2(capsys):
    assert exit_code(["simulate"]) == 2
    assert "SCENARIO" in capsys.readouterr().err


def test_another_scenarios_option_exits_2(tmp_path, capsys):
    out = tmp_path / "x.json"
    assert exit_code(["simulate", "step-prep", "--strides", "2", "--out", str(out)]) == 2
    assert "unrecognized arguments: --strides 2" in capsys.readouterr().err
    assert exit_code(["simulate", "feet"]) == 2  # its FILE is required
    assert "FILE" in capsys.readouterr().err
    assert not out.exists()


# ------------------------------------------------------------------------- --robot
def test_robot_by_name(tmp_path, capsys):
    out = tmp_path / "solo.json"
    assert main(["simulate", "step-prep", "--robot", "solo12", "--steps", "3", "--out", str(out)]) == 0
    header = runlog.read(out).header
    assert header["robot"] == "solo" and header["spec"]["path"].endswith("solo12.toml")
    assert "step-prep on solo (nq=19, nv=18)" in capsys.readouterr().out


@pytest.mark.parametrize("pattern", ["wave", "tripod"])
def test_pattern_reaches_the_gait(tmp_path, capsys, pattern):
    """walk --pattern: the hexapod swings one foot at a time or its tripods, as asked."""
    out = tmp_path / "hexapod.json"
    assert main(["simulate", "walk", "--spec", str(Path(__file__).parent / "data" / "hexapod.toml"),
                 "--pattern", pattern, "--strides", "1", "--samples-transfer", "6", "--samples-swing", "6",
                 "--inner-iterations", "2", "--steps", "5", "--out", str(out)]) in (0, 3)
    parameters = runlog.read(out).header["parameters"]
    assert parameters["pattern"] == pattern
    assert {len(group) for group in parameters["groups"]} == ({1} if pattern == "wave" else {3})


def test_unknown_robot_exits_1_with_the_bundled_names(tmp_path, capsys):
    out = tmp_path / "x.json"
    assert main(["simulate", "step-prep", "--robot", "solo13", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("redundo: error: unknown robot 'solo13'")
    assert "planar_biped, solo12, talos_legs" in err
    assert not out.exists()


def test_spec_overrides_robot(tmp_path, capsys):
    spec = tmp_path / "mine.toml"
    shutil.copy(REPO / "urdf" / "planar_biped.toml", spec)
    spec.write_text(spec.read_text().replace('urdf = "planar_biped.urdf"',
                                             f'urdf = "{REPO / "urdf" / "planar_biped.urdf"}"'))
    out = tmp_path / "run.json"
    assert main(["simulate", "step-prep", "--robot", "solo12", "--spec", str(spec), "--steps", "2",
                 "--out", str(out)]) == 0
    header = runlog.read(out).header
    assert header["robot"] == "planar_biped" and header["spec"]["path"] == str(spec.resolve())


# ------------------------------------------------------------------------- variant
def test_variant_writes_a_biped_that_runs(tmp_path, capsys):
    assert main(["variant", "--links-per-leg", "4", "--out-dir", str(tmp_path / "v"), "--stem", "four"]) == 0
    assert capsys.readouterr().out.split() == ["wrote", str(tmp_path / "v" / "four.urdf"),
                                               "wrote", str(tmp_path / "v" / "four.toml")]
    assert main(["simulate", "step-prep", "--urdf", str(tmp_path / "v" / "four.urdf"), "--steps", "2"]) == 0
    assert "nq=11" in capsys.readouterr().out


# ------------------------------------------------------------ could not run it (1)
def test_missing_urdf_exits_1(tmp_path, capsys):
    missing = tmp_path / "no" / "robot.urdf"
    out, plot = tmp_path / "run.json", tmp_path / "fig.png"
    rc = main(["simulate", "step-prep", "--urdf", str(missing), "--out", str(out), "--plot", str(plot)])
    assert rc == 1
    captured = capsys.readouterr()
    assert captured.err.startswith("redundo: error:")
    assert str(missing) in captured.err and "does not exist" in captured.err
    assert "Traceback" not in captured.err
    assert not out.exists() and not plot.exists()
    assert list(tmp_path.iterdir()) == []


def test_missing_spec_exits_1(tmp_path, capsys):
    missing = tmp_path / "robot.toml"
    out = tmp_path / "run.json"
    assert main(["simulate", "step-prep", "--spec", str(missing), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("redundo: error:") and str(missing) in err
    assert not out.exists()


def test_malformed_urdf_exits_1(tmp_path, capsys):
    urdf = tmp_path / "planar_biped.urdf"
    urdf.write_text("<robot name='x'><link")
    shutil.copy(REPO / "urdf" / "planar_biped.toml", tmp_path / "planar_biped.toml")
    out = tmp_path / "run.json"
    assert main(["simulate", "step-prep", "--urdf", str(urdf), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("redundo: error:") and str(urdf) in err
    assert not out.exists()


@pytest.mark.parametrize("zeta", ["0", "-1", "nan", "inf"])
def test_bad_zeta_value_exits_1(tmp_path, capsys, zeta):
    out = tmp_path / "run.json"
    assert main(["simulate", "step-prep", f"--zeta={zeta}", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("redundo: error: law parameter zeta =") and "must be a finite number > 0" in err
    assert not out.exists()


def test_out_is_a_folder_exits_1(tmp_path, capsys):
    folder = tmp_path / "logs"
    folder.mkdir()
    assert main(["simulate", "step-prep", "--steps", "2", "--out", str(folder)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("redundo: error:") and str(folder) in err


def test_unsupported_plot_suffix_exits_1(tmp_path, capsys):
    plot = tmp_path / "fig.xyz"
    assert main(["simulate", "step-prep", "--steps", "2", "--plot", str(plot)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("redundo: error:") and "xyz" in err


# ----------------------------------------------------------------- real processes
def test_module_entry_point_runs(tmp_path):
    out = tmp_path / "run.json"
    result = run_module("simulate", "step-prep", "--steps", "5", "--every", "2", "--out", "run.json",
                        cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "statuses:" in result.stdout and "wrote run.json" in result.stdout
    assert runlog.read(out).column("k") == [0, 2, 4]


def test_module_entry_point_errors(tmp_path):
    result = run_module("simulate", "step-prep", "--urdf", "missing.urdf", "--out", "run.json",
                        cwd=tmp_path)
    assert result.returncode == 1
    assert result.stderr.startswith("redundo: error:") and "missing.urdf" in result.stderr
    assert not (tmp_path / "run.json").exists()
    usage = run_module("simulate", "nope", cwd=tmp_path)
    assert usage.returncode == 2 and "step-prep" in usage.stderr


def test_installed_console_script(tmp_path):
    script = Path(sys.executable).parent / "redundo"
    if not script.is_file():
        found = shutil.which("redundo")
        if found is None:
            pytest.skip("the redundo console script is not installed beside this interpreter")
        script = Path(found)
    result = subprocess.run([str(script), "simulate", "step-prep", "--help"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    for option in SIM_OPTIONS:
        assert option in result.stdout


# ------------------------------------------------------------------- progress bars
def _sweep_quick(tmp_path: Path, stderr: int) -> subprocess.Popen[bytes]:
    shutil.copy(REPO / "tools" / "examples" / "sweep_quick.toml", tmp_path / "grid.toml")
    return subprocess.Popen([sys.executable, "-m", "redundo", "sweep", "step-prep", "--grid", "grid.toml",
                             "--jobs", "1", "--out", "table.csv"], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=stderr, env=dict(os.environ, MPLBACKEND="Agg"))


def _on_a_terminal(start) -> tuple[subprocess.Popen[bytes], bytes, bytes]:
    """Run ``start(stderr)`` with its stderr on a pseudo-terminal: (process, stdout, what the
    terminal showed)."""
    import pty

    master, slave = pty.openpty()
    process = start(slave)
    os.close(slave)
    stdout, _ = process.communicate(timeout=300)
    terminal = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        terminal += chunk
    os.close(master)
    return process, stdout, terminal


@pytest.mark.slow  # a sweep
def test_sweep_shows_a_progress_bar_on_a_terminal(tmp_path):
    process, stdout, terminal = _on_a_terminal(lambda stderr: _sweep_quick(tmp_path, stderr))
    assert process.returncode == 0
    assert b"sweep step-prep: 100%" in terminal and b"4/4" in terminal, terminal[-500:]
    assert b"[4/4] link_length=0.375, links_per_leg=4: stable" in stdout


@pytest.mark.slow  # a sweep
def test_sweep_is_quiet_on_a_pipe(tmp_path):
    process = _sweep_quick(tmp_path, subprocess.PIPE)
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 0
    assert b"%|" not in stderr and b"%|" not in stdout, stderr
    assert b"4 rows (4 stable)" in stdout


@pytest.mark.slow  # the command on a whole run
def test_view_shows_its_progress_on_a_terminal_and_is_quiet_on_a_pipe(tmp_path):
    """`redundo view RUN --html` says what it is doing (reading, meshes, frames, tracks) on a
    terminal, and nothing on a pipe."""
    run = tmp_path / "run.json"
    assert subprocess.run([sys.executable, "-m", "redundo", "simulate", "step-prep", "--steps", "30", "--out",
                           str(run)], capture_output=True, timeout=300).returncode == 0
    process, stdout, terminal = _on_a_terminal(lambda stderr: subprocess.Popen(
        [sys.executable, "-m", "redundo", "view", str(run), "--html", "a.html"], cwd=tmp_path,
        stdout=subprocess.PIPE, stderr=stderr))
    assert process.returncode == 0, terminal[-500:]
    for stage in (b"view: reading run.json", b"view: the frames' kinematics", b"view: the animation's tracks",
                  b"view: writing the page"):
        assert stage in terminal, (stage, terminal[-800:])
    assert b"wrote a.html" in stdout
    piped = subprocess.run([sys.executable, "-m", "redundo", "view", str(run), "--html", "b.html"],
                           cwd=tmp_path, capture_output=True, timeout=300)
    assert piped.returncode == 0 and b"%|" not in piped.stderr and b"view:" not in piped.stderr, piped.stderr
