"""Loads the compiled core, ``motion_align._native``, with a message that says what to do."""

from __future__ import annotations

import sys

try:
    from .. import _native
except ImportError as exc:  # pragma: no cover - exercised only on a broken install
    raise ImportError(
        "motion_align: the compiled module motion_align._native could not be loaded "
        f"({exc}). It must be built for this Python ({sys.version.split()[0]}, "
        f"{sys.implementation.cache_tag}): run `make build` in the project, or install the "
        "add-on zip made for this Blender."
    ) from exc

__all__ = ["_native"]
