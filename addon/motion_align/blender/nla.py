"""The time-curve retime mode: the original action in an NLA strip whose strip time is animated by
the warp, so the take plays in sync without a single key of it being rewritten, and the timing
stays editable in the Graph Editor (the strip's ``strip_time`` curve); simplify_time_curve leaves
a few Bezier keys on it that an animator can drag, and the stored result reads the curve as it is.

With ``use_animated_time`` the strip time *is* the action frame played: the curve holds one LINEAR
key per reference frame F of the aligned range, valued phi(F), and one key at each end of the
action where the constant shifts of the retime modes take over, so that every scene frame shows
what Resample would show.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core.retime import TimeMap
from ..core.time_curve import DEFAULT_TOLERANCE, simplify
from . import compat
from .actions import TIME_TRACK, action_range, remove_time_curve, stored_result, time_curve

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


#: Blender's interpolation codes (BEZT_IPO_BEZ, _LIN), for foreach_set.
_BEZIER, _LINEAR = 2, 1


def simplify_time_curve(owner, tolerance: float = DEFAULT_TOLERANCE) -> tuple[int, int, float]:
    """Replaces the keys of `owner`'s time curve over the aligned range by a few Bezier keys
    within `tolerance` frames of the warp it plays now (as edited), handles aligned, so that an
    animator can drag them; the keys of the constant shifts outside the range stay. Returns the
    key counts before and after and the largest distance from the warp (frames). ValueError
    when `owner` has no time curve or its curve is broken."""
    curve = time_curve(owner)
    stored = stored_result(owner)
    if curve is None or stored is None:
        raise ValueError(f"'{owner.name}' has no time curve: align it in the Time Curve mode first")
    if stored.curve_error:
        raise ValueError(stored.curve_error)
    fitted = simplify(stored.warp, tolerance)
    (r0, r1), (t0, _t1) = stored.reference_range, stored.target_range
    points = curve.keyframe_points
    before = len(points)
    co = np.empty(2 * before, dtype=np.float32)
    points.foreach_get("co", co)
    co = co.reshape(-1, 2).astype(np.float64)
    outside = co[(co[:, 0] < r0 - 1e-3) | (co[:, 0] > r1 + 1e-3)]
    shift = np.array([r0, t0], dtype=np.float64)
    inside = fitted.keys + shift
    keys = np.concatenate([outside[outside[:, 0] < r0], inside, outside[outside[:, 0] > r1]])
    left = np.concatenate([outside[outside[:, 0] < r0], fitted.handle_left + shift,
                           outside[outside[:, 0] > r1]])  # fmt: skip
    right = np.concatenate([outside[outside[:, 0] < r0], fitted.handle_right + shift,
                            outside[outside[:, 0] > r1]])  # fmt: skip
    n_before = int((outside[:, 0] < r0).sum())
    interpolation = np.full(keys.shape[0], _LINEAR, dtype=np.int32)
    interpolation[n_before : n_before + inside.shape[0] - 1] = _BEZIER
    while len(points):
        points.remove(points[-1], fast=True)
    points.add(keys.shape[0])
    points.foreach_set("interpolation", interpolation)
    for point in points:  # few keys; handle types do not go through foreach_set
        point.handle_left_type = point.handle_right_type = "ALIGNED"
    for name, values in (("co", keys), ("handle_left", left), ("handle_right", right)):
        points.foreach_set(name, values.astype(np.float32).ravel())
    curve.update()
    return before, keys.shape[0], fitted.max_error
