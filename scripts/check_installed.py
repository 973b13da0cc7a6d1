"""Run from outside the project by `make test-pip`: the package that `pip install .` installed
imports from site-packages, with its own compiled module, and aligns a motion with a warped copy
of itself; the console script runs. Exits 1 with a message otherwise."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np

import motion_align as ma

here = os.path.dirname(ma.__file__)
assert "site-packages" in here, f"motion_align imported from {here}, not the installed copy"
native = ma.core.native._native.__file__
assert os.path.dirname(native) == here, native
rng = np.random.default_rng(0)
motion = ma.Motion(np.cumsum(rng.normal(size=(120, 4, 3)), axis=0))
psi = ma.random_warp(120, 120, seed=1)
error = ma.l1_error(ma.align(motion, ma.reparameterize(motion, psi)), psi.inverse())
if not error < 1.0:
    sys.exit(f"check_installed: the installed package aligns with {error:.2f} % error")
script = shutil.which("motion-align", path=os.path.dirname(sys.executable))
help_text = subprocess.run([script, "--help"], capture_output=True, text=True, check=True).stdout
assert "align" in help_text
print(f"installed package OK: {here} ({os.path.basename(native)}), L1 error {error:.3f} %")
