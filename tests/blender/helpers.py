"""Test helpers inside Blender: snapshots of actions, duplicated armatures."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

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


def run_in_new_blender(
    tmp_path: pathlib.Path, code: str | pathlib.Path, *args: str
) -> subprocess.CompletedProcess:
    """Runs `code` (Python source, or a script's path) with `args` in a new Blender process like
    this one (Debian's binary, or this Python with the bpy module), with its user folders in
    tmp_path and without this checkout on its path."""
    env = dict(
        os.environ,
        BLENDER_USER_SCRIPTS=str(tmp_path / "scripts"),
        BLENDER_USER_CONFIG=str(tmp_path / "config"),
        BLENDER_USER_EXTENSIONS=str(tmp_path / "extensions"),
        BLENDER_USER_RESOURCES=str(tmp_path / "resources"),
    )
    env.pop("PYTHONPATH", None)
    is_file = isinstance(code, pathlib.Path)
    if bpy.app.binary_path:
        command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1"]
        command += ["--python" if is_file else "--python-expr", str(code), "--", *args]
    else:
        command = [sys.executable, *([str(code)] if is_file else ["-c", code]), *args]
    return subprocess.run(command, capture_output=True, text=True, env=env, timeout=300)


def use(**settings) -> None:
    """Sets the panel's settings (``scene.motion_align``), where every operator reads them, as
    an animator does before pressing Align."""
    s = bpy.context.scene.motion_align
    for name, value in settings.items():
        setattr(s, name, value)
