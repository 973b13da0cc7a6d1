"""The sidebar panel: View3D > Sidebar (N) > Motion Align."""

from __future__ import annotations

import bpy

from ..blender.jobs import action_range, original_action
from ..blender.plot import IMAGE_NAME

PER_JOINT_METHODS = {"srvt_r3", "srvt_s2", "moving_frames"}


def _range_label(obj) -> str:
    """The action that Align reads (the original one after an earlier align) and its range."""
    if obj is None or obj.animation_data is None or obj.animation_data.action is None:
        return "no action"
    start, end = action_range(original_action(obj)[0])
    return f"frames {start}-{end}"


class MOTIONALIGN_PT_main(bpy.types.Panel):
    """Align two armatures in time"""

    bl_label = "Motion Align"
    bl_idname = "MOTIONALIGN_PT_main"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Motion Align"

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        col = layout.column(align=True)
        col.prop(s, "reference")
        col.prop(s, "target")

        box = layout.box()
        box.prop(s, "use_custom_ranges")
        if s.use_custom_ranges:
            row = box.row(align=True)
            row.prop(s, "reference_start", text="Ref")
            row.prop(s, "reference_end", text="")
            row = box.row(align=True)
            row.prop(s, "target_start", text="Tgt")
            row.prop(s, "target_end", text="")
        else:
            box.label(text=f"Reference: {_range_label(s.reference)}")
            box.label(text=f"Target: {_range_label(s.target)}")

        col = layout.column()
        col.prop(s, "method")
        row = col.row(align=True)
        row.prop(s, "anchored")
        sub = row.row()
        sub.enabled = s.anchored
        sub.prop(s, "tolerance")
        col.prop(s, "joints_mode")
        col.prop(s, "keyframe_joints")
        if s.method in PER_JOINT_METHODS:
            col.prop(s, "combine")
        col.prop(s, "retime_mode")

        row = layout.row(align=True)
        row.scale_y = 1.4
        row.operator("motion_align.align", icon="PLAY")
        row = layout.row(align=True)
        row.operator("motion_align.consistency_check", icon="CHECKMARK")
        row.operator("motion_align.revert", icon="LOOP_BACK")
        row = layout.row()
        row.prop(s, "seed")

        if s.check_text:
            layout.label(text=s.check_text, icon="INFO")
        if s.has_result:
            box = layout.box()
            box.label(text=f"Method: {s.result_method}")
            box.label(text=f"Frames: {s.result_frames}")
            box.label(text=f"Joints: {s.result_joints}   Time: {1e3 * s.result_seconds:.0f} ms")
            box.label(text=f"Energy: {s.result_energy:.4g}")
            image = bpy.data.images.get(IMAGE_NAME)
            if image is not None and image.preview is not None:
                box.template_icon(icon_value=image.preview.icon_id, scale=8.0)
                box.label(text="x: reference, y: target frames")
                box.label(text="blue: warp, grey: unchanged")
                box.label(text="red: keyframes")


classes = (MOTIONALIGN_PT_main,)
