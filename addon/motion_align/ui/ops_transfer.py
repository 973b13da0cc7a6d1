"""Transfer Motion: the reference armature's take performed by the target armature (another
skeleton), as a new action on it (blender/transfer.py)."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, StringProperty

from ..blender import transfer
from .common import action_named, object_named, reports_errors

#: The transfer's choices (core.transfer.FEET, ROOTS) as Blender enum items.
FEET_ITEMS = [
    ("PLANTED", "Planted", "Feet in contact stay where the take plants them (leg IK)"),
    ("FREE", "Free", "The limbs' directions only; the feet go where the legs take them"),
]
ROOT_ITEMS = [
    ("SCALED", "Scaled", "The hips' height and travel scale by the leg length ratio"),
    ("SOURCE", "Source", "The hips travel the take's distance in metres"),
    ("IN_PLACE", "In Place", "No travel: the character moves on the spot"),
]


class MOTIONALIGN_OT_transfer(bpy.types.Operator):
    """Transfer the take's motion onto another rig (another skeleton): a new action on the rig,
    limbs as the take's, feet planted, the hips scaled to the rig; nothing existing changes"""

    bl_idname = "motion_align.transfer"
    bl_label = "Transfer Motion"
    bl_options = {"REGISTER", "UNDO"}

    take: StringProperty(
        name="Take", description="The armature whose take is transferred (empty: the panel's "
        "reference)",
    )  # fmt: skip
    take_action: StringProperty(
        name="Take Action", description="The take (action name; empty: what the take plays)"
    )
    onto: StringProperty(
        name="Onto", description="The rig that performs it (empty: the panel's target)"
    )
    timing: StringProperty(
        name="Timing", description="An armature whose take sets the timing (empty: the take's own)"
    )
    feet: EnumProperty(name="Feet", items=FEET_ITEMS, default="PLANTED",
                       description="What happens to feet in contact")  # fmt: skip
    root: EnumProperty(name="Root", items=ROOT_ITEMS, default="SCALED",
                       description="How the hips travel")  # fmt: skip

    @classmethod
    def poll(cls, context):
        s = getattr(context.scene, "motion_align", None)
        return s is not None and s.reference is not None and s.target is not None

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        take = object_named(self.take, s.reference)
        onto = object_named(self.onto, s.target)
        if take is None or onto is None:
            raise ValueError("choose the take's armature and the rig to transfer onto")
        done = transfer.transfer_motion(
            context.scene, take, onto, action_named(self.take_action),
            object_named(self.timing, None), self.feet.lower(), self.root.lower(),
        )  # fmt: skip
        self.report({"INFO"}, done.summary())
        return {"FINISHED"}


classes = (MOTIONALIGN_OT_transfer,)
