"""Operators (``motion_align.*``), by topic: align (ops_align), sync points (ops_sync), the
joint mapping (ops_mapping), takes and results (ops_takes), the group's common timing
(ops_group), motion transfer (ops_transfer). Each reads the panel's settings
(``scene.motion_align``, the one home of every alignment setting) and takes as properties only
what a script names: the takes, frame ranges, sync points. All are callable headlessly, e.g.
``bpy.ops.motion_align.align(reference="Ref", target="Tgt")``; here: the classes to register,
and the menu entries.
"""

from __future__ import annotations

import bpy

from ..blender import curves
from . import common, ops_align, ops_group, ops_mapping, ops_sync, ops_takes, ops_transfer

classes = (
    *common.classes,
    *ops_takes.classes[:1],  # Import Take first, as in the menus
    *ops_align.classes[:2],
    *ops_group.classes,
    *ops_sync.classes,
    *ops_align.classes[2:],
    *ops_takes.classes[1:],
    *ops_mapping.classes,
    *ops_transfer.classes,
)

#: The operators Object > Animation lists (so that F3 search finds them).
MENU_OPERATORS = (
    "motion_align.import_take",
    "motion_align.transfer",
    "motion_align.align",
    "motion_align.align_selected",
    "motion_align.align_common",
    "motion_align.add_sync_point",
    "motion_align.adjust",
    "motion_align.find_in_target",
    "motion_align.apply_warp",
    "motion_align.toggle_original",
    "motion_align.simplify_time_curve",
    "motion_align.revert",
    "motion_align.consistency_check",
    "motion_align.reparameterize",
    "motion_align.save_warp",
)


def draw_menu(self, _context) -> None:
    """Object > Animation: the Motion Align operators."""
    layout = self.layout
    layout.separator()
    for idname in MENU_OPERATORS:
        label = getattr(bpy.types, _op_class(idname)).bl_label
        layout.operator(idname, text=f"Motion Align: {label}")


def _op_class(idname: str) -> str:
    module, name = idname.split(".")
    return f"{module.upper()}_OT_{name}"


def draw_import_menu(self, _context) -> None:
    """File > Import: Motion Align's take import."""
    self.layout.operator("motion_align.import_take", text="Motion Align Take (.bvh, .c3d)")


def register_hooks() -> None:
    """The menu entries, and the handler that redraws the plot of an edited time curve."""
    bpy.types.VIEW3D_MT_object_animation.append(draw_menu)
    bpy.types.TOPBAR_MT_file_import.append(draw_import_menu)
    curves.register_handlers()


def unregister_hooks() -> None:
    curves.unregister_handlers()
    bpy.types.TOPBAR_MT_file_import.remove(draw_import_menu)
    bpy.types.VIEW3D_MT_object_animation.remove(draw_menu)
