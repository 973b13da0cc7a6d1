"""The add-on's settings, stored on the scene (``scene.motion_align``)."""

from __future__ import annotations

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from ..blender import actions
from . import align_settings
from .align_settings import performer_method

BATCH_ITEMS = [
    ("SELECTED", "Selected", "Every selected armature but the reference"),
    (
        "ACTIONS",
        "Target's Takes",
        "Every action that animates the target's bones (filtered by name), except the reference "
        "take and this add-on's results",
    ),
]


def _is_armature(_self, obj) -> bool:
    return obj.type == "ARMATURE"


def _take_of(side: str):
    """The poll of a side's Action picker: the actions that drive that side's armature's bones
    (every take before an armature is chosen), this add-on's results left out."""

    def poll(self, action) -> bool:
        if actions.is_ours(action):
            return False
        obj = getattr(self, side)
        return obj is None or actions.drives_bones(action, obj)

    return poll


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
    """Another take on either side: an action that drives none of its side's new armature goes
    (the picker offers that armature's takes), the old pair's mapping and check no longer
    apply, and the ranges follow the new actions."""
    for side in ("reference", "target"):
        obj, action = getattr(self, side), getattr(self, f"{side}_action")
        if obj is not None and action is not None and not actions.drives_bones(action, obj):
            setattr(self, f"{side}_action", None)  # runs this again, with the action gone
            return
    self.joint_map.clear()
    self.joint_map_for = ""
    self.check_text = ""
    fill_ranges(self)


def _performers_changed(self, _context) -> None:
    """Each choice of performers with its method (CTW for different performers, the core's
    preset), where the method was the other choice's."""
    presets = {performer_method(p) for p in ("SAME", "DIFFERENT")}
    if self.method in presets:
        self.method = performer_method(self.performers)


def _ranges_toggled(self, _context) -> None:
    if self.use_custom_ranges:
        fill_ranges(self)


def _bone_edited(self, _context) -> None:
    """A bone chosen by hand: the row says so (show_mapping writes `source` after the bones)."""
    self.source = "edited"


class MotionAlignJointPair(bpy.types.PropertyGroup):
    """A row of the joint mapping: which bone plays a canonical body joint on each side."""

    canonical: StringProperty(name="Joint", description="Canonical body joint")
    reference_bone: StringProperty(
        name="Reference bone", description="Bone of the reference (empty: not used)",
        update=_bone_edited,
    )  # fmt: skip
    target_bone: StringProperty(
        name="Target bone", description="Bone of the target (empty: not used)",
        update=_bone_edited,
    )  # fmt: skip
    source: StringProperty(
        name="Found by", description="name, hierarchy, topology, override or edited"
    )
    removed: BoolProperty(
        name="Removed", default=False,
        description="Taken out of the mapping: this body joint is not aligned (restore it with +)",
    )  # fmt: skip


def _batch_row_chosen(self, _context) -> None:
    """A row of the batch list chosen: the panel shows that take (its result, its Revert)."""
    if not 0 <= self.batch_index < len(self.batch_results):
        return
    row = self.batch_results[self.batch_index]
    obj, take = bpy.data.objects.get(row.target), bpy.data.actions.get(row.take)
    if obj is not None and (self.target != obj or self.target_action != take):
        self.target = obj
        self.target_action = take


class MotionAlignBatchTake(bpy.types.PropertyGroup):
    """A take of the last batch (Align Selected): where its result is and its verdict."""

    target: StringProperty(name="Target", description="The armature")
    take: StringProperty(name="Take", description="The take aligned (the original action)")
    result: StringProperty(name="Result", description="What the align wrote")
    level: StringProperty(name="Verdict", description="good, check, poor or none")
    text: StringProperty(name="Verdict text", description="The verdict and its number")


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
        poll=_take_of("reference"),
        update=_pair_changed,
        description="The reference take: one of the reference armature's actions (empty: the "
        "action it plays)",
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
        poll=_take_of("target"),
        update=_pair_changed,
        description="The target take: one of the target armature's actions (empty: the action "
        "it plays, or its original after an earlier align)",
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
    batch_results: CollectionProperty(
        type=MotionAlignBatchTake, description="The takes of the last Align Selected"
    )
    batch_index: IntProperty(
        default=-1, update=_batch_row_chosen, description="The batch take the panel shows"
    )
    seed: IntProperty(
        name="Seed",
        default=0,
        min=0,
        description="Seed of the random warp of the consistency check",
    )
    show_details: BoolProperty(
        name="Details",
        default=False,
        description="The result's summary: how it aligned, what it found and what it cost",
    )
    check_text: StringProperty(default="", description="The last consistency check")


align_settings.annotate(MotionAlignSettings, updates={"performers": _performers_changed})

classes = (MotionAlignJointPair, MotionAlignBatchTake, MotionAlignSettings)


def register_properties() -> None:
    bpy.types.Scene.motion_align = PointerProperty(type=MotionAlignSettings)


def unregister_properties() -> None:
    del bpy.types.Scene.motion_align
