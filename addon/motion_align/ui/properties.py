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

from ..blender import actions
from ..blender.jobs import PERFORMER_METHODS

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
        "ctw",
        "CTW",
        "Canonical time warping: the directions in which both takes agree, then the elastic DP "
        "(for two different performers)",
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
    (
        "REMAP",
        "Remap Keys",
        "Write <action>_aligned: every key moved through the warp; keeps the key count and "
        "interpolation",
    ),
    (
        "RESAMPLE",
        "Resample",
        "Write <action>_aligned: one key per reference frame, valued from the original curve",
    ),
    (
        "TIME_CURVE",
        "Time Curve",
        "Write no keys: the original action plays in an NLA strip whose strip time follows the "
        "warp (editable in the Graph Editor; Revert removes it)",
    ),
]
BATCH_ITEMS = [
    ("SELECTED", "Selected", "Every selected armature but the reference"),
    (
        "ACTIONS",
        "Target's Takes",
        "Every action that animates the target's bones (filtered by name), except the reference "
        "take and this add-on's results",
    ),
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
ENDS_ITEMS = [
    ("PINNED", "Pinned", "The first and last frames of both takes correspond (the default)"),
    ("FREE_START", "Free Start", "The target's match may begin after its first frame"),
    ("FREE_END", "Free End", "The target's match may end before its last frame"),
    (
        "FREE",
        "Free",
        "The match may begin and end anywhere in the target (a T-pose before, a longer hold "
        "after); its other frames keep their timing, shifted",
    ),
]
PERFORMER_ITEMS = [
    ("SAME", "Same", "Two takes of one performer"),
    (
        "DIFFERENT",
        "Different",
        "Two people (a double, a dance partner): CTW on the joints' heights, blind to place, "
        "facing and size, with mirror images tried (a partner stepping with the other foot)",
    ),
]
JOINT_ITEMS = [
    ("SHARED", "Shared bones", "Every bone both armatures have by name"),
    ("SELECTED", "Selected bones", "The target's selected bones that the reference also has"),
]


def _is_armature(_self, obj) -> bool:
    return obj.type == "ARMATURE"


def _is_take(_self, action) -> bool:
    """Actions the pickers offer: every action but this add-on's results."""
    return not actions.is_ours(action)


def _take_range(obj, action) -> tuple[int, int] | None:
    if obj is None:
        return None
    try:
        take = actions.take_of(obj, action, "")
    except ValueError:
        return None
    return actions.action_range(take.action)


def fill_ranges(settings) -> None:
    """Sets the custom ranges to the chosen takes' frame ranges."""
    for side in ("reference", "target"):
        obj, action = getattr(settings, side), getattr(settings, f"{side}_action")
        frames = _take_range(obj, action)
        if frames is not None:
            setattr(settings, f"{side}_start", frames[0])
            setattr(settings, f"{side}_end", frames[1])


def _pair_changed(self, _context) -> None:
    """Another take on either side: the old pair's mapping and check no longer apply, and the
    ranges follow the new actions."""
    self.joint_map.clear()
    self.joint_map_for = ""
    self.check_text = ""
    fill_ranges(self)


def _performers_changed(self, _context) -> None:
    """Each choice of performers with its method (jobs.PERFORMER_METHODS: CTW for different
    performers, README "Two performers"), where the method was the other choice's."""
    if self.method in PERFORMER_METHODS.values():
        self.method = PERFORMER_METHODS[self.performers]


def _ranges_toggled(self, _context) -> None:
    if self.use_custom_ranges:
        fill_ranges(self)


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
    """Panel settings (the results live on what each align wrote: blender.actions)."""

    reference: PointerProperty(
        name="Reference",
        type=bpy.types.Object,
        poll=_is_armature,
        update=_pair_changed,
        description="Armature whose timing is kept",
    )
    reference_action: PointerProperty(
        name="Action",
        type=bpy.types.Action,
        poll=_is_take,
        update=_pair_changed,
        description="The reference take (empty: the action the reference plays)",
    )
    target: PointerProperty(
        name="Target",
        type=bpy.types.Object,
        poll=_is_armature,
        update=_pair_changed,
        description="Armature whose take is retimed (may be the reference with another action)",
    )
    target_action: PointerProperty(
        name="Action",
        type=bpy.types.Action,
        poll=_is_take,
        update=_pair_changed,
        description="The target take (empty: the action the target plays, or its original "
        "after an earlier align)",
    )
    use_custom_ranges: BoolProperty(
        name="Custom Frame Ranges",
        default=False,
        update=_ranges_toggled,
        description="Align these ranges instead of each action's own (filled from the actions; "
        "they must lie inside them)",
    )
    reference_start: IntProperty(
        name="Reference Start", default=1, description="First reference frame aligned"
    )
    reference_end: IntProperty(
        name="Reference End", default=250, description="Last reference frame aligned"
    )
    target_start: IntProperty(
        name="Target Start", default=1, description="First target frame aligned"
    )
    target_end: IntProperty(name="Target End", default=250, description="Last target frame aligned")
    method: EnumProperty(
        name="Method",
        items=METHOD_ITEMS,
        default="srvt_r3",
        description="The feature compared frame by frame (the README compares them)",
    )
    performers: EnumProperty(
        name="Performers",
        items=PERFORMER_ITEMS,
        default="SAME",
        update=_performers_changed,
        description="Whether the two takes show the same person or two different people",
    )
    ends: EnumProperty(
        name="Target Ends",
        items=ENDS_ITEMS,
        default="PINNED",
        description="Which ends of the target take must match the reference's",
    )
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
    joints_mode: EnumProperty(
        name="Joints",
        items=JOINT_ITEMS,
        default="SHARED",
        description="Which bones the alignment compares",
    )
    match: EnumProperty(
        name="Match",
        items=MATCH_ITEMS,
        default="AUTO",
        description="How the bones of both armatures correspond",
    )
    joint_map: CollectionProperty(
        type=MotionAlignJointPair,
        description="Which bone plays each body joint on either rig (Detect, or the last align "
        "across rigs)",
    )
    joint_map_index: IntProperty(default=0, description="The mapping row edited below the list")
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
    combine: EnumProperty(
        name="Combine",
        items=COMBINE_ITEMS,
        default="stacked",
        description="How the joints of a per-joint method make one warp",
    )
    retime_mode: EnumProperty(
        name="Retime",
        items=RETIME_ITEMS,
        default="REMAP",
        description="How the target is made to play in sync",
    )
    batch_source: EnumProperty(
        name="Align",
        items=BATCH_ITEMS,
        default="SELECTED",
        description="What Align Selected aligns to the reference",
    )
    batch_filter: StringProperty(
        name="Filter",
        default="",
        description="Only actions whose name contains this text (empty: every take of the rig)",
    )
    seed: IntProperty(
        name="Seed",
        default=0,
        min=0,
        description="Seed of the random warp of the consistency check",
    )
    check_text: StringProperty(default="", description="The last consistency check")


classes = (MotionAlignJointPair, MotionAlignSettings)


def register_properties() -> None:
    bpy.types.Scene.motion_align = PointerProperty(type=MotionAlignSettings)


def unregister_properties() -> None:
    del bpy.types.Scene.motion_align
