#!/usr/bin/env bash
# The README's second quick-start command: install what the tests need into .venv and run the
# whole suite (lint, types, the documentation built with warnings as errors, the tests).
# .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e ".[test,bench,docs,table]"
# Byte-compile the environment once (with PYTHONDONTWRITEBYTECODE set, as on some CI
# machines, every process would otherwise recompile pinocchio's and numba's Python), then
# compile and cache the on-line law's kernel, so that the first run does not pay for it.
.venv/bin/python -m compileall -q -j 0 .venv/lib > /dev/null
.venv/bin/python -m redundo.law.kernel
# The viewer's browser test drives Debian's chromium through playwright (which downloads no
# browser): install it with apt when it is missing (as root, e.g. on CI).
if [ ! -x /usr/bin/chromium ]; then
    DEBIAN_FRONTEND=noninteractive apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium
fi
.venv/bin/ruff check redundo tools tests examples
.venv/bin/mypy redundo
# The documentation, rebuilt whole (-E: an incremental build would not repeat the warnings of
# pages it did not reread): a warning (a broken reference, a docstring autodoc cannot read) fails.
.venv/bin/sphinx-build -E -W --keep-going -q -b html docs build/docs
# The tests on every core (pytest-xdist; -n auto: one worker a core, two on CI's machine), each
# test file whole on one worker (--dist loadfile): a file's module-scoped runs are made once and
# its tests keep their order. A later -n or --dist in "$@" wins (bash tools/test.sh -n 0: one process).
.venv/bin/python -m pytest -n auto --dist loadfile "$@"
