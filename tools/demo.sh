#!/usr/bin/env bash
# The README's first quick-start command: set up a virtual environment in .venv,
# install redundo into it, and run the paper's first simulation (step-prep) with its
# run log, summary table and figure under out/.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e .
mkdir -p out
.venv/bin/redundo simulate step-prep --out out/step-prep.json --plot out/step-prep.png
