"""Sampling a take in Blender: the fast path (F-curves and forward kinematics in the compiled
core) against frame_set per frame, on the CMU 131 pair (1247 and 994 frames), and the Time Curve
retime mode against Resample. Runs inside Blender:

    blender -b --python bench/blender_sampling.py      # Debian's Blender
    .venv-bpy50/bin/python bench/blender_sampling.py   # the bpy module

Prints medians of REPEATS runs, measured in this one run.
"""

from __future__ import annotations

import os
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import motion_align  # noqa: E402
from motion_align.blender import compat  # noqa: E402
from motion_align.blender.actions import Take, action_range  # noqa: E402
from motion_align.blender.sampling import sample_armature, sample_take  # noqa: E402

REPEATS = 5


def median_seconds(fn) -> float:
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    bpy.ops.wm.open_mainfile(filepath=os.path.join(ROOT, "blend_samples", "cmu_131_pair.blend"))
    scene = bpy.context.scene
    s = scene.motion_align
    takes = []
    for obj in (s.reference, s.target):
        action, slot = compat.object_action(obj)
        takes.append((Take(obj, action, slot), action_range(action)))
    fast = median_seconds(lambda: [sample_take(scene, t, r) for t, r in takes])
    slow = median_seconds(lambda: [sample_armature(t.obj, *r, scene) for t, r in takes])
    worst = 0.0
    for take, frames in takes:
        a = sample_take(scene, take, frames)
        b = sample_armature(take.obj, *frames, scene)
        height = np.ptp(b.positions[0, :, 2])
        worst = max(worst, float(np.abs(a.motion.positions - b.positions).max() / height))
    print(f"Blender {bpy.app.version_string}: sampling the CMU 131 pair (1247 + 994 frames)")
    print(f"  fast path ({a.path}): {1e3 * fast:.0f} ms; frame_set: {1e3 * slow:.0f} ms; "
          f"{slow / fast:.1f}x; largest difference {worst:.1e} of the height")  # fmt: skip

    # Time Curve against Resample, at every reference frame.
    ref, target = s.reference, s.target
    start, end = action_range(compat.object_action(ref)[0])
    bpy.context.scene.motion_align.retime_mode = "RESAMPLE"
    bpy.ops.motion_align.align(reference=ref.name, target=target.name)
    resampled = sample_armature(target, start, end, scene)
    bpy.context.scene.motion_align.retime_mode = "TIME_CURVE"
    bpy.ops.motion_align.align(reference=ref.name, target=target.name)
    timed = sample_armature(target, start, end, scene)
    height = np.ptp(resampled.positions[0, :, 2])
    error = np.abs(timed.positions - resampled.positions).max() / height
    print(f"  Time Curve vs Resample over {end - start + 1} reference frames: largest "
          f"difference {error:.1e} of the height")  # fmt: skip


if __name__ == "__main__":
    motion_align.register()
    try:
        main()
    finally:
        motion_align.unregister()
