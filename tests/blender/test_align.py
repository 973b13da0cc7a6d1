"""The add-on in real Blender: consistency, real pairs, safety, bad set-ups."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

import motion_align as ma
from motion_align.blender import actions, compat, retiming
from motion_align.blender.sampling import action_range, sample_armature

from conftest import DATA, ROOT
from helpers import action_snapshot, duplicate, use

#: A reparameterised copy aligned through the add-on: the retimed target's distance to the
#: reference, a share of the skeleton height, on average (measured 0.000165) and at worst (0.009),
#: and the warp's L1 error % (0.116; 0.137 for the copy on another rig).
MEAN_HEIGHTS = 0.00025
WORST_HEIGHTS = 0.0135
WARP_PERCENT = 0.2
#: Real pairs: how much the pose distance drops at least (measured with the default: CMU 131
#: 34 %, issue 32's goal 25 % (19 % at stiffness 8, whose warp maps the takes' stop 1.45 s early:
#: stiffness_rise halves it there); the CMU 07 / 08 walks 65 %).
POSE_DROP = {"cmu_131_pair.blend": 0.25, "cmu_07_08_walks.blend": 0.4}


def _height(motion: ma.Motion) -> float:
    return float(np.ptp(motion.positions[0, :, 2]))


@pytest.mark.parametrize("mode", ["REMAP", "RESAMPLE"])
def test_consistency_through_the_add_on(open_sample, mode):
    scene, ref, _ = open_sample("karate_pair.blend")
    target = duplicate(ref, "karate_1_warped")
    name, psi = retiming.reparameterize(target, seed=3, strength=0.5)
    assert target.animation_data.action.name == name
    use(retime_mode=mode)
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert target.animation_data.action.name.endswith("_aligned")
    warp_error = ma.l1_error(actions.stored_result(target).warp, psi.inverse())
    assert warp_error <= WARP_PERCENT
    start, end = action_range(compat.object_action(ref)[0])
    a = sample_armature(ref, start, end, scene)
    b = sample_armature(target, start, end, scene)
    distance = np.linalg.norm(a.positions - b.positions, axis=2)
    height = _height(a)
    assert distance.mean() <= MEAN_HEIGHTS * height
    assert distance.max() <= WORST_HEIGHTS * height


def test_the_result_is_kept_on_the_action_it_wrote(open_sample):
    """The operator's own warp, summary and ranges live on the retimed action (not only in the
    panel's text): saved with the file, read by Revert, the headless tool and these tests."""
    _scene, ref, target = open_sample("karate_pair.blend")
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    result = actions.stored_result(target)
    assert result.take_line.startswith(f"aligned {target.name} ")
    assert result.reference_range == action_range(compat.object_action(ref)[0])
    assert result.warp.reference_frames == result.reference_range[1] - result.reference_range[0] + 1
    assert result.result.method == "srvt_r3" and result.result.match == "names"
    original = target.get(actions.ORIGINAL_ACTION)
    assert actions.stored_result(bpy.data.actions[original]) is None  # the original: untouched
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert actions.stored_result(target) is None


@pytest.mark.parametrize("blend", ["cmu_131_pair.blend", "cmu_07_08_walks.blend"])
def test_real_pairs_play_closer_after_alignment(open_sample, blend):
    scene, ref, target = open_sample(blend)
    start, end = action_range(compat.object_action(ref)[0])
    a = sample_armature(ref, start, end, scene)
    before = ma.pose_distance(a, sample_armature(target, start, end, scene))
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    after = ma.pose_distance(a, sample_armature(target, start, end, scene))
    print(f"{blend}: pose distance {before:.4f} -> {after:.4f} ({1 - after / before:.0%} less)")
    assert after <= (1 - POSE_DROP[blend]) * before


def test_original_action_is_untouched_and_revert_restores_it(open_sample):
    _, ref, target = open_sample("karate_pair.blend")
    original = target.animation_data.action
    snapshot = action_snapshot(original)
    for mode in ("REMAP", "RESAMPLE"):  # twice in a row
        use(retime_mode=mode)
        assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert target.animation_data.action is not original
    assert action_snapshot(original) == snapshot
    assert original.use_fake_user
    assert sum(a.name.startswith(original.name + "_aligned") for a in bpy.data.actions) == 1
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert target.animation_data.action is original
    assert action_snapshot(original) == snapshot
    assert not any(a.name.startswith(original.name + "_aligned") for a in bpy.data.actions)
    if compat.SLOTTED:
        assert target.animation_data.action_slot is not None


def test_retimed_action_keeps_every_curve(open_sample):
    _, ref, target = open_sample("karate_pair.blend")
    original = target.animation_data.action
    before = action_snapshot(original)
    use(retime_mode="REMAP")
    bpy.ops.motion_align.align(reference=ref.name, target=target.name)
    retimed = target.animation_data.action
    after = action_snapshot(retimed)
    assert set(after) == set(before)
    for key in before:  # remap keeps the key count
        assert len(after[key]["co"]) == len(before[key]["co"])
    if compat.SLOTTED:
        assert target.animation_data.action_slot.identifier.startswith("OB")
    use(retime_mode="RESAMPLE")
    bpy.ops.motion_align.align(reference=ref.name, target=target.name)
    resampled = action_snapshot(target.animation_data.action)
    frames = action_range(compat.object_action(ref)[0])
    for key in before:  # resample: one key per reference frame
        assert len(resampled[key]["co"]) // 8 == frames[1] - frames[0] + 1


def _state():
    return {
        o.name: (
            o.animation_data.action.name if o.animation_data and o.animation_data.action else None
        )
        for o in bpy.data.objects
    }, len(bpy.data.actions)


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("same", "same take"),
        ("no_action", "plays no action"),
        ("mesh", "not an armature"),
        ("no_shared", "share no bone names"),
        ("short_range", "at least 3 are needed"),
        ("missing", "no object named"),
    ],
)
def test_bad_setups_report_and_change_nothing(open_sample, setup, message, capsys):
    scene, ref, target = open_sample("karate_pair.blend")
    kwargs = {"reference": ref.name, "target": target.name}
    if setup == "same":
        kwargs["target"] = ref.name
    elif setup == "no_action":
        other = duplicate(target, "no_action")
        other.animation_data_clear()
        kwargs["target"] = other.name
    elif setup == "mesh":
        mesh = bpy.data.objects.new("mesh", bpy.data.meshes.new("mesh"))
        scene.collection.objects.link(mesh)
        kwargs["target"] = mesh.name
    elif setup == "no_shared":
        for bone in target.data.bones:
            bone.name = "x_" + bone.name
        scene.motion_align.match = "NAMES"
    elif setup == "short_range":
        kwargs.update(target_start=10, target_end=11)
    elif setup == "missing":
        kwargs["target"] = "nobody"
    before = _state()
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.motion_align.align(**kwargs)
    assert _state() == before


def test_library_linked_target_is_refused(open_sample, tmp_path):
    scene, ref, target = open_sample("karate_pair.blend")
    library = tmp_path / "library.blend"
    bpy.data.libraries.write(str(library), {target}, fake_user=True)
    name = target.name
    target.name = name + "_local"
    with bpy.data.libraries.load(str(library), link=True) as (src, dst):
        dst.objects = [n for n in src.objects if n == name]
    linked = next(o for o in bpy.data.objects if o.library is not None)
    scene.collection.objects.link(linked)
    before = _state()
    with pytest.raises(RuntimeError, match="linked from a library"):
        bpy.ops.motion_align.align(reference=ref.name, target=linked.name)
    assert _state() == before


def test_consistency_check_operator(open_sample):
    scene, ref, _ = open_sample("karate_pair.blend")
    assert bpy.ops.motion_align.consistency_check(reference=ref.name, seed=2) == {"FINISHED"}
    text = scene.motion_align.check_text
    error = float(text.split("L1 error ")[1].split(" %")[0])
    assert error <= WARP_PERCENT


def test_panel_results_and_plot(open_sample):
    _scene, ref, target = open_sample("karate_pair.blend")
    use(anchored=True)
    bpy.ops.motion_align.align(reference=ref.name, target=target.name)
    result = actions.aligned_result(target)
    assert result.result.method == "srvt_r3" and result.result.anchored
    assert len(result.result.joints) > 10 and result.seconds > 0
    image = bpy.data.images[f"Motion Align warp {target.name}"]
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    rgba = pixels.reshape(image.size[1], image.size[0], 4)
    blue = (rgba[..., 2] > 0.6) & (rgba[..., 0] < 0.3)
    assert blue.sum() > 200  # the warp curve is drawn


def test_a_failure_midway_leaves_the_scene_as_it_was(open_sample, monkeypatch):
    _, ref, target = open_sample("karate_pair.blend")
    from motion_align.blender import retime

    calls = {"n": 0}
    original_write = retime._write_keys

    def failing_write(fc, keys):
        calls["n"] += 1
        if calls["n"] == 5:
            raise MemoryError("simulated failure while writing the fifth F-curve")
        original_write(fc, keys)

    monkeypatch.setattr(retime, "_write_keys", failing_write)
    before = _state()
    snapshot = action_snapshot(target.animation_data.action)
    with pytest.raises(RuntimeError, match="simulated failure"):
        bpy.ops.motion_align.align(reference=ref.name, target=target.name)
    assert _state() == before  # no half-built action left, the target plays its action
    assert action_snapshot(target.animation_data.action) == snapshot
    assert "motion_align_original_action" not in target


def test_original_action_survives_save_and_reload(open_sample, tmp_path):
    _, ref, target = open_sample("karate_pair.blend")
    original, name = target.animation_data.action.name, target.name
    bpy.ops.motion_align.align(reference=ref.name, target=name)
    path = tmp_path / "saved.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    assert original in bpy.data.actions and bpy.data.actions[original].use_fake_user
    assert bpy.ops.motion_align.revert(target=name) == {"FINISHED"}
    assert bpy.data.objects[name].animation_data.action.name == original


#: The add-on's warp against the core's on the BVH files (measured 0.0000: the same motions),
#: and the target replayed through it (8e-6 of the height: float32 F-curves).
CROSS_RIG_WARP_PERCENT = 1e-3
CROSS_RIG_HEIGHTS = 1.2e-5


def _rig_pair_target_motion():
    """The Rigify target of karate_rigify_pair.blend as make_samples built it (a Motion)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_samples", ROOT / "blend_samples" / "make_samples.py"
    )
    make_samples = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_samples)
    _, _, tgt_file, _, family, seed, change, *_ = make_samples.RIG_PAIR
    return make_samples.other_rig_bvh(str(DATA / tgt_file), family, seed, change)


def test_another_rig_aligns_through_body_joints_and_the_panel_shows_them(open_sample):
    """The target has Rigify names, other proportions, size and facing."""
    scene, ref, target = open_sample("karate_rigify_pair.blend")
    assert "DEF-forearm.R" in target.pose.bones and "DEF-forearm.R" not in ref.pose.bones
    original = target.animation_data.action
    snapshot = action_snapshot(original)
    assert bpy.ops.motion_align.map_joints(reference=ref.name, target=target.name) == {"FINISHED"}
    s = scene.motion_align
    detected = {r.canonical: (r.reference_bone, r.target_bone) for r in s.joint_map}
    assert detected["forearm.R"] == ("RightForearm", "DEF-forearm.R")
    assert detected["hips"] == ("Hips", "DEF-spine")

    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert actions.aligned_result(target).result.match == "canonical"
    used = {r.canonical: (r.reference_bone, r.target_bone, r.source) for r in s.joint_map}
    assert (
        len(used) == len(actions.aligned_result(target).result.joints) == 19
    )  # karate has no toes
    assert used["upper_arm.L"] == ("LeftArm", "DEF-upper_arm.L", "name")
    assert used["hips"][2] == "name"  # Rigify numbering: "spine" is the hips
    assert used["neck"][2] == "hierarchy"
    assert target.animation_data.action.name == f"{original.name}_aligned"
    assert action_snapshot(original) == snapshot

    # The warp is the core's on the BVH files: rig, size and facing do not change it.
    ref_motion = ma.load_bvh(DATA / "karate_right_arm_1.bvh")
    core = ma.align(ref_motion, _rig_pair_target_motion())
    assert core.result.match == "canonical"
    start, end = action_range(compat.object_action(ref)[0])
    t0, t1 = action_range(original)
    with actions.Playing(target, original, None if not compat.SLOTTED else original.slots[0]):
        tgt_motion = sample_armature(target, t0, t1, scene)
    addon_warp = actions.stored_result(target).warp  # the operator's own
    assert ma.l1_error(addon_warp, core) <= CROSS_RIG_WARP_PERCENT

    # Retimed: the target now plays its original through the warp on the reference's frames.
    retimed = sample_armature(target, start, end, scene)
    expected = addon_warp.apply(tgt_motion)
    distance = np.linalg.norm(retimed.positions - expected.positions, axis=2)
    assert distance.mean() <= CROSS_RIG_HEIGHTS * _height(tgt_motion)

    # An edited row of the list is used by the next align.
    row = next(r for r in s.joint_map if r.canonical == "spine")
    row.target_bone = "DEF-spine.001"
    s.joint_map.remove(next(i for i, r in enumerate(s.joint_map) if r.canonical == "neck"))
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    rows = {r.canonical: r for r in s.joint_map}
    assert "neck" not in rows and len(actions.aligned_result(target).result.joints) == 18


def test_selected_bones_across_rigs_pick_their_body_joints(open_sample):
    scene, ref, target = open_sample("karate_rigify_pair.blend")
    chosen = {"DEF-upper_arm.R", "DEF-forearm.R", "DEF-hand.R", "DEF-spine.003"}
    for bone in target.pose.bones:
        compat.select_pose_bone(bone, bone.name in chosen)
    use(joints_mode="SELECTED")
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    s = scene.motion_align
    assert actions.aligned_result(target).result.match == "canonical" and len(
        actions.aligned_result(target).result.joints
    ) == len(chosen)
    assert {r.target_bone for r in s.joint_map} == chosen
    for bone in target.pose.bones:
        compat.select_pose_bone(bone, False)
    with pytest.raises(RuntimeError, match="no bone of 'karate_2_rigify' is selected"):
        use(joints_mode="SELECTED")
        bpy.ops.motion_align.align(reference=ref.name, target=target.name)
    compat.select_pose_bone(target.pose.bones["ORG-extra.007"], True)  # selected, but no body joint
    with pytest.raises(RuntimeError, match="plays a body joint"):
        use(joints_mode="SELECTED")
        bpy.ops.motion_align.align(reference=ref.name, target=target.name)


def test_selected_bones_of_one_rig(open_sample):
    """Same rig: the target's selected bones that the reference shares (every Blender version:
    5.0 moved the selection onto pose bones)."""
    _scene, ref, target = open_sample("karate_pair.blend")
    chosen = {"RightArm", "RightForearm", "Chest"}
    for bone in target.pose.bones:
        compat.select_pose_bone(bone, bone.name in chosen)
    use(joints_mode="SELECTED")
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert actions.aligned_result(target).result.match == "names"
    assert len(actions.aligned_result(target).result.joints) == len(chosen)


#: A turned and moved armature object gives the warp of the unturned one: measured 0.0000 %
#: (the body frame reads each take in its own heading; the sampled positions differ by rounding).
TURNED_WARP_PERCENT = 1e-3


@pytest.mark.parametrize("blend", ["cmu_131_pair.blend", "karate_rigify_pair.blend"])
def test_a_turned_and_moved_target_gives_the_same_warp(open_sample, blend):
    """The issue's case: the target armature turned by 90 degrees about Z and moved 2 m aside
    (to see both side by side) changed the warp by 214 frames on average before."""
    import math

    _, ref, target = open_sample(blend)
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    first = actions.aligned_result(target).warp
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    target.rotation_euler.z += math.radians(90.0)
    target.location.x += 2.0
    bpy.context.view_layer.update()
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    second = actions.aligned_result(target).warp
    assert ma.l1_error(first, second) < TURNED_WARP_PERCENT
    frames = np.abs(first.samples - second.samples)
    print(f"{blend}: warps differ by {frames.mean():.4f} frames on average, {frames.max():.4f} max")
