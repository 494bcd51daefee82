"""Hostile input to the viewer (issue 13): pages that would leak files, a server that would
answer any web page, values a page cannot hold.

- A URDF whose COLLADA meshes name textures outside its package roots (an absolute
  path, a ``../..`` escape): the file's bytes are not in the page, directly or through a
  run log whose header names the URDF; a warning names each; a texture inside the roots
  is used (its colour reaches the page), so the check can fail.
- A mesh outside the roots is refused, unless its folder is named with --package-dir.
- The live server: a DNS-rebinding handshake (foreign Host and Origin) is refused, as are
  a foreign Origin, a missing token, a foreign Host on HTTP; the real handshake succeeds,
  and the tokened page works in chromium while the bare one gets 403.
- 1e300 in a run log, and --rate 1e-310, are redundo errors naming the value.
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import socket
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, PngImagePlugin
from viewer_browser import browser as chromium

from redundo import load_robot
from redundo.io import runlog
from redundo.model.robot import URDF_DIR
from redundo.scenarios import step_prep
from redundo.viewer import LiveViewer, MeshcatServer, ViewerError
from redundo.viewer.command import main as view_main

pytestmark = pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated:DeprecationWarning")
SECRET_MARK = "REDUNDO-SECRET-7f3a9c"
SECRET_RGB = (17, 201, 83)
INSIDE_RGB = (240, 10, 200)


def _dae(image: str) -> str:
    """A textured square (two triangles, UVs) whose texture is *image*."""
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_images><image id="tex" name="tex"><init_from>{image}</init_from></image></library_images>
  <library_effects><effect id="fx"><profile_COMMON>
    <newparam sid="surf"><surface type="2D"><init_from>tex</init_from></surface></newparam>
    <newparam sid="samp"><sampler2D><source>surf</source></sampler2D></newparam>
    <technique sid="common"><lambert><diffuse><texture texture="samp" texcoord="UV"/></diffuse></lambert>
    </technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="mat"><instance_effect url="#fx"/></material></library_materials>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="12">0 0 0 0.05 0 0 0.05 0.05 0 0 0.05 0</float_array>
      <technique_common><accessor source="#pa" count="4" stride="3"><param name="X" type="float"/>
      <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <source id="t"><float_array id="ta" count="8">0 0 1 0 1 1 0 1</float_array>
      <technique_common><accessor source="#ta" count="4" stride="2"><param name="S" type="float"/>
      <param name="T" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles material="m" count="2"><input semantic="VERTEX" source="#v" offset="0"/>
      <input semantic="TEXCOORD" source="#t" offset="1" set="0"/><p>0 0 1 1 2 2 0 0 2 2 3 3</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"><bind_material>
    <technique_common><instance_material symbol="m" target="#mat">
    <bind_vertex_input semantic="UV" input_semantic="TEXCOORD" input_set="0"/></instance_material>
    </technique_common></bind_material></instance_geometry></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """tmp/robot/hostile.urdf: the biped with three links' boxes swapped for COLLADA squares,
    one texture inside the robot's folder, one by absolute path and one by ../.. to
    tmp/secret/secret.png (a real PNG holding a marker)."""
    root = tmp_path_factory.mktemp("hostile")
    secret_dir, robot_dir = root / "secret", root / "robot"
    (robot_dir / "meshes").mkdir(parents=True)
    secret_dir.mkdir()
    info = PngImagePlugin.PngInfo()
    info.add_text("comment", SECRET_MARK)
    Image.new("RGB", (4, 4), SECRET_RGB).save(secret_dir / "secret.png", pnginfo=info)
    Image.new("RGB", (4, 4), INSIDE_RGB).save(robot_dir / "meshes" / "inside.png")
    (robot_dir / "meshes" / "inside.dae").write_text(_dae("inside.png"))
    (robot_dir / "meshes" / "absolute.dae").write_text(_dae(str(secret_dir / "secret.png")))
    (robot_dir / "meshes" / "escape.dae").write_text(_dae("../../secret/secret.png"))
    text = (URDF_DIR / "planar_biped.urdf").read_text()
    boxes = re.findall(r'<box size="[^"]*"/>', text)
    assert len(boxes) >= 3
    for box, mesh in zip(dict.fromkeys(boxes), ("inside", "absolute", "escape"), strict=False):
        text = text.replace(box, f'<mesh filename="meshes/{mesh}.dae"/>', 1)
    (robot_dir / "hostile.urdf").write_text(text)
    shutil.copy(URDF_DIR / "planar_biped.toml", robot_dir / "hostile.toml")
    return {"root": root, "urdf": robot_dir / "hostile.urdf", "secret": secret_dir / "secret.png"}


def _leaks(page: str, secret: bytes) -> list[str]:
    """How the secret file could appear in a page: its marker, its base64 at any of the
    three alignments, its colour in a mesh's colours."""
    found = []
    if SECRET_MARK in page:
        found.append("its marker")
    for shift in range(3):
        chunk = base64.b64encode(secret[shift:]).decode()[4:-4]
        if chunk in page:
            found.append(f"its base64 (shift {shift})")
    if any(tuple(c) == SECRET_RGB for c in _mesh_colours(page)):
        found.append("its colour")
    return found


def _mesh_colours(page: str) -> list[np.ndarray]:
    library = json.loads(re.search(r'id="redundo-meshes">(.*?)</script>', page, re.S).group(1))
    colours = []
    for mesh in library["meshes"]:
        if mesh["colours"] is not None:
            colours += list(np.frombuffer(base64.b64decode(mesh["colours"]), dtype=np.uint8).reshape(-1, 3))
    return colours


def test_textures_outside_the_roots_are_not_in_the_page(hostile, tmp_path, capsys):
    out = tmp_path / "hostile.html"
    assert view_main(["--urdf", str(hostile["urdf"]), "--html", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"redundo: warning: hostile.urdf: {str(hostile['secret'])!r}" in err, err
    assert "'../../secret/secret.png'" in err and "left out of the page" in err, err
    page = out.read_text()
    assert not _leaks(page, hostile["secret"].read_bytes()), _leaks(page, hostile["secret"].read_bytes())
    assert any(tuple(c) == INSIDE_RGB for c in _mesh_colours(page)), "the texture inside the roots is used"


def test_the_leak_check_sees_a_texture_inside_wider_roots(hostile, tmp_path):
    """Negative twin: with the secret's folder named a package root, the same check finds
    the texture's colour in the page (so the test above could fail)."""
    out = tmp_path / "wide.html"
    assert view_main(["--urdf", str(hostile["urdf"]), "--html", str(out),
                      "--package-dir", str(hostile["root"])]) == 0
    assert "its colour" in _leaks(out.read_text(), hostile["secret"].read_bytes())


def test_textures_outside_the_roots_through_a_run_log(hostile, tmp_path, capsys):
    """Someone else's run log naming the hostile URDF: viewing it embeds nothing outside."""
    robot = load_robot(hostile["urdf"])
    path = runlog.write(tmp_path / "theirs.json", step_prep(robot, steps=4))
    assert runlog.read(path).header["urdf"]["path"] == str(hostile["urdf"])
    out = tmp_path / "theirs.html"
    assert view_main([str(path), "--html", str(out)]) == 0
    assert "left out of the page" in capsys.readouterr().err
    assert not _leaks(out.read_text(), hostile["secret"].read_bytes())


@pytest.mark.parametrize("how", ["absolute", "escape"])
def test_a_mesh_outside_the_roots_is_refused(hostile, tmp_path, how):
    outside = hostile["root"] / "elsewhere"
    outside.mkdir(exist_ok=True)
    shutil.copy(hostile["urdf"].parent / "meshes" / "inside.dae", outside / "part.dae")
    name = str(outside / "part.dae") if how == "absolute" else "../elsewhere/part.dae"
    text = hostile["urdf"].read_text().replace('filename="meshes/inside.dae"', f'filename="{name}"')
    urdf = hostile["urdf"].parent / f"outside-{how}.urdf"
    urdf.write_text(text)
    shutil.copy(hostile["urdf"].with_suffix(".toml"), urdf.with_suffix(".toml"))
    out = tmp_path / "refused.html"
    with pytest.raises(ViewerError, match="outside its package roots") as info:
        view_main_raising(["--urdf", str(urdf), "--html", str(out)])
    assert name in str(info.value) and "--package-dir" in str(info.value)
    assert not out.exists()
    assert view_main(["--urdf", str(urdf), "--html", str(out), "--package-dir", str(outside)]) == 0


def view_main_raising(argv: list[str]) -> int:
    import argparse

    from redundo.viewer.command import add_view_arguments, view_command

    parser = argparse.ArgumentParser()
    add_view_arguments(parser)
    return view_command(parser.parse_args(argv))


# ------------------------------------------------------------------ the live server
def _handshake(port: int, host: str, origin: str | None, token: str | None) -> str:
    """The status line the server answers a WebSocket upgrade with."""
    query = f"/?token={token}" if token is not None else "/"
    lines = [f"GET {query} HTTP/1.1", f"Host: {host}", "Upgrade: websocket", "Connection: Upgrade",
             "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==", "Sec-WebSocket-Version: 13"]
    if origin is not None:
        lines.append(f"Origin: {origin}")
    with socket.create_connection(("127.0.0.1", port), timeout=20) as connection:
        connection.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        answer = connection.recv(4096).decode("latin-1")
    return answer.split("\r\n", 1)[0]


def _get(url: str, host: str | None = None) -> int:
    request = urllib.request.Request(url, headers={"Host": host} if host else {})
    try:
        with urllib.request.urlopen(request, timeout=20) as answer:
            return int(answer.status)
    except urllib.error.HTTPError as error:
        return int(error.code)


def test_live_server_refuses_a_dns_rebinding_page():
    with MeshcatServer(0) as server:
        port = int(re.search(r":(\d+)/", server.web_url).group(1))
        token = server.web_url.split("token=", 1)[1]
        own, evil = f"127.0.0.1:{port}", f"evil.example:{port}"
        assert "101" in _handshake(port, own, f"http://{own}", token), "the real handshake must work"
        assert "403" in _handshake(port, evil, f"http://{evil}", token), "DNS rebinding: foreign Host, Origin"
        assert "403" in _handshake(port, own, f"http://{evil}", token), "a foreign Origin"
        assert "403" in _handshake(port, own, "null", token), "an opaque Origin (a file page)"
        assert "403" in _handshake(port, own, f"http://{own}", None), "no token"
        assert "403" in _handshake(port, own, f"http://{own}", "x" + token), "a wrong token"
        assert _get(server.web_url) == 200
        assert _get(server.web_url, host=evil) == 403
        assert _get(f"http://{own}/static/") == 403
        assert _get(f"http://{own}/static/main.min.js") == 403


@pytest.mark.slow  # a browser session
def test_live_page_works_with_its_token_only(tmp_path):
    robot = load_robot()
    with chromium(tmp_path / "profile") as context, LiveViewer(robot, port=0, announce=False) as live:
        live.show_configuration(robot.neutral())
        page = context.new_page()
        bare = page.goto(live.url.split("?", 1)[0])
        assert bare is not None and bare.status == 403
        page.goto(live.url)
        page.wait_for_function("""() => {
            if (typeof viewer === 'undefined') return false;
            let node = viewer.scene_tree;
            for (const name of ["meshcat", "robot", "visuals"]) {
                node = node.children[name];
                if (node === undefined) return false;
            }
            return Object.keys(node.children).length > 0;
        }""", timeout=30000)
        page.close()
        assert not context.refused, context.refused


# ------------------------------------------------------------ values a page cannot hold
def test_a_run_log_value_beyond_float32_is_a_clear_error(tmp_path, capsys):
    robot = load_robot()
    log = step_prep(robot, steps=4)
    log.steps[2]["com"] = [1e300, 0.0, 0.3]
    path = runlog.write(tmp_path / "huge.json", log)
    out = tmp_path / "huge.html"
    assert view_main([str(path), "--html", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("redundo: error: run log step 2") and "1e+300" in err and "3.4e+38" in err, err
    assert "Traceback" not in err and not out.exists()


def test_a_rate_whose_animation_cannot_fit_is_a_clear_error(tmp_path, capsys):
    path = runlog.write(tmp_path / "run.json", step_prep(load_robot(), steps=4))
    out = tmp_path / "slow.html"
    assert view_main([str(path), "--html", str(out), "--rate", "1e-310"]) == 1
    err = capsys.readouterr().err
    assert "rate = 1e-310" in err and "valid: a rate >=" in err and "Traceback" not in err, err
    assert not out.exists()
