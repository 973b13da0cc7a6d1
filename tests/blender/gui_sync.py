"""Sync points from the window, under a virtual screen with simulated events:

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --enable-event-simulate \\
        --python tests/blender/gui_sync.py

- Add Sync Point runs modally: it marks the reference's current frame, the target shows its
  original take while the frame is moved with simulated arrow keys, Enter adds the marker pair at
  the frame reached; Esc cancels and leaves no marker.
- Adjust runs modally: a sync point's marker set to another frame re-solves and retimes the
  target at once (its pose at a frame changes, the warp passes the moved point), and Enter ends
  it with the target in the panel's retime mode.
- To Their Common Timing runs modally (the group in a worker thread) and retimes every take.

Prints "N passed, N failed" and exits with 1 if any check failed.
"""

from __future__ import annotations

import os
import sys
import time
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
import numpy as np  # noqa: E402
from gui_window import window_context as context  # noqa: E402

import motion_align  # noqa: E402
from motion_align.blender import actions, sync_points  # noqa: E402

REFERENCE_FRAME, STEPS = 60, 7  # the point marked, and the arrow presses to the target's frame
state: dict = {"failures": [], "passed": 0}


def check(name: str, condition: bool, detail: str = "") -> None:
    if condition:
        state["passed"] += 1
    else:
        state["failures"].append((name, detail))


def takes():
    s = bpy.context.scene.motion_align
    return sync_points.panel_takes(s.reference, s.target)


def press(kind: str, then, delay: float = 0.3) -> None:
    win, _area, region = context()
    x, y = region.x + region.width // 2, region.y + region.height // 2  # over the 3D view
    win.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
    win.event_simulate(type=kind, value="PRESS", x=x, y=y)
    win.event_simulate(type=kind, value="RELEASE", x=x, y=y)
    bpy.app.timers.register(then, first_interval=delay)


def invoke(idname: str) -> set:
    win, area, region = context()
    s = bpy.context.scene.motion_align
    with bpy.context.temp_override(window=win, area=area, region=region):
        op = getattr(bpy.ops.motion_align, idname)
        return op("INVOKE_DEFAULT", reference=s.reference.name, target=s.target.name)


def start():
    scene = bpy.context.scene
    scene.frame_set(REFERENCE_FRAME)
    state["played"] = actions.compat.object_action(scene.motion_align.target)[0]
    result = invoke("add_sync_point")
    check("Add Sync Point runs modally", result == {"RUNNING_MODAL"}, str(result))
    state["steps"] = 0
    bpy.app.timers.register(step, first_interval=0.3)


def step():
    if state["steps"] < STEPS:
        state["steps"] += 1
        press("RIGHT_ARROW", step, 0.15)
        return None
    press("RET", after_enter)
    return None


def after_enter():
    ref_action, tgt_action = takes()
    points = sync_points.sync_points(ref_action, tgt_action)
    got = [(p.reference_frame, p.target_frame) for p in points]
    check("Enter adds the marker pair at the frame reached",
          got == [(REFERENCE_FRAME, REFERENCE_FRAME + STEPS)], str(got))  # fmt: skip
    s = bpy.context.scene.motion_align
    check("the target plays what it played before",
          actions.compat.object_action(s.target)[0] == state["played"])  # fmt: skip
    result = invoke("add_sync_point")
    check("Add Sync Point runs modally again", result == {"RUNNING_MODAL"}, str(result))
    press("ESC", after_escape)
    return None


def after_escape():
    ref_action, tgt_action = takes()
    count = len(sync_points.sync_points(ref_action, tgt_action))
    check("Esc cancels Add Sync Point", count == 1, f"{count} points")
    s = bpy.context.scene.motion_align
    assert bpy.ops.motion_align.align(reference=s.reference.name, target=s.target.name) == {
        "FINISHED"
    }
    state["pose"] = pose_at(REFERENCE_FRAME + 30)
    result = invoke("adjust")
    check("Adjust runs modally", result == {"RUNNING_MODAL"}, str(result))
    bpy.app.timers.register(move_marker, first_interval=0.5)
    return None


def pose_at(frame: int) -> np.ndarray:
    scene = bpy.context.scene
    scene.frame_set(frame)
    target = scene.motion_align.target
    return np.array([np.array(target.matrix_world @ b.head) for b in target.pose.bones])


def move_marker():
    ref_action, _ = takes()
    marker = next(m for m in ref_action.pose_markers if m.name == "sync 1")
    marker.frame = REFERENCE_FRAME + 30  # the same target frame, now 30 frames later
    state["moved"] = time.monotonic()
    bpy.app.timers.register(after_move, first_interval=1.0)
    return None


def after_move():
    target = bpy.context.scene.motion_align.target
    changed = np.abs(pose_at(REFERENCE_FRAME + 30) - state["pose"]).max()
    check("moving a marker in Adjust changes the target's pose", changed > 1e-3, f"{changed}")
    result = actions.aligned_result(target)
    (r0, _), (t0, _) = result["reference_range"], result["target_range"]
    at = t0 + np.interp(REFERENCE_FRAME + 30 - r0, np.arange(len(result["warp"].samples)),
                        result["warp"].samples)  # fmt: skip
    check("the warp passes the moved point", abs(at - (REFERENCE_FRAME + STEPS)) <= 0.5, f"{at}")
    check("while adjusting the target plays through the time curve",
          actions.time_track(target) is not None)  # fmt: skip
    press("RET", after_adjust, 1.0)
    return None


def after_adjust():
    target = bpy.context.scene.motion_align.target
    ended = actions.time_track(target) is None and actions.aligned_result(target) is not None
    check("Enter ends Adjust in the panel's retime mode", ended)
    # To Their Common Timing from the window: modal, the takes retimed when it ends.
    from motion_align.blender import jobs

    ref = bpy.data.objects["karate_1"]
    names = [ref.name]
    for i in range(2):
        copy = ref.copy()
        copy.name = f"group_take_{i}"
        bpy.context.scene.collection.objects.link(copy)
        jobs.reparameterize(copy, seed=i, strength=0.5)
        names.append(copy.name)
    state["group"] = names
    win, area, region = context()
    with bpy.context.temp_override(window=win, area=area, region=region):
        result = bpy.ops.motion_align.align_common("INVOKE_DEFAULT", targets=",".join(names))
    check("To Their Common Timing runs modally", result == {"RUNNING_MODAL"}, str(result))
    state["group_started"] = time.monotonic()
    bpy.app.timers.register(wait_for_the_group, first_interval=0.2)
    return None


def wait_for_the_group():
    done = [actions.aligned_result(bpy.data.objects[n]) for n in state["group"]]
    if not all(done) and time.monotonic() - state["group_started"] < 60:
        return 0.2
    check("the common timing retimes every take",
          all(r is not None and r.get("group") == state["group"] for r in done))  # fmt: skip
    finish()
    return None


def finish():
    for name, detail in state["failures"]:
        print(f"FAILED: {name} {detail}")
    print(f"{state['passed']} passed, {len(state['failures'])} failed", flush=True)
    os._exit(1 if state["failures"] else 0)


def guarded(fn):
    def run():
        try:
            return fn()
        except Exception:
            print(traceback.format_exc(), flush=True)
            os._exit(1)

    return run


for _name in ("start", "step", "after_enter", "after_escape", "move_marker", "after_move",
              "after_adjust", "wait_for_the_group"):  # fmt: skip
    globals()[_name] = guarded(globals()[_name])
motion_align.register()
bpy.ops.wm.open_mainfile(filepath=os.path.join(ROOT, "blend_samples", "karate_pair.blend"))
bpy.app.timers.register(start, first_interval=1.0)
