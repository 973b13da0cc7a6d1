"""The core's vocabulary the add-on's panel and operators are made from (core/options.py: the
options table, the methods' traits, the spelling of values in Blender), passed up the layers."""

from __future__ import annotations

from ..core.align import METHOD_TRAITS
from ..core.options import (
    BY_NAME,
    DEFAULTS,
    OPTIONS,
    blender_identifier,
    from_blender_identifier,
    parse_sync_points,
    with_performers,
)

__all__ = [
    "BY_NAME",
    "DEFAULTS",
    "METHOD_TRAITS",
    "OPTIONS",
    "blender_identifier",
    "from_blender_identifier",
    "parse_sync_points",
    "with_performers",
]
