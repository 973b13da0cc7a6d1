"""Run from outside the project by `make test-pip`: the package that `pip install ".[c3d]"`
installed imports from site-packages, with its own compiled module and its type stub, and aligns
a motion with a warped copy of itself; the c3d extra reads a C3D file (argv[1]); the console
script runs. Exits 1 with a message otherwise."""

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
assert os.path.isfile(os.path.join(here, "_native.pyi")), "the type stub is not installed"
if len(sys.argv) > 1:  # the c3d extra: ezc3d installed with the package
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        markers = ma.load_c3d(sys.argv[1])
    assert markers.frames > 100 and markers.events, "the C3D file did not read"
script = shutil.which("motion-align", path=os.path.dirname(sys.executable))
help_text = subprocess.run([script, "--help"], capture_output=True, text=True, check=True).stdout
assert "align" in help_text
print(f"installed package OK: {here} ({os.path.basename(native)}), L1 error {error:.3f} %")
