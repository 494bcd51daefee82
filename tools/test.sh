#!/usr/bin/env bash
# The README's second quick-start command: install what the tests need into .venv
# and run the whole suite (lint, types, tests). .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e ".[test]"
.venv/bin/ruff check redundo tools tests
.venv/bin/mypy redundo
.venv/bin/python -m pytest "$@"
