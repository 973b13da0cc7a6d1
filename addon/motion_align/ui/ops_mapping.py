"""The joint mapping across rigs: Detect (both armatures' bones mapped onto the body joints,
shown in the panel's list, where each bone can be changed), and a row taken out or put back."""

from __future__ import annotations

import bpy

from ..blender import mapping
from .common import Takes, reports_errors, show_mapping


class MOTIONALIGN_OT_map_joints(Takes, bpy.types.Operator):
    """Map both armatures' bones onto the canonical body joints and show the mapping in the
    panel, where each bone can be changed"""

    bl_idname = "motion_align.map_joints"
    bl_label = "Detect Mapping"
    bl_options = {"REGISTER", "UNDO"}

    @reports_errors
    def execute(self, context):
        reference, target = self.armatures(context)
        rows = mapping.detect_mapping(context.scene, self.take_pair(context))
        show_mapping(context.scene.motion_align, rows, reference, target)
        both = sum(1 for r in rows if r.reference and r.target)
        self.report(
            {"INFO"}, f"{both} body joints mapped on both '{reference.name}' and '{target.name}'"
        )
        return {"FINISHED"}


class MOTIONALIGN_OT_joint_map_remove(bpy.types.Operator):
    """Take the active row out of the mapping (that body joint is not aligned; + restores it)"""

    bl_idname = "motion_align.joint_map_remove"
    bl_label = "Remove Mapping Row"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        s = context.scene.motion_align
        return 0 <= s.joint_map_index < len(s.joint_map) and not (
            s.joint_map[s.joint_map_index].removed
        )

    def execute(self, context):
        s = context.scene.motion_align
        s.joint_map[s.joint_map_index].removed = True
        return {"FINISHED"}


class MOTIONALIGN_OT_joint_map_restore(bpy.types.Operator):
    """Put the active row back into the mapping, with its bones"""

    bl_idname = "motion_align.joint_map_restore"
    bl_label = "Restore Mapping Row"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        s = context.scene.motion_align
        return 0 <= s.joint_map_index < len(s.joint_map) and s.joint_map[s.joint_map_index].removed

    def execute(self, context):
        s = context.scene.motion_align
        s.joint_map[s.joint_map_index].removed = False
        return {"FINISHED"}


classes = (
    MOTIONALIGN_OT_map_joints,
    MOTIONALIGN_OT_joint_map_remove,
    MOTIONALIGN_OT_joint_map_restore,
)
