"""The add-on's settings, stored on the scene (``scene.motion_align``)."""

from __future__ import annotations

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

METHOD_ITEMS = [
    (
        "srvt_r3",
        "SRVT in R³",
        "Square-root velocity of every joint trajectory (default: most "
        "accurate for takes on the same rig)",
    ),
    ("srvt_s2", "SRVT on S²", "Joint directions from the body centre (ignores size)"),
    ("gram", "Gram matrices", "Body shape up to rotation (ignores facing)"),
    (
        "moving_frames",
        "Moving frames",
        "Curvature and torsion of each trajectory (ignores size and orientation; noisier)",
    ),
    (
        "keyframes",
        "Keyframes",
        "Elevation extrema of the most moving joints, matched between the takes: coarse, instant",
    ),
]
COMBINE_ITEMS = [
    ("stacked", "Stacked", "One alignment over all joints at once (default)"),
    ("median", "Median", "One alignment per joint, pointwise median of the warps"),
    ("mean", "Mean", "One alignment per joint, weighted mean of the warps"),
]
RETIME_ITEMS = [
    ("REMAP", "Remap keys", "Move every key through the warp; keeps key count and interpolation"),
    ("RESAMPLE", "Resample", "One key per reference frame, valued from the original curve"),
]
MATCH_ITEMS = [
    (
        "AUTO",
        "Automatic",
        "By bone name for two takes of one rig, else through the canonical body joints",
    ),
    ("NAMES", "Bone names", "Bones with the same name on both armatures"),
    (
        "CANONICAL",
        "Body joints",
        "Map both rigs onto 21 body joints (hips, spine, ..., toes) and compare them after "
        "normalising size, proportions, place and facing",
    ),
]
JOINT_ITEMS = [
    ("SHARED", "Shared bones", "Every bone both armatures have by name"),
    ("SELECTED", "Selected bones", "The target's selected bones that the reference also has"),
]


def _is_armature(_self, obj) -> bool:
    return obj.type == "ARMATURE"


class MotionAlignJointPair(bpy.types.PropertyGroup):
    """A row of the joint mapping: which bone plays a canonical body joint on each side."""

    canonical: StringProperty(name="Joint", description="Canonical body joint")
    reference_bone: StringProperty(
        name="Reference bone", description="Bone of the reference (empty: not used)"
    )
    target_bone: StringProperty(
        name="Target bone", description="Bone of the target (empty: not used)"
    )
    source: StringProperty(
        name="Found by", description="name, hierarchy, topology, override or edited"
    )


class MotionAlignSettings(bpy.types.PropertyGroup):
    """Panel settings and the last run's results."""

    reference: PointerProperty(
        name="Reference",
        type=bpy.types.Object,
        poll=_is_armature,
        description="Armature whose timing is kept",
    )
    target: PointerProperty(
        name="Target",
        type=bpy.types.Object,
        poll=_is_armature,
        description="Armature whose action is retimed",
    )
    use_custom_ranges: BoolProperty(
        name="Custom frame ranges",
        default=False,
        description="Align these ranges instead of each action's own",
    )
    reference_start: IntProperty(name="Reference start", default=1)
    reference_end: IntProperty(name="Reference end", default=250)
    target_start: IntProperty(name="Target start", default=1)
    target_end: IntProperty(name="Target end", default=250)
    method: EnumProperty(name="Method", items=METHOD_ITEMS, default="srvt_r3")
    anchored: BoolProperty(
        name="Anchored",
        default=False,
        description="Anchor the alignment at elevation keyframes, each checked first (the report "
        "says which were used)",
    )
    tolerance: FloatProperty(
        name="Tolerance",
        default=0.1,
        min=0.0,
        max=1.0,
        description="How far the anchored path may pass from each keyframe "
        "(fraction of the target's frames; 0 = exactly through them)",
    )
    joints_mode: EnumProperty(name="Joints", items=JOINT_ITEMS, default="SHARED")
    match: EnumProperty(name="Match", items=MATCH_ITEMS, default="AUTO")
    joint_map: CollectionProperty(type=MotionAlignJointPair)
    joint_map_index: IntProperty(default=0)
    joint_map_for: StringProperty(
        default="", description="Reference and target the mapping list was made for"
    )
    use_joint_map: BoolProperty(
        name="Use this mapping",
        default=True,
        description="Align with the bones of the list (edit them to override the automatic "
        "mapping); off: map automatically",
    )
    keyframe_joints: StringProperty(
        name="Keyframe joints",
        default="",
        description="Comma-separated bones for the elevation "
        "keyframes (empty: the bones that move most vertically, up to 8)",
    )
    combine: EnumProperty(name="Combine", items=COMBINE_ITEMS, default="stacked")
    retime_mode: EnumProperty(name="Retime", items=RETIME_ITEMS, default="REMAP")
    seed: IntProperty(
        name="Seed",
        default=0,
        min=0,
        description="Seed of the random warp of the consistency check",
    )
    # Results of the last run, shown by the panel.
    has_result: BoolProperty(default=False)
    result_text: StringProperty(default="")
    result_method: StringProperty(default="")
    result_frames: StringProperty(default="")
    result_seconds: FloatProperty(default=0.0)
    result_energy: FloatProperty(default=0.0)
    result_joints: IntProperty(default=0)
    result_match: StringProperty(default="")
    check_text: StringProperty(default="")


classes = (MotionAlignJointPair, MotionAlignSettings)


def register_properties() -> None:
    bpy.types.Scene.motion_align = PointerProperty(type=MotionAlignSettings)


def unregister_properties() -> None:
    del bpy.types.Scene.motion_align
