"""Runs pytest inside Blender:

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/run_in_blender.py \\
        -- [pytest arguments]

Blender's own Python runs the tests (Debian's Blender uses the system Python 3.11, with Debian's
python3-pytest and python3-numpy). The exit status is pytest's.
"""

import os
import sys

import pytest

args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
here = os.path.dirname(os.path.abspath(__file__))
code = pytest.main(["-p", "no:cacheprovider", "--rootdir", here, *(args or [here])])
sys.exit(int(code))
