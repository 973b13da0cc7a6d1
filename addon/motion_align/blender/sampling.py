"""Sampling armatures: world-space joint positions over a frame range."""

from __future__ import annotations

import bpy
import numpy as np

from ..core import Motion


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
