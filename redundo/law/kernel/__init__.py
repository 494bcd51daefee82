"""The arithmetic of one on-line step, compiled with numba: the path every run goes through.

The modules of this package are the compiled twins of the reference: :mod:`.task` and
:mod:`.frames` of :mod:`redundo.model.state`, one module per constraint family named like
its Python definition in :mod:`redundo.objective` (:mod:`.com`, :mod:`.chassis`,
:mod:`.joints`, :mod:`.incidence`, :mod:`.terrain`, :mod:`.tracking`, :mod:`.torque`), :mod:`.penalty` of
the penalty and the objective's sum, :mod:`.analysis` of :mod:`redundo.law.analysis`, and
:mod:`.step` (the entry points) of the pieces of a step. They read and write named records
(:mod:`.records`). tests/test_kernel.py holds each equal to its reference. The off-line
planner's passes run here too (:mod:`.planner`, on the law's analysis and rows, with the
kinematics of :mod:`.kinematics`, the Lie-group maps of :mod:`.lie` and the dJ/dq products of
:mod:`.hessian`; records in :mod:`.plan_records`), held equal to
:mod:`redundo.planner.problem` by tests/test_planner_compiled.py. So does the arithmetic around
the statics' force QP (:mod:`.statics`, the twin of :mod:`redundo.physics.direct`'s and
:mod:`redundo.physics.statics`' NumPy code, held equal to the qpsolvers path by
tests/test_statics_fast.py).

**Compilation.** Each function is compiled once per machine at its first call (about a
minute in all on a 2-core machine, one compilation per function and argument types, the
controller handing the kernel one array type for every configuration; ``python -m
redundo.law.kernel``, which compiles the statics in a second process beside the law, took
42 s from an empty cache) and cached in a folder of the user's cache
(``$REDUNDO_CACHE_DIR``, else ``$XDG_CACHE_HOME/redundo`` or ``~/.cache/redundo``) named
after a hash of this package's sources and numba's version, so that an edit of any kernel
module, or another numba, never loads a stale compilation. ``python -m redundo.law.kernel``
compiles everything ahead (the test and demo scripts do it after installing); otherwise the
first controller says so.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import numba

__all__ = ["CACHE_DIR", "is_compiled", "announce_first_use", "mark_compiled"]


def _cache_dir() -> Path:
    digest = hashlib.sha256(numba.__version__.encode())
    for source in sorted(Path(__file__).resolve().parent.glob("*.py")):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    root = os.environ.get("REDUNDO_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "redundo")
    return Path(root) / f"kernel-{digest.hexdigest()[:16]}"


CACHE_DIR = _cache_dir()
"""Where this kernel's compilations are cached."""
_READY = CACHE_DIR / "compiled"
_announced = False
_marked = False

_previous = numba.config.CACHE_DIR  # type: ignore[attr-defined]
numba.config.CACHE_DIR = str(CACHE_DIR)  # type: ignore[attr-defined]  # read by each njit(cache=True)
try:
    from . import plan_records, planner, records, statics, step  # noqa: E402,F401  (decorates every kernel function)
finally:
    numba.config.CACHE_DIR = _previous  # type: ignore[attr-defined]


def is_compiled() -> bool:
    """Whether this kernel was compiled (and cached) on this machine already."""
    return _READY.exists()


def announce_first_use() -> None:
    """Say on stderr, once per process, that the kernel is being compiled (first use)."""
    global _announced
    if not _announced and not is_compiled():
        _announced = True
        print("redundo: compiling the on-line law for this machine (once: about a minute on a 2-core "
              f"machine; cached in {CACHE_DIR})", file=sys.stderr, flush=True)


def mark_compiled() -> None:
    """Record that the kernel is compiled and cached (after a first step went through it);
    once per process (the controller calls it at every step: a file-system check each time
    cost about 2 us of a 20-40 us step)."""
    global _marked
    if _marked:
        return
    _marked = True
    if not _READY.exists():
        try:
            CACHE_DIR.mkdir(parents=True, exist_ok=True)
            _READY.touch()
        except OSError:  # a read-only cache: numba falls back to its own locations
            pass
