"""Operators (``motion_align.*``): thin wrappers that read settings, call motion_align.blender
and report. All are callable headlessly with their properties, e.g.
``bpy.ops.motion_align.align(reference="Ref", target="Tgt", method="srvt_r3")``."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..blender import actions, jobs, mapping
from ..blender.plot import warp_image
from .properties import COMBINE_ITEMS, JOINT_ITEMS, MATCH_ITEMS, METHOD_ITEMS, RETIME_ITEMS

_SHARED = (
    "method",
    "match",
    "anchored",
    "tolerance",
    "joints_mode",
    "keyframe_joints",
    "combine",
    "retime_mode",
    "seed",
)


def _object(context, name: str, fallback):
    if not name:
        return fallback
    obj = bpy.data.objects.get(name)
    if obj is None:
        raise ValueError(f"no object named '{name}'")
    return obj


class _FromSettings:
    """Operator properties default to the panel's settings when invoked from the UI."""

    def invoke(self, context, _event):
        s = context.scene.motion_align
        for name in _SHARED:
            if hasattr(self, name):
                setattr(self, name, getattr(s, name))
        if hasattr(self, "reference"):
            self.reference = s.reference.name if s.reference else ""
        if hasattr(self, "target"):
            self.target = s.target.name if s.target else ""
        if hasattr(self, "reference_start") and s.use_custom_ranges:
            self.reference_start, self.reference_end = s.reference_start, s.reference_end
            self.target_start, self.target_end = s.target_start, s.target_end
        return self.execute(context)


def _range(start: int, end: int):
    return None if start < 0 or end < 0 else (start, end)


def _keyframe_joints(text: str):
    names = [n.strip() for n in text.split(",") if n.strip()]
    return names or None


def _pair_key(reference, target) -> str:
    return f"{reference.name}\x1f{target.name}"


def show_mapping(settings, rows, reference, target) -> None:
    """Fills the panel's mapping list with `rows` (mapping.JointPair) for this pair."""
    settings.joint_map.clear()
    for row in rows:
        item = settings.joint_map.add()
        item.canonical = row.canonical
        item.reference_bone = row.reference
        item.target_bone = row.target
        item.source = row.source
    settings.joint_map_for = _pair_key(reference, target)


def mapping_overrides(settings, reference, target) -> dict:
    """reference_map / target_map from the panel's list, when it was made for this pair and is
    in use; {} otherwise (automatic mapping)."""
    if not settings.use_joint_map or settings.joint_map_for != _pair_key(reference, target):
        return {}
    if not len(settings.joint_map):
        return {}
    rows = {r.canonical: r for r in settings.joint_map}
    # Every canonical joint: the list's bone, or none for a row taken out of the list.
    return {
        f"{side}_map": {
            c: (getattr(rows[c], f"{side}_bone") or None) if c in rows else None
            for c in mapping.CANONICAL_JOINTS
        }
        for side in ("reference", "target")
    }


class MOTIONALIGN_OT_align(_FromSettings, bpy.types.Operator):
    """Align the target armature to the reference in time and retime the target's action"""

    bl_idname = "motion_align.align"
    bl_label = "Align"
    bl_options = {"REGISTER", "UNDO"}

    reference: StringProperty(name="Reference", description="Reference armature (object name)")
    target: StringProperty(name="Target", description="Target armature (object name)")
    method: EnumProperty(name="Method", items=METHOD_ITEMS, default="srvt_r3")
    anchored: BoolProperty(name="Anchored", default=False)
    tolerance: FloatProperty(name="Tolerance", default=0.1, min=0.0, max=1.0)
    joints_mode: EnumProperty(name="Joints", items=JOINT_ITEMS, default="SHARED")
    match: EnumProperty(name="Match", items=MATCH_ITEMS, default="AUTO")
    keyframe_joints: StringProperty(name="Keyframe joints", default="")
    combine: EnumProperty(name="Combine", items=COMBINE_ITEMS, default="stacked")
    retime_mode: EnumProperty(name="Retime", items=RETIME_ITEMS, default="REMAP")
    reference_start: IntProperty(
        name="Reference start", default=-1, description="-1: the reference action's range"
    )
    reference_end: IntProperty(name="Reference end", default=-1)
    target_start: IntProperty(
        name="Target start", default=-1, description="-1: the target action's range"
    )
    target_end: IntProperty(name="Target end", default=-1)

    def execute(self, context):
        s = context.scene.motion_align
        try:
            reference = _object(context, self.reference, s.reference)
            target = _object(context, self.target, s.target)
            options = {"anchored": self.anchored, "tolerance": self.tolerance}
            if self.method != "gram" and self.method != "keyframes":
                options["combine"] = self.combine
            kf = _keyframe_joints(self.keyframe_joints)
            if kf:
                options["keyframe_joints"] = kf
            options["match"] = jobs.MATCH_VALUES[self.match]
            if options["match"] != "names":
                options.update(mapping_overrides(s, reference, target))
            report = jobs.align_armatures(
                context.scene,
                reference,
                target,
                method=self.method,
                selected_only=self.joints_mode == "SELECTED",
                retime_mode=self.retime_mode,
                reference_range=_range(self.reference_start, self.reference_end),
                target_range=_range(self.target_start, self.target_end),
                **options,
            )
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        s.has_result = True
        s.result_text = report.summary()
        s.result_method = report.method + (" anchored" if self.anchored else "")
        s.result_frames = (
            f"{report.reference_range[0]}-{report.reference_range[1]} ← "
            f"{report.target_range[0]}-{report.target_range[1]}"
        )
        s.result_seconds = report.seconds_total
        s.result_energy = report.warp.energy
        s.result_joints = len(report.joints)
        s.result_match = report.match
        if report.match == "canonical":
            show_mapping(s, report.mapping, reference, target)
        warp_image(report.warp, report.keyframes)
        self.report({"INFO"}, report.summary())
        return {"FINISHED"}


class MOTIONALIGN_OT_map_joints(_FromSettings, bpy.types.Operator):
    """Map both armatures' bones onto the canonical body joints and show the mapping in the
    panel, where each bone can be changed"""

    bl_idname = "motion_align.map_joints"
    bl_label = "Detect mapping"
    bl_options = {"REGISTER", "UNDO"}

    reference: StringProperty(name="Reference")
    target: StringProperty(name="Target")

    def execute(self, context):
        s = context.scene.motion_align
        try:
            reference = _object(context, self.reference, s.reference)
            target = _object(context, self.target, s.target)
            rows = mapping.detect_mapping(context.scene, reference, target)
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        show_mapping(s, rows, reference, target)
        both = sum(1 for r in rows if r.reference and r.target)
        self.report({"INFO"}, f"{both} body joints mapped on both '{reference.name}' and "
                    f"'{target.name}'")  # fmt: skip
        return {"FINISHED"}


class MOTIONALIGN_OT_consistency_check(_FromSettings, bpy.types.Operator):
    """Align the reference with a seeded reparameterised copy of itself and report the error
    against the known warp (paper 3.3)"""

    bl_idname = "motion_align.consistency_check"
    bl_label = "Consistency check"
    bl_options = {"REGISTER"}

    reference: StringProperty(name="Reference")
    method: EnumProperty(name="Method", items=METHOD_ITEMS, default="srvt_r3")
    anchored: BoolProperty(name="Anchored", default=False)
    tolerance: FloatProperty(name="Tolerance", default=0.1, min=0.0, max=1.0)
    seed: IntProperty(name="Seed", default=0, min=0)
    strength: FloatProperty(name="Strength", default=0.5, min=0.0, max=3.0)

    def execute(self, context):
        s = context.scene.motion_align
        try:
            reference = _object(context, self.reference, s.reference)
            result = jobs.consistency_check(
                context.scene,
                reference,
                seed=self.seed,
                strength=self.strength,
                method=self.method,
                anchored=self.anchored,
                tolerance=self.tolerance,
            )
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        run = result.runs[0]
        s.check_text = (
            f"{self.method}: L1 error {run.error:.3f} % over {run.frames} frames "
            f"(seed {run.seed}), {1e3 * run.seconds:.1f} ms"
        )
        self.report({"INFO"}, f"consistency check: {s.check_text}")
        return {"FINISHED"}


class MOTIONALIGN_OT_reparameterize(bpy.types.Operator):
    """Play an armature's action through a seeded random warp (test material)"""

    bl_idname = "motion_align.reparameterize"
    bl_label = "Reparameterize"
    bl_options = {"REGISTER", "UNDO"}

    object: StringProperty(name="Armature", description="Object name (default: active)")
    seed: IntProperty(name="Seed", default=0, min=0)
    strength: FloatProperty(name="Strength", default=0.5, min=0.0, max=3.0)
    warp_file: StringProperty(
        name="Warp file",
        subtype="FILE_PATH",
        description="A warp JSON to apply instead of a random one",
    )
    retime_mode: EnumProperty(name="Retime", items=RETIME_ITEMS, default="RESAMPLE")

    def execute(self, context):
        try:
            obj = _object(context, self.object, context.active_object)
            warp = jobs.load_warp(bpy.path.abspath(self.warp_file)) if self.warp_file else None
            name, _ = jobs.reparameterize(
                obj, seed=self.seed, strength=self.strength, warp=warp, retime_mode=self.retime_mode
            )
        except (ValueError, OSError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"'{obj.name}' now plays '{name}'")
        return {"FINISHED"}


class MOTIONALIGN_OT_revert(_FromSettings, bpy.types.Operator):
    """Put the target's original action back"""

    bl_idname = "motion_align.revert"
    bl_label = "Revert"
    bl_options = {"REGISTER", "UNDO"}

    target: StringProperty(name="Target")

    def execute(self, context):
        s = context.scene.motion_align
        try:
            name = actions.revert(_object(context, self.target, s.target))
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        s.has_result = False
        self.report({"INFO"}, f"restored action '{name}'")
        return {"FINISHED"}


classes = (
    MOTIONALIGN_OT_align,
    MOTIONALIGN_OT_map_joints,
    MOTIONALIGN_OT_consistency_check,
    MOTIONALIGN_OT_reparameterize,
    MOTIONALIGN_OT_revert,
)
