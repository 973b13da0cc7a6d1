"""motion_align: synchronise two motions in time.

Importable without Blender: ``import motion_align as ma`` gives the Python API
(``ma.load_bvh``, ``ma.align``, ``ma.Warp``, ``ma.consistency_check``, ...). Inside Blender the
same package is the add-on.
"""

from .core import (
    COMBINES,
    DEFAULT_OPTIONS,
    METHODS,
    ConsistencyResult,
    ConsistencyRun,
    Motion,
    Warp,
    align,
    consistency_check,
    l1_error,
    load_bvh,
    random_warp,
    reparameterize,
    save_retimed_bvh,
)

__version__ = "0.1.0"

__all__ = [
    "COMBINES",
    "DEFAULT_OPTIONS",
    "METHODS",
    "ConsistencyResult",
    "ConsistencyRun",
    "Motion",
    "Warp",
    "__version__",
    "align",
    "consistency_check",
    "l1_error",
    "load_bvh",
    "random_warp",
    "reparameterize",
    "save_retimed_bvh",
]
