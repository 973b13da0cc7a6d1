"""``python -m motion_align``: the command line (motion_align.cli)."""

import sys

from .cli import main

sys.exit(main())
