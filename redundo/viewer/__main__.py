"""``python -m redundo.viewer``: the ``redundo view`` command alone."""

import sys

from .command import main

sys.exit(main())
