"""Takes and results: Import Take, the before/after toggle, Revert (of the target, of one take of
a batch), Save Warp, Apply Warp to other objects, Simplify Time Curve, Reparameterize (test
material)."""

from __future__ import annotations

import os

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    StringProperty,
)
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..blender import actions, curves, import_take, retiming
from .align_settings import KEY_RETIME_ITEMS, RETIME_ITEMS
from .common import (
    Target,
    names,
    object_named,
    panel_target_has_result,
    panel_target_has_time_curve,
    reports_errors,
)


class MOTIONALIGN_OT_apply_warp(Target, bpy.types.Operator):
    """Retime the other selected objects (props, cameras, shape keys) through the target's last
    warp, so they stay in sync with it"""

    bl_idname = "motion_align.apply_warp"
    bl_label = "Apply Warp to Selected"
    bl_options = {"REGISTER", "UNDO"}

    objects: StringProperty(
        name="Objects", description="Comma-separated objects (empty: the selected ones)"
    )
    retime_mode: EnumProperty(
        name="Retime", items=RETIME_ITEMS, default="AUTO",
        description="How they are retimed (Automatic: their keys moved, as hand keys)",
    )  # fmt: skip

    @classmethod
    def poll(cls, context):
        return panel_target_has_result(context)

    @reports_errors
    def execute(self, context):
        target = self.target_armature(context)
        if self.objects:
            objects = [object_named(n, None) for n in names(self.objects)]
        else:
            objects = list(context.selected_objects)
        for line in retiming.apply_warp(target, objects, self.retime_mode):
            self.report({"INFO"}, line)
        return {"FINISHED"}


class MOTIONALIGN_OT_toggle_original(Target, bpy.types.Operator):
    """Play the target's original take instead of its aligned one, or back (keeps both)"""

    bl_idname = "motion_align.toggle_original"
    bl_label = "Original"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return panel_target_has_result(context)

    @reports_errors
    def execute(self, context):
        target = self.target_armature(context)
        original = actions.toggle_original(target)
        for follower in actions.followers(target):
            if actions.showing_original(follower) != original:
                actions.toggle_original(follower)
        shown = "the original take" if original else "the aligned take"
        self.report({"INFO"}, f"'{target.name}' plays {shown}")
        return {"FINISHED"}


class MOTIONALIGN_OT_save_warp(Target, ExportHelper, bpy.types.Operator):
    """Save the target's last warp as JSON (the command line and Reparameterize read it)"""

    bl_idname = "motion_align.save_warp"
    bl_label = "Save Warp"
    bl_options = {"REGISTER"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})

    @classmethod
    def poll(cls, context):
        return panel_target_has_result(context)

    def invoke(self, context, event):
        target = object_named(self.target, context.scene.motion_align.target)
        if not self.filepath and target is not None:
            self.filepath = bpy.path.clean_name(target.name) + "_warp.json"
        return ExportHelper.invoke(self, context, event)

    @reports_errors
    def execute(self, context):
        target = self.target_armature(context)
        warp = actions.result_warp(target)  # the time curve as edited, in that mode
        warp.save(bpy.path.abspath(self.filepath))
        self.report({"INFO"}, f"saved the warp of '{target.name}' to {self.filepath}")
        return {"FINISHED"}


class MOTIONALIGN_OT_import_take(ImportHelper, bpy.types.Operator):
    """Import BVH takes as new actions on the selected armature (bones by name, or through the
    body joints onto another rig), or on a new armature; C3D marker takes as animated empties;
    earlier takes are kept"""

    bl_idname = "motion_align.import_take"
    bl_label = "Import Take"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh;*.c3d", options={"HIDDEN"})
    files: CollectionProperty(type=bpy.types.OperatorFileListElement, options={"HIDDEN"})
    directory: StringProperty(subtype="DIR_PATH", options={"HIDDEN"})
    armature: StringProperty(
        name="Armature",
        description="The armature the takes go onto (empty: the active armature, else a new one)",
    )
    new_armature: BoolProperty(
        name="New Armature", default=False,
        description="Build a new armature from the first file instead (the others go onto it)",
    )  # fmt: skip
    real_time: BoolProperty(
        name="Real Time", default=False,
        description="Key the take at its own frame rate on the scene's timeline (else one key "
        "per frame of the file, as Blender's importer does)",
    )  # fmt: skip
    match: EnumProperty(
        name="Match",
        items=[
            ("AUTO", "Automatic", "By bone name when the rig has the take's joints, else through "
             "the body joints"),
            ("NAMES", "Bone Names", "Bones named as the take's joints"),
            ("CANONICAL", "Body Joints", "Both mapped onto 21 body joints: another rig"),
        ],
        default="AUTO",
        description="How the take's joints find the rig's bones",
    )  # fmt: skip

    def _paths(self) -> list[str]:
        if self.files and self.directory and any(f.name for f in self.files):
            return [os.path.join(self.directory, f.name) for f in self.files if f.name]
        return [self.filepath] if self.filepath else []

    @reports_errors
    def execute(self, context):
        paths = [bpy.path.abspath(p) for p in self._paths()]
        if not paths:
            raise ValueError("choose one or more BVH files")
        target = None
        if not self.new_armature:
            target = object_named(self.armature, None)
            active = context.view_layer.objects.active
            if target is None and active is not None and active.type == "ARMATURE":
                target = active
        lines = []
        for path in paths:
            done = import_take.import_take(
                context.scene, path, target, self.match.lower(), self.real_time
            )
            target = bpy.data.objects[done.armature]  # later files onto the same rig
            lines.append(done.summary())
        for line in lines:
            self.report({"INFO"}, line)
        if len(lines) > 1:
            self.report({"INFO"}, f"imported {len(lines)} takes onto '{target.name}'")
        return {"FINISHED"}


class MOTIONALIGN_OT_simplify_time_curve(Target, bpy.types.Operator):
    """Leave a few keys on the target's time curve (within a tolerance of its warp), so that its
    timing can be edited by dragging them in the Graph Editor"""

    bl_idname = "motion_align.simplify_time_curve"
    bl_label = "Simplify Time Curve"
    bl_options = {"REGISTER", "UNDO"}

    tolerance: FloatProperty(
        name="Tolerance", default=0.25, min=0.01, max=10.0,
        description="Largest distance of the curve from the warp, in frames",
    )  # fmt: skip

    @classmethod
    def poll(cls, context):
        return panel_target_has_time_curve(context)

    @reports_errors
    def execute(self, context):
        target = self.target_armature(context)
        self.report({"INFO"}, curves.simplify(target, self.tolerance))
        return {"FINISHED"}


class MOTIONALIGN_OT_revert_batch_take(bpy.types.Operator):
    """Revert one take of the last batch: the armature plays its original again if it played
    this take's result, else only this result is deleted"""

    bl_idname = "motion_align.revert_batch_take"
    bl_label = "Revert Take"
    bl_options = {"REGISTER", "UNDO"}

    index: IntProperty(name="Row", default=-1, description="-1: the active row of the list")

    @classmethod
    def poll(cls, context):
        return len(context.scene.motion_align.batch_results) > 0

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        index = self.index if self.index >= 0 else s.batch_index
        if not 0 <= index < len(s.batch_results):
            raise ValueError("choose a take of the batch list")
        row = s.batch_results[index]
        line = retiming.revert_take(row.target, row.take, row.result, context.scene)
        self.report({"INFO"}, line)
        s.batch_results.remove(index)
        s.batch_index = min(index, len(s.batch_results) - 1)
        return {"FINISHED"}


class MOTIONALIGN_OT_reparameterize(bpy.types.Operator):
    """Play an armature's action through a seeded random warp, or a saved one (test material)"""

    bl_idname = "motion_align.reparameterize"
    bl_label = "Reparameterize"
    bl_options = {"REGISTER", "UNDO"}

    object: StringProperty(name="Armature", description="Object name (default: active)")
    seed: IntProperty(name="Seed", default=0, min=0, description="Seed of the random warp")
    strength: FloatProperty(
        name="Strength", default=0.5, min=0.0, max=3.0, description="How far the warp bends"
    )
    warp_file: StringProperty(
        name="Warp File",
        subtype="FILE_PATH",
        description="A warp JSON to apply instead of a random one",
    )
    retime_mode: EnumProperty(
        name="Retime", items=KEY_RETIME_ITEMS, default="RESAMPLE", description="How keys move"
    )

    @reports_errors
    def execute(self, context):
        obj = object_named(self.object, context.active_object)
        warp = retiming.load_warp(bpy.path.abspath(self.warp_file)) if self.warp_file else None
        name, _ = retiming.reparameterize(
            obj, seed=self.seed, strength=self.strength, warp=warp, retime_mode=self.retime_mode
        )
        self.report({"INFO"}, f"'{obj.name}' now plays '{name}'")
        return {"FINISHED"}


class MOTIONALIGN_OT_revert(Target, bpy.types.Operator):
    """Put the target's original take back (and that of the objects following its warp) and
    delete the results"""

    bl_idname = "motion_align.revert"
    bl_label = "Revert"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return panel_target_has_result(context)

    @reports_errors
    def execute(self, context):
        name = actions.revert(self.target_armature(context), context.scene)
        self.report({"INFO"}, f"restored action '{name}'")
        return {"FINISHED"}


classes = (
    MOTIONALIGN_OT_import_take,
    MOTIONALIGN_OT_apply_warp,
    MOTIONALIGN_OT_toggle_original,
    MOTIONALIGN_OT_save_warp,
    MOTIONALIGN_OT_simplify_time_curve,
    MOTIONALIGN_OT_revert_batch_take,
    MOTIONALIGN_OT_reparameterize,
    MOTIONALIGN_OT_revert,
)
