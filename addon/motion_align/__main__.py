"""``python -m motion_align``: the command line (see motion_align.core.cli)."""

import sys

from .core.cli import main

sys.exit(main())
