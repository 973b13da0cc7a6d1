"""Takes and action bookkeeping: a take is an action on an armature; which take an object or
another animated ID (shape keys) plays, what it played before this add-on retimed it, and the
result of an align stored where it was written (custom properties), so that Revert, the
before/after toggle, the headless tool and the tests read the real result, not the panel's text.

Custom properties written (none of them on an original action):
- on an action this add-on wrote: RETIMED_FROM (its source take) and RESULT;
- on a retimed ID (the target, a follower): ORIGINAL_ACTION / ORIGINAL_SLOT (what it played
  before the first align; "" for no action), ALIGNED_ACTION (the result to show again after
  the toggle), TIME_TRACK (the NLA track of the time-curve mode), RESULT in time-curve mode,
  SCENE_RANGE (the scene's frame range before the first align, put back by Revert), and on
  followers FOLLOWS (the target whose warp they follow).

In the time-curve mode the warp is the curve as it is: an animator may edit (or Simplify) the
strip-time curve, and the stored result then reads its warp from the curve (curve_warp).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

import bpy
import numpy as np

from .. import core
from . import compat

ORIGINAL_ACTION = "motion_align_original_action"
ORIGINAL_SLOT = "motion_align_original_slot"
RETIMED_FROM = "motion_align_retimed_from"
RESULT = "motion_align_result"
ALIGNED_ACTION = "motion_align_aligned_action"
TIME_TRACK = "motion_align_time_track"
FOLLOWS = "motion_align_follows"
SCENE_RANGE = "motion_align_scene_range"
#: A time curve within this many frames of the stored warp is the stored warp (float32 keys).
CURVE_UNCHANGED = 1e-3


@dataclass(frozen=True)
class Take:
    """An action played on an armature (the object, the action, its slot on 4.4+)."""

    obj: bpy.types.Object
    action: bpy.types.Action
    slot: object | None = None

    @property
    def label(self) -> str:
        """'armature' when the action is the one it plays, else 'armature / action'."""
        own = armature_take(self.obj)[0]
        return self.obj.name if own is self.action else f"{self.obj.name} / {self.action.name}"


def source_action(action: bpy.types.Action | None) -> bpy.types.Action | None:
    """The take an action stands for: its source when this add-on wrote it, else itself."""
    if action is None:
        return None
    name = action.get(RETIMED_FROM)
    source = bpy.data.actions.get(name) if name else None
    return source if source is not None else action


def time_track(owner):
    """This add-on's time-curve NLA track on `owner`, or None."""
    name = owner.get(TIME_TRACK)
    anim = owner.animation_data
    if not name or anim is None:
        return None
    return anim.nla_tracks.get(name)


def time_curve(owner):
    """The strip-time F-curve of `owner`'s time-curve track (the warp as the animator edits
    it), or None."""
    track = time_track(owner)
    if track is None or not len(track.strips):
        return None
    return track.strips[0].fcurves.find("strip_time")


def curve_warp(owner, stored: StoredResult) -> core.Warp:
    """The warp `owner`'s time curve plays now: its value at every reference frame of the
    aligned range, counted from the target range's first frame (the stored warp while the curve
    is unchanged). ValueError, naming the frame, where an edit moved the ends or made the curve
    stop or run backwards."""
    warp = stored.warp
    curve = time_curve(owner)
    if curve is None:
        return warp
    (r0, r1), (t0, t1) = stored.reference_range, stored.target_range
    played = np.array([curve.evaluate(float(f)) for f in range(r0, r1 + 1)]) - t0
    if played.size == warp.reference_frames and (
        np.abs(played - warp.samples).max() <= CURVE_UNCHANGED
    ):
        return warp
    if abs(played[0]) > CURVE_UNCHANGED or abs(played[-1] - (t1 - t0)) > CURVE_UNCHANGED:
        raise ValueError(
            f"the time curve of '{owner.name}' must play target frame {t0} at frame {r0} and "
            f"{t1} at {r1}; it plays {t0 + played[0]:.2f} and {t0 + played[-1]:.2f}: put its "
            "first and last key back"
        )
    step = np.diff(played)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0])
        raise ValueError(
            f"the time curve of '{owner.name}' must always move forward, but from frame "
            f"{r0 + i} to {r0 + i + 1} it goes from target frame {t0 + played[i]:.2f} to "
            f"{t0 + played[i + 1]:.2f}: move the keys there"
        )
    played[0], played[-1] = 0.0, float(t1 - t0)
    return core.Warp(played, t1 - t0 + 1, energy=warp.energy, result=warp.result)


def played_source(owner) -> tuple[bpy.types.Action | None, object | None]:
    """The take `owner` plays, as recorded: the source of a retimed action, the action of this
    add-on's time-curve strip, else the action it plays (and its slot)."""
    track = time_track(owner)
    if track is not None and len(track.strips):
        strip = track.strips[0]
        return strip.action, getattr(strip, "action_slot", None) if compat.SLOTTED else None
    action, slot = compat.object_action(owner)
    source = source_action(action)
    if source is not action:
        return source, compat.slot_for(source, owner, compat.id_type(owner))
    return action, slot


def armature_take(obj: bpy.types.Object) -> tuple[bpy.types.Action | None, object | None]:
    """The take an armature stands for when no action is chosen (the one rule of what a take
    is, for the reference and the target, the panel, the operators and the headless tool): while
    it plays what this add-on put there (a result, the time curve, or the before/after toggle's
    original), the take it played before its first align; otherwise what it plays, a result
    standing for its source (played_source)."""
    playing = compat.object_action(obj)[0]
    managed = time_track(obj) is not None or is_ours(playing) or bool(obj.get(ALIGNED_ACTION))
    original = recorded_original(obj) if managed else None
    return original if original is not None and original[0] is not None else played_source(obj)


def recorded_original(owner) -> tuple[bpy.types.Action | None, object | None] | None:
    """What `owner` played before its first align (action and slot; (None, None) when it played
    nothing), or None when nothing is recorded or the recorded action no longer exists."""
    if ORIGINAL_ACTION not in owner:
        return None
    name = owner[ORIGINAL_ACTION]
    if not name:
        return None, None
    action = bpy.data.actions.get(name)
    if action is None:
        return None
    slot = None
    if compat.SLOTTED:
        ident = owner.get(ORIGINAL_SLOT)
        slot = next((s for s in action.slots if s.identifier == ident), None)
        slot = slot or compat.slot_for(action, owner, compat.id_type(owner))
    return action, slot


def drives_bones(action: bpy.types.Action, obj: bpy.types.Object) -> bool:
    """Whether `action` animates at least one bone of the armature `obj` (a take of this rig;
    on 4.4+ through the slot it has for `obj`)."""
    if obj is None or obj.type != "ARMATURE" or obj.pose is None:
        return False
    bones = obj.pose.bones
    slot = compat.slot_for(action, obj) if compat.SLOTTED else None
    for fc in compat.action_fcurves(action, slot):
        path = fc.data_path
        if path.startswith('pose.bones["') and path[12:].split('"]', 1)[0] in bones:
            return True
    return False


def take_of(obj: bpy.types.Object, action: bpy.types.Action | None, role: str) -> Take:
    """The take `action` on `obj`: a result of this add-on stands for the take it was made from
    (a result is never retimed again, nor aligned to); no action, the armature's own take
    (armature_take). ValueError when there is none."""
    if action is None:
        action, slot = armature_take(obj)
    else:
        action = source_action(action)
        slot = compat.slot_for(action, obj)
        if obj.type == "ARMATURE" and not drives_bones(action, obj):
            raise ValueError(
                f"the {role} action '{action.name}' drives none of the bones of '{obj.name}' "
                "(it is a take of another skeleton): choose one of its takes"
            )
    if action is None:
        raise ValueError(f"{role} '{obj.name}' has no action: choose one, or animate it first")
    return Take(obj, action, slot)


def action_range(action: bpy.types.Action) -> tuple[int, int]:
    """The action's frame range, in whole frames."""
    start, end = action.frame_range
    return round(start), round(end)


class Playing:
    """Context manager: `obj` plays `action`/`slot` alone inside (this add-on's time-curve track
    muted), what it played before afterwards."""

    def __init__(self, obj, action, slot) -> None:
        self.obj, self.action, self.slot = obj, action, slot

    def __enter__(self):
        self.before = compat.object_action(self.obj)
        self.track = time_track(self.obj)
        self.muted = self.track.mute if self.track is not None else None
        if self.track is not None:
            self.track.mute = True
        if self.before[0] is not self.action or self.before[1] is not self.slot:
            compat.assign_action(self.obj, self.action, self.slot)
        return self

    def __exit__(self, *exc) -> None:
        if compat.object_action(self.obj) != self.before:
            compat.assign_action(self.obj, *self.before)
        if self.track is not None:
            self.track.mute = self.muted


#: The NLA track Holding plays the held pose on, for as long as it holds.
HOLD_TRACK = "Motion Align hold"


class Holding:
    """Context manager: `take`'s armature holds its pose at `frame` inside, whatever frame the
    scene shows: the take plays in a temporary NLA strip whose strip time stays at `frame`, the
    active action's influence 0 (it stays assigned, so the take is still the armature's);
    everything as it was afterwards. The take's keys are only read."""

    def __init__(self, take: Take, frame: float) -> None:
        self.take, self.frame = take, float(frame)

    def __enter__(self):
        anim = self.take.obj.animation_data or self.take.obj.animation_data_create()
        self.influence = anim.action_influence
        self.track = anim.nla_tracks.new()
        try:
            self.track.name = HOLD_TRACK
            strip = self.track.strips.new(HOLD_TRACK, 1, self.take.action)
            compat.strip_slot(strip, self.take.slot)
            strip.frame_start, strip.frame_end = -1.0e6, 1.0e6
            strip.extrapolation = "HOLD"
            strip.use_animated_time = True
            strip.strip_time = self.frame
            strip.keyframe_insert("strip_time", frame=0.0)
        except BaseException:
            anim.nla_tracks.remove(self.track)
            raise
        anim.action_influence = 0.0
        return self

    def __exit__(self, *exc) -> None:
        anim = self.take.obj.animation_data
        anim.nla_tracks.remove(self.track)
        anim.action_influence = self.influence


def remove_time_curve(owner) -> None:
    """Removes this add-on's time-curve NLA track from `owner` (and its record), if any."""
    track = time_track(owner)
    if track is not None:
        owner.animation_data.nla_tracks.remove(track)
    for key in (TIME_TRACK,):
        if key in owner:
            del owner[key]


def is_ours(action) -> bool:
    """Whether this add-on wrote `action`."""
    return action is not None and action.get(RETIMED_FROM) is not None


def shown_results(owner) -> list[str]:
    """Names of this add-on's results `owner` plays, or shows again after the toggle."""
    names = [compat.object_action(owner)[0], owner.get(ALIGNED_ACTION)]
    names = [a if isinstance(a, str) else a.name for a in names if a]
    return [n for n in dict.fromkeys(names) if is_ours(bpy.data.actions.get(n))]


def remove_if_ours_and_unused(action) -> None:
    """Removes a result of this add-on that nothing plays any more (its fake user aside)."""
    if is_ours(action) and action.users - int(action.use_fake_user) == 0:
        bpy.data.actions.remove(action)


def remember_original(owner, playing=None) -> None:
    """Records what `owner` plays now (or `playing`: an (action, slot) it played before) as
    what Revert puts back, unless already recorded."""
    if ORIGINAL_ACTION in owner:
        return
    action, slot = playing if playing is not None else compat.object_action(owner)
    owner[ORIGINAL_ACTION] = action.name if action is not None else ""
    if slot is not None:
        owner[ORIGINAL_SLOT] = slot.identifier


#: The schema of the result kept on what an align wrote (a JSON custom property): the warp as
#: Warp.to_dict writes it (its AlignResult, with that schema's own version, inside) and the
#: Blender side of the align (StoredResult's other fields) under "blender".
RECORD_FORMAT = "motion_align.blender_result"
#: 3: {"format", "version", "warp", "blender"}, the Blender fields StoredResult's; 2: the same
#: with the line of what was done as "summary"; 1 (no "format"): the warp's samples and the
#: align's fields in one flat dict. All three read.
RECORD_VERSION = 3


@dataclass(frozen=True)
class StoredResult:
    """An align's result as kept on what it wrote: the warp (with its AlignResult) and what the
    align did in Blender. The panel, Revert, Apply Warp, the headless tool and the tests read it.

    Attributes:
        warp: the warp (reference -> target frames of the aligned ranges); in the time-curve mode
            the curve as it plays now (curve_warp), else as stored.
        take_line: what was aligned and written, and the time each step took (the line above
            the result's summary).
        reference, reference_action, target, target_action: the takes (object and action
            names; reference "" for a group's take).
        reference_range, target_range: the scene frames the warp runs over (free ends: the
            matched ones).
        retime_mode: how the target plays it (REMAP, RESAMPLE, TIME_CURVE).
        seconds: the whole align, sampling to retime.
        sampling: how the takes were sampled.
        mapping: (canonical joint, reference bone, target bone, how found) across rigs.
        sync_points: the sync points used, (reference, target, tolerance) in warp frames.
        sync_names: their names (the markers').
        group: with To Their Common Timing, every take of the group (else empty).
        follows: for an object retimed by Apply Warp, the target it follows.
        curve_error: why an edited time curve cannot be read (the stored warp is kept).
    """

    warp: core.Warp
    take_line: str = ""
    reference: str = ""
    reference_action: str = ""
    target: str = ""
    target_action: str = ""
    reference_range: tuple[int, int] = (0, 0)
    target_range: tuple[int, int] = (0, 0)
    retime_mode: str = ""
    seconds: float = 0.0
    sampling: str = ""
    mapping: tuple[tuple[str, str, str, str], ...] = ()
    sync_points: tuple[tuple[float, ...], ...] = ()
    sync_names: tuple[str, ...] = ()
    group: tuple[str, ...] = ()
    follows: str = ""
    curve_error: str = ""

    @property
    def result(self) -> core.AlignResult | None:
        """The alignment's result (None for a warp made otherwise)."""
        return self.warp.result

    @property
    def verdict(self) -> core.Verdict:
        """The verdict on the result (core.verdict)."""
        return core.verdict(self.warp)

    def summary(self) -> str:
        """The result's one-line summary (AlignResult.summary), as the command line prints it."""
        result = self.result
        return result.summary() if result is not None else self.take_line

    def to_json(self) -> str:
        """The custom property's text (RECORD_FORMAT)."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        fields.pop("warp")
        fields.pop("curve_error")
        return json.dumps(
            {
                "format": RECORD_FORMAT,
                "version": RECORD_VERSION,
                "warp": self.warp.to_dict(),
                "blender": fields,
            },
            default=_plain,
        )

    @classmethod
    def from_json(cls, text: str) -> StoredResult:
        """A stored result from its text, of either version (ValueError when not one)."""
        try:
            record = json.loads(text)
        except (TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"not a stored result ({exc})") from None
        if not isinstance(record, dict):
            raise ValueError("not a stored result")
        if record.get("format") != RECORD_FORMAT:  # version 1: one flat dict
            warp = core.Warp(
                record["samples"], record["target_frames"], energy=record["energy"],
                result=core.AlignResult.from_dict(record),
            )  # fmt: skip
            fields = {**record, "take_line": record.get("summary", "")}
        else:
            warp = core.Warp.from_dict(record["warp"], "stored result")
            fields = dict(record["blender"])
            fields.setdefault("take_line", fields.get("summary", ""))
        known = {f.name for f in dataclasses.fields(cls)} - {"warp", "curve_error"}
        values = {k: _tuples(v) for k, v in fields.items() if k in known and v is not None}
        return cls(warp=warp, **values)


def _tuples(value):
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def _plain(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


def stored_result(obj_or_action) -> StoredResult | None:
    """The result kept on the action `obj_or_action` is (or plays), or on the object in the
    time-curve mode (its warp then the curve as it plays); None when there is none."""
    holders = [obj_or_action]
    if not isinstance(obj_or_action, bpy.types.Action):
        holders = [compat.object_action(obj_or_action)[0]]
        if time_track(obj_or_action) is not None:
            holders.insert(0, obj_or_action)
    for holder in holders:
        if holder is not None and RESULT in holder:
            stored = StoredResult.from_json(holder[RESULT])
            if holder is obj_or_action and stored.retime_mode == "TIME_CURVE":
                try:
                    stored = dataclasses.replace(stored, warp=curve_warp(holder, stored))
                except ValueError as exc:  # the stored warp stays; its readers say why
                    stored = dataclasses.replace(stored, curve_error=str(exc))
            return stored
    return None


def result_warp(owner) -> core.Warp:
    """The warp of `owner`'s last result as it plays (its time curve as edited); ValueError
    when there is none or an edit broke the curve."""
    stored = aligned_result(owner) if owner is not None else None
    if stored is None:
        raise ValueError("the target has no aligned result: align it first")
    if stored.curve_error:
        raise ValueError(stored.curve_error)
    return stored.warp


def take_result(owner, take: bpy.types.Action) -> StoredResult | None:
    """The result of the take `take` of `owner`: its last result when it was made from that
    take, else the result action retimed from it (a batch on one rig keeps one per take)."""
    result = aligned_result(owner)
    if result is not None and result.target_action == take.name:
        return result
    for action in bpy.data.actions:
        if action.get(RETIMED_FROM) == take.name and RESULT in action:
            stored = stored_result(action)
            if stored is not None and stored.target == owner.name:
                return stored
    return None


def aligned_result(owner) -> StoredResult | None:
    """The last result of `owner`, also while the toggle shows its original."""
    result = stored_result(owner)
    if result is None and owner.get(ALIGNED_ACTION):
        action = bpy.data.actions.get(owner[ALIGNED_ACTION])
        result = stored_result(action) if action is not None else None
    return result


def showing_original(owner) -> bool:
    """Whether the before/after toggle shows `owner`'s original take instead of its result."""
    track = time_track(owner)
    if track is not None:
        return track.mute
    return bool(owner.get(ALIGNED_ACTION)) and not is_ours(compat.object_action(owner)[0])


def toggle_original(owner) -> bool:
    """Shows `owner`'s original take instead of its aligned one, or back; the result is kept.
    Returns whether the original is shown now. ValueError when `owner` has no result."""
    track = time_track(owner)
    if track is not None:
        track.mute = not track.mute
        anim = owner.animation_data
        if track.mute:  # play the source take directly
            strip = track.strips[0]
            compat.assign_action(owner, strip.action, getattr(strip, "action_slot", None))
        else:
            anim.action = None
        return track.mute
    current = compat.object_action(owner)[0]
    if is_ours(current):
        owner[ALIGNED_ACTION] = current.name
        current.use_fake_user = True
        source = source_action(current)
        compat.assign_action(owner, source, compat.slot_for(source, owner, compat.id_type(owner)))
        return True
    name = owner.get(ALIGNED_ACTION)
    aligned = bpy.data.actions.get(name) if name else None
    if aligned is None:
        raise ValueError(f"'{owner.name}' has no aligned take to compare with: align it first")
    compat.assign_action(owner, aligned, compat.slot_for(aligned, owner, compat.id_type(owner)))
    return False


def _restore(owner) -> str:
    """Puts back what `owner` played before its first align and forgets the result."""
    aligned = shown_results(owner)
    remove_time_curve(owner)
    name = owner.get(ORIGINAL_ACTION, "")
    original = recorded_original(owner)
    if original is None:
        raise ValueError(f"the original action '{name}' of '{owner.name}' no longer exists")
    action, slot = original
    compat.assign_action(owner, action, slot)
    for key in (ORIGINAL_ACTION, ORIGINAL_SLOT, ALIGNED_ACTION, RESULT, FOLLOWS):
        if key in owner:
            del owner[key]
    for result in aligned:
        candidate = bpy.data.actions.get(result)
        if candidate is not None and candidate != action:
            candidate.use_fake_user = False
            remove_if_ours_and_unused(candidate)
    return name


def followers(target: bpy.types.Object) -> list:
    """The IDs (objects, shape keys) retimed through `target`'s warp by Apply warp."""
    ids = [*bpy.data.objects, *bpy.data.shape_keys]
    return [i for i in ids if i.get(FOLLOWS) == target.name and i is not target]


def remember_scene_range(owner, scene) -> None:
    """Keeps the scene's frame range before `owner`'s first align (Revert puts it back)."""
    if SCENE_RANGE not in owner:
        owner[SCENE_RANGE] = [scene.frame_start, scene.frame_end]


def revert(target: bpy.types.Object, scene=None) -> str:
    """Puts back the action `target` played before align (and that of every follower), removes
    the results, and the frame range of `scene` (default: the current one) as it was before the
    first align while it is still the range align set; returns the target's action name ("" for
    none)."""
    if target is None:
        raise ValueError("choose a target armature")
    if ORIGINAL_ACTION not in target:
        raise ValueError(f"'{target.name}' was not retimed by Motion Align: nothing to revert")
    name = target[ORIGINAL_ACTION]
    if name and name not in bpy.data.actions:
        raise ValueError(f"the original action '{name}' of '{target.name}' no longer exists")
    result = aligned_result(target)
    for follower in followers(target):
        _restore(follower)
    name = _restore(target)
    scene = scene if scene is not None else bpy.context.scene
    before = target.get(SCENE_RANGE)
    if before is not None:
        before = [int(v) for v in before]  # copied: deleting the property frees its array
        del target[SCENE_RANGE]
        aligned = tuple(result.reference_range) if result else None
        if aligned is None or (scene.frame_start, scene.frame_end) == aligned:
            scene.frame_start, scene.frame_end = int(before[0]), int(before[1])
    return name
