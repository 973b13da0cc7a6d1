"""The time-curve retime mode: the original action in an NLA strip whose strip time is animated by
the warp, so the take plays in sync without a single key of it being rewritten, and the timing
stays editable in the Graph Editor (the strip's ``strip_time`` curve).

With ``use_animated_time`` the strip time *is* the action frame played: the curve holds one LINEAR
key per reference frame F of the aligned range, valued phi(F), and one key at each end of the
action where the constant shifts of the retime modes take over, so that every scene frame shows
what Resample would show.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core.retime import TimeMap
from . import compat
from .actions import TIME_TRACK, action_range, remove_time_curve

#: Name of the NLA track (and strip) the time-curve mode writes.
TRACK_NAME = "Motion Align"


def time_curve_keys(timemap: TimeMap, action_start: float, action_end: float) -> np.ndarray:
    """Keys (K, 2) of the strip-time curve: (scene frame, action frame), increasing in both."""
    frames = timemap.reference_start + np.arange(timemap.warp.reference_frames, dtype=np.float64)
    keys = [np.column_stack([frames, timemap.target_frame(frames)])]
    if action_start < timemap.target_start:
        shift = timemap.reference_start - timemap.target_start
        keys.insert(0, np.array([[action_start + shift, action_start]]))
    if action_end > timemap.target_end:
        shift = timemap.reference_end - timemap.target_end
        keys.append(np.array([[action_end + shift, action_end]]))
    return np.concatenate(keys)


def write_time_curve(owner, action: bpy.types.Action, slot, timemap: TimeMap):
    """Makes `owner` (an object or shape keys) play `action` through the warp: a new NLA track
    TRACK_NAME with one strip of `action` and an animated strip time (replacing an earlier one of
    this add-on), no active action. The action is only read. Returns the track."""
    remove_time_curve(owner)
    anim = owner.animation_data or owner.animation_data_create()
    a0, a1 = action_range(action)
    keys = time_curve_keys(timemap, a0, a1)
    track = anim.nla_tracks.new()
    try:
        track.name = TRACK_NAME
        strip = track.strips.new(TRACK_NAME, int(np.floor(keys[0, 0])), action)
        compat.strip_slot(strip, slot)
        strip.frame_end = max(float(np.ceil(keys[-1, 0])), strip.frame_start + 1.0)
        strip.extrapolation = "HOLD"
        strip.blend_type = "REPLACE"
        strip.use_animated_time = True
        strip.strip_time = float(keys[0, 1])
        strip.keyframe_insert("strip_time", frame=float(keys[0, 0]))
        curve = strip.fcurves.find("strip_time")
        points = curve.keyframe_points
        points.add(keys.shape[0] - len(points))
        flat = keys.astype(np.float32).ravel()
        for name in ("co", "handle_left", "handle_right"):
            points.foreach_set(name, flat)
        points.foreach_set("interpolation", np.ones(keys.shape[0], dtype=np.int32))  # LINEAR
        curve.update()
    except BaseException:
        anim.nla_tracks.remove(track)
        raise
    owner[TIME_TRACK] = track.name
    anim.action = None
    return track
