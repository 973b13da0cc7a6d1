"""Writing the retimed action: every F-curve of the target's action, copied through a TimeMap
into a new action with foreach_get / foreach_set (no per-key Python loops)."""

from __future__ import annotations

import numpy as np

from ..core.retime import TimeMap, remap_keys, resample_frames
from . import compat

#: Modes that write a new action (see docs/blender.md): keys moved through the warp, or one key per
#: reference frame. The third retime mode, TIME_CURVE, writes no action (nla.py).
MODES = ("REMAP", "RESAMPLE")
_FLOAT_PAIRS = ("co", "handle_left", "handle_right")
_ENUMS = ("interpolation", "easing")
_HANDLE_TYPES = ("handle_left_type", "handle_right_type")


def _read(points, name: str, n: int, dtype) -> np.ndarray:
    width = 2 if name in _FLOAT_PAIRS else 1
    out = np.empty(n * width, dtype=dtype)
    points.foreach_get(name, out)
    return out.reshape(n, 2) if width == 2 else out


def _write(points, name: str, values: np.ndarray) -> None:
    points.foreach_set(name, np.ascontiguousarray(values).ravel())


def _keys(fc, handle_types: bool = True) -> dict[str, np.ndarray]:
    points = fc.keyframe_points
    n = len(points)
    keys = {name: _read(points, name, n, np.float32).astype(np.float64) for name in _FLOAT_PAIRS}
    keys.update({name: _read(points, name, n, np.int32) for name in _ENUMS})
    for name in _HANDLE_TYPES:  # key by key in Blender 3.4: read only where they are kept
        keys[name] = (
            compat.read_handle_types(points, name)
            if handle_types
            else np.full(n, -1, dtype=np.int32)
        )
    return keys


def _retimed_keys(fc, timemap: TimeMap, mode: str) -> dict[str, np.ndarray]:
    if mode == "REMAP":
        keys = _keys(fc)
        co, hl, hr = remap_keys(keys["co"], keys["handle_left"], keys["handle_right"], timemap)
        return {**keys, "co": co, "handle_left": hl, "handle_right": hr}
    # RESAMPLE: one key per reference frame of the aligned range, valued at phi(F); keys outside
    # the aligned target range keep their shape (and handle types), shifted.
    keys = _keys(fc, handle_types=False)
    x = keys["co"][:, 0]
    outside = (x < timemap.target_start) | (x > timemap.target_end)
    if outside.any():
        keys.update({name: compat.read_handle_types(fc.keyframe_points, name)
                     for name in _HANDLE_TYPES})  # fmt: skip
    co, hl, hr = remap_keys(keys["co"], keys["handle_left"], keys["handle_right"], timemap)
    frames, source = resample_frames(timemap)
    values = np.fromiter((fc.evaluate(s) for s in source), dtype=np.float64, count=source.size)
    before = np.searchsorted(x, source, side="right") - 1  # the source key each sample follows
    before = np.clip(before, 0, x.size - 1)
    sampled = np.column_stack([frames, values])
    out = {
        "co": np.concatenate([co[outside], sampled]),
        "handle_left": np.concatenate([hl[outside], sampled]),
        "handle_right": np.concatenate([hr[outside], sampled]),
        "interpolation": np.concatenate(
            [keys["interpolation"][outside], keys["interpolation"][before]]
        ),
        "easing": np.concatenate([keys["easing"][outside], keys["easing"][before]]),
        # Resampled keys get automatic (clamped) handles: -1 marks "keep the new key's default".
        "handle_left_type": np.concatenate(
            [keys["handle_left_type"][outside], np.full(frames.size, -1, np.int32)]
        ),
        "handle_right_type": np.concatenate(
            [keys["handle_right_type"][outside], np.full(frames.size, -1, np.int32)]
        ),
    }
    order = np.argsort(out["co"][:, 0], kind="stable")
    return {name: values[order] for name, values in out.items()}


def _write_keys(fc, keys: dict[str, np.ndarray]) -> None:
    points = fc.keyframe_points
    n = keys["co"].shape[0]
    points.add(n)
    for name in _HANDLE_TYPES:
        wanted = keys[name]
        if n and np.any(wanted >= 0):  # -1: a new key's own type (automatic clamped)
            compat.write_handle_types(points, name, wanted)
    for name in ("interpolation", "easing"):
        _write(points, name, keys[name].astype(np.int32))
    for name in _FLOAT_PAIRS:
        _write(points, name, keys[name].astype(np.float32))
    fc.update()


#: AUTO chooses Resample when the take's curves hold a key on at least this share of the frames
#: of its range on average (mocap, baked animation), else Remap Keys (hand keys).
DENSE_KEYS = 0.5


def chosen_mode(action, frame_range: tuple[int, int], slot=None) -> tuple[str, str]:
    """The retime mode AUTO stands for on a take, and why: RESAMPLE for dense keys, REMAP (its
    key count and interpolation kept) for sparse hand keys."""
    curves = [fc for fc in compat.action_fcurves(action, slot) if len(fc.keyframe_points)]
    frames = max(1, frame_range[1] - frame_range[0] + 1)
    per_curve = sum(len(fc.keyframe_points) for fc in curves) / max(1, len(curves))
    density = f"{per_curve:.0f} keys per curve over {frames} frames"
    if per_curve >= DENSE_KEYS * frames:
        return "RESAMPLE", f"automatic: Resample, {density}"
    return "REMAP", f"automatic: Remap Keys, {density}"


def build_retimed_action(
    source_action, source_slot, obj, timemap: TimeMap, mode: str, name: str
) -> compat.ActionWriter:
    """A new action `name` with every F-curve of `source_action` (for `source_slot`) retimed,
    for `obj` (an object, or shape keys).

    The source is only read. The new action is complete when this returns; on any error it is
    removed again and the error propagates, so a failure leaves nothing behind.
    """
    if mode not in MODES:
        raise ValueError(f"unknown retime mode {mode!r}; valid: {', '.join(MODES)}")
    writer = compat.ActionWriter(name, compat.slot_name(source_slot, obj), compat.id_type(obj))
    try:
        for fc in compat.action_fcurves(source_action, source_slot):
            new = writer.new_fcurve(fc.data_path, fc.array_index, compat.fcurve_group_name(fc))
            new.extrapolation = fc.extrapolation
            new.mute = fc.mute
            new.hide = fc.hide
            new.lock = fc.lock
            if len(fc.keyframe_points):
                _write_keys(new, _retimed_keys(fc, timemap, mode))
    except BaseException:
        writer.discard()
        raise
    return writer
