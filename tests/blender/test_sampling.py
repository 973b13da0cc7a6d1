"""Sampling a take without frame_set: the F-curves evaluated and the bones posed in the compiled
core give frame_set's positions, on the samples and on every rotation mode; rigs where something
else moves the bones take the frame_set path and say why; the scene shows the same afterwards."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from motion_align.blender import compat
from motion_align.blender.actions import Take
from motion_align.blender.sampling import FAST_PATH, sample_armature, sample_take

#: Fast path vs frame_set, x the rig's height (float32 F-curves both ways; 3.5e-7 measured).
FAST_HEIGHTS = 5.3e-7


def _height(positions: np.ndarray) -> float:
    return float(np.ptp(positions[..., 2]))


def _compare(scene, obj, frames):
    action, slot = compat.object_action(obj)
    fast = sample_take(scene, Take(obj, action, slot), frames)
    assert fast.path == FAST_PATH
    slow = sample_armature(obj, *frames, scene)
    assert fast.motion.joint_names == slow.joint_names
    error = np.abs(fast.motion.positions - slow.positions).max()
    assert error <= FAST_HEIGHTS * _height(slow.positions), error
    return error


@pytest.mark.parametrize(
    "blend",
    [
        "karate_pair.blend",
        "cmu_131_pair.blend",
        "cmu_07_08_walks.blend",
        "karate_rigify_pair.blend",
    ],
)
def test_fast_sampling_equals_frame_set_on_the_samples(open_sample, blend):
    scene, ref, tgt = open_sample(blend)
    for obj in (ref, tgt):
        action, _ = compat.object_action(obj)
        start, end = (round(v) for v in action.frame_range)
        _compare(scene, obj, (start, min(end, start + 150)))


def _armature(name: str, modes: list[str]):
    """A chain of bones with rolls and bends, one per rotation mode, keyed with random values
    (Bezier with auto handles, and linear / constant segments) on every channel."""
    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.location = (0.3, -0.2, 0.1)
    obj.rotation_euler = (0.1, 0.2, 0.3)
    bpy.ops.object.mode_set(mode="EDIT")
    parent = None
    rng = np.random.default_rng(5)
    for i, _mode in enumerate(modes):
        bone = data.edit_bones.new(f"b{i}")
        bone.head = (0.0, 0.1 * i, 0.4 * i) if parent is None else parent.tail
        bone.tail = tuple(np.array(bone.head) + rng.normal(0, 0.3, 3) + (0, 0, 0.4))
        bone.roll = float(rng.uniform(-1, 1))
        bone.parent = parent
        bone.use_connect = parent is not None and i % 2 == 0
        parent = bone
    bpy.ops.object.mode_set(mode="OBJECT")
    for i, mode in enumerate(modes):
        pb = obj.pose.bones[f"b{i}"]
        pb.rotation_mode = mode
        for frame in range(1, 40, 6):
            pb.location = rng.normal(0, 0.1, 3)
            pb.scale = 1 + rng.normal(0, 0.1, 3)
            pb.rotation_quaternion = rng.normal(0, 1, 4)
            pb.rotation_euler = rng.normal(0, 1, 3)
            pb.rotation_axis_angle = [rng.uniform(-2, 2), *rng.normal(0, 1, 3)]
            for path in ("location", "scale", _ROTATION[mode]):
                pb.keyframe_insert(path, frame=frame)
    action = obj.animation_data.action
    for k, fc in enumerate(compat.action_fcurves(action, compat.object_action(obj)[1])):
        if k % 5 == 1:
            fc.keyframe_points[2].interpolation = "LINEAR"
        if k % 7 == 3:
            fc.keyframe_points[3].interpolation = "CONSTANT"
        if k % 4 == 2:
            fc.extrapolation = "LINEAR"
    return obj


_ROTATION = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}
_ROTATION.update({m: "rotation_euler" for m in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")})


def test_fast_sampling_on_every_rotation_mode():
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    obj = _armature("modes", list(_ROTATION))
    _compare(scene, obj, (-5, 45))  # extrapolated before the first and after the last key


def test_rigs_with_constraints_take_frame_set_and_say_why(open_sample):
    scene, ref, _ = open_sample("karate_pair.blend")
    bone = ref.pose.bones[3]
    bone.constraints.new("COPY_ROTATION").target = ref
    action, slot = compat.object_action(ref)
    sampled = sample_take(scene, Take(ref, action, slot), (1, 20))
    assert sampled.path == f"frame_set: bone '{bone.name}' has constraints"
    expected = sample_armature(ref, 1, 20, scene)
    assert np.array_equal(sampled.motion.positions, expected.positions)


def test_sampling_another_take_leaves_the_scene_as_it_was(open_sample):
    """Another action sampled on an armature (both paths): the armature plays what it played,
    at the frame it was at."""
    scene, ref, tgt = open_sample("karate_pair.blend")
    other, other_slot = compat.object_action(tgt)
    playing = compat.object_action(ref)
    scene.frame_set(17)
    for constrained in (False, True):
        if constrained:
            ref.constraints.new("COPY_LOCATION")
        sampled = sample_take(scene, Take(ref, other, compat.slot_for(other, ref)), (1, 30))
        assert sampled.path.startswith("frame_set") == constrained
        assert compat.object_action(ref) == playing
        assert scene.frame_current == 17
    heads = np.array([b.head for b in ref.pose.bones])
    scene.frame_set(17)
    assert np.allclose(heads, np.array([b.head for b in ref.pose.bones]))
    assert other_slot is None or compat.object_action(tgt)[1] == other_slot


def test_easing_keys_take_frame_set_and_say_why(open_sample):
    scene, ref, _ = open_sample("karate_pair.blend")
    action, slot = compat.object_action(ref)
    curve = compat.action_fcurves(action, slot)[4]
    curve.keyframe_points[2].interpolation = "SINE"
    sampled = sample_take(scene, Take(ref, action, slot), (1, 20))
    assert sampled.path == f"frame_set: '{curve.data_path}' uses easing interpolation"
    assert np.array_equal(sampled.motion.positions, sample_armature(ref, 1, 20, scene).positions)
