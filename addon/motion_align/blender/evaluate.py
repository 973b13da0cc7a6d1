"""Sampling an action on an armature without ``frame_set``: its F-curves read with foreach_get,
evaluated and posed by forward kinematics in the compiled core. This holds only where nothing but
the action's transform keys moves the bones; `obstacle` says what else would, and sampling then
falls back to ``frame_set`` (sampling.py)."""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass

import bpy
import numpy as np

from ..core import animation
from . import compat

#: The pose bone channels the fast path evaluates, and their widths.
CHANNELS = {
    "location": 3,
    "rotation_quaternion": 4,
    "rotation_euler": 3,
    "rotation_axis_angle": 4,
    "scale": 3,
}
_BONE_PATH = re.compile(r'^pose\.bones\["((?:[^"\\]|\\.)*)"\]\.(\w+)$')
_BONE_PROP = re.compile(r'^pose\.bones\["((?:[^"\\]|\\.)*)"\]\[')
_KEY_ARRAYS = ("co", "handle_left", "handle_right")
_BEZIER = animation.INTERPOLATIONS["BEZIER"]
#: Object channels: an action that moves the armature object itself changes matrix_world.
_OBJECT_TRANSFORMS = re.compile(r"^(delta_)?(location|rotation_\w+|scale)$")


def _bone_name(quoted: str) -> str:
    return quoted.replace('\\"', '"').replace("\\\\", "\\")


def obstacle(
    obj: bpy.types.Object, action: bpy.types.Action, slot, own_track: str | None = None
) -> str | None:
    """Why `action` on `obj` cannot be evaluated without frame_set, or None when it can: the
    object or a bone has constraints, drivers, an NLA track, a parent, partial inheritance, or
    the action has curves beyond bone transforms (modifiers, easing, baked samples, object
    motion). `own_track` names an NLA track of this add-on's that plays the same action."""
    if any(not c.mute for c in obj.constraints):
        return f"'{obj.name}' has object constraints"
    if obj.parent is not None:
        return f"'{obj.name}' has a parent"
    for holder, what in ((obj, "object"), (obj.data, "armature")):
        anim = holder.animation_data
        if anim is not None and len(anim.drivers):
            return f"the {what} '{holder.name}' has drivers"
    anim = obj.animation_data
    if anim is not None:
        if any(not t.mute and t.name != own_track for t in anim.nla_tracks):
            return f"'{obj.name}' has NLA tracks"
        if anim.action_influence != 1.0 or anim.action_blend_type != "REPLACE":
            return f"'{obj.name}' blends its action (influence or blending)"
    for pb in obj.pose.bones:
        if any(not c.mute for c in pb.constraints):
            return f"bone '{pb.name}' has constraints"
        bone = pb.bone
        if (
            bone.inherit_scale != "FULL"
            or not bone.use_inherit_rotation
            or not bone.use_local_location
            or bone.use_relative_parent
        ):
            return f"bone '{pb.name}' does not inherit its parent's transform fully"
    for fc in compat.action_fcurves(action, slot):
        if fc.mute:
            continue
        path = fc.data_path
        match = _BONE_PATH.match(path)
        if match is None:
            if _BONE_PROP.match(path) or path.startswith('["'):
                continue  # custom properties: they move no bone without drivers
            if _OBJECT_TRANSFORMS.match(path):
                return "the action moves the armature object"
            return f"the action animates '{path}'"
        if match.group(2) not in CHANNELS:
            return f"the action animates '{path}'"
        if len(fc.modifiers):
            return f"'{path}' has F-curve modifiers"
        if not len(fc.keyframe_points):
            if len(fc.sampled_points):
                return f"'{path}' holds baked samples"
            continue
        if fc.extrapolation not in animation.EXTRAPOLATIONS:
            return f"'{path}' has {fc.extrapolation.lower()} extrapolation"
    return None  # the keys' interpolation: sample_action checks it as it reads them


class FrameSetNeeded(ValueError):
    """sample_action met keys it does not evaluate (easing interpolation); the message says
    which."""


def _pose_values(bones, name: str, width: int) -> np.ndarray:
    values = np.empty(len(bones) * width, dtype=np.float32)
    bones.foreach_get(name, values)
    return values.reshape(len(bones), width).astype(np.float64)


@dataclass
class ActionInputs:
    """Everything the fast path's positions depend on, read from Blender once: the evaluated
    curves' keys (one buffer per attribute), their interpolation, offsets, extrapolation and
    targets (channel, bone, component), the bones' current pose values, their rest matrices,
    lengths, parents, rotation modes, connected and leaf bones, and the object's matrix."""

    keys: dict[str, np.ndarray]
    codes: np.ndarray
    offsets: np.ndarray
    extrapolations: list
    targets: list[tuple[str, int, int]]
    values: dict[str, np.ndarray]
    rest: np.ndarray
    lengths: np.ndarray
    parents: list[int]
    modes: list[str]
    connected: list[int]
    leaves: list[int]
    matrix: np.ndarray

    def digest(self) -> str:
        """A hash of every input: two takes with equal digests sample alike (sampling's
        cache key)."""
        h = hashlib.blake2b(digest_size=16)
        arrays = [*self.keys.values(), self.codes, self.offsets, *self.values.values(),
                  self.rest, self.lengths, self.matrix]  # fmt: skip
        for a in arrays:
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(repr((self.extrapolations, self.targets, self.parents, self.modes,
                       self.connected, self.leaves)).encode())  # fmt: skip
        return h.hexdigest()


def read_action(obj: bpy.types.Object, action: bpy.types.Action, slot) -> ActionInputs:
    """The inputs of `action` evaluated on `obj` (call only when obstacle() is None).
    FrameSetNeeded when a curve has keys with easing interpolation."""
    bones = obj.pose.bones
    index = {b.name: i for i, b in enumerate(bones)}
    n = len(bones)
    values = {name: _pose_values(bones, name, w) for name, w in CHANNELS.items()}
    chosen = []  # (F-curve, channel, bone, component) of each curve evaluated
    for fc in compat.action_fcurves(action, slot):
        match = _BONE_PATH.match(fc.data_path)
        if fc.mute or match is None or match.group(2) not in CHANNELS:
            continue
        bone = index.get(_bone_name(match.group(1)))
        if bone is None or not len(fc.keyframe_points):
            continue
        if not 0 <= fc.array_index < CHANNELS[match.group(2)]:
            continue
        chosen.append((fc, match.group(2), bone, fc.array_index))
    # Every curve's keys read straight into one buffer per attribute (no per-curve arrays).
    sizes = np.array([len(fc.keyframe_points) for fc, *_ in chosen], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int32)
    total = int(offsets[-1])
    codes = np.empty(total, dtype=np.int32)
    keys = {name: np.empty(2 * total, dtype=np.float32) for name in _KEY_ARRAYS}
    for c, (fc, *_) in enumerate(chosen):
        a, b = int(offsets[c]), int(offsets[c + 1])
        points = fc.keyframe_points
        points.foreach_get("interpolation", codes[a:b])
        if codes[a:b].max() > _BEZIER:
            raise FrameSetNeeded(f"'{fc.data_path}' uses easing interpolation")
        points.foreach_get("co", keys["co"][2 * a : 2 * b])
        if (codes[a:b] == _BEZIER).any():  # handles matter only around Bezier keys
            points.foreach_get("handle_left", keys["handle_left"][2 * a : 2 * b])
            points.foreach_get("handle_right", keys["handle_right"][2 * a : 2 * b])
        else:
            keys["handle_left"][2 * a : 2 * b] = keys["co"][2 * a : 2 * b]
            keys["handle_right"][2 * a : 2 * b] = keys["co"][2 * a : 2 * b]
    data_bones = obj.data.bones
    rest = np.empty(16 * n, dtype=np.float32)
    lengths = np.empty(n, dtype=np.float32)
    bone_order = [data_bones[b.name] for b in bones]  # pose bones and bones by name
    for i, bone in enumerate(bone_order):
        rest[16 * i : 16 * i + 16] = np.array(bone.matrix_local, dtype=np.float32).ravel()
        lengths[i] = bone.length
    return ActionInputs(
        keys=keys,
        codes=codes,
        offsets=offsets,
        extrapolations=[animation.EXTRAPOLATIONS[fc.extrapolation] for fc, *_ in chosen],
        targets=[(name, bone, component) for _, name, bone, component in chosen],
        values=values,
        rest=rest.reshape(n, 4, 4),
        lengths=lengths,
        parents=[index[b.parent.name] if b.parent is not None else -1 for b in bones],
        modes=[b.rotation_mode for b in bones],
        connected=[i for i, b in enumerate(bones) if b.bone.use_connect],
        leaves=[i for i, b in enumerate(bones) if not b.children],
        matrix=np.array(obj.matrix_world, dtype=np.float64),
    )


def positions(inputs: ActionInputs, frames: np.ndarray) -> np.ndarray:
    """World positions (F, N, 3) of sampling.joint_names(obj) (bone heads, then the tails of
    leaf bones) at `frames`, from the inputs read_action gave. Touches no Blender data."""
    frames = np.asarray(frames, dtype=np.float64)
    if inputs.targets:
        sampled = animation.evaluate_curves(
            inputs.keys["co"],
            inputs.keys["handle_left"],
            inputs.keys["handle_right"],
            inputs.codes,
            inputs.offsets,
            inputs.extrapolations,
            frames,
        )
    else:
        sampled = np.empty((frames.size, 0))
    per_frame = {
        name: np.repeat(v[None], frames.size, axis=0) for name, v in inputs.values.items()
    }  # (F, B, width)
    for column, (name, bone, component) in enumerate(inputs.targets):
        per_frame[name][:, bone, component] = sampled[:, column]
    per_frame["location"][:, inputs.connected] = 0.0  # Blender ignores a connected bone's location
    n = len(inputs.modes)
    rotation = np.zeros((frames.size, n, 4))
    for b, mode in enumerate(inputs.modes):
        if mode == "QUATERNION":
            rotation[:, b] = per_frame["rotation_quaternion"][:, b]
        elif mode == "AXIS_ANGLE":
            rotation[:, b] = per_frame["rotation_axis_angle"][:, b]
        else:
            rotation[:, b, :3] = per_frame["rotation_euler"][:, b]
    return animation.pose_positions(
        inputs.rest,
        inputs.lengths,
        inputs.parents,
        inputs.modes,
        inputs.matrix,
        per_frame["location"],
        rotation,
        per_frame["scale"],
        inputs.leaves,
    )


def sample_action(
    obj: bpy.types.Object, action: bpy.types.Action, slot, frames: np.ndarray
) -> np.ndarray:
    """World positions (F, N, 3) of sampling.joint_names(obj) (bone heads, then the tails of
    leaf bones) at `frames`, with `action` evaluated on `obj`'s bones; call only when
    obstacle() is None. Bones the action does not animate keep their current pose values.
    FrameSetNeeded when a curve has keys with easing interpolation."""
    return positions(read_action(obj, action, slot), frames)
