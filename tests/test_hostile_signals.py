"""SIGINT, SIGTERM and SIGKILL at several moments of ``simulate``, ``plan`` and ``sweep``,
then the same command again (``--resume`` for a sweep): no partial or corrupt file, exit
status 130 and one line for SIGINT and SIGTERM, and the run after completes.

The commands are the real ``redundo`` main, started by a one-line launcher that prints
``ready`` once ``redundo.cli`` is imported (the moments are then counted from the command's
start, whatever the machine's load). Besides, a signal that arrives while an output is
being written (in this process) leaves the old file, or none, and no temporary.
"""

from __future__ import annotations

import json
import os
import pty
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from redundo import signals
from redundo.io import runlog
from redundo.io.atomic import write_atomic
from redundo.planner.planfile import read_plan
from redundo.sweep import read_table
from redundo.sweep.table import journal_path

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
LAUNCH = "import sys; from redundo.cli import main; print('ready', flush=True); sys.exit(main(sys.argv[1:]))"
SIMULATE = ["simulate", "walk", "--strides", "30", "--out", "run.json"]  # some 10 s of run, then its write
PLAN = ["plan", "climb-step", "--method", "gradient", "--max-iterations", "100000", "--out", "plan.json"]
PLAN_LONG_ONLINE = ["plan", "walk", "--strides", "6", "--out", "plan.json"]  # some 3 s of on-line law


def start(argv: list[str], cwd: Path, stderr: int = subprocess.PIPE) -> subprocess.Popen:
    process = subprocess.Popen([sys.executable, "-c", LAUNCH, *argv], cwd=cwd, stdout=subprocess.PIPE,
                               stderr=stderr, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    assert process.stdout is not None and process.stdout.readline().strip() == "ready"
    return process


def wait_until(condition, process: subprocess.Popen, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    assert process.poll() is None, "the command ended before the moment came"
    assert condition(), "the moment never came"


def stop(process: subprocess.Popen, number: int) -> tuple[str, str]:
    assert process.poll() is None, "the command ended before the signal"
    process.send_signal(number)
    try:
        return process.communicate(timeout=120)
    finally:
        process.kill()


def leftovers(folder: Path) -> list[str]:
    """Temporaries of the atomic writer (``.<name>.<random>.tmp``) left in *folder*."""
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def assert_interrupted(process: subprocess.Popen, stderr: str, number: int,
                       last_line: str | None = None) -> None:
    if number == signal.SIGKILL:
        assert process.returncode == -signal.SIGKILL
        return
    assert process.returncode == signals.EXIT_INTERRUPTED, (process.returncode, stderr)
    lines = stderr.strip().splitlines()
    interrupted = [line for line in lines if "interrupted" in line]
    assert len(interrupted) == 1, f"one line says so: {lines}"
    assert "Traceback" not in stderr, stderr
    if last_line is not None:
        assert lines[-1].startswith(last_line), lines


# ------------------------------------------------------------------------ simulate
@pytest.fixture(scope="module")
def simulate_folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("simulate")


@pytest.mark.slow  # a whole run interrupted
@pytest.mark.parametrize("number,moment", [
    (signal.SIGINT, 0.1), (signal.SIGTERM, 0.1),     # while the parser is built (held back till then)
    (signal.SIGINT, 2.5), (signal.SIGTERM, 2.5),     # during the run
    (signal.SIGKILL, 2.5),
], ids=["SIGINT-start", "SIGTERM-start", "SIGINT-run", "SIGTERM-run", "SIGKILL-run"])
def test_simulate_interrupted(simulate_folder, number, moment):
    folder = simulate_folder / f"{signal.Signals(number).name}-{moment}"
    folder.mkdir()
    process = start(SIMULATE, folder)
    time.sleep(moment)
    _, stderr = stop(process, number)
    assert_interrupted(process, stderr, number, "redundo: interrupted")
    assert sorted(p.name for p in folder.iterdir()) == [], "nothing written: no log, no temporary"


@pytest.mark.slow
def test_simulate_runs_after_its_interruptions(simulate_folder):
    done = subprocess.run([sys.executable, "-m", "redundo.cli", *SIMULATE], cwd=simulate_folder,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert len(runlog.read(simulate_folder / "run.json")) > 1000 and leftovers(simulate_folder) == []


def test_a_run_stopped_at_a_non_finite_value_is_written_and_named(tmp_path):
    """walk --clearance 1e300: the swing apex 1e300 m up gives an infinite feet error mid-run.
    The log of the steps before it is written, the command exits 1 naming the step (the run
    was lost at the end, 'a run log value is inf')."""
    done = subprocess.run([sys.executable, "-m", "redundo.cli", "simulate", "walk", "--strides", "1",
                           "--clearance", "1e300", "--out", "run.json"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 1, done.stderr
    message = done.stderr.strip().splitlines()
    assert len(message) == 1, message
    assert message[0].startswith("redundo: error: the run stopped at inner step "), message
    k = int(message[0].split("inner step k = ", 1)[1].split(" ", 1)[0])
    assert "feet_error = inf is not finite" in message[0] and "the steps before it are kept" in message[0]
    log = runlog.read(tmp_path / "run.json")
    assert len(log) == k and log.header["complete"] is False and log.header["stopped_at"]["k"] == k
    assert "wrote run.json" in done.stdout


# ---------------------------------------------------------------------------- plan
@pytest.fixture(scope="module")
def plan_folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("plan")


class Terminal:
    """A pseudo-terminal for a command's stderr: the planner's progress bar shows only on one."""

    def __init__(self) -> None:
        self.master, self.slave = pty.openpty()
        os.set_blocking(self.master, False)
        self.seen = b""

    def read(self) -> str:
        while True:
            try:
                chunk = os.read(self.master, 65536)
            except BlockingIOError:
                break
            except OSError:  # EIO: the command closed its end
                break
            if not chunk:
                break
            self.seen += chunk
        return self.seen.decode(errors="replace").replace("\r", "\n")

    def close(self) -> None:
        os.close(self.master)


@pytest.mark.slow  # a whole run interrupted
@pytest.mark.parametrize("number,moment", [
    (signal.SIGTERM, "on-line law"), (signal.SIGINT, "optimising"), (signal.SIGTERM, "optimising"),
    (signal.SIGKILL, "optimising"),
], ids=["SIGTERM-online", "SIGINT-optimising", "SIGTERM-optimising", "SIGKILL-optimising"])
def test_plan_interrupted(plan_folder, number, moment):
    folder = plan_folder / f"{signal.Signals(number).name}-{moment.replace(' ', '-')}"
    folder.mkdir()
    terminal = Terminal()
    process: subprocess.Popen | None = None
    try:
        process = start(PLAN_LONG_ONLINE if moment == "on-line law" else PLAN, folder, stderr=terminal.slave)
        os.close(terminal.slave)
        if moment == "on-line law":
            wait_until(lambda: "running the on-line law" in terminal.read(), process)
            time.sleep(0.5)
            assert "cost" not in terminal.read(), "the optimisation started before the signal"
        else:  # the progress bar's third iteration
            wait_until(lambda: "3/100000" in terminal.read(), process, timeout=180)
        assert process.poll() is None, "the command ended before the signal"
        process.send_signal(number)
        process.wait(timeout=120)
        time.sleep(0.2)
        stderr = terminal.read()
    finally:
        terminal.close()
        if process is not None and process.poll() is None:  # a failed wait: not left running
            process.kill()
            process.wait()
    plan = folder / "plan.json"
    if number == signal.SIGKILL or moment == "on-line law":
        assert_interrupted(process, stderr, number, "redundo: interrupted")
        assert not plan.exists()
    else:  # the best plan so far, whole
        assert_interrupted(process, stderr, number, "interrupted: the best plan so far is written")
        written = read_plan(plan)
        assert written.header["status"] == "interrupted" and written.header["iterations"] >= 3
    assert leftovers(folder) == []


@pytest.mark.slow  # an optimised plan
def test_plan_runs_after_its_interruptions(plan_folder):
    done = subprocess.run([sys.executable, "-m", "redundo.cli", "plan", "climb-step", "--max-iterations", "2",
                           "--out", "plan.json"], cwd=plan_folder, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert read_plan(plan_folder / "plan.json").header["status"] != "interrupted"


# --------------------------------------------------------------------------- sweep
ROWS = 16
GRID = f"""
    format = 1
    [grid]
    link_length = {[round(0.2 + 0.005 * i, 3) for i in range(ROWS)]}
    [scenario]
    steps = 2000
"""
# 2000 steps a row: with 400 the SIGTERM-1-job case failed once in a loaded two-worker run after
# the statics got faster (rows that short leave little time between the second row and the last).
# A row stops when stationary, so its steps do not make it longer: 16 rows. With 8 (about 0.25 s
# a row here, 1.5 s after the second) the same case failed once more in a loaded run after the
# controller's step got faster.


@pytest.mark.slow  # a sweep interrupted, then resumed
@pytest.mark.parametrize("number,jobs", [
    (signal.SIGTERM, 1), pytest.param(signal.SIGINT, 2, marks=pytest.mark.slow),
    pytest.param(signal.SIGTERM, 2, marks=pytest.mark.slow), (signal.SIGKILL, 1)],
                         ids=["SIGTERM-1-job", "SIGINT-2-jobs", "SIGTERM-2-jobs", "SIGKILL-1-job"])
def test_sweep_interrupted_then_resumed(tmp_path, number, jobs):
    grid = tmp_path / "grid.toml"
    grid.write_text(textwrap.dedent(GRID))
    out = tmp_path / "table.csv"
    argv = ["sweep", "step-prep", "--grid", str(grid), "--out", str(out), "--jobs", str(jobs), "--quiet"]
    process = start(argv, tmp_path)
    journal = journal_path(out)
    wait_until(lambda: journal.exists() and len(journal.read_text().splitlines()) >= 3, process)  # 2 rows
    _, stderr = stop(process, number)
    assert_interrupted(process, stderr, number, "redundo: interrupted: ")
    if number == signal.SIGKILL:  # no table yet: the journal keeps the rows finished
        assert not out.exists()
        _, kept = read_table(journal)
    else:
        assert not journal.exists(), "the journal is folded into the table"
        _, kept = read_table(out)
        assert f"{len(kept)} of {ROWS} rows are in" in stderr and "--resume" in stderr, stderr
    assert 2 <= len(kept) < ROWS and leftovers(tmp_path) == []
    resumed = subprocess.run([sys.executable, "-m", "redundo.cli", *argv, "--resume"], cwd=tmp_path,
                             capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"; {ROWS - len(kept)} run now;" in resumed.stdout, resumed.stdout
    _, rows = read_table(out)
    assert [r["task"] for r in rows] == list(range(ROWS)) and not journal.exists()


def test_sweep_interrupted_before_it_starts(tmp_path):
    grid = tmp_path / "grid.toml"
    grid.write_text(textwrap.dedent(GRID))
    process = start(["sweep", "step-prep", "--grid", str(grid), "--out", str(tmp_path / "table.csv")],
                    tmp_path)
    time.sleep(0.1)
    _, stderr = stop(process, signal.SIGTERM)
    assert_interrupted(process, stderr, signal.SIGTERM, "redundo: interrupted")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.toml"]


# ----------------------------------------------------------- during a write, here
@pytest.mark.parametrize("number", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("existed", [False, True], ids=["new", "replacing"])
def test_a_signal_during_a_write_leaves_no_partial_file(tmp_path, number, existed):
    target = tmp_path / "run.json"
    if existed:
        target.write_text('{"old": true}')

    def write(handle) -> None:
        handle.write(b'{"half": ')
        handle.flush()
        os.kill(os.getpid(), number)  # delivered at the next instruction, mid-write
        handle.write(b"1}")

    with signals.graceful(), pytest.raises(KeyboardInterrupt):
        write_atomic(target, write)
    assert leftovers(tmp_path) == []
    if existed:
        assert json.loads(target.read_text()) == {"old": True}
    else:
        assert not target.exists()


def test_a_sigkilled_writers_temporary_goes_with_the_next_write(tmp_path):
    """SIGKILL mid-write (nothing runs after it): the target is untouched, the writer's
    temporary stays, and the next write of the same target removes it."""
    target = tmp_path / "run.json"
    target.write_text('{"old": true}')
    script = ("import os, signal, sys\nfrom redundo.io.atomic import write_atomic\n"
              "def write(handle):\n    handle.write(b'{\"half\": ')\n    handle.flush()\n"
              "    os.kill(os.getpid(), signal.SIGKILL)\n"
              "write_atomic(sys.argv[1], write)\n")
    killed = subprocess.run([sys.executable, "-c", script, str(target)], capture_output=True, timeout=60)
    assert killed.returncode == -signal.SIGKILL
    assert json.loads(target.read_text()) == {"old": True}
    assert len(leftovers(tmp_path)) == 1, "SIGKILL leaves its temporary"
    live = tmp_path / f".run.json.{os.getpid()}.live0000.tmp"  # a live writer's: kept
    live.write_bytes(b"")
    write_atomic(target, lambda handle: handle.write(b'{"new": true}'))
    assert json.loads(target.read_text()) == {"new": True}
    assert leftovers(tmp_path) == [live.name]


def test_sigterm_is_a_keyboard_interrupt_only_within_graceful():
    before = signal.getsignal(signal.SIGTERM)
    with signals.graceful():
        assert signal.getsignal(signal.SIGTERM) is not before
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)  # the handler runs at the next instruction
        assert signals.received()
    assert signal.getsignal(signal.SIGTERM) is before
    # forgotten once out: library code called later in the process (a plan's L-BFGS asks
    # received() at each evaluation) is not stopped by this command's signal
    assert not signals.received()


CALLBACKS = textwrap.dedent("""
    import signal

    def compare(a, b):  # libc's qsort calls it back: an exception raised here is printed and dropped
        if not sent:
            sent.append(number)
            signal.raise_signal(number)  # the handler runs now, inside the callback
        return a[0] - b[0]
""")


def _sort_with_a_signal_inside(number: int) -> list[int]:
    """libc's qsort of four ints, its comparison (module ``callbacks_under_test``, a ctypes
    callback) sending *number* to this process the first time it is called."""
    import ctypes

    namespace = {"__name__": "callbacks_under_test", "sent": [], "number": number}
    exec(CALLBACKS, namespace)  # noqa: S102 - the callback's module, of its own name
    kind = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_int))
    values = (ctypes.c_int * 4)(3, 1, 2, 0)
    ctypes.CDLL(None).qsort(values, 4, ctypes.sizeof(ctypes.c_int), kind(namespace["compare"]))
    assert namespace["sent"] == [number]
    return list(values)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
@pytest.mark.parametrize("number", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_inside_a_c_callback_is_delivered_after_it(monkeypatch, number):
    """A signal that lands in Python code called back from C (llvmlite's object-cache hooks as
    numba loads cached code) is not dropped with the exception: it is raised once out."""
    from llvmlite.binding import executionengine

    assert executionengine.__name__.startswith(signals.CALLBACK_MODULES)  # the real hooks' module
    with signals.graceful():
        monkeypatch.setattr(signals, "CALLBACK_MODULES", ())  # the hazard: the interrupt is lost
        _sort_with_a_signal_inside(number)  # (that comparison's answer lost with it: the order may be wrong)
        time.sleep(0.2)  # nothing is raised: it was dropped inside the callback
        monkeypatch.setattr(signals, "CALLBACK_MODULES", ("callbacks_under_test",))
        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            assert _sort_with_a_signal_inside(number) == [0, 1, 2, 3]  # the sort itself completes
            time.sleep(5)  # delivered again to this (main) thread, which wakes from its sleep
        assert time.monotonic() - start < 2.0
        assert signals.received()


SWALLOW = textwrap.dedent("""
    import gc, signal, sys
    from redundo.cli import main

    def swallow(phase, info):  # a gc callback: an exception raised in it is printed and dropped
        if phase == "start" and not done:
            done.append(1)
            signal.raise_signal(signal.SIGINT)  # the handler runs here, its KeyboardInterrupt lost

    done = []
""")
"""A command's script whose first gc pass after ``gc.callbacks.append(swallow)`` raises SIGINT
inside a gc callback, where its KeyboardInterrupt is lost."""

SWALLOWED = SWALLOW + textwrap.dedent("""
    def arm(): gc.callbacks.append(swallow)
    import redundo.simulation.recorder as recorder
    record = recorder.Recorder.record
    def record_then_arm(self, k, *args, **kwargs):  # a gc pass during the run
        if k == 5:
            arm()
            gc.collect()
        return record(self, k, *args, **kwargs)
    recorder.Recorder.record = record_then_arm
    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.slow  # a whole run
def test_a_swallowed_interrupt_still_abandons_the_run(tmp_path):
    """A Ctrl-C whose KeyboardInterrupt a library swallows (here a gc callback, as numba's C
    callbacks or a __del__ do) lets the run go on to its end; simulate then abandons it whole:
    exit 130, one line, nothing written."""
    done = subprocess.run([sys.executable, "-c", SWALLOWED, "simulate", "step-prep", "--steps", "40",
                           "--out", "run.json"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert "Exception ignored" in done.stderr and "KeyboardInterrupt" in done.stderr  # it was swallowed
    assert done.returncode == signals.EXIT_INTERRUPTED, done.stderr
    assert done.stderr.strip().splitlines()[-1] == "redundo: interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == [], "nothing written"


SWALLOWED_IN_PLAN = SWALLOW + textwrap.dedent("""
    import redundo.planner.compiled as compiled
    gradient = compiled.CompiledProblem.gradient
    calls = []
    def gradient_then_arm(self, *args, **kwargs):  # a gc pass during the optimisation
        calls.append(1)
        if len(calls) == 3:
            gc.callbacks.append(swallow)
            gc.collect()
        return gradient(self, *args, **kwargs)
    compiled.CompiledProblem.gradient = gradient_then_arm
    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.slow  # an optimised plan
@pytest.mark.parametrize("command,line", [
    (["climb-step", "--max-iterations", "100000"], "interrupted: the best plan so far is written"),
    (["walk", "--periodic"], "interrupted: the cycle planned so far is written"),
], ids=["plan", "periodic"])
def test_a_swallowed_interrupt_still_stops_the_plan(tmp_path, command, line):
    """A Ctrl-C whose KeyboardInterrupt a library swallows during the optimisation stops the
    plan at its next evaluation as if it had been raised: exit 130, the best plan so far
    written whole, its status ``interrupted``. (Without the check the plan optimises on to
    convergence and exits 0; the periodic cycle's augmented Lagrangian, without its own, went
    on to its next outer iterations and exited 0 too.)"""
    done = subprocess.run([sys.executable, "-c", SWALLOWED_IN_PLAN, "plan", *command, "--out", "plan.json"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert "Exception ignored" in done.stderr and "KeyboardInterrupt" in done.stderr  # it was swallowed
    assert done.returncode == signals.EXIT_INTERRUPTED, done.stderr
    assert line in done.stderr
    written = read_plan(tmp_path / "plan.json")
    assert written.header["status"] == "interrupted"
    if "--periodic" not in command:
        assert written.header["iterations"] <= 3


SWALLOWED_IN_VIEW = SWALLOW + textwrap.dedent("""
    import redundo.viewer.live as live
    serve = live.LiveViewer.serve
    def serve_after_a_gc_pass(self):  # the Ctrl-C lost just before the server is waited for
        gc.callbacks.append(swallow)
        gc.collect()
        return serve(self)
    live.LiveViewer.serve = serve_after_a_gc_pass
    sys.exit(main(sys.argv[1:]))
""")


def test_a_swallowed_interrupt_still_stops_view_live(tmp_path):
    """A Ctrl-C whose KeyboardInterrupt a library swallowed before ``view --live`` waits for
    its server ends the command as Ctrl-C does (exit 0, the server stopped) within a poll of
    the wait; without the server's wait asking signals.raise_if_received, it served on until
    killed."""
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    command = ["view", "--robot", "planar_biped", "--live", "--port", str(port)]
    done = subprocess.run([sys.executable, "-c", SWALLOWED_IN_VIEW, *command], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert "Exception ignored" in done.stderr and "KeyboardInterrupt" in done.stderr  # it was swallowed
    assert done.returncode == 0, done.stderr
    assert "serving on 127.0.0.1 only" in done.stdout
