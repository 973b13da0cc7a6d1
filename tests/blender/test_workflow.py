"""What an animator meets in the panel's workflow, each found when the add-on was tried as a new
user would: the plot survives save and reopen, ranges follow the chosen actions, a new pair
shows nothing of the old one, the redo panel's choice is the panel's, operators are in a menu
(F3 finds them), the mapping list loses rows, Detect works without animation, the scene's range
follows the reference."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from motion_align.blender import actions, compat
from motion_align.blender.plot import image_name
from motion_align.blender.sampling import action_range
from motion_align.ui import common, operators, panels

from helpers import duplicate, use


def test_the_plot_is_saved_with_the_file(open_sample, tmp_path):
    _, ref, target = open_sample("karate_pair.blend")
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    name = image_name(target.name)
    image = bpy.data.images[name]
    assert image.packed_file is not None and image.use_fake_user
    assert not image.is_dirty  # Ctrl+O's dialog does not offer to save it
    before = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(before)
    path = tmp_path / "saved.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    image = bpy.data.images[name]
    after = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(after)
    assert np.abs(after - before).max() <= 1 / 255  # the same picture, from the .blend


def test_ranges_follow_the_actions_and_are_refused_outside_them(open_sample):
    scene, ref, target = open_sample("karate_pair.blend")
    s = scene.motion_align
    s.use_custom_ranges = True
    assert (s.reference_start, s.reference_end) == action_range(ref.animation_data.action)
    assert (s.target_start, s.target_end) == action_range(target.animation_data.action)
    writer = compat.ActionWriter("short_take", target.name)
    curve = writer.new_fcurve('pose.bones["Hips"].location', 0)
    curve.keyframe_points.insert(5, 0.0)
    curve.keyframe_points.insert(40, 1.0)
    s.target_action = writer.action
    assert (s.target_start, s.target_end) == (5, 40)
    _, end = action_range(target.animation_data.action)
    with pytest.raises(RuntimeError, match=r"reaches outside the action .* \(frames 1-238\)"):
        bpy.ops.motion_align.align(
            reference=ref.name, target=target.name, target_start=1, target_end=end + 20
        )


def test_a_new_pair_shows_nothing_of_the_old_one(open_sample):
    scene, ref, target = open_sample("karate_pair.blend")
    s = scene.motion_align
    assert bpy.ops.motion_align.map_joints(reference=ref.name, target=target.name) == {"FINISHED"}
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert bpy.ops.motion_align.consistency_check(reference=ref.name) == {"FINISHED"}
    assert len(s.joint_map) and s.check_text and panels.current_result(s) is not None
    other = duplicate(ref, "karate_1_copy")
    s.reference = other
    assert not len(s.joint_map) and not s.check_text
    assert panels.current_result(s) is None  # karate_2's result was made against karate_1
    s.reference = ref
    assert panels.current_result(s).reference == ref.name


def test_what_ran_is_what_the_panel_shows(open_sample):
    """The panel's settings are the one home of every setting: Align runs with them (no copy on
    the operator to fall out of step), and the result says so."""
    scene, ref, target = open_sample("karate_pair.blend")
    s = scene.motion_align
    assert s.retime_mode == "AUTO"  # the default: chosen per take
    use(retime_mode="RESAMPLE", method="GRAM")
    assert bpy.ops.motion_align.align(
        reference=ref.name, target=target.name
    ) == {"FINISHED"}  # fmt: skip
    stored = actions.aligned_result(target)
    assert (stored.retime_mode, stored.result.method) == ("RESAMPLE", "gram")
    assert (s.retime_mode, s.method) == ("RESAMPLE", "GRAM")


def test_the_operators_are_in_the_object_animation_menu():
    menu = bpy.types.VIEW3D_MT_object_animation
    assert operators.draw_menu in menu._dyn_ui_initialize()
    for idname in operators.MENU_OPERATORS:
        module, name = idname.split(".")
        assert hasattr(getattr(bpy.ops, module), name)


def test_a_mapping_row_can_be_removed_restored_and_edited(open_sample):
    scene, ref, target = open_sample("karate_rigify_pair.blend")
    s = scene.motion_align
    assert bpy.ops.motion_align.map_joints(reference=ref.name, target=target.name) == {"FINISHED"}
    n = len(s.joint_map)
    s.joint_map_index = 3
    row = s.joint_map[3]
    bones = (row.reference_bone, row.target_bone)
    assert bpy.ops.motion_align.joint_map_remove() == {"FINISHED"}
    assert len(s.joint_map) == n and row.removed  # kept, greyed out, left out of the align
    overrides = common.mapping_overrides(s, ref, target)
    assert overrides["target_map"][row.canonical] is None
    assert bpy.ops.motion_align.joint_map_restore() == {"FINISHED"}
    assert not row.removed and (row.reference_bone, row.target_bone) == bones
    assert common.mapping_overrides(s, ref, target)["target_map"][row.canonical] == bones[1]
    # A bone chosen by hand says so; the next Detect shows what detection finds again.
    found_by = row.source
    row.target_bone = target.data.bones[0].name
    assert row.source == "edited" != found_by
    assert bpy.ops.motion_align.map_joints(reference=ref.name, target=target.name) == {"FINISHED"}
    assert s.joint_map[3].source == found_by


def test_detect_works_on_an_armature_without_animation(open_sample):
    scene, ref, target = open_sample("karate_rigify_pair.blend")
    target.animation_data.action = None
    assert bpy.ops.motion_align.map_joints(reference=ref.name, target=target.name) == {"FINISHED"}
    rows = {r.canonical: r.target_bone for r in scene.motion_align.joint_map}
    assert rows["forearm.R"] == "DEF-forearm.R"
    with pytest.raises(RuntimeError, match="plays no action: choose one in Takes"):
        bpy.ops.motion_align.align(reference=ref.name, target=target.name)


def test_the_scene_range_follows_the_reference(open_sample):
    scene, ref, target = open_sample("karate_pair.blend")
    scene.frame_start, scene.frame_end = 1, 400
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert (scene.frame_start, scene.frame_end) == action_range(compat.object_action(ref)[0])


def test_the_result_names_the_method_and_explains_the_energy(open_sample):
    _, ref, target = open_sample("karate_pair.blend")
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    result = actions.aligned_result(target)
    assert 0 < result.warp.energy < result.result.energy_scale  # a share of matching nothing
    assert result.result.keyframes == ()  # so the plot's legend names none


def test_every_setting_and_operator_property_has_a_tooltip():
    from motion_align.ui import properties

    missing = []
    rnas = [cls.bl_rna for cls in properties.classes]
    for cls in operators.classes:
        if issubclass(cls, bpy.types.Operator):
            rnas.append(getattr(bpy.ops.motion_align, cls.bl_idname.split(".")[1]).get_rna_type())
        else:
            rnas.append(cls.bl_rna)
    for rna in rnas:
        for prop in rna.properties:
            if prop.identifier in ("rna_type", "name") or prop.is_hidden:
                continue
            if not prop.description:
                missing.append(f"{rna.identifier}.{prop.identifier}")
    assert not missing, missing


def test_different_performers_from_the_panel(open_sample):
    """Performers: Different picks CTW (and the joints' heights, mirror images tried)."""
    scene, ref, target = open_sample("karate_pair.blend")
    s = scene.motion_align
    s.performers = "DIFFERENT"
    assert s.method == "CTW"
    use(method="CTW", performers="DIFFERENT")
    assert bpy.ops.motion_align.align(
        reference=ref.name, target=target.name
    ) == {"FINISHED"}  # fmt: skip
    result = actions.aligned_result(target)
    assert result.result.method == "ctw"
    s.performers = "SAME"
    assert s.method == "SRVT_R3"


def test_find_in_target_sets_the_range_and_aligns(open_sample):
    """The reference take hidden inside a longer target action (unrelated keys before and
    after): Find in Target sets the target's range to it and aligns; Free ends align it too."""
    scene, ref, target = open_sample("karate_pair.blend")
    s = scene.motion_align
    original = compat.object_action(ref)[0]
    r0, r1 = action_range(original)
    # The target plays the reference's take shifted by 60 frames, held still before and after.
    writer = compat.ActionWriter("hidden_take", target.name)
    for fc in compat.action_fcurves(original, compat.object_action(ref)[1]):
        new = writer.new_fcurve(fc.data_path, fc.array_index)
        keys = [(k.co[0], k.co[1]) for k in fc.keyframe_points]
        new.keyframe_points.add(len(keys) + 2)
        points = [(1.0, keys[0][1])] + [(f + 60, v) for f, v in keys] + [(r1 + 120, keys[-1][1])]
        for point, (f, v) in zip(new.keyframe_points, points, strict=True):
            point.co = (f, v)
            point.interpolation = "LINEAR"
        new.update()
    compat.assign_action(target, writer.action, writer.slot)
    assert bpy.ops.motion_align.find_in_target(
        reference=ref.name, target=target.name, segments=2
    ) == {"FINISHED"}  # fmt: skip
    assert s.use_custom_ranges
    assert abs(s.target_start - (r0 + 60)) <= 3 and abs(s.target_end - (r1 + 60)) <= 3
    assert actions.aligned_result(target).target_range == (s.target_start, s.target_end)
    bpy.ops.motion_align.revert(target=target.name)
    s.use_custom_ranges = False
    use(ends="FREE")
    assert bpy.ops.motion_align.align(
        reference=ref.name, target=target.name
    ) == {"FINISHED"}  # fmt: skip
    t0, t1 = actions.aligned_result(target).target_range
    assert abs(t0 - (r0 + 60)) <= 3 and abs(t1 - (r1 + 60)) <= 3
