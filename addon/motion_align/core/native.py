"""Loads the compiled core, ``motion_align._native``, with a message that says what to do."""

from __future__ import annotations

import os
import sys
import sysconfig

try:
    from .. import _native
except ImportError as exc:  # exercised only on a broken or mismatched install
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    built = sorted(f for f in os.listdir(here) if f.startswith("_native"))
    wanted = "_native" + (sysconfig.get_config_var("EXT_SUFFIX") or ".so")
    found = ", ".join(built) if built else "no compiled module at all"
    raise ImportError(
        f"motion_align: the compiled module could not be loaded ({exc}). This Python is "
        f"{sys.version.split()[0]} and needs {wanted}; the add-on folder has {found}. Build it "
        "for this Python with `make build` (PYTHON=<this python>) in the project, or install "
        "the add-on zip made for this Blender version."
    ) from exc

__all__ = ["_native"]
