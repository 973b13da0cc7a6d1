"""motion_align: synchronise two motions in time.

Importable without Blender: ``import motion_align as ma`` gives the Python API
(``ma.load_bvh``, ``ma.align``, ``ma.Warp``, ``ma.consistency_check``, ...). Inside Blender the
same package is the add-on.
"""

from . import core
from .core import *  # noqa: F403  (the public API, listed in core.__all__)

__version__ = "0.1.0"

bl_info = {
    "name": "Motion Align",
    "author": "motion_align developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Motion Align",
    "description": "Synchronise two armatures' motions in time and retime the target's action",
    "category": "Animation",
}


def _classes() -> tuple:
    from .ui import operators, panels, properties

    return properties.classes + operators.classes + panels.classes


def register() -> None:
    """Registers the add-on's settings, operators and panel (Blender calls this)."""
    import bpy

    from .ui import operators, properties

    for cls in _classes():
        bpy.utils.register_class(cls)
    properties.register_properties()
    operators.register_hooks()


def unregister() -> None:
    """Unregisters everything register() added."""
    import bpy

    from .ui import operators, properties

    operators.unregister_hooks()
    properties.unregister_properties()
    for cls in reversed(_classes()):
        bpy.utils.unregister_class(cls)


__all__ = [*core.__all__, "__version__", "register", "unregister"]
