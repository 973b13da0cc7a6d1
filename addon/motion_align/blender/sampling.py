"""Sampling armatures: world-space joint positions over a frame range, with the checks of the
set-up that come first."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np

from .. import core
from ..core import Motion
from . import compat
from .actions import Playing, action_range, original_action


def joint_names(obj: bpy.types.Object) -> list[str]:
    """Joints of an armature as sampling names them: every bone's head by the bone's name, and the
    tail of every bone without children as ``<bone>_end`` (like BVH End Sites)."""
    bones = obj.pose.bones
    return [b.name for b in bones] + [b.name + "_end" for b in bones if not b.children]


def joint_parents(obj: bpy.types.Object) -> list[int]:
    """Parent of each joint of joint_names(obj): a bone's parent bone (-1 for roots), and for a
    leaf tail ``<bone>_end`` its bone."""
    bones = obj.pose.bones
    index = {b.name: i for i, b in enumerate(bones)}
    heads = [index[b.parent.name] if b.parent is not None else -1 for b in bones]
    return heads + [index[b.name] for b in bones if not b.children]


def sample_armature(
    obj: bpy.types.Object, frame_start: int, frame_end: int, scene: bpy.types.Scene
) -> Motion:
    """World-space bone heads (and leaf tails) of `obj` at every frame of [frame_start, frame_end].

    The scene's current frame is restored afterwards. fps is the scene's.
    """
    bones = obj.pose.bones
    n = len(bones)
    leaves = np.array([i for i, b in enumerate(bones) if not b.children], dtype=np.int64)
    frames = range(int(frame_start), int(frame_end) + 1)
    out = np.empty((len(frames), n + leaves.size, 3), dtype=np.float64)
    heads = np.empty(3 * n, dtype=np.float32)
    tails = np.empty(3 * n, dtype=np.float32)
    current, subframe = scene.frame_current, scene.frame_subframe
    try:
        for k, f in enumerate(frames):
            scene.frame_set(f)
            bones.foreach_get("head", heads)
            bones.foreach_get("tail", tails)
            m = np.array(obj.matrix_world, dtype=np.float64)
            local = np.concatenate([heads.reshape(n, 3), tails.reshape(n, 3)[leaves]])
            out[k] = local @ m[:3, :3].T + m[:3, 3]
    finally:
        scene.frame_set(current, subframe=subframe)
    fps = scene.render.fps / scene.render.fps_base
    return Motion(out, joint_names(obj), fps, parents=joint_parents(obj))


def check_armature(obj: bpy.types.Object | None, role: str) -> None:
    """ValueError unless `obj` is an editable armature with an action."""
    if obj is None:
        raise ValueError(f"choose a {role} armature")
    if obj.type != "ARMATURE":
        raise ValueError(f"{role} '{obj.name}' is a {obj.type.lower()}, not an armature")
    if obj.library is not None or getattr(obj, "override_library", None) is not None:
        raise ValueError(
            f"{role} '{obj.name}' is linked from a library and cannot be changed; "
            "make it local first"
        )
    if obj.animation_data is None or obj.animation_data.action is None:
        raise ValueError(f"{role} '{obj.name}' has no action to align")


def check_range(frame_range: tuple[int, int], role: str) -> tuple[int, int]:
    """The range as whole frames; ValueError when it has fewer than 3."""
    start, end = (int(v) for v in frame_range)
    if end - start + 1 < 3:
        raise ValueError(
            f"the {role} frame range {start}-{end} has {max(end - start + 1, 0)} "
            "frames; at least 3 are needed"
        )
    return start, end


@dataclass
class SampledPair:
    """Both armatures sampled over their ranges (the target playing its original action)."""

    reference: core.Motion
    target: core.Motion
    reference_range: tuple[int, int]
    target_range: tuple[int, int]
    target_action: bpy.types.Action
    target_slot: object | None


def sample_pair(scene, reference, target, reference_range=None, target_range=None) -> SampledPair:
    """Checks both armatures and their ranges (ValueError), then samples them."""
    check_armature(reference, "reference")
    check_armature(target, "target")
    ref_action, _ = compat.object_action(reference)
    tgt_action, tgt_slot = original_action(target)
    r0, r1 = check_range(reference_range or action_range(ref_action), "reference")
    t0, t1 = check_range(target_range or action_range(tgt_action), "target")
    ref_motion = sample_armature(reference, r0, r1, scene)
    with Playing(target, tgt_action, tgt_slot):
        tgt_motion = sample_armature(target, t0, t1, scene)
    return SampledPair(ref_motion, tgt_motion, (r0, r1), (t0, t1), tgt_action, tgt_slot)
