"""Import Take: a BVH file through the library's own reader becomes a new action on an armature
the animator already has (bones by name, or through the canonical body joints onto another
rig), or on a new armature built from the file. Several files, one action each; every earlier
take keeps a fake user, so that importing never loses one. A C3D marker take comes in as
animated empties, one per marker."""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass

import bpy
import numpy as np

from .. import core
from ..core.retarget import PosedTake, RigRest, by_names, rest_positions, take_onto_rig
from ..core.transfer import bone_channels, rig_of_rest
from . import compat

#: Pose-bone channels per rotation mode: (data path, the channel values used of the 4).
_ROTATION_PATHS = {
    "QUATERNION": ("rotation_quaternion", 4),
    "AXIS_ANGLE": ("rotation_axis_angle", 4),
}
#: A new armature's bones shorter than this share of the skeleton are given this length.
_SHORTEST_BONE = 0.01


@dataclass(frozen=True)
class ImportedTake:
    """What an import did: the armature, the new action, how bones were matched."""

    armature: str
    action: str
    frames: int
    fps: float
    match: str
    bones: int
    mapping: tuple[tuple[str, str], ...]
    created: bool
    scene_fps: float = 0.0
    real_time: bool = False
    notes: tuple[str, ...] = ()  #: what the reader left out or filled (a C3D file's gaps)

    def summary(self) -> str:
        if self.match == "markers":
            line = (
                f"imported '{self.armature}': {self.bones} markers as animated empties, "
                f"{self.frames} frames at {self.fps:g} fps"
            )
            return line + "".join(f"; {note}" for note in self.notes)
        how = (
            f"{self.bones} bones by name"
            if self.match == "names"
            else f"{self.bones} bones through the body joints"
        )
        made = "a new armature " if self.created else ""
        line = (
            f"imported '{self.action}' onto {made}'{self.armature}': {self.frames} frames at "
            f"{self.fps:g} fps, {how}"
        )
        if not self.real_time and self.scene_fps and abs(self.scene_fps - self.fps) > 1e-6:
            line += (
                f"; one key per frame: at the scene's {self.scene_fps:g} fps it plays "
                f"{self.fps / self.scene_fps:.2g}x slower than recorded (Real Time keys it at "
                "its own rate)"
            )
        return line


def rig_rest(obj: bpy.types.Object) -> RigRest:
    """The armature's rest skeleton (bones in the armature's order)."""
    bones = obj.data.bones
    names = [b.name for b in bones]
    index = {n: i for i, n in enumerate(names)}
    parents = [index[b.parent.name] if b.parent else -1 for b in bones]
    rest = np.array([np.array(b.matrix_local) for b in bones], dtype=np.float64)
    lengths = np.array([b.length for b in bones], dtype=np.float64)
    modes = [obj.pose.bones[n].rotation_mode for n in names]
    return RigRest(names, parents, rest, lengths, modes)


def new_armature(scene: bpy.types.Scene, take: core.Motion, name: str) -> bpy.types.Object:
    """An armature built from the take's rest pose (its BVH OFFSETs, Z up), one bone per joint
    but the End Sites, each pointing at its child (the mean of its children; its End Site), as
    Blender's importer builds one; quaternion rotations. The object is scaled by the file's
    unit (file_unit), so that a take in centimetres or CMU's units stands a person's height in
    metres."""
    rest = rest_positions(take)
    joints = take._bvh.joints
    children: list[list[int]] = [[] for _ in joints]
    for j, joint in enumerate(joints):
        if joint["parent"] >= 0:
            children[joint["parent"]].append(j)
    size = max(float(np.ptp(rest, axis=0).max()), 1e-6)
    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    view_layer = bpy.context.view_layer
    previous = view_layer.objects.active
    view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        edit = {}
        for j, joint in enumerate(joints):
            if joint["end_site"]:
                continue
            bone = data.edit_bones.new(joint["name"])
            head = rest[j]
            ends = [rest[c] for c in children[j]]
            tail = np.mean(ends, axis=0) if ends else head + np.array([0.0, 0.0, 0.1 * size])
            if np.linalg.norm(tail - head) < _SHORTEST_BONE * size:
                tail = head + np.array([0.0, 0.0, _SHORTEST_BONE * size])
            bone.head, bone.tail = head.tolist(), tail.tolist()
            if joint["parent"] >= 0:
                bone.parent = edit[joints[joint["parent"]]["name"]]
            edit[joint["name"]] = bone
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
        view_layer.objects.active = previous if previous is not None else obj
    for pose_bone in obj.pose.bones:
        pose_bone.rotation_mode = "QUATERNION"
    obj.scale = (file_unit(take),) * 3  # the file's units in metres: a person's height
    return obj


def file_unit(take: core.Motion) -> float:
    """The take's length unit in metres read from its leg length (metres, centimetres,
    millimetres, inches, CMU's 1/0.45 inch); 1 for a skeleton without mapped legs."""
    from ..core.native import _native

    try:
        leg = _native.leg_length(take.positions[:1], _native.map_joints(take.core()))
        return float(_native.unit_in_metres(leg))
    except ValueError:
        return 1.0


def _channel_paths(mode: str) -> tuple[str, int]:
    return _ROTATION_PATHS.get(mode, ("rotation_euler", 3))


def write_take(
    obj: bpy.types.Object, posed: PosedTake, rig: RigRest, name: str, frames: np.ndarray
) -> compat.ActionWriter:
    """A new action `name` for `obj` with one key per frame of the take (at scene `frames`) on the
    rotation channels of every posed bone and the location channels of the moved ones."""
    writer = compat.ActionWriter(name, obj.name, "OBJECT")
    try:
        index = {n: i for i, n in enumerate(rig.names)}
        jobs = []
        for bone in posed.posed:
            b = index[bone]
            path, width = _channel_paths(rig.rotation_modes[b])
            channels = posed.rotation[:, b, :]
            if width == 3:  # Euler: the x, y, z values
                channels = channels[:, :3]
            jobs += [(bone, path, k, channels[:, k]) for k in range(width)]
        for bone in posed.moved:
            b = index[bone]
            jobs += [(bone, "location", k, posed.location[:, b, k]) for k in range(3)]
        for bone, path, k, values in jobs:
            fc = writer.new_fcurve(f'pose.bones["{bone}"].{path}', k, bone)
            points = fc.keyframe_points
            points.add(len(frames))
            co = np.column_stack([frames, values]).astype(np.float32).ravel()
            for attribute in ("co", "handle_left", "handle_right"):
                points.foreach_set(attribute, co)
            points.foreach_set("interpolation", np.ones(len(frames), dtype=np.int32))  # LINEAR
            fc.update()
    except BaseException:
        writer.discard()
        raise
    return writer


def play_new_take(
    obj: bpy.types.Object, posed: PosedTake, rig: RigRest, name: str, frames: np.ndarray
) -> bpy.types.Action:
    """write_take's new action played by `obj`; it and the action `obj` played before keep a fake
    user (nothing is lost)."""
    writer = write_take(obj, posed, rig, name, frames)
    writer.action.use_fake_user = True
    playing = compat.object_action(obj)[0]
    if playing is not None:
        playing.use_fake_user = True
    compat.assign_action(obj, writer.action, writer.slot)
    return writer.action


def import_markers(scene: bpy.types.Scene, path: str, real_time: bool = False) -> ImportedTake:
    """A C3D marker take (ma.load_c3d: gaps filled, the visible span kept) as animated empties:
    one empty per marker, parented to an empty named after the file, each with its own action of
    location keys (one per frame, or at the file's rate with `real_time`). The file's events
    become timeline markers ("Foot Strike Left" ...)."""
    with warnings.catch_warnings(record=True) as caught:  # the reader's notes: in the report
        warnings.simplefilter("always")
        take = core.load_c3d(path)
    notes = tuple(str(w.message).removeprefix(f"{path}: ") for w in caught)
    stem = os.path.splitext(os.path.basename(path))[0]
    root = bpy.data.objects.new(stem, None)
    scene.collection.objects.link(root)
    fps = scene.render.fps / scene.render.fps_base
    step = fps / take.fps if real_time else 1.0
    frames = 1.0 + np.arange(take.frames, dtype=np.float64) * step
    for j, name in enumerate(take.joint_names):
        empty = bpy.data.objects.new(f"{stem}:{name}", None)
        empty.empty_display_type = "SPHERE"
        empty.empty_display_size = 0.01
        empty.parent = root
        scene.collection.objects.link(empty)
        writer = compat.ActionWriter(empty.name, empty.name, "OBJECT")
        try:
            for k in range(3):
                fc = writer.new_fcurve("location", k, "Object Transforms")
                points = fc.keyframe_points
                points.add(take.frames)
                co = np.column_stack([frames, take.positions[:, j, k]]).astype(np.float32).ravel()
                for attribute in ("co", "handle_left", "handle_right"):
                    points.foreach_set(attribute, co)
                points.foreach_set("interpolation", np.ones(take.frames, dtype=np.int32))
                fc.update()
        except BaseException:
            writer.discard()
            raise
        compat.assign_action(empty, writer.action, writer.slot)
    for event in take.events:
        label = f"{event.label} {event.context}".strip()
        scene.timeline_markers.new(label, frame=round(1.0 + event.frame * step))
    return ImportedTake(
        root.name, f"{take.joints} marker actions", take.frames, take.fps, "markers", take.joints,
        (), True, fps, real_time, notes,
    )  # fmt: skip


def import_take(
    scene: bpy.types.Scene, path: str, armature: bpy.types.Object | None = None,
    match: str = "auto", real_time: bool = False,
) -> ImportedTake:  # fmt: skip
    """Reads the BVH file `path` and makes it a new action on `armature` (None: a new armature
    named after the file), which then plays it; the action it played keeps a fake user, as does
    the new one. One key per frame of the file from scene frame 1, as Blender's importer keys
    it; with `real_time`, keys at the file's rate on the scene's timeline (sub-frames when the
    scene's rate is lower).

    Raises:
        ValueError: an unreadable file, an object that is not an armature, or too few body
            joints shared with the rig (the message names them).
    """
    if path.lower().endswith(".c3d"):
        return import_markers(scene, path, real_time)
    if not path.lower().endswith(".bvh"):
        raise ValueError(f"{path}: Import Take reads BVH files (.bvh) and C3D marker files (.c3d)")
    take = core.load_bvh(path)
    stem = os.path.splitext(os.path.basename(path))[0]
    created = armature is None
    if created:
        armature = new_armature(scene, take, stem)
    elif armature.type != "ARMATURE":
        raise ValueError(f"'{armature.name}' is not an armature: select the rig to import onto")
    rig = rig_rest(armature)
    if by_names(take, rig, match):
        posed = take_onto_rig(take, rig, "names")
    else:  # another skeleton: the motion transfer (feet planted, the hips by the leg ratio)
        posed = bone_channels(rig, core.transfer(take, rig_of_rest(rig)), "canonical")
    fps = scene.render.fps / scene.render.fps_base
    step = fps / take.fps if real_time else 1.0
    frames = 1.0 + np.arange(take.frames, dtype=np.float64) * step
    action = play_new_take(armature, posed, rig, stem, frames)
    return ImportedTake(
        armature.name, action.name, take.frames, take.fps, posed.match, len(posed.posed),
        posed.mapping, created, fps, real_time,
    )  # fmt: skip
