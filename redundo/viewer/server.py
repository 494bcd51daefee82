"""meshcat's server, bound to 127.0.0.1 only.

meshcat 0.3.2's ``ZMQWebSocketBridge`` binds its ZeroMQ socket to its ``host``
(127.0.0.1) but its web server (``tornado`` ``Application.listen(port)``) to every
interface, with no option to change that. :class:`LoopbackBridge` is that bridge with
its web application bound to 127.0.0.1: nothing of it listens on another address.

The server runs in its own process, started by :class:`MeshcatServer`::

    with MeshcatServer(port=7000) as server:      # ViewerError if the port is in use
        print(server.web_url)                      # http://127.0.0.1:7000/static/?token=...
        vis = meshcat.Visualizer(zmq_url=server.zmq_url)

It serves only its own page: a request whose ``Host`` is not ``127.0.0.1:<port>``, a
WebSocket whose ``Origin`` is not ``http://127.0.0.1:<port>`` (a DNS-rebinding page, any
other site), or a request without the per-run token of the printed URL (or the cookie
the page sets from it), is refused with 403 (:func:`_make_bridge`).

The process prints ``zmq_url=...`` and ``web_url=...`` once it listens, and stops on
SIGTERM, SIGINT, or when its standard input closes (so it never outlives the process
that started it). Run it alone with ``python -m redundo.viewer.server --port P``.
"""

from __future__ import annotations

import argparse
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import threading
import time
from types import TracebackType
from typing import IO, Any

from .. import signals
from .defaults import DEFAULT_PORT
from .errors import ViewerError

__all__ = ["LOOPBACK", "DEFAULT_PORT", "MeshcatServer", "check_port", "cookie_name", "TOKEN_PARAMETER",
           "main"]

LOOPBACK = "127.0.0.1"
WAIT_POLL = 0.5
"""[s] how often :meth:`MeshcatServer.wait` asks whether a swallowed Ctrl-C arrived."""
START_TIMEOUT = 60.0
"""[s] longest wait for the server process to report its URLs."""
EXIT_PORT_IN_USE = 3
EXIT_FAILED = 4


def check_port(port: object) -> int:
    """*port* as an int in [0, 65535] (0: any free port), or a ViewerError."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ViewerError(f"port = {port!r}: must be an integer in [0, 65535] (0: any free port)")
    return port


TOKEN_PARAMETER = "token"
"""the query parameter carrying the per-run token (``/static/?token=...``)."""


def cookie_name(port: int) -> str:
    """The cookie holding the token once the page is open (cookies ignore ports: one name per port)."""
    return f"redundo-token-{port}"


def _make_bridge(port: int, token: str) -> Any:
    """meshcat's bridge with its web server on 127.0.0.1:*port* (the ZeroMQ socket is
    on 127.0.0.1 too: meshcat binds it to the bridge's host), serving only its own page:

    - every request whose ``Host`` is not ``127.0.0.1:<port>`` (a DNS-rebinding page
      names its own host) is refused with 403;
    - a WebSocket whose ``Origin`` is not ``http://127.0.0.1:<port>`` is refused (403);
    - the page and the WebSocket need the per-run *token*: in the URL's query (the URL
      printed), or in the cookie the page sets when opened with it (``SameSite=Strict``,
      ``HttpOnly``), as Jupyter does.
    """
    import hmac

    import tornado.httpserver
    import tornado.netutil
    import tornado.web
    from meshcat.servers.zmqserver import (
        VIEWER_HTML,
        VIEWER_ROOT,
        StaticFileHandlerNoCache,
        WebSocketHandler,
        ZMQWebSocketBridge,
    )

    class LoopbackApplication(tornado.web.Application):
        """A tornado application whose ``listen`` binds 127.0.0.1 only."""

        bound_port = 0

        def listen(self, port: int, address: str | None = None,  # type: ignore[override]
                   **kwargs: Any) -> tornado.httpserver.HTTPServer:
            sockets = tornado.netutil.bind_sockets(port, address=LOOPBACK)
            server = tornado.httpserver.HTTPServer(self, **kwargs)
            server.add_sockets(sockets)
            self.bound_port = int(sockets[0].getsockname()[1])
            return server

    def guard(handler: Any) -> None:
        """Refuse (403) a request of a foreign host, or without the token."""
        host = f"{LOOPBACK}:{handler.application.bound_port}"
        if handler.request.host != host:
            raise tornado.web.HTTPError(403, f"Host {handler.request.host!r} is not {host!r}")
        given = handler.get_query_argument(TOKEN_PARAMETER, None)
        if given is None:
            given = handler.get_cookie(cookie_name(handler.application.bound_port))
        if given is None or not hmac.compare_digest(given, token):
            raise tornado.web.HTTPError(403, "missing or wrong token: open the URL redundo printed")

    class GuardedStatic(StaticFileHandlerNoCache):  # type: ignore[misc]
        def prepare(self) -> None:
            guard(self)
            if self.get_query_argument(TOKEN_PARAMETER, None) is not None:
                self.set_cookie(cookie_name(self.application.bound_port), token, path="/", httponly=True,
                                samesite="Strict")

    class GuardedWebSocket(WebSocketHandler):  # type: ignore[misc]
        def prepare(self) -> None:
            guard(self)

        def check_origin(self, origin: str) -> bool:
            return bool(origin == f"http://{LOOPBACK}:{self.application.bound_port}")

    class LoopbackBridge(ZMQWebSocketBridge):  # type: ignore[misc]
        def make_app(self) -> LoopbackApplication:
            return LoopbackApplication([
                (r"/static/(.*)", GuardedStatic, {"path": VIEWER_ROOT, "default_filename": VIEWER_HTML}),
                (r"/", GuardedWebSocket, {"bridge": self}),
            ])

    bridge = LoopbackBridge(host=LOOPBACK, port=port)
    bridge.fileserver_port = bridge.app.bound_port  # the real one when port = 0
    bridge.web_url = f"http://{LOOPBACK}:{bridge.fileserver_port}/static/?{TOKEN_PARAMETER}={token}"
    return bridge


def main(argv: list[str] | None = None) -> int:
    """Run the server until SIGTERM, SIGINT or the end of standard input."""
    parser = argparse.ArgumentParser(prog="python -m redundo.viewer.server",
                                     description="meshcat's server, bound to 127.0.0.1")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT,
                        help=f"web port on 127.0.0.1 (default {DEFAULT_PORT}; 0: any free port)")
    args = parser.parse_args(argv)
    import secrets

    try:
        bridge = _make_bridge(check_port(args.port), secrets.token_urlsafe(24))
    except OSError as exc:
        print(f"error: cannot listen on {LOOPBACK}:{args.port}: {exc}", file=sys.stderr, flush=True)
        return EXIT_PORT_IN_USE
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises ViewerError
        print(f"error: the meshcat server cannot start: {exc!r}", file=sys.stderr, flush=True)
        return EXIT_FAILED
    loop = bridge.ioloop

    def watch_stdin() -> None:
        try:
            sys.stdin.buffer.read()
        except (OSError, ValueError):
            pass
        loop.add_callback(loop.stop)

    for number in (signal.SIGTERM, signal.SIGINT):
        loop.asyncio_loop.add_signal_handler(number, loop.stop)
    threading.Thread(target=watch_stdin, daemon=True).start()
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    bridge.run()
    return 0


class MeshcatServer:
    """meshcat's server on 127.0.0.1:*port*, in a child process (see the module doc).

    *port* 0 takes any free port. :meth:`start` raises :class:`ViewerError` when the
    port is in use or the server does not start; :meth:`close` stops it.
    """

    def __init__(self, port: int = DEFAULT_PORT):
        self.port = check_port(port)
        self.process: subprocess.Popen[bytes] | None = None
        self.zmq_url = ""
        self.web_url = ""
        self._stderr: IO[bytes] | None = None

    @property
    def pid(self) -> int:
        if self.process is None:
            raise ViewerError("the meshcat server is not running")
        return self.process.pid

    def start(self) -> MeshcatServer:
        if self.process is not None:
            return self
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self._stderr = tempfile.TemporaryFile()
        self.process = subprocess.Popen(
            [sys.executable, "-u", "-m", "redundo.viewer.server", "--port", str(self.port)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, env=env,
            start_new_session=True)
        try:
            self._read_urls()
        except BaseException:
            self.close()
            raise
        return self

    def _read_urls(self) -> None:
        assert self.process is not None and self.process.stdout is not None
        stdout = self.process.stdout
        selector = selectors.DefaultSelector()
        selector.register(stdout, selectors.EVENT_READ)
        deadline = time.monotonic() + START_TIMEOUT
        buffer = b""
        urls: dict[str, str] = {}
        try:
            while "web_url" not in urls:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise ViewerError(f"the meshcat server did not start within {START_TIMEOUT:.0f} s"
                                      + self._error_text())
                if not selector.select(remaining):
                    continue
                chunk = os.read(stdout.fileno(), 4096)
                if not chunk:
                    self.process.wait()
                    self._raise_exited()
                buffer += chunk
                *lines, buffer = buffer.split(b"\n")
                for line in lines:
                    key, _, value = line.decode("utf-8", "replace").strip().partition("=")
                    if key in ("zmq_url", "web_url"):
                        urls[key] = value
        finally:
            selector.close()
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]

    def _error_text(self) -> str:
        if self._stderr is None:
            return ""
        self._stderr.seek(0)
        text = self._stderr.read().decode("utf-8", "replace").strip()
        return f": {text.splitlines()[-1]}" if text else ""

    def _raise_exited(self) -> None:
        assert self.process is not None
        code = self.process.returncode
        if code == EXIT_PORT_IN_USE:
            raise ViewerError(f"port {self.port} on {LOOPBACK} is in use (or not allowed)"
                              f"{self._error_text()}; choose another with --port, or 0 for any free port")
        raise ViewerError(f"the meshcat server exited with status {code}{self._error_text()}")

    def close(self) -> None:
        """Stop the server process and wait for it."""
        process, self.process = self.process, None
        if process is not None:
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
            for stream in (process.stdin, process.stdout):
                if stream is not None:
                    stream.close()
        if self._stderr is not None:
            self._stderr.close()
            self._stderr = None

    def wait(self) -> int:
        """Block until the server process ends (Ctrl-C raises KeyboardInterrupt here; so does a
        Ctrl-C whose KeyboardInterrupt a library swallowed before, within a command:
        :func:`redundo.signals.raise_if_received`, asked every :data:`WAIT_POLL` seconds)."""
        if self.process is None:
            raise ViewerError("the meshcat server is not running")
        while True:
            try:
                return self.process.wait(timeout=WAIT_POLL)
            except subprocess.TimeoutExpired:
                signals.raise_if_received()

    def __enter__(self) -> MeshcatServer:
        return self.start()

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()


if __name__ == "__main__":
    sys.exit(main())
