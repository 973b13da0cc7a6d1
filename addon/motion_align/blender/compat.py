"""Actions across Blender versions: legacy ``action.fcurves`` (<= 4.3) and slotted, layered
actions (4.4+; ``action.fcurves`` is gone in 5.0). Everything else asks this module for "the
F-curves this object plays" and for a new action to write into."""

from __future__ import annotations

import bpy
import numpy as np

#: Blender 4.4 introduced slotted actions; 5.0 removed the legacy ``Action.fcurves``.
SLOTTED = bpy.app.version >= (4, 4, 0)


def object_action(obj) -> tuple[bpy.types.Action | None, object | None]:
    """The action `obj` (an object, or any animated ID: shape keys ...) plays and its slot
    (``None`` before 4.4 or without a slot)."""
    anim = obj.animation_data
    if anim is None or anim.action is None:
        return None, None
    slot = getattr(anim, "action_slot", None) if SLOTTED else None
    if SLOTTED and slot is None and len(anim.action.slots):
        slot = anim.action.slots[0]
    return anim.action, slot


def slot_for(action: bpy.types.Action, owner, id_type: str = "OBJECT") -> object | None:
    """The slot of `action` that `owner` (an ID) plays it through: its assigned slot when it
    plays `action`, else the slot named after it, the one it last used, or the first slot of
    `id_type` (None before 4.4)."""
    if not SLOTTED or not len(action.slots):
        return None
    anim = owner.animation_data
    if anim is not None and anim.action is action and anim.action_slot is not None:
        return anim.action_slot
    suitable = [s for s in action.slots if getattr(s, "target_id_type", id_type) == id_type]
    last = getattr(anim, "last_slot_identifier", "") if anim is not None else ""
    for s in suitable:
        if s.identifier == last or s.name_display == owner.name:
            return s
    return suitable[0] if suitable else action.slots[0]


def action_fcurves(action: bpy.types.Action, slot: object | None = None) -> list:
    """The F-curves of `action` for `slot` (all of them on legacy actions)."""
    if not SLOTTED:
        return list(action.fcurves)
    if slot is None:
        if not len(action.slots):
            return []
        slot = action.slots[0]
    curves = []
    for layer in action.layers:
        for strip in layer.strips:
            bag = strip.channelbag(slot)
            if bag is not None:
                curves.extend(bag.fcurves)
    return curves


def slot_name(slot: object | None, obj: bpy.types.Object) -> str:
    """Display name of a slot, or the object's name."""
    return getattr(slot, "name_display", None) or obj.name


class ActionWriter:
    """A new action to write F-curves into, with a slot named like the target's on 4.4+."""

    def __init__(self, name: str, slot_like: str, id_type: str = "OBJECT") -> None:
        self.action = bpy.data.actions.new(name)
        self.slot = None
        self._bag = None
        if SLOTTED:
            self.slot = self.action.slots.new(id_type=id_type, name=slot_like)
            layer = self.action.layers.new("Layer")
            strip = layer.strips.new(type="KEYFRAME")
            self._bag = strip.channelbag(self.slot, ensure=True)

    def new_fcurve(self, data_path: str, index: int, group: str | None = None):
        """An empty F-curve for `data_path[index]`, in the named group if given."""
        if SLOTTED:
            fc = self._bag.fcurves.new(data_path, index=index)
            if group:
                grp = self._bag.groups.get(group) or self._bag.groups.new(group)
                fc.group = grp
            return fc
        return self.action.fcurves.new(data_path, index=index, action_group=group or "")

    def discard(self) -> None:
        """Removes the action (after a failure, so that nothing half-built remains)."""
        bpy.data.actions.remove(self.action)


def assign_action(obj, action: bpy.types.Action | None, slot: object | None) -> None:
    """Makes `obj` (an object or another animated ID) play `action` (through `slot` on 4.4+),
    or no action for None."""
    anim = obj.animation_data or obj.animation_data_create()
    anim.action = action
    if SLOTTED and action is not None and slot is not None:
        anim.action_slot = slot


def id_type(owner) -> str:
    """The ID type a slot for `owner` is made for: "OBJECT", "KEY" (shape keys) ..."""
    return "KEY" if isinstance(owner, bpy.types.Key) else "OBJECT"


def strip_slot(strip, slot) -> None:
    """Makes an NLA strip play its action through `slot` (4.4+)."""
    if SLOTTED and slot is not None and hasattr(strip, "action_slot"):
        strip.action_slot = slot


def fcurve_group_name(fc) -> str | None:
    """The name of an F-curve's group, if any."""
    return fc.group.name if fc.group is not None else None


#: Blender 5.0 moved bone selection in pose mode from ``Bone.select`` to ``PoseBone.select``.
POSE_BONE_SELECT = "select" in bpy.types.PoseBone.bl_rna.properties


def pose_bone_selected(pose_bone: bpy.types.PoseBone) -> bool:
    """Whether a pose bone is selected (Bone.select before 5.0, PoseBone.select since)."""
    return bool(pose_bone.select if POSE_BONE_SELECT else pose_bone.bone.select)


def select_pose_bone(pose_bone: bpy.types.PoseBone, state: bool) -> None:
    """Selects or deselects a pose bone, in every Blender version."""
    if POSE_BONE_SELECT:
        pose_bone.select = state
    else:
        pose_bone.bone.select = state


#: Blender's raw handle type codes (DNA HD_*), as foreach_get / foreach_set give and take them.
HANDLE_CODES = {"FREE": 0, "AUTO": 1, "VECTOR": 2, "ALIGNED": 3, "AUTO_CLAMPED": 4}
_HANDLE_NAMES = {code: name for name, code in HANDLE_CODES.items()}
_FOREACH_HANDLES: list[bool] = []


def _foreach_handles_work() -> bool:
    """Whether foreach_get / foreach_set carry keyframe handle types (Blender 3.4 reads 0 and
    ignores what is set; 4.x and 5.x carry the raw codes). Probed once on a temporary action."""
    if not _FOREACH_HANDLES:
        action = bpy.data.actions.new("motion_align probe")
        try:
            fc = (action.fcurves.new("location", index=0) if hasattr(action, "fcurves")
                  and not SLOTTED else None)  # fmt: skip
            if fc is None:  # slotted actions: 4.4+, where foreach carries them
                _FOREACH_HANDLES.append(True)
            else:
                fc.keyframe_points.add(1)
                fc.keyframe_points[0].handle_left_type = "ALIGNED"
                raw = np.zeros(1, dtype=np.int32)
                fc.keyframe_points.foreach_get("handle_left_type", raw)
                _FOREACH_HANDLES.append(int(raw[0]) == HANDLE_CODES["ALIGNED"])
        finally:
            bpy.data.actions.remove(action)
    return _FOREACH_HANDLES[0]


def read_handle_types(points, name: str) -> np.ndarray:
    """The raw codes (int32, one per key) of `name` ("handle_left_type" or
    "handle_right_type") of keyframe `points`."""
    n = len(points)
    if _foreach_handles_work():
        out = np.empty(n, dtype=np.int32)
        points.foreach_get(name, out)
        return out
    return np.fromiter((HANDLE_CODES[getattr(p, name)] for p in points), np.int32, count=n)


def write_handle_types(points, name: str, codes: np.ndarray) -> None:
    """Sets `name` of keyframe `points` just added (all of the new keys' one type) from raw codes
    (HANDLE_CODES); a negative code leaves that key's type as it is."""
    codes = np.ascontiguousarray(codes, dtype=np.int32)
    if _foreach_handles_work():
        if np.any(codes < 0):
            codes = np.where(codes < 0, read_handle_types(points, name), codes).astype(np.int32)
        points.foreach_set(name, codes)
        return
    # Key by key, only where the type differs from the new keys' own (the first key's).
    current = HANDLE_CODES[getattr(points[0], name)] if len(points) else -1
    for i in np.flatnonzero((codes >= 0) & (codes != current)):
        setattr(points[int(i)], name, _HANDLE_NAMES[int(codes[i])])
