"""Sampling takes: world-space joint positions of an action played on an armature over a frame
range, with the checks of the set-up that come first.

Two paths give the same positions (within 1e-6 of the rig's height, tests/blender): the action's
F-curves evaluated and posed in the compiled core (evaluate.py), used when nothing but the
action's own bone keys moves the bones, and ``frame_set`` per frame otherwise (constraints,
drivers, NLA ...). Either way the scene shows what it showed before: the take is played inside
`Playing`, and the current frame is restored.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import bpy
import numpy as np

from ..core import Motion
from . import compat, evaluate
from .actions import TIME_TRACK, Playing, Take, action_range, take_of

#: How `Sampled.path` names the fast path.
FAST_PATH = "F-curves"
#: How `Sampled.path` names a take sampled before and unchanged since (sample_take's cache).
CACHED = "cached"
#: Takes sampled on the fast path, by a hash of everything their positions depend on
#: (evaluate.ActionInputs.digest, read once for the sampling itself), the range and the fps: a
#: re-solve after a sync point moved evaluates nothing. Numbers only, no Blender data (which
#: undo may free).
_SAMPLED: OrderedDict[tuple, Motion] = OrderedDict()
CACHE_TAKES = 8


def forget_samples() -> None:
    """Empties sample_take's cache (a file loaded: other data under the same names)."""
    _SAMPLED.clear()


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


def _fps(scene: bpy.types.Scene) -> float:
    return scene.render.fps / scene.render.fps_base


def _frame_set_positions(obj, frames, scene) -> np.ndarray:
    bones = obj.pose.bones
    n = len(bones)
    leaves = np.array([i for i, b in enumerate(bones) if not b.children], dtype=np.int64)
    out = np.empty((len(frames), n + leaves.size, 3), dtype=np.float64)
    heads = np.empty(3 * n, dtype=np.float32)
    tails = np.empty(3 * n, dtype=np.float32)
    current, subframe = scene.frame_current, scene.frame_subframe
    try:
        for k, f in enumerate(frames):
            scene.frame_set(int(f))
            bones.foreach_get("head", heads)
            bones.foreach_get("tail", tails)
            m = np.array(obj.matrix_world, dtype=np.float64)
            local = np.concatenate([heads.reshape(n, 3), tails.reshape(n, 3)[leaves]])
            out[k] = local @ m[:3, :3].T + m[:3, 3]
    finally:
        scene.frame_set(current, subframe=subframe)
    return out


def sample_armature(
    obj: bpy.types.Object, frame_start: int, frame_end: int, scene: bpy.types.Scene
) -> Motion:
    """World-space bone heads (and leaf tails) of `obj` at every frame of [frame_start,
    frame_end] as the scene plays it now (its action, NLA, constraints: ``frame_set``). The
    scene's current frame is restored afterwards. fps is the scene's."""
    frames = range(int(frame_start), int(frame_end) + 1)
    out = _frame_set_positions(obj, frames, scene)
    return Motion(out, joint_names(obj), _fps(scene), parents=joint_parents(obj))


@dataclass
class Sampled:
    """A take sampled over a range, and which path sampled it (FAST_PATH, or "frame_set: "
    and why the fast path could not)."""

    motion: Motion
    frame_range: tuple[int, int]
    path: str


def sample_take(scene: bpy.types.Scene, take: Take, frame_range: tuple[int, int]) -> Sampled:
    """`take` (its action on its armature) sampled at every frame of `frame_range`, whatever the
    armature plays now; the scene shows the same afterwards."""
    obj = take.obj
    start, end = frame_range
    frames = np.arange(int(start), int(end) + 1, dtype=np.float64)
    reason = evaluate.obstacle(obj, take.action, take.slot, own_track=obj.get(TIME_TRACK))
    key = None
    if reason is None:
        try:
            inputs = evaluate.read_action(obj, take.action, take.slot)
        except evaluate.FrameSetNeeded as exc:
            reason = str(exc)
    if reason is None:
        key = (inputs.digest(), int(start), int(end), _fps(scene))
        if key in _SAMPLED:
            _SAMPLED.move_to_end(key)
            return Sampled(_SAMPLED[key], (int(start), int(end)), CACHED)
        positions = evaluate.positions(inputs, frames)
        path = FAST_PATH
    if reason is not None:
        current, subframe = scene.frame_current, scene.frame_subframe
        try:
            with Playing(obj, take.action, take.slot):
                positions = _frame_set_positions(obj, frames, scene)
        finally:  # shown again as it was: its own action, at its frame
            scene.frame_set(current, subframe=subframe)
        path = f"frame_set: {reason}"
    motion = Motion(positions, joint_names(obj), _fps(scene), parents=joint_parents(obj))
    if key is not None and path == FAST_PATH:
        _SAMPLED[key] = motion
        while len(_SAMPLED) > CACHE_TAKES:
            _SAMPLED.popitem(last=False)
    return Sampled(motion, (int(start), int(end)), path)


def sample_pose(scene: bpy.types.Scene, obj: bpy.types.Object) -> Motion:
    """The armature's current pose as a one-frame motion (for the joint mapping of a rig without
    animation)."""
    frame = scene.frame_current
    positions = _frame_set_positions(obj, [frame], scene)
    return Motion(positions, joint_names(obj), _fps(scene), parents=joint_parents(obj))


def check_armature(obj: bpy.types.Object | None, role: str, needs_action: bool = True) -> None:
    """ValueError unless `obj` is an editable armature (with an action, if `needs_action`)."""
    if obj is None:
        raise ValueError(f"choose a {role} armature")
    if obj.type != "ARMATURE":
        raise ValueError(f"{role} '{obj.name}' is a {obj.type.lower()}, not an armature")
    if obj.library is not None or getattr(obj, "override_library", None) is not None:
        raise ValueError(
            f"{role} '{obj.name}' is linked from a library and cannot be changed; "
            "make it local first"
        )
    if needs_action and compat.object_action(obj)[0] is None and obj.get(TIME_TRACK) is None:
        raise ValueError(
            f"{role} '{obj.name}' plays no action: choose one in Takes, or animate it first"
        )


def check_range(
    frame_range: tuple[int, int], role: str, action: bpy.types.Action | None = None
) -> tuple[int, int]:
    """The range as whole frames; ValueError when it has fewer than 3 frames or, with
    `action`, reaches outside the action's frame range."""
    start, end = (int(v) for v in frame_range)
    if end - start + 1 < 3:
        raise ValueError(
            f"the {role} frame range {start}-{end} has {max(end - start + 1, 0)} "
            "frames; at least 3 are needed"
        )
    if action is not None:
        a0, a1 = action_range(action)
        if start < a0 or end > a1:
            raise ValueError(
                f"the {role} frame range {start}-{end} reaches outside the action "
                f"'{action.name}' (frames {a0}-{a1})"
            )
    return start, end


@dataclass
class SampledPair:
    """Both takes sampled over their ranges (the target's original take, also after an earlier
    align)."""

    reference: Sampled
    target: Sampled
    reference_take: Take
    target_take: Take

    @property
    def reference_range(self) -> tuple[int, int]:
        return self.reference.frame_range

    @property
    def target_range(self) -> tuple[int, int]:
        return self.target.frame_range


def resolve_takes(
    reference: bpy.types.Object,
    target: bpy.types.Object,
    reference_action: bpy.types.Action | None = None,
    target_action: bpy.types.Action | None = None,
) -> tuple[Take, Take]:
    """The reference and target takes (the actions default to what each plays; the target's
    stands for its original take after an earlier align). ValueError for a wrong set-up: not
    armatures, no action, or one take on both sides."""
    check_armature(reference, "reference", needs_action=reference_action is None)
    check_armature(target, "target", needs_action=target_action is None)
    ref = take_of(reference, reference_action, "reference")
    tgt = take_of(target, target_action, "target")
    if ref.obj == tgt.obj and ref.action == tgt.action:
        raise ValueError(
            f"the reference and the target are the same take ('{ref.label}'): choose another "
            "armature or another action"
        )
    return ref, tgt


def sample_for_mapping(scene, obj, role: str, action=None, frame_range=None) -> Motion:
    """`obj`'s take (`action`, default what it plays) over its range, or its current pose when it
    plays nothing: enough to map its bones onto the body joints."""
    check_armature(obj, role, needs_action=False)
    if action is None and compat.object_action(obj)[0] is None and obj.get(TIME_TRACK) is None:
        return sample_pose(scene, obj)
    take = take_of(obj, action, role)
    r = check_range(frame_range or action_range(take.action), role, take.action)
    return sample_take(scene, take, r).motion


@dataclass(frozen=True)
class TakePair:
    """The two takes of an align, as the panel and the operators choose them: each an armature,
    its action (None: the armature's own take, actions.armature_take) and its frame range (None:
    the action's)."""

    reference: bpy.types.Object | None
    target: bpy.types.Object | None
    reference_action: bpy.types.Action | None = None
    target_action: bpy.types.Action | None = None
    reference_range: tuple[int, int] | None = None
    target_range: tuple[int, int] | None = None


def sample_pair(scene, pair: TakePair) -> SampledPair:
    """Checks both takes and their ranges (ValueError), then samples them."""
    ref, tgt = resolve_takes(pair.reference, pair.target, pair.reference_action, pair.target_action)
    r = check_range(pair.reference_range or action_range(ref.action), "reference", ref.action)
    t = check_range(pair.target_range or action_range(tgt.action), "target", tgt.action)
    return SampledPair(sample_take(scene, ref, r), sample_take(scene, tgt, t), ref, tgt)
