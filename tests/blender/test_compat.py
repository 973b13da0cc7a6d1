"""The Blender data API that the add-on touches, in this Blender (3.4, 4.5, 5.0, 5.3): what the
compat layer picks exists here, and what it writes reads back.

Measured by comparing the RNA of bpy 5.0.1 and 5.3.1: between them nothing that the add-on uses
changed (5.1-5.3 only added properties and functions); 4.5 is the one line with both slotted
actions and the legacy Action.fcurves, and with Bone.select; 5.0 removed Action.fcurves and moved
selection to PoseBone.select. This test fails on the first Blender where one of them moves.
"""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from motion_align.blender import compat

VERSION = bpy.app.version


def rna_has(type_name: str, member: str) -> bool:
    rna = getattr(bpy.types, type_name).bl_rna
    return member in rna.properties or member in rna.functions


def rna_parameters(type_name: str, function: str) -> list[str]:
    return [
        p.identifier for p in getattr(bpy.types, type_name).bl_rna.functions[function].parameters
    ]


#: (type, property or function) the add-on uses in every Blender it supports.
ALWAYS = [
    ("Object", "animation_data"),
    ("Object", "animation_data_create"),
    ("Object", "matrix_world"),
    ("Object", "pose"),
    ("AnimData", "action"),
    ("FCurve", "keyframe_points"),
    ("FCurve", "evaluate"),
    ("FCurve", "update"),
    ("FCurve", "group"),
    ("FCurve", "extrapolation"),
    ("FCurveKeyframePoints", "add"),
    ("Keyframe", "co"),
    ("Keyframe", "handle_left"),
    ("Keyframe", "handle_right"),
    ("Keyframe", "interpolation"),
    ("Keyframe", "easing"),
    ("Keyframe", "handle_left_type"),
    ("PoseBone", "head"),
    ("PoseBone", "tail"),
    ("PoseBone", "parent"),
    ("Scene", "frame_set"),
    ("Scene", "frame_subframe"),
]
#: ... on slotted actions (4.4+).
SLOTTED = [
    ("Action", "slots"),
    ("Action", "layers"),
    ("ActionSlots", "new"),
    ("ActionSlot", "name_display"),
    ("ActionLayers", "new"),
    ("ActionStrips", "new"),
    ("ActionKeyframeStrip", "channelbag"),
    ("ActionChannelbag", "fcurves"),
    ("ActionChannelbag", "groups"),
    ("ActionChannelbagFCurves", "new"),
    ("ActionChannelbagGroups", "new"),
    ("AnimData", "action_slot"),
]


@pytest.mark.parametrize(("type_name", "member"), ALWAYS + (SLOTTED if compat.SLOTTED else []))
def test_what_the_add_on_uses_is_here(type_name, member):
    assert rna_has(type_name, member), f"Blender {bpy.app.version_string}: {type_name}.{member}"


def test_the_compat_layer_picks_this_blenders_api():
    assert (VERSION >= (4, 4, 0)) == compat.SLOTTED
    assert rna_has("Action", "fcurves") == (VERSION < (5, 0, 0))
    assert (VERSION >= (5, 0, 0)) == compat.POSE_BONE_SELECT
    assert rna_has("Bone", "select") == (VERSION < (5, 0, 0))
    if compat.SLOTTED:
        assert "ensure" in rna_parameters("ActionKeyframeStrip", "channelbag")
        assert rna_parameters("ActionChannelbagFCurves", "new")[:2] == ["data_path", "index"]
        assert rna_parameters("ActionSlots", "new")[:2] == ["id_type", "name"]


def test_a_written_action_reads_back_and_plays():
    obj = bpy.data.objects.new("compat_probe", None)
    bpy.context.scene.collection.objects.link(obj)
    writer = compat.ActionWriter("compat_probe_action", obj.name)
    try:
        fc = writer.new_fcurve("location", 2, group="Object Transforms")
        fc.keyframe_points.add(3)
        fc.keyframe_points.foreach_set("co", np.array([1, 0, 5, 2, 9, 1], dtype=np.float32))
        fc.update()
        compat.assign_action(obj, writer.action, writer.slot)
        action, slot = compat.object_action(obj)
        assert action == writer.action
        curves = compat.action_fcurves(action, slot)
        assert [(c.data_path, c.array_index) for c in curves] == [("location", 2)]
        assert compat.fcurve_group_name(curves[0]) == "Object Transforms"
        bpy.context.scene.frame_set(5)
        assert obj.location.z == pytest.approx(2.0)
    finally:
        bpy.data.objects.remove(obj)
        writer.discard()
