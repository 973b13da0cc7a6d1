"""Transfer Motion: one armature's take performed by another armature, as a new action on it
(core.transfer: limbs in the take's directions, feet planted, the hips by the leg ratio).

Both armatures are read in their own armature space (bone heads and rest matrices), so the objects
may be moved, turned or scaled: the take's size and facing are read from its rest pose, the
result stands on the plane z = 0 of the rig's armature space and the object's transform places it
in the scene. The take's action and every action the rig had are left as they were; the rig then
plays the new action `<take>_on_<rig>`, and what it played before keeps a fake user."""

from __future__ import annotations

from dataclasses import dataclass, field

import bpy
import numpy as np

from .. import core
from ..core.transfer import bone_channels, rig_of_rest
from .actions import Playing, Take, action_range, take_of
from .import_take import play_new_take, rig_rest
from .sampling import check_armature


@dataclass(frozen=True)
class TransferDone:
    """What a transfer did: the rig, the new action, its frames and the transfer's report."""

    rig: str
    action: str
    frames: int
    first_frame: int
    report: core.TransferReport
    timing: str | None = None
    #: the core's result (the rig's joints in its armature space, per frame)
    moved: core.Transfer | None = field(default=None, repr=False, compare=False)

    def summary(self) -> str:
        """One line for the operator's report."""
        timed = f" in the timing of '{self.timing}'" if self.timing else ""
        return f"'{self.action}' on '{self.rig}'{timed}, {self.frames} frames: " + (
            self.report.summary()
        )


def sample_rotations(scene: bpy.types.Scene, take: Take, frames: range) -> tuple:
    """`take` played at every frame of `frames` (frame_set, so that constraints and drivers
    count): its bones' heads (F, B, 3) and their rotations relative to rest (F, B, 4; w, x, y,
    z), both in the armature's space. The scene shows what it showed before afterwards."""
    obj = take.obj
    bones = obj.pose.bones
    count = len(bones)
    rest = np.array([np.array(obj.data.bones[b.name].matrix_local) for b in bones])
    rest_inverse = np.linalg.inv(rest[:, :3, :3])
    heads = np.empty((len(frames), count, 3))
    rotations = np.empty((len(frames), count, 4))
    buffer = np.empty(16 * count, dtype=np.float32)
    current, subframe = scene.frame_current, scene.frame_subframe
    try:
        with Playing(obj, take.action, take.slot):
            for k, frame in enumerate(frames):
                scene.frame_set(int(frame))
                bones.foreach_get("matrix", buffer)
                # foreach_get gives each 4 x 4 matrix column by column.
                matrices = buffer.reshape(count, 4, 4).transpose(0, 2, 1).astype(np.float64)
                heads[k] = matrices[:, :3, 3]
                turns = matrices[:, :3, :3] @ rest_inverse
                rotations[k] = _quaternions(turns)
    finally:
        scene.frame_set(current, subframe=subframe)
    return heads, rotations


def _quaternions(matrices: np.ndarray) -> np.ndarray:
    """(B, 4) unit quaternions (w, x, y, z) of (B, 3, 3) rotations (scale removed first), through
    Blender's own mathutils."""
    from mathutils import Matrix

    out = np.empty((matrices.shape[0], 4))
    for b, m in enumerate(matrices):
        q = Matrix(m.tolist()).to_quaternion()
        out[b] = (q.w, q.x, q.y, q.z)
    return out


def transfer_motion(
    scene: bpy.types.Scene,
    take: bpy.types.Object,
    onto: bpy.types.Object,
    take_action: bpy.types.Action | None = None,
    timing: bpy.types.Object | None = None,
    feet: str = "planted",
    root: str = "scaled",
) -> TransferDone:
    """`take`'s action (`take_action`, default what it plays) performed by `onto`: a new action
    `<take>_on_<rig>` that `onto` then plays, keyed on every frame of the take's range (the
    reference's, with `timing`: another armature whose take sets the timing). Nothing existing
    is modified. ValueError names what is wrong (not armatures, no action, one armature on both
    sides, a rig without legs or hips)."""
    check_armature(take, "take", needs_action=take_action is None)
    check_armature(onto, "rig", needs_action=False)
    if take == onto:
        raise ValueError(
            f"'{take.name}' is both the take and the rig: transfer onto another armature"
        )
    source = take_of(take, take_action, "take")
    start, end = action_range(source.action)
    fps = scene.render.fps / scene.render.fps_base
    heads, rotations = sample_rotations(scene, source, range(start, end + 1))
    take_rest = rig_rest(take)
    take_rig = rig_of_rest(take_rest)
    motion = core.Motion(heads, list(take_rig.names), fps, parents=list(take_rig.parents))
    reference = None
    first = start
    if timing is not None:
        check_armature(timing, "timing")
        if timing == onto:
            raise ValueError("the timing armature is the rig itself: choose the reference take")
        ref_take = take_of(timing, None, "timing")
        r0, r1 = action_range(ref_take.action)
        ref_heads, _ = sample_rotations(scene, ref_take, range(r0, r1 + 1))
        ref_rig = rig_of_rest(rig_rest(timing))
        reference = core.Motion(ref_heads, list(ref_rig.names), fps, parents=list(ref_rig.parents))
        first = r0
    onto_rest = rig_rest(onto)
    moved = core.transfer(
        motion, rig_of_rest(onto_rest), timing=reference, feet=feet, root=root,
        take_rig=take_rig, rotations=rotations,
    )  # fmt: skip
    posed = bone_channels(onto_rest, moved)
    frames = first + np.arange(moved.motion.frames, dtype=np.float64)
    action = play_new_take(onto, posed, onto_rest, f"{source.action.name}_on_{onto.name}", frames)
    return TransferDone(
        onto.name, action.name, moved.motion.frames, first, moved.report,
        timing.name if timing is not None else None, moved,
    )  # fmt: skip
