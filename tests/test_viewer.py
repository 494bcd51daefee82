"""The viewer in a real browser: Debian's chromium driven by playwright, no mocks.

The exported HTML of a step-prep run is opened from disk; its scene is walked by
``viewer.scene_tree``'s ``children`` and compared with the run log at chosen frames
(a negative twin shows the check fails when the CoM marker is missing). The live
server is checked to listen on 127.0.0.1 only (from /proc), to serve the scene, and to
follow a simulation as it runs. Bad input gives clear errors.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import selectors
import shutil
import signal
import socket
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from viewer_browser import browser as chromium
from viewer_browser import (
    check_frame,
    check_support,
    expected_of_step,
    open_page,
    redraw,
    robot_pixel,
    scene_report,
)

from redundo import (
    Controller,
    RunLogError,
    Target,
    compute_state,
    load_robot,
    support_from_feet,
)
from redundo.errors import InputError
from redundo.io import runlog
from redundo.model import stance
from redundo.model.robot import URDF_DIR
from redundo.objective.support import Polygon, convex_hull
from redundo.scenarios import SCENARIOS, step_prep
from redundo.simulation import Recorder, Sample, Stopping, run_inner_loop
from redundo.viewer import LiveViewer, MeshcatServer, ViewerError, export_html
from redundo.viewer.command import add_view_command
from redundo.viewer.scene import SupportShape, Terrain, scene_of_run
from redundo.viewer.visuals import RobotVisuals

REPO = Path(__file__).resolve().parents[1]
# meshcat 0.3.2 imports pyzmq's deprecated zmq.eventloop.ioloop: its warning, not ours.
pytestmark = pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated:DeprecationWarning")
RATE = 30.0
OUTSIDE_FRAME = 5  # step-prep: the CoM projection is outside the left sole until step 17


# ----------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, runlog.RunLog]:
    """A 60-step step-prep run log, written and read back."""
    path = tmp_path_factory.mktemp("viewer_run") / "step-prep.json"
    runlog.write(path, step_prep(load_robot(), steps=60))
    return path, runlog.read(path)


@pytest.fixture(scope="module")
def climb_run(tmp_path_factory: pytest.TempPathFactory) -> runlog.RunLog:
    """A climb-step run log (one step in 5, and the last), written and read back."""
    path = tmp_path_factory.mktemp("viewer_climb") / "climb-step.json"
    return runlog.read(runlog.write(path, SCENARIOS["climb-step"](load_robot()), every=5))


@pytest.fixture(scope="module")
def html(run: tuple[Path, runlog.RunLog], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The run's self-contained HTML export."""
    path, log = run
    return export_html(load_robot(log.header["urdf"]["path"], log.header["spec"]["path"]), log,
                       tmp_path_factory.mktemp("viewer_html") / "step-prep.html", rate=RATE)


@pytest.fixture(scope="module")
def context(tmp_path_factory: pytest.TempPathFactory):
    """Debian's chromium (no browser download), one fresh profile for the module."""
    with chromium(tmp_path_factory.mktemp("chromium_profile")) as ctx:
        yield ctx


def view_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="redundo")
    add_view_command(parser.add_subparsers(dest="command", required=True))
    return parser


def view(*argv: str) -> int:
    args = view_parser().parse_args(["view", *argv])
    return int(args.handler(args))


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


# ------------------------------------------------------- the exported HTML, in chromium
@pytest.mark.slow  # a browser session
@pytest.mark.parametrize("frame", [OUTSIDE_FRAME, -1], ids=["com-outside", "com-inside"])
def test_exported_scene_is_the_run_log(html, run, context, frame):
    _, log = run
    step = log.steps[frame]
    assert (step["com_margin"] < 0) == (frame == OUTSIDE_FRAME), "the chosen frames lost their meaning"
    page = open_page(context, html.as_uri())
    problems = check_frame(page, expected_of_step(load_robot(), step), step["k"] / RATE)
    assert not problems, "\n".join(problems)
    assert not page.errors, page.errors
    assert not context.refused, f"the page fetched from the network: {context.refused}"
    page.close()


@pytest.mark.slow  # a browser session
def test_negative_twin_fails_without_the_com_marker(html, run, context, tmp_path):
    """The same check on a page whose CoM marker was never drawn must fail (the
    animation alone still creates the node: only its mesh is missing)."""
    text = html.read_text()
    match = re.search(r'(<script type="application/json" id="redundo-commands">)(.*?)(</script>)', text,
                      re.S)
    assert match is not None
    commands = json.loads(match.group(2))
    kept = [c for c in commands if not (c["type"] == "set_object" and c["path"] == "/meshcat/redundo/com")]
    assert len(kept) == len(commands) - 1
    broken = tmp_path / "no-marker.html"
    broken.write_text(text[:match.start(2)] + json.dumps(kept) + text[match.end(2):])
    step = run[1].steps[-1]
    page = open_page(context, broken.as_uri())
    problems = check_frame(page, expected_of_step(load_robot(), step), step["k"] / RATE)
    page.close()
    assert problems and all("CoM marker" in p for p in problems), problems


@pytest.mark.slow  # a browser session
def test_screenshot_has_the_robots_pixels(html, run, context):
    """Render the last frame with and without the robot: its pixels are where its
    chassis projects. REDUNDO_VIEWER_PNG=path keeps the picture (the README's)."""
    from PIL import Image

    step = run[1].steps[-1]
    page = open_page(context, html.as_uri())
    scene_report(page, [], step["k"] / RATE)
    redraw(page)
    shown = np.asarray(Image.open(_png(page.screenshot())).convert("RGB"), dtype=int)
    page.evaluate("() => { viewer.scene_tree.children['meshcat'].children['robot'].object.visible = false; }")
    redraw(page)
    hidden = np.asarray(Image.open(_png(page.screenshot())).convert("RGB"), dtype=int)
    x, y = robot_pixel(page, "meshcat/robot/visuals/chassis_0")
    left, top, width, height = page.evaluate(
        "() => { const r = viewer.renderer.domElement.getBoundingClientRect(); "
        "return [r.left, r.top, r.width, r.height]; }")
    page.close()
    differs = np.abs(shown - hidden).max(axis=2) > 30
    pane = differs[int(top):int(top + height), int(left):int(left + width)]
    assert pane.sum() > 0.01 * pane.size, f"only {pane.sum()} pixels of the 3D view are the robot's"
    assert 0 <= x < shown.shape[1] and 0 <= y < shown.shape[0], (x, y)
    assert differs[y - 2:y + 3, x - 2:x + 3].all(), f"the chassis is not drawn at pixel {(x, y)}"
    target = os.environ.get("REDUNDO_VIEWER_PNG")
    if target:
        Image.fromarray(shown.astype(np.uint8)).save(target, optimize=True)


def _png(data: bytes):
    import io

    return io.BytesIO(data)


@pytest.mark.slow  # a browser session
def test_polygon_support_and_terrain(run, context, tmp_path):
    """A hand-made 3D-style support (a polygon, vertices out of order) and a terrain
    with a step, on the step-prep run."""
    _, log = run
    header = dict(log.header, terrain={"ground": 0.0, "steps": [{"x": 0.35, "height": 0.06}]})
    steps = []
    for step in log.steps:
        lo, hi = step["support"]["lo"], step["support"]["hi"]
        polygon = [[lo, -0.06], [hi, 0.05], [hi, -0.06], [lo, 0.05]]  # a bow tie as given
        margin = Polygon(polygon).margin(step["com"])
        steps.append(dict(step, support={"kind": "polygon", "vertices": polygon, "contacts": ["left"]},
                          com_margin=margin))
    made = runlog.RunLog(header, steps)
    page = open_page(context, export_html(load_robot(), made, tmp_path / "polygon.html", rate=RATE).as_uri())
    for step in (steps[OUTSIDE_FRAME], steps[-1]):
        expected = expected_of_step(load_robot(), step)
        problems = check_frame(page, expected, step["k"] / RATE)
        problems += check_support(page, step["support"], expected["support_z"], step["com_margin"] >= 0,
                                  None)
        assert not problems, "\n".join(problems)
    report = scene_report(page, ["meshcat/redundo/terrain/ground", "meshcat/redundo/terrain/step_0"],
                          vertices=True)
    ground, rise = report["meshcat/redundo/terrain/ground"], report["meshcat/redundo/terrain/step_0"]
    assert ground["drawable"] and rise["drawable"]
    assert np.isclose(ground["vertices"][:, 2].max(), 0.0, atol=1e-6)
    assert np.isclose(ground["vertices"][:, 0].max(), 0.35, atol=1e-6)
    assert np.isclose(rise["vertices"][:, 2].max(), 0.06, atol=1e-6)
    assert np.isclose(rise["vertices"][:, 0].min(), 0.35, atol=1e-6)
    page.close()


@pytest.mark.slow  # a browser session
@pytest.mark.parametrize("name", ["step-prep", "climb-step"])
def test_exported_html_plays_the_whole_motion(name, run, context, tmp_path, request):
    """The animation lasts the whole run, and its first and last frames are the run's."""
    if name not in SCENARIOS:
        pytest.skip(f"scenario {name!r} does not exist yet (scenarios: {sorted(SCENARIOS)})")
    log = run[1] if name == "step-prep" else request.getfixturevalue("climb_run")
    out = export_html(load_robot(), log, tmp_path / f"{name}.html", rate=RATE)
    page = open_page(context, out.as_uri())
    duration = page.evaluate("() => viewer.animator.duration")
    assert duration == pytest.approx(log.steps[-1]["k"] / RATE, abs=1e-4)
    middle = log.steps[len(log.steps) // 2]
    for step, at in ((log.steps[0], 0.0), (middle, middle["k"] / RATE), (log.steps[-1], duration)):
        problems = check_frame(page, expected_of_step(load_robot(), step,
                                                      _ground_at(log, step["com"][0])), at)
        assert not problems, f"{name} at t = {at}:\n" + "\n".join(problems)
    page.close()


def _ground_at(log: runlog.RunLog, x: float) -> float:
    terrain = log.header.get("terrain") or {"ground": 0.0, "steps": []}
    return terrain["ground"] + sum(s["height"] for s in terrain["steps"] if x >= s["x"])


@pytest.mark.slow  # a browser session
def test_view_any_urdf_in_its_stance(context, tmp_path):
    """`view --spec urdf/solo12.toml`: a 3D robot with STL meshes, its support polygon."""
    out = tmp_path / "solo.html"
    assert view("--spec", str(URDF_DIR / "solo12.toml"), "--html", str(out)) == 0
    robot = load_robot(spec=URDF_DIR / "solo12.toml")
    q = stance(robot)
    state = compute_state(robot, q)
    hull = convex_hull(state.feet_position[:, :2])
    step = {"q": q.tolist(), "com": state.com.tolist(), "feet_target": state.task.tolist(),
            "support": {"kind": "polygon", "vertices": hull.tolist(),
                        "contacts": list(robot.spec.foot_names)},
            "com_margin": Polygon(hull).margin(state.com)}
    page = open_page(context, out.as_uri())
    problems = check_frame(page, expected_of_step(robot, step), None)
    assert not problems, "\n".join(problems)
    page.close()


# ------------------------------------------------------------------------ live mode
def _address(hex_address: str) -> str:
    raw = bytes.fromhex(hex_address)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1])
    return socket.inet_ntop(socket.AF_INET6, b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4)))


def listening(pid: int | None = None) -> list[tuple[str, int]]:
    """(address, port) of every listening TCP socket, from /proc/net/tcp{,6}: of process
    *pid* only, or of every process."""
    inodes = None
    if pid is not None:
        inodes = set()
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[len("socket:["):-1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and (inodes is None or inode in inodes):  # 0A: LISTEN
                address, port = local.split(":")
                found.append((_address(address), int(port, 16)))
    return found


def not_loopback(sockets: list[tuple[str, int]]) -> list[tuple[str, int]]:
    return [(a, p) for a, p in sockets if not (a.startswith("127.") or a == "::1")]


def test_socket_check_sees_a_wildcard_listener():
    """The check below can fail: a socket on 0.0.0.0 in this process is reported."""
    with socket.socket() as wildcard:
        wildcard.bind(("0.0.0.0", 0))
        wildcard.listen()
        port = wildcard.getsockname()[1]
        assert ("0.0.0.0", port) in not_loopback(listening(os.getpid()))


def test_live_server_listens_on_loopback_only():
    port = free_port()
    with MeshcatServer(port) as server:
        pattern = rf"http://127\.0\.0\.1:{port}/static/\?token=[A-Za-z0-9_-]{{20,}}"
        assert re.fullmatch(pattern, server.web_url), server.web_url
        with urllib.request.urlopen(server.web_url, timeout=30) as answer:
            assert answer.status == 200 and b"MeshCat" in answer.read()
        mine = listening(server.pid)
        assert ("127.0.0.1", port) in mine, mine
        assert len(mine) >= 2, f"the web and ZeroMQ sockets: {mine}"
        assert not not_loopback(mine), f"the meshcat server listens beyond 127.0.0.1: {mine}"
        assert not [s for s in not_loopback(listening()) if s[1] == port]
        pid = server.pid
    assert not Path(f"/proc/{pid}").exists() or "zombie" in Path(f"/proc/{pid}/status").read_text()
    assert ("127.0.0.1", port) not in listening()


@pytest.mark.slow  # a browser session
def test_live_viewer_follows_a_simulation(context):
    """Entries appended by the inner loop are shown as they come: the browser opened
    afterwards gets the CoM where the last step put it."""
    robot = load_robot()
    state = compute_state(robot, stance(robot))
    target = Target(state.task.copy(), support_from_feet(robot.spec, state.feet_position, ["left"]))
    controller = Controller(robot)
    controller.reset(state.q)
    with LiveViewer(robot, port=0, announce=False) as live:
        steps = live.steps()
        run_inner_loop(controller, target, Stopping(max_steps=30), Recorder(controller.terms, entries=steps),
                       Sample(0, 0.0, "step-prep"))
        assert len(steps) == 30
        first, last = np.array(steps[0]["com"]), np.array(steps[-1]["com"])
        assert np.linalg.norm(last - first) > 1e-3
        page = context.new_page()
        page.goto(live.url)
        page.wait_for_function("""(want) => {
            let node = viewer.scene_tree;
            for (const name of ["meshcat", "redundo", "com"]) {
                node = node.children[name];
                if (node === undefined) return false;
            }
            const p = node.object.position;
            return node.children["<object>"] !== undefined &&
                Math.hypot(p.x - want[0], p.y - want[1], p.z - want[2]) < 1e-9;
        }""", arg=last.tolist(), timeout=30000)
        page.close()
    assert not context.refused, context.refused


def test_view_live_command_serves_until_interrupted(run):
    port = free_port()
    with _serving([sys.executable, "-m", "redundo.viewer", str(run[0]), "--live", "--port", str(port)],
                  port) as lines:
        url = printed_url(lines, port)
        with urllib.request.urlopen(url, timeout=30) as answer:
            assert answer.status == 200


def printed_url(lines: str, port: int) -> str:
    """The tokened URL a live command printed."""
    match = re.search(rf"http://127\.0\.0\.1:{port}/static/\?token=[A-Za-z0-9_-]+", lines)
    assert match is not None, f"no URL with a token on port {port} in {lines!r}"
    return match.group(0)


@contextlib.contextmanager
def _serving(command: list[str], port: int):
    """Run a command that serves on *port* until Ctrl-C; yield what it printed up to its
    "Ctrl-C", then interrupt it: it must end with status 0, its server with it."""
    process = subprocess.Popen(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        yield _read_until(process, "Ctrl-C")
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=60) == 0, process.stderr.read() if process.stderr else ""
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert ("127.0.0.1", port) not in listening(), "the server outlived the command"


def _read_until(process: subprocess.Popen, marker: str) -> str:
    assert process.stdout is not None
    text = ""
    with selectors.DefaultSelector() as selector:
        selector.register(process.stdout, selectors.EVENT_READ)
        while marker not in text:
            if not selector.select(timeout=60):
                raise AssertionError(f"no {marker!r} from the command; it printed {text!r}")
            line = process.stdout.readline()
            if not line:
                raise AssertionError(f"the command ended: {text!r} {process.stderr.read()}")
            text += line
    return text


def test_a_port_in_use_is_a_clear_error(run):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(ViewerError, match=rf"port {port} on 127\.0\.0\.1 is in use"):
            MeshcatServer(port).start()
        with pytest.raises(ViewerError, match="in use"):
            view(str(run[0]), "--live", "--port", str(port))


# ------------------------------------------------------------------------ bad input
def test_run_log_of_another_format_is_refused(run, tmp_path, capsys):
    document = json.loads(run[0].read_text())
    document["format"] = 2
    other = tmp_path / "other.json"
    other.write_text(json.dumps(document))
    with pytest.raises(RunLogError, match="format 2"):
        view(str(other), "--html", str(tmp_path / "out.html"))
    from redundo.viewer.command import main

    assert main([str(other), "--html", str(tmp_path / "out.html")]) == 1
    assert "format 2" in capsys.readouterr().err
    assert not (tmp_path / "out.html").exists()


def test_truncated_run_log_is_refused(run, tmp_path):
    text = run[0].read_text()
    cut = tmp_path / "cut.json"
    cut.write_text(text[: len(text) // 2])
    with pytest.raises(RunLogError, match="truncated"):
        view(str(cut))


def test_missing_mesh_files_are_listed(tmp_path):
    text = (URDF_DIR / "planar_biped.urdf").read_text()
    text = text.replace('<box size="0.325 0.125 0.075"/>', '<mesh filename="meshes/chassis.stl"/>', 1)
    text = text.replace('<box size="0.1 0.045 0.0075"/>',
                        '<mesh filename="package://nowhere/meshes/foot.stl"/>', 1)
    urdf = tmp_path / "meshy.urdf"
    urdf.write_text(text)
    shutil.copy(URDF_DIR / "planar_biped.toml", tmp_path / "meshy.toml")
    out = tmp_path / "meshy.html"
    with pytest.raises(ViewerError) as info:
        view("--urdf", str(urdf), "--html", str(out))
    message = str(info.value)
    assert "2 mesh file(s)" in message and "meshes/chassis.stl" in message
    assert "package://nowhere/meshes/foot.stl" in message and "'chassis'" in message
    assert not out.exists()
    with pytest.raises(ViewerError, match="mesh file"):
        LiveViewer(load_robot(urdf), port=0)


def test_a_run_of_another_robot_is_refused(run, tmp_path):
    from redundo.model.biped import BipedParameters, write_biped

    urdf, _ = write_biped(BipedParameters(links_per_leg=4), tmp_path)
    with pytest.raises(ViewerError, match="nq = 11"):
        view(str(run[0]), "--urdf", str(urdf), "--html", str(tmp_path / "x.html"))


@pytest.mark.parametrize("argv, message", [
    ((), "nothing to view"),
    (("--urdf", "URDF", "--port", "7000"), "--port 7000 applies to --live only"),
    (("--urdf", "URDF", "--html", "out.png"), "unknown suffix '.png'"),
])
def test_bad_command_lines(argv, message, tmp_path):
    argv = tuple(str(URDF_DIR / "planar_biped.urdf") if a == "URDF" else a for a in argv)
    with pytest.raises(InputError, match=re.escape(message)):
        view(*argv)


def test_bad_terrain_header_is_refused():
    with pytest.raises(ViewerError, match="terrain step 0"):
        Terrain.from_header({"terrain": {"ground": 0.0, "steps": [{"x": 1.0}]}})
    terrain = Terrain.from_header({"terrain": {"ground": 0.1, "steps": [{"x": 1.0, "height": 0.2},
                                                                        {"x": 0.5, "height": 0.1}]}})
    assert [terrain.height(x) for x in (0.0, 0.5, 1.0)] == pytest.approx([0.1, 0.2, 0.4])


# -------------------------------------------------------------------- command, API
def test_view_command_help_and_default_output(run, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        view_parser().parse_args(["view", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for option in ("RUN.json", "--html", "--live", "--port", "--urdf", "--spec", "--rate", "--time"):
        assert option in out, option
    copy = tmp_path / "run.json"
    shutil.copy(run[0], copy)
    assert view(str(copy)) == 0
    assert (tmp_path / "run.html").is_file() and "wrote" in capsys.readouterr().out


def test_sample_time_keeps_the_last_step_of_each_sample(run):
    robot = load_robot()
    log = runlog.RunLog(run[1].header, [dict(s, i=s["k"] // 10) for s in run[1].steps])
    scene = scene_of_run(robot, RobotVisuals(robot), log, time="sample")
    assert [f.key for f in scene.frames] == [0, 1, 2, 3, 4, 5]
    assert [f.step for f in scene.frames] == [9, 19, 29, 39, 49, 59]


def test_polygon_geometry():
    hull = convex_hull(np.array([[0, 0], [1, 1], [1, 0], [0, 1], [0.5, 0.5]]))
    assert len(hull) == 4
    area = 0.5 * np.sum(hull[:, 0] * np.roll(hull[:, 1], -1) - np.roll(hull[:, 0], -1) * hull[:, 1])
    assert area == pytest.approx(1.0), "counter-clockwise, the unit square"
    assert Polygon(hull).margin([0.5, 0.25]) == pytest.approx(0.25)
    assert Polygon(hull).margin([1.5, 0.5]) == pytest.approx(-0.5)
    vertices, faces = SupportShape("polygon", hull, 0.2).slab(0.01)
    assert vertices.shape == (8, 3) and faces.max() == 7
    assert np.allclose(vertices[:4, 2], 0.2) and np.allclose(vertices[4:, 2], 0.21)


def test_the_core_never_imports_the_viewer():
    code = ("import pkgutil, importlib, sys, redundo\n"
            "def walk(package):\n"  # pkgutil.walk_packages would import redundo.viewer itself
            "    for m in pkgutil.iter_modules(package.__path__, package.__name__ + '.'):\n"
            "        if m.name in ('redundo.viewer', 'redundo.cli', 'redundo.__main__'):\n"
            "            continue\n"
            "        module = importlib.import_module(m.name)\n"
            "        if m.ispkg:\n"
            "            walk(module)\n"
            "walk(redundo)\n"
            "bad = sorted(m for m in sys.modules if m.startswith('redundo.viewer'))\n"
            "assert not bad, bad\n"
            "print(len([m for m in sys.modules if m.startswith('redundo.')]))\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert int(result.stdout) > 10, "the core's modules were imported"


@pytest.mark.slow  # 220 seeks, each checking the 220 support regions' nodes
def test_seeking_to_a_support_change_shows_the_new_support(climb_run, context, tmp_path):
    """Seeking the animation to the first step of a new support region shows that region
    (and the step before it, the previous one): three.js keeps key times in 32-bit floats,
    so a discrete track keyed exactly at a step could still show the previous value."""
    log = climb_run
    out = export_html(load_robot(), log, tmp_path / "climb.html", rate=RATE)
    page = open_page(context, out.as_uri())
    changes = [(before, after) for before, after in zip(log.steps, log.steps[1:], strict=False)
               if after["support"] != before["support"]]
    assert len(changes) >= 4, f"setup: climb-step should change support several times, {len(changes)}"
    problems, robot = [], load_robot()
    for before, after in changes:
        for step in (before, after):
            expected = expected_of_step(robot, step, _ground_at(log, step["com"][0]))
            problems += [f"k = {step['k']}: {p}" for p in check_support(
                page, step["support"], expected["support_z"], step["com_margin"] >= 0, step["k"] / RATE)]
    assert not problems, "\n".join(problems)
    page.close()


@pytest.mark.slow  # the simulate --live command, its server and a browser
def test_simulate_live_shows_the_run_then_serves_until_interrupted(context, tmp_path):
    """`redundo simulate step-prep --live`: each step goes to the loopback server as it is
    computed; then the whole run is served as an animation whose last frame is the run's
    last step (checked in the browser), until Ctrl-C; nothing outlives the command."""
    port = free_port()
    out = tmp_path / "live.json"
    with _serving([sys.executable, "-m", "redundo.cli", "simulate", "step-prep", "--steps", "40", "--live",
                   "--port", str(port), "--out", str(out)], port) as lines:
        assert "40 inner steps" in lines, lines
        assert not not_loopback([s for s in listening() if s[1] == port])
        log = runlog.read(out)
        page = context.new_page()
        page.goto(printed_url(lines, port))
        page.wait_for_function("() => typeof viewer !== 'undefined' && viewer.animator.duration > 0",
                               timeout=30000)
        duration = page.evaluate("() => viewer.animator.duration")
        assert duration == pytest.approx(log.steps[-1]["k"] / RATE, abs=1e-4)
        problems = check_frame(page, expected_of_step(load_robot(), log.steps[-1]), duration)
        assert not problems, "\n".join(problems)
        page.close()


def test_simulate_port_needs_live(capsys):
    from redundo.cli import main

    assert main(["simulate", "step-prep", "--steps", "2", "--port", "7001"]) == 1
    assert "--port 7001 applies to --live only" in capsys.readouterr().err


@pytest.mark.slow  # the simulate --live command, interrupted
def test_simulate_interrupted_mid_run_ends_cleanly():
    """Ctrl-C while the run is computed: status 130, a one-line message, no server left."""
    port = free_port()
    process = subprocess.Popen([sys.executable, "-m", "redundo.cli", "simulate", "climb-step", "--live",
                                "--port", str(port)], cwd=REPO, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        _read_until(process, f"http://127.0.0.1:{port}/static/")
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=60) == 130
        assert process.stderr is not None and process.stderr.read().strip().endswith("redundo: interrupted")
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert ("127.0.0.1", port) not in listening(), "the server outlived the command"


@pytest.mark.slow  # a browser session
@pytest.mark.parametrize("name", ["anymal", "talos_legs"])
def test_meshes_are_decimated_to_the_triangle_budget_or_kept_whole(name):
    """The page's meshes within 1 % of the default budget (whole meshes far above it), and
    every mesh whole with --full-meshes (triangle_budget=None)."""
    from redundo.model.robot import load_robot
    from redundo.viewer.defaults import DEFAULT_TRIANGLE_BUDGET

    robot = load_robot(name)
    small, whole = RobotVisuals(robot), RobotVisuals(robot, None)
    assert whole.original_triangles > 1.5 * DEFAULT_TRIANGLE_BUDGET  # the case decimation is for
    assert DEFAULT_TRIANGLE_BUDGET * 0.9 <= small.triangles <= DEFAULT_TRIANGLE_BUDGET * 1.01, small.triangles
    assert whole.triangles == whole.original_triangles == small.original_triangles
    assert all(m.triangles <= m.original_triangles for m in small.meshes)


@pytest.mark.slow
def test_a_two_cycle_solo12_crawl_page_is_under_20_mb(tmp_path):
    """The packaging issue's and the viewer issue's bound, through the commands a user runs."""
    import subprocess
    import sys

    run, page = tmp_path / "run.npz", tmp_path / "run.html"
    for argv in (["simulate", "crawl", "--robot", "solo12", "--cycles", "2", "--out", str(run)],
                 ["view", str(run), "--html", str(page)]):
        done = subprocess.run([sys.executable, "-m", "redundo", *argv], capture_output=True, text=True,
                              timeout=900)
        assert done.returncode == 0, done.stderr[-2000:]
    size = page.stat().st_size
    assert 1e6 < size < 20e6, f"{size / 1e6:.1f} MB"
    assert f"({size / 1e6:.1f} MB;" in done.stdout
