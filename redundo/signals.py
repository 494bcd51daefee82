"""Stopping a command gracefully: SIGTERM as Ctrl-C, exit status 130, one line.

A command run through :func:`run` (the ``redundo`` command's ``main`` runs every
sub-command so) stops on SIGTERM as it stops on SIGINT (Ctrl-C): the signal raises
:class:`KeyboardInterrupt` in the main thread at the next Python instruction, so that
every output being written is abandoned whole (:mod:`redundo.io.atomic` removes its
temporary file), a sweep stops its workers and folds the rows it finished into its table,
a plan keeps the best point so far. The command then exits with status
:data:`EXIT_INTERRUPTED` (128 + SIGINT, as a shell reports Ctrl-C) and one line on stderr:
``redundo: interrupted`` or, when the command kept something, ``redundo: interrupted: ``
and what it kept and how to go on (:class:`Interrupted`'s message). SIGKILL cannot be
caught: what it leaves is what :mod:`redundo.io.atomic` and the sweep's journal guarantee
(no partial output; the rows finished, for ``--resume``).

Each SIGINT or SIGTERM raises KeyboardInterrupt: a second one while the first is being
handled abandons what the stop was writing (whole or not at all: the output stays as it
was; a sweep's rows stay in its journal). The ``redundo`` command's ``main`` is
:func:`guarded`: a signal while it builds its parser is held back and delivered when the
sub-command starts, so that it is neither lost nor a traceback. A signal that arrives while
Python code runs inside a C callback (numba loading compiled code: :data:`CALLBACK_MODULES`),
where the exception would be dropped, is delivered again a moment later.
"""

from __future__ import annotations

import contextlib
import functools
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any

from .errors import RedundoError

__all__ = ["Interrupted", "EXIT_INTERRUPTED", "graceful", "guarded", "run", "received",
           "raise_if_received"]

EXIT_INTERRUPTED = 130
"""the exit status of an interrupted command (128 + SIGINT)."""

_received: list[int] = []
"""the signals received while :func:`graceful` was in force (for code that must tell an
interruption from a failure it causes, e.g. a worker process killed by the same signal);
forgotten when the outermost :func:`graceful` ends."""

_depth = [0]
"""the :func:`graceful` blocks entered and not yet left (main thread)."""


class Interrupted(RedundoError):
    """A command stopped by SIGINT or SIGTERM that kept what it had finished: the message says
    what was kept and how to go on (``--resume``)."""


def received() -> bool:
    """Whether SIGINT or SIGTERM arrived since :func:`graceful` was entered (a command that
    finishes its work with this true had its KeyboardInterrupt swallowed somewhere, in a
    library's ``__del__`` or C callback: ``simulate`` then abandons its run whole, a plan
    stops). Always False outside :func:`graceful`: a signal of an earlier command in the same
    process does not stop library code called since."""
    return _depth[0] > 0 and bool(_received)


def raise_if_received() -> None:
    """Raise KeyboardInterrupt if :func:`received`: a command's backstop for a Ctrl-C whose
    KeyboardInterrupt a library swallowed (the work then stops as if it had been raised)."""
    if received():
        raise KeyboardInterrupt


CALLBACK_MODULES: tuple[str, ...] = ("llvmlite.",)
"""Modules whose Python code runs inside C callbacks (ctypes), where an exception raised is
printed ("Exception ignored on calling ctypes callback function") and dropped: llvmlite's
object-cache hooks, which run whenever numba loads compiled code from its cache (a run's
first call of each compiled function). A signal that arrives there is delivered again
:data:`RETRY` seconds later (by SIGALRM, which :func:`graceful` takes while SIGALRM is unused;
no thread is started in a handler), until it lands outside them. Raised inside, a Ctrl-C was
lost, and ``simulate --live`` went on to serve its run (found under load: 3 SIGINTs of 20 sent
as a run started)."""

RETRY = 0.02
"""[s] the wait before a signal that arrived inside a C callback is delivered again."""

_retry: list[int] = []
"""the signals that arrived inside a C callback, to deliver again (:func:`_alarm`)."""


def _in_callback(frame: FrameType | None) -> bool:
    """Whether *frame* or one of its callers is code of :data:`CALLBACK_MODULES`."""
    while frame is not None:
        if str(frame.f_globals.get("__name__", "")).startswith(CALLBACK_MODULES):
            return True
        frame = frame.f_back
    return False


def _stop(signum: int, frame: FrameType | None) -> None:
    _received.append(signum)  # received() says so at once, even if the raise below is swallowed
    if _in_callback(frame) and signal.getsignal(signal.SIGALRM) is _alarm:
        _retry.append(signum)  # raised here it would be dropped: delivered again in a moment
        signal.setitimer(signal.ITIMER_REAL, RETRY)
        return
    raise KeyboardInterrupt


def _alarm(signum: int, frame: FrameType | None) -> None:
    """SIGALRM within :func:`graceful`: the signal that arrived inside a C callback, again."""
    if _retry:
        _stop(_retry.pop(), frame)


_deferred: list[list[int]] = []
"""while :func:`guarded` holds signals back: the signals that arrived."""


def _defer(signum: int, frame: FrameType | None) -> None:
    if not _deferred:  # no longer held back
        _stop(signum, frame)
    _received.append(signum)
    _deferred[-1].append(signum)


_OURS = (_stop, _defer, signal.default_int_handler)
"""the SIGINT handlers :func:`graceful` replaces (another is a caller's own: kept)."""


def _install(handler: Callable[[int, FrameType | None], None]) -> dict[int, Any]:
    """*handler* for SIGTERM and (unless a caller set its own) SIGINT; the previous handlers."""
    previous: dict[int, Any] = {n: signal.getsignal(n) for n in (signal.SIGTERM, signal.SIGINT)}
    signal.signal(signal.SIGTERM, handler)
    if previous[signal.SIGINT] in _OURS:
        signal.signal(signal.SIGINT, handler)
    return previous


def _release() -> None:
    """Stop holding signals back (:func:`guarded`); one that arrived meanwhile raises here."""
    if not _deferred or threading.current_thread() is not threading.main_thread():
        return
    arrived = _deferred.pop()
    _install(_stop)
    if arrived:
        raise KeyboardInterrupt


@contextlib.contextmanager
def graceful() -> Iterator[None]:
    """Within: SIGTERM raises KeyboardInterrupt as SIGINT does (main thread only; elsewhere
    nothing is changed). The previous handlers are restored on exit."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if not _deferred:
        _received.clear()
    previous = _install(_defer if _deferred else _stop)
    if signal.getsignal(signal.SIGALRM) == signal.SIG_DFL:  # unused: the retries' timer (_stop)
        previous[signal.SIGALRM] = signal.SIG_DFL
        signal.signal(signal.SIGALRM, _alarm)
    _depth[0] += 1
    try:
        yield
    finally:
        _depth[0] -= 1
        if _depth[0] == 0:
            _received.clear()
        pending = []
        if signal.SIGALRM in previous:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            pending, _retry[:] = list(_retry), []
        for number, handler in previous.items():
            signal.signal(number, handler)
        if pending:  # a signal not delivered yet: now, as the previous handlers take it
            signal.raise_signal(pending[0])


def guarded(main: Callable[..., int]) -> Callable[..., int]:
    """*main* (a command's entry point) within :func:`graceful`, SIGINT and SIGTERM held back
    until :func:`run` starts the sub-command (or *main* ends): a signal while *main* builds
    its parser (importing the viewer, trimesh, scipy) is delivered then, and not lost in an
    import that catches BaseException (trimesh's import of scipy does). Interrupted, one line
    and :data:`EXIT_INTERRUPTED`."""
    @functools.wraps(main)
    def entry(*args: Any, **kwargs: Any) -> int:
        main_thread = threading.current_thread() is threading.main_thread()
        if main_thread:
            _received.clear()
            _deferred.append([])
        try:
            with graceful():
                try:
                    return main(*args, **kwargs)
                finally:
                    _release()
        except KeyboardInterrupt:
            print("redundo: interrupted", file=sys.stderr)
        finally:
            if main_thread:
                _deferred.clear()
        sys.stderr.flush()
        return EXIT_INTERRUPTED
    return entry


def run(handler: Callable[[Any], int], args: Any) -> int:
    """``handler(args)``'s exit status, within :func:`graceful`; interrupted, one line on
    stderr and :data:`EXIT_INTERRUPTED`."""
    try:
        _release()  # the signals guarded held back, if any: one that arrived raises here
        with graceful():
            return int(handler(args))
    except Interrupted as exc:
        print(f"redundo: interrupted: {exc}", file=sys.stderr)
    except KeyboardInterrupt:
        print("redundo: interrupted", file=sys.stderr)
    sys.stderr.flush()
    return EXIT_INTERRUPTED
