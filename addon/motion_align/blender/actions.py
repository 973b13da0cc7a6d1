"""Action bookkeeping: which action an object plays, what it played before this add-on retimed
it, and the result of an align stored on the action it wrote (custom properties), so that
Revert, the headless tool and the tests read the real result, not the panel's text."""

from __future__ import annotations

import json

import bpy

from .. import core
from . import compat

#: Custom properties: on the target, the action (and slot) it played before align; on an
#: action this add-on wrote, the action it was retimed from and the result of that align.
ORIGINAL_ACTION = "motion_align_original_action"
ORIGINAL_SLOT = "motion_align_original_slot"
RETIMED_FROM = "motion_align_retimed_from"
RESULT = "motion_align_result"


def original_action(obj: bpy.types.Object):
    """The action (and slot) `obj` played before this add-on retimed it, else its current one."""
    name = obj.get(ORIGINAL_ACTION)
    action = bpy.data.actions.get(name) if name else None
    if action is None:
        return compat.object_action(obj)
    slot = None
    if compat.SLOTTED:
        ident = obj.get(ORIGINAL_SLOT)
        slot = next((s for s in action.slots if s.identifier == ident), None)
        if slot is None and len(action.slots):
            slot = action.slots[0]
    return action, slot


def action_range(action: bpy.types.Action) -> tuple[int, int]:
    """The action's frame range, in whole frames."""
    start, end = action.frame_range
    return round(start), round(end)


class Playing:
    """Context manager: `obj` plays `action`/`slot` inside, what it played before afterwards."""

    def __init__(self, obj, action, slot) -> None:
        self.obj, self.action, self.slot = obj, action, slot

    def __enter__(self):
        self.before = compat.object_action(self.obj)
        if self.before[0] is not self.action:
            compat.assign_action(self.obj, self.action, self.slot)
        return self

    def __exit__(self, *exc) -> None:
        if compat.object_action(self.obj)[0] is not self.before[0]:
            compat.assign_action(self.obj, *self.before)


def remove_if_ours_and_unused(action) -> None:
    if action is not None and action.get(RETIMED_FROM) is not None and action.users == 0:
        bpy.data.actions.remove(action)


def store_result(action: bpy.types.Action, warp: core.Warp, summary: str, **fields) -> None:
    """Keeps an align's result on the action it wrote: the warp (its samples, frame counts and
    energy), the one-line summary and `fields` (method, ranges, match ...)."""
    record = {
        "samples": [float(v) for v in warp.samples],
        "target_frames": warp.target_frames,
        "energy": float(warp.energy),
        "summary": summary,
        **fields,
    }
    action[RESULT] = json.dumps(record)


def stored_result(obj_or_action) -> dict | None:
    """The result store_result kept on the action `obj_or_action` is (or plays), with its warp
    as core.Warp under "warp"; None when that action was not written by an align."""
    action = obj_or_action
    if isinstance(obj_or_action, bpy.types.Object):
        action = compat.object_action(obj_or_action)[0]
    if action is None or RESULT not in action:
        return None
    record = json.loads(action[RESULT])
    record["warp"] = core.Warp(record["samples"], record["target_frames"], energy=record["energy"])
    return record


def revert(target: bpy.types.Object) -> str:
    """Puts back the action `target` played before align; returns its name."""
    if target is None:
        raise ValueError("choose a target armature")
    name = target.get(ORIGINAL_ACTION)
    if not name:
        raise ValueError(f"'{target.name}' was not retimed by Motion Align: nothing to revert")
    action, slot = original_action(target)
    if action is None or action.name != name:
        raise ValueError(f"the original action '{name}' of '{target.name}' no longer exists")
    current = compat.object_action(target)[0]
    compat.assign_action(target, action, slot)
    del target[ORIGINAL_ACTION]
    if ORIGINAL_SLOT in target:
        del target[ORIGINAL_SLOT]
    if current is not action:
        remove_if_ours_and_unused(current)
    return action.name
