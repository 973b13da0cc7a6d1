"""Re-solving in Blender after a sync point moved, on the CMU 131 pair (1247 and 994 frames):
a full Align (sampling, prepare, solve, retime) beside Align again after a marker moved (the
takes' samples and the prepared problem reused: solve and retime only), in the Time Curve mode
Adjust uses and in the panel's default mode, and Adjust's re-solve itself. Two sync points.
Runs inside Blender:

    blender -b --python bench/blender_resolve.py      # Debian's Blender 3.4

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

import motion_align  # noqa: E402
from motion_align.blender import actions, jobs, sync_points  # noqa: E402

REPEATS = 5


def main() -> None:
    motion_align.register()
    bpy.ops.wm.open_mainfile(filepath=os.path.join(ROOT, "blend_samples", "cmu_131_pair.blend"))
    s = bpy.context.scene.motion_align
    ref, target = s.reference, s.target
    ref_action, tgt_action = sync_points.panel_takes(ref, target)
    sync_points.add_sync_point(ref_action, tgt_action, 400, 330)
    sync_points.add_sync_point(ref_action, tgt_action, 800, 640)
    moved = next(m for m in tgt_action.pose_markers if m.name == "sync 1")
    print(f"Blender {bpy.app.version_string}, {len(ref_action.fcurves)} + "
          f"{len(tgt_action.fcurves)} F-curves, 2 sync points")  # fmt: skip
    print("\n| Align | retime mode | median ms | sampling |")
    print("|---|---|---:|---|")
    for mode in ("TIME_CURVE", "AUTO"):
        s.retime_mode = mode  # the panel's setting, which every operator reads
        kw = dict(reference=ref.name, target=target.name)

        def full(kw=kw):
            jobs.forget_problems()
            assert bpy.ops.motion_align.align(**kw) == {"FINISHED"}

        def again(kw=kw):
            moved.frame += 1
            assert bpy.ops.motion_align.align(**kw) == {"FINISHED"}

        for label, fn in (("full", full), ("after a marker moved", again)):
            times = []
            for _ in range(REPEATS):
                start = time.perf_counter()
                fn()
                times.append(time.perf_counter() - start)
            sampling = actions.aligned_result(target).sampling
            print(f"| {label} | {mode.lower()} | {1e3 * statistics.median(times):.0f} | "
                  f"{sampling} |", flush=True)  # fmt: skip
    summary = actions.aligned_result(target).take_line
    print(f"\nlast: {summary}")


main()
