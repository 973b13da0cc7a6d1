"""The sidebar panel: View3D > Sidebar (N) > Motion Align."""

from __future__ import annotations

import bpy

from ..blender.actions import action_range, original_action
from ..blender.plot import IMAGE_NAME

PER_JOINT_METHODS = {"srvt_r3", "srvt_s2", "moving_frames"}


def _range_label(obj) -> str:
    """The action that Align reads (the original one after an earlier align) and its range."""
    if obj is None or obj.animation_data is None or obj.animation_data.action is None:
        return "no action"
    start, end = action_range(original_action(obj)[0])
    return f"frames {start}-{end}"


class MOTIONALIGN_UL_joint_map(bpy.types.UIList):
    """Rows of the joint mapping: canonical joint, reference bone, target bone (the active row is
    edited below the list)."""

    bl_idname = "MOTIONALIGN_UL_joint_map"

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname):
        split = layout.split(factor=0.32, align=True)
        split.label(text=item.canonical)
        split = split.split(factor=0.5, align=True)
        split.label(text=item.reference_bone or "-")
        split.label(text=item.target_bone or "-")


def _bone_field(layout, item, prop: str, obj, text: str) -> None:
    if obj is not None and obj.type == "ARMATURE":
        layout.prop_search(item, prop, obj.data, "bones", text=text)
    else:
        layout.prop(item, prop, text=text)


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
        col.prop(s, "match")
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

        box = layout.box()
        row = box.row()
        row.label(text="Joint mapping", icon="ARMATURE_DATA")
        row.operator("motion_align.map_joints", text="Detect", icon="VIEWZOOM")
        if len(s.joint_map):
            box.prop(s, "use_joint_map")
            header = box.row().split(factor=0.3)
            header.label(text="joint")
            header.label(text="reference")
            header.label(text="target")
            box.template_list(
                "MOTIONALIGN_UL_joint_map", "", s, "joint_map", s, "joint_map_index", rows=6
            )
            if 0 <= s.joint_map_index < len(s.joint_map):
                item = s.joint_map[s.joint_map_index]
                col = box.column(align=True)
                col.label(text=f"{item.canonical} (found by {item.source or 'you'})")
                _bone_field(col, item, "reference_bone", s.reference, "Reference")
                _bone_field(col, item, "target_bone", s.target, "Target")
        else:
            box.label(text="Other rigs map onto body joints: Detect shows how")

        if s.check_text:
            layout.label(text=s.check_text, icon="INFO")
        if s.has_result:
            box = layout.box()
            box.label(text=f"Method: {s.result_method}")
            box.label(text=f"Frames: {s.result_frames}")
            joints = f"Joints: {s.result_joints}"
            if s.result_match == "canonical":
                joints += " (body joints)"
            box.label(text=f"{joints}   Time: {1e3 * s.result_seconds:.0f} ms")
            box.label(text=f"Energy: {s.result_energy:.4g}")
            image = bpy.data.images.get(IMAGE_NAME)
            if image is not None and image.preview is not None:
                box.template_icon(icon_value=image.preview.icon_id, scale=8.0)
                box.label(text="x: reference, y: target frames")
                box.label(text="blue: warp, grey: unchanged")
                box.label(text="red: keyframes")


classes = (MOTIONALIGN_UL_joint_map, MOTIONALIGN_PT_main)
