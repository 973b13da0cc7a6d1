"""Apply Warp to Selected: a prop, a camera and shape keys animated with the take follow the
target's warp in every retime mode, toggle with it and are reverted with it; their original
actions stay bit-identical."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from motion_align.blender import actions, compat
from motion_align.core.retime import TimeMap

from helpers import action_snapshot

#: The follower's value at phi(F), x the span of its curve (measured 0: float32 keys allowed for).
FOLLOW_SPAN = 1e-4


def _props(scene):
    """A keyed empty (the sword), a camera and a mesh with a keyed shape key, over the take."""
    sword = bpy.data.objects.new("Sword", None)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    mesh = bpy.data.meshes.new("Face")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
    face = bpy.data.objects.new("Face", mesh)
    for obj in (sword, camera, face):
        scene.collection.objects.link(obj)
    face.shape_key_add(name="Basis")
    smile = face.shape_key_add(name="Smile")
    for frame in (1, 60, 130, 238):
        sword.location = (frame / 7.0, np.sin(frame / 20.0), 0.0)
        sword.keyframe_insert("location", frame=frame)
        camera.rotation_euler = (0.0, 0.0, frame / 100.0)
        camera.keyframe_insert("rotation_euler", frame=frame)
        smile.value = (frame % 3) / 2.0
        smile.keyframe_insert("value", frame=frame)
    return sword, camera, face


def _channels(sword, camera, face):
    """(ID, data path, index, read the value now) of each followed channel."""
    keys = face.data.shape_keys
    return [
        (sword, "location", 0, lambda: sword.location[0]),
        (sword, "location", 1, lambda: sword.location[1]),
        (camera, "rotation_euler", 2, lambda: camera.rotation_euler[2]),
        (keys, 'key_blocks["Smile"].value', 0, lambda: keys.key_blocks["Smile"].value),
    ]


def _curve(owner, path, index, action):
    slot = compat.slot_for(action, owner, compat.id_type(owner))
    return next(
        fc
        for fc in compat.action_fcurves(action, slot)
        if fc.data_path == path and fc.array_index == index
    )


@pytest.mark.parametrize("mode", ["REMAP", "RESAMPLE", "TIME_CURVE"])
def test_props_cameras_and_shape_keys_follow_the_warp(open_sample, mode):
    scene, ref, target = open_sample("karate_pair.blend")
    sword, camera, face = _props(scene)
    channels = _channels(sword, camera, face)
    originals = {id(o): compat.object_action(o)[0] for o, *_ in channels}
    snapshots = {k: action_snapshot(a) for k, a in originals.items()}
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert bpy.ops.motion_align.apply_warp(
        target=target.name, objects="Sword,Camera,Face", retime_mode=mode
    ) == {"FINISHED"}  # fmt: skip
    result = actions.aligned_result(target)
    timemap = TimeMap(result.warp, result.reference_range[0], result.target_range[0])
    frames = np.arange(result.reference_range[0], result.reference_range[1] + 1, 7)
    for owner, path, index, read in channels:
        assert owner.get(actions.FOLLOWS) == target.name
        curve = _curve(owner, path, index, originals[id(owner)])
        span = np.ptp([k.co[1] for k in curve.keyframe_points]) or 1.0
        if mode == "REMAP":  # keys moved through the warp: the curve's shape between them moves
            retimed = _curve(owner, path, index, compat.object_action(owner)[0])
            moved = np.array([k.co[0] for k in retimed.keyframe_points])
            old = np.array([k.co[0] for k in curve.keyframe_points])
            assert np.allclose(moved, timemap.reference_frame(old), atol=1e-3)
            continue
        for frame, source in zip(frames, timemap.target_frame(frames), strict=False):
            scene.frame_set(int(frame))
            assert abs(read() - curve.evaluate(source)) <= FOLLOW_SPAN * span, (path, frame)
    # The toggle shows the followers' originals with the target's.
    assert bpy.ops.motion_align.toggle_original(target=target.name) == {"FINISHED"}
    assert all(actions.showing_original(o) for o, *_ in channels)
    assert bpy.ops.motion_align.toggle_original(target=target.name) == {"FINISHED"}
    assert not any(actions.showing_original(o) for o, *_ in channels)
    # Revert puts every follower back.
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    for owner, *_ in channels:
        assert compat.object_action(owner)[0] == originals[id(owner)]
        assert actions.FOLLOWS not in owner
    assert {k: action_snapshot(a) for k, a in originals.items()} == snapshots
    assert not any(actions.is_ours(a) for a in bpy.data.actions)


def test_apply_warp_needs_a_result_and_an_animated_object(open_sample):
    scene, ref, target = open_sample("karate_pair.blend")
    with pytest.raises(RuntimeError, match="has no aligned result: align it first"):
        bpy.ops.motion_align.apply_warp(target=target.name, objects=ref.name)
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    still = bpy.data.objects.new("Still", None)
    scene.collection.objects.link(still)
    with pytest.raises(RuntimeError, match="no other selected object is animated"):
        bpy.ops.motion_align.apply_warp(target=target.name, objects="Still")
