"""Making an ID play a take through a warp: the step every retiming job ends with (align, the
group's common timing, Apply Warp, Reparameterize), in each retime mode, replacing the ID's own
earlier result; Apply Warp, one take of a batch reverted, test material reparameterised.

A new action is built completely before it is assigned; original actions are only read.
"""

from __future__ import annotations

from collections.abc import Sequence

import bpy

from .. import core
from ..core.retime import TimeMap
from . import compat
from .actions import (
    ALIGNED_ACTION,
    FOLLOWS,
    RESULT,
    RETIMED_FROM,
    StoredResult,
    action_range,
    aligned_result,
    is_ours,
    played_source,
    remember_original,
    remove_if_ours_and_unused,
    remove_time_curve,
    result_warp,
    revert,
    shown_results,
    source_action,
    time_track,
)
from .nla import write_time_curve
from .retime import MODES, build_retimed_action
from .sampling import check_armature, check_range

#: Every retime mode: a new action (MODES of retime.py) or the NLA time curve; AUTO chooses
#: between the first two per take (retime.chosen_mode).
RETIME_MODES = (*MODES, "TIME_CURVE", "AUTO")


def check_mode(mode: str) -> None:
    """ValueError naming the valid modes unless `mode` is one of RETIME_MODES."""
    if mode not in RETIME_MODES:
        raise ValueError(f"unknown retime mode {mode!r}; valid: {', '.join(RETIME_MODES)}")


def retime_owner(owner, take_action, take_slot, timemap: TimeMap, mode: str, record) -> str:
    """Makes `owner` play `take_action` through `timemap` in `mode`, replacing its own earlier
    result under one stable name; `record(name)` gives the result to keep (a StoredResult).
    Returns the name of what it wrote (the action, or the NLA track)."""
    playing = compat.object_action(owner)
    earlier = shown_results(owner)
    new_action = None
    if mode == "TIME_CURVE":
        written = write_time_curve(owner, take_action, take_slot, timemap).name
    else:
        final = f"{take_action.name}_aligned"
        writer = build_retimed_action(
            take_action, take_slot, owner, timemap, mode, f"{final}.motion_align_new"
        )
        new_action = writer.action
        new_action[RETIMED_FROM] = take_action.name
        remove_time_curve(owner)
        compat.assign_action(owner, new_action, writer.slot)
    # Written: from here on nothing fails midway.
    remember_original(owner, playing)
    # Every original take survives whatever plays: the retimed one, and the one `owner` played
    # until now (two takes on one rig: the reference take, which nothing plays any more).
    take_action.use_fake_user = True
    if playing[0] is not None and not is_ours(playing[0]):
        playing[0].use_fake_user = True
    if ALIGNED_ACTION in owner:
        del owner[ALIGNED_ACTION]
    for name in earlier:
        action = bpy.data.actions.get(name)
        if action is None or action == new_action:
            continue
        if source_action(action) is take_action:  # the earlier result of this take: replaced
            action.use_fake_user = False
            remove_if_ours_and_unused(action)
        else:  # the result of another take of this armature (a batch): kept
            action.use_fake_user = True
    if new_action is not None:
        new_action.name = final  # free now that the earlier result is gone
        written = new_action.name
        new_action[RESULT] = record(written).to_json()
        if RESULT in owner:
            del owner[RESULT]
    else:
        owner[RESULT] = record(written).to_json()
    return written


def _animated_ids(obj: bpy.types.Object) -> list:
    """The object and its shape keys, those of them that play an action or our time curve."""
    ids = [obj]
    keys = getattr(obj.data, "shape_keys", None) if obj.data is not None else None
    if keys is not None:
        ids.append(keys)
    return [i for i in ids if compat.object_action(i)[0] is not None or time_track(i)]


def apply_warp(
    target: bpy.types.Object, objects: Sequence[bpy.types.Object], retime_mode: str = "REMAP"
) -> list[str]:
    """Retimes the animation of `objects` (their object and shape-key actions: a prop, a camera)
    through `target`'s last warp, in `retime_mode`; returns one line per retimed ID. They follow
    `target`: its Revert reverts them too. ValueError when `target` has no result or no other
    object is animated."""
    check_mode(retime_mode)
    if retime_mode == "AUTO":
        retime_mode = "REMAP"  # props and cameras: keyed by hand, their keys moved
    if target is None:
        raise ValueError("choose the target whose warp the selected objects follow")
    warp = result_warp(target)  # the time curve as edited, in that mode
    stored = aligned_result(target)
    timemap = TimeMap(warp, stored.reference_range[0], stored.target_range[0])
    others = [o for o in objects if o != target and o.name != stored.reference]
    owners = [i for obj in others for i in _animated_ids(obj)]
    if not owners:
        raise ValueError(
            "no other selected object is animated: select the props, cameras or meshes with "
            "shape keys that should follow"
        )

    def record(_name: str) -> StoredResult:
        return StoredResult(
            warp,
            take_line=f"follows the warp of '{target.name}'",
            follows=target.name,
            retime_mode=retime_mode,
            reference_range=stored.reference_range,
            target_range=stored.target_range,
        )

    lines = []
    for owner in owners:
        action, slot = played_source(owner)
        written = retime_owner(owner, action, slot, timemap, retime_mode, record)
        owner[FOLLOWS] = target.name
        lines.append(f"'{owner.name}' now plays '{written}' through the warp of '{target.name}'")
    return lines


def revert_take(target_name: str, take_name: str, result_name: str, scene=None) -> str:
    """Reverts one take of a batch: when the armature plays this take's result (or its time
    curve), all of it is reverted (actions.revert); otherwise only this result is deleted, what
    the armature plays stays. Returns the report line; ValueError when the armature is gone."""
    target = bpy.data.objects.get(target_name)
    if target is None:
        raise ValueError(f"the armature '{target_name}' of that take no longer exists")
    playing = compat.object_action(target)[0]
    track = time_track(target)
    plays_it = (playing is not None and playing.name == result_name) or (
        track is not None and track.name == result_name
        and played_source(target)[0] is not None and played_source(target)[0].name == take_name
    )  # fmt: skip
    if plays_it:
        restored = revert(target, scene)
        return f"'{target_name}' plays its original take '{restored}' again"
    action = bpy.data.actions.get(result_name)
    if action is None or not is_ours(action):
        raise ValueError(f"the result '{result_name}' of take '{take_name}' no longer exists")
    action.use_fake_user = False
    remove_if_ours_and_unused(action)
    return f"deleted the result '{result_name}' of take '{take_name}' ('{target_name}' plays on)"


def load_warp(path: str) -> core.Warp:
    """A warp JSON written by Warp.save (ValueError or OSError when it cannot be read)."""
    return core.Warp.load(path)


def reparameterize(
    obj: bpy.types.Object,
    seed: int = 0,
    strength: float = 0.5,
    warp: core.Warp | None = None,
    retime_mode: str = "RESAMPLE",
    frame_range=None,
) -> tuple[str, core.Warp]:
    """Makes `obj` play its action through a warp psi (seeded random, or given, sampled on the
    new frames and valued in the original ones): new frame k shows the original at psi(k). Writes
    `<action>_reparam` and assigns it; the original stays as it is. Returns the action name and
    psi."""
    check_armature(obj, "armature")
    if retime_mode not in MODES:
        raise ValueError(f"reparameterize writes an action: retime mode one of {', '.join(MODES)}")
    action, slot = compat.object_action(obj)
    f0, f1 = check_range(frame_range or action_range(action), "armature", action)
    frames = f1 - f0 + 1
    if warp is None:
        warp = core.random_warp(frames, frames, strength=strength, seed=seed)
    if warp.target_frames != frames:
        raise ValueError(
            f"the warp targets {warp.target_frames} frames but the action has {frames}"
        )
    writer = build_retimed_action(
        action, slot, obj, TimeMap(warp, f0, f0), retime_mode, f"{action.name}_reparam"
    )
    compat.assign_action(obj, writer.action, writer.slot)
    return writer.action.name, warp
