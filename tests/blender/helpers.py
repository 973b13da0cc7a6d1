"""Test helpers inside Blender: snapshots of actions, duplicated armatures."""

from __future__ import annotations

import bpy
import numpy as np

from motion_align.blender import compat


def action_snapshot(action) -> dict:
    """Every F-curve's keys (co, handles, interpolation) of an action, for bit-exact comparison."""
    out = {}
    for fc in compat.action_fcurves(action, None if not compat.SLOTTED else action.slots[0]):
        n = len(fc.keyframe_points)
        arrays = {}
        for name, width, dtype in (
            ("co", 2, np.float32),
            ("handle_left", 2, np.float32),
            ("handle_right", 2, np.float32),
            ("interpolation", 1, np.int32),
        ):
            a = np.empty(n * width, dtype=dtype)
            fc.keyframe_points.foreach_get(name, a)
            arrays[name] = a.tobytes()
        out[(fc.data_path, fc.array_index)] = arrays
    return out


def duplicate(obj, name: str):
    """A copy of an armature object (sharing its action) linked into the scene."""
    copy = obj.copy()
    copy.data = obj.data.copy()
    copy.name = name
    bpy.context.scene.collection.objects.link(copy)
    return copy
