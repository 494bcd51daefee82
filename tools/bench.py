#!/usr/bin/env python3
"""redundo's on-line step against the floor and against Pink: see redundo/bench.py.

    python tools/bench.py [--quick] [--json bench.json]      (same as: redundo bench)
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from redundo.bench import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
