"""The three retime modes: Time Curve (an NLA strip with animated strip time) gives Resample's
poses at every reference frame, stays editable and is removed by Revert; every mode leaves the
original actions bit-identical; the before/after toggle; one stable result name."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from motion_align.blender import actions, compat
from motion_align.blender.nla import TRACK_NAME
from motion_align.blender.sampling import action_range, sample_armature

from helpers import action_snapshot, use

#: Time Curve vs Resample poses, x the rig's height (measured 0: float32 keys allowed for).
TIME_CURVE_HEIGHTS = 1e-4
MODES = ("REMAP", "RESAMPLE", "TIME_CURVE")


def _align(ref, target, mode: str) -> None:
    use(retime_mode=mode)
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}


def _reference_frames(ref) -> tuple[int, int]:
    return action_range(compat.object_action(ref)[0])


@pytest.mark.parametrize("blend", ["karate_pair.blend", "cmu_131_pair.blend"])
def test_time_curve_plays_the_resampled_poses(open_sample, blend):
    scene, ref, target = open_sample(blend)
    start, end = _reference_frames(ref)
    _align(ref, target, "RESAMPLE")
    resampled = sample_armature(target, start, end, scene)
    _align(ref, target, "TIME_CURVE")
    anim = target.animation_data
    assert anim.action is None
    track = anim.nla_tracks[TRACK_NAME]
    strip = track.strips[0]
    assert (
        strip.use_animated_time and strip.action.name == actions.stored_result(target).target_action
    )
    curve = strip.fcurves.find("strip_time")
    assert len(curve.keyframe_points) >= end - start + 1  # one key per reference frame
    timed = sample_armature(target, start, end, scene)
    height = np.ptp(resampled.positions[0, :, 2])
    error = np.abs(timed.positions - resampled.positions).max()
    assert error <= TIME_CURVE_HEIGHTS * height, error
    # Nothing of the Resample result is left: the time curve replaced it.
    assert not any(actions.is_ours(a) for a in bpy.data.actions)


def test_the_time_curve_is_editable_and_revert_removes_it(open_sample):
    scene, ref, target = open_sample("karate_pair.blend")
    original = target.animation_data.action
    _align(ref, target, "TIME_CURVE")
    curve = target.animation_data.nla_tracks[TRACK_NAME].strips[0].fcurves.find("strip_time")
    key = curve.keyframe_points[40]
    frame = int(key.co[0])
    key.co[1] += 10.0  # the animator shifts one frame's timing in the Graph Editor
    curve.update()
    scene.frame_set(frame)
    shifted = np.array([b.head for b in target.pose.bones])
    with actions.Playing(target, original, compat.slot_for(original, target)):
        scene.frame_set(round(key.co[1]))
        expected = np.array([b.head for b in target.pose.bones])
    if abs(key.co[1] - round(key.co[1])) < 1e-3:
        assert np.allclose(shifted, expected, atol=1e-3)
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert TRACK_NAME not in target.animation_data.nla_tracks
    assert target.animation_data.action == original
    assert actions.ORIGINAL_ACTION not in target and actions.RESULT not in target


@pytest.mark.parametrize("mode", MODES)
def test_every_mode_leaves_the_originals_bit_identical(open_sample, mode):
    _scene, ref, target = open_sample("karate_pair.blend")
    originals = [compat.object_action(o)[0] for o in (ref, target)]
    snapshots = [action_snapshot(a) for a in originals]
    _align(ref, target, mode)
    _align(ref, target, mode)  # again: replaces its own result
    assert bpy.ops.motion_align.toggle_original(target=target.name) == {"FINISHED"}
    assert bpy.ops.motion_align.toggle_original(target=target.name) == {"FINISHED"}
    assert [action_snapshot(a) for a in originals] == snapshots
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert [action_snapshot(a) for a in originals] == snapshots
    assert compat.object_action(target)[0] == originals[1]
    assert not any(actions.is_ours(a) for a in bpy.data.actions)


@pytest.mark.parametrize("mode", MODES)
def test_before_after_toggle_keeps_the_result(open_sample, mode):
    scene, ref, target = open_sample("karate_pair.blend")
    original = target.animation_data.action
    start, end = _reference_frames(ref)
    before = sample_armature(target, start, end, scene)
    _align(ref, target, mode)
    aligned = sample_armature(target, start, end, scene)
    assert bpy.ops.motion_align.toggle_original(target=target.name) == {"FINISHED"}
    assert actions.showing_original(target)
    assert np.allclose(sample_armature(target, start, end, scene).positions, before.positions)
    assert compat.object_action(target)[0] == original
    assert actions.aligned_result(target) is not None  # kept while the original plays
    assert bpy.ops.motion_align.toggle_original(target=target.name) == {"FINISHED"}
    assert not actions.showing_original(target)
    assert np.allclose(sample_armature(target, start, end, scene).positions, aligned.positions)


def test_align_again_keeps_one_stable_name(open_sample):
    _, ref, target = open_sample("karate_pair.blend")
    name = f"{target.animation_data.action.name}_aligned"
    for mode in ("REMAP", "RESAMPLE", "REMAP", "TIME_CURVE", "REMAP"):
        _align(ref, target, mode)
        if mode != "TIME_CURVE":
            assert target.animation_data.action.name == name
        assert [a.name for a in bpy.data.actions if actions.is_ours(a)] == (
            [] if mode == "TIME_CURVE" else [name]
        )


def test_remap_keeps_hand_set_handle_types_and_shapes(open_sample):
    """A hand-keyed prop retimed in Remap Keys keeps each key's handle types (free, vector,
    aligned) and its handles scaled, not recomputed as automatic ones (foreach_set does not
    carry handle types in Blender 3.4: compat writes them key by key there)."""
    scene, ref, target = open_sample("karate_pair.blend")
    prop = bpy.data.objects.new("Prop", None)
    scene.collection.objects.link(prop)
    for frame in (1, 60, 130, 238):
        prop.location = (frame / 10.0, 0.0, 0.0)
        prop.keyframe_insert("location", index=0, frame=frame)
    action = prop.animation_data.action
    (curve,) = compat.action_fcurves(action, compat.slot_for(action, prop))
    types = ("FREE", "VECTOR", "ALIGNED", "FREE")
    for point, kind in zip(curve.keyframe_points, types, strict=True):
        point.handle_left_type = point.handle_right_type = kind
    curve.keyframe_points[0].handle_right = (20.0, 9.0)  # a hand-drawn ease
    curve.update()
    _align(ref, target, "RESAMPLE")
    assert bpy.ops.motion_align.apply_warp(
        target=target.name, objects="Prop", retime_mode="REMAP"
    ) == {"FINISHED"}  # fmt: skip
    retimed = compat.object_action(prop)[0]
    (moved,) = compat.action_fcurves(retimed, compat.slot_for(retimed, prop))
    assert [p.handle_left_type for p in moved.keyframe_points] == list(types)
    assert [p.handle_right_type for p in moved.keyframe_points] == list(types)
    # The hand-drawn handle keeps its value (its frame offset scaled by the warp's slope).
    assert moved.keyframe_points[0].handle_right[1] == pytest.approx(9.0, abs=1e-4)
