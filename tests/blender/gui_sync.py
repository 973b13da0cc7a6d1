"""Sync points from the window, under a virtual screen with simulated events:

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --enable-event-simulate \\
        --python tests/blender/gui_sync.py

- Add Sync Point runs modally: it marks the reference's current frame and holds the reference
  on that pose while the target shows its original take and the frame is moved with simulated
  arrow keys; Enter adds the marker pair at the frame reached and the reference plays again;
  Esc cancels and leaves no marker.
- A marker pair made by hand is pinned: its "± 0" button gives it tolerance 0, whatever the
  keyframe corridor's tolerance of the panel.
- Adjust runs modally: a sync point's marker set to another frame (and the undo step a drag
  pushes) re-solves and retimes the target at once (its pose at a frame changes, the warp passes
  the moved point), Enter ends it with the target in the panel's retime mode, and one undo takes
  the whole of Adjust back.
- To Their Common Timing runs modally (the group in a worker thread), retimes every take, and
  leaves each a result with its verdict, shown by the Result sub-panel and listed.

Every step waits for what it checks (gui_window.wait_until), never for a fixed time.
Prints "N passed, N failed" and exits with 1 if any check failed.
"""

from __future__ import annotations

import os
import sys
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
import numpy as np  # noqa: E402
from gui_window import wait_until  # noqa: E402
from gui_window import window_context as context  # noqa: E402

import motion_align  # noqa: E402
from motion_align.blender import actions, compat, sync_points  # noqa: E402
from motion_align.ui import panels  # noqa: E402

REFERENCE_FRAME, STEPS = 60, 7  # the point marked, and the arrow presses to the target's frame
#: A pose held is the same pose to rounding; a pose that moves differs by more than this (the
#: skeleton's units: the karate takes' centimetres).
SAME_POSE = 1e-6
state: dict = {"failures": [], "passed": 0}


def check(name: str, condition: bool, detail: str = "") -> None:
    if condition:
        state["passed"] += 1
    else:
        state["failures"].append((name, detail))


def timed_out(message: str) -> None:
    state["failures"].append((message, ""))


def takes():
    s = bpy.context.scene.motion_align
    return sync_points.panel_takes(s.reference, s.target)


def press(kind: str) -> None:
    win, _area, region = context()
    x, y = region.x + region.width // 2, region.y + region.height // 2  # over the 3D view
    win.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
    win.event_simulate(type=kind, value="PRESS", x=x, y=y)
    win.event_simulate(type=kind, value="RELEASE", x=x, y=y)


def invoke(idname: str, **properties) -> set:
    win, area, region = context()
    s = bpy.context.scene.motion_align
    with bpy.context.temp_override(window=win, area=area, region=region):
        op = getattr(bpy.ops.motion_align, idname)
        return op("INVOKE_DEFAULT", reference=s.reference.name, target=s.target.name, **properties)


def heads(obj) -> np.ndarray:
    """`obj`'s bone heads in the world as the scene shows them now."""
    bpy.context.view_layer.update()
    return np.array([np.array(obj.matrix_world @ b.head) for b in obj.pose.bones])


def pose_at(obj, frame: int) -> np.ndarray:
    bpy.context.scene.frame_set(frame)
    return heads(obj)


def finished(idname: str) -> bool:
    """Whether the operator `idname` (the window manager's spelling, MOTION_ALIGN_OT_...) is
    the last one finished (an undo empties that list: Adjust's own return to its start)."""
    ops = bpy.context.window_manager.operators
    return len(ops) > 0 and ops[-1].bl_idname == idname


def start():
    scene = bpy.context.scene
    s = scene.motion_align
    state["held"] = pose_at(s.reference, REFERENCE_FRAME)
    state["played"] = compat.object_action(s.target)[0]
    result = invoke("add_sync_point")
    check("Add Sync Point runs modally", result == {"RUNNING_MODAL"}, str(result))
    state["steps"] = 0
    step()


def step():
    """One arrow press, then the next once the frame has moved."""
    scene = bpy.context.scene
    if state["steps"] == STEPS:
        s = scene.motion_align
        moved = np.abs(heads(s.reference) - state["held"]).max()
        check("the reference holds the marked pose while the target is scrubbed",
              moved <= SAME_POSE, f"moved by {moved}")  # fmt: skip
        press("RET")
        ref_action, tgt_action = takes()
        wait_until(lambda: sync_points.sync_points(ref_action, tgt_action), after_enter,
                   "Enter to add the marker pair", timed_out)  # fmt: skip
        return
    state["steps"] += 1
    expected = REFERENCE_FRAME + state["steps"]
    press("RIGHT_ARROW")
    wait_until(lambda: scene.frame_current == expected, step,
               f"the arrow key to move to frame {expected}", timed_out)  # fmt: skip


def after_enter():
    ref_action, tgt_action = takes()
    points = sync_points.sync_points(ref_action, tgt_action)
    got = [(p.reference_frame, p.target_frame) for p in points]
    check("Enter adds the marker pair at the frame reached",
          got == [(REFERENCE_FRAME, REFERENCE_FRAME + STEPS)], str(got))  # fmt: skip
    s = bpy.context.scene.motion_align
    check("the target plays what it played before",
          compat.object_action(s.target)[0] == state["played"])  # fmt: skip
    moved = np.abs(heads(s.reference) - state["held"]).max()
    check("the reference plays its take again after Enter", moved > SAME_POSE, f"{moved}")
    result = invoke("add_sync_point")
    check("Add Sync Point runs modally again", result == {"RUNNING_MODAL"}, str(result))
    press("ESC")
    wait_until(lambda: compat.object_action(s.reference)[0] is not None, after_escape,
               "Esc to end Add Sync Point", timed_out)  # fmt: skip


def after_escape():
    ref_action, tgt_action = takes()
    count = len(sync_points.sync_points(ref_action, tgt_action))
    check("Esc cancels Add Sync Point", count == 1, f"{count} points")
    hand_made_point()
    s = bpy.context.scene.motion_align
    assert bpy.ops.motion_align.align(reference=s.reference.name, target=s.target.name) == {
        "FINISHED"
    }
    state["before_adjust"] = _snapshot(s.target)
    state["pose"] = pose_at(s.target, REFERENCE_FRAME + 30)
    result = invoke("adjust")
    check("Adjust runs modally", result == {"RUNNING_MODAL"}, str(result))
    move_marker()


def hand_made_point() -> None:
    """A marker pair an animator makes by hand in the Action editors (no tolerance yet): the
    panel offers "± 0", and its button pins the point, whatever the panel's corridor tolerance."""
    s = bpy.context.scene.motion_align
    ref_action, tgt_action = takes()
    ref_action.pose_markers.new("by hand").frame = REFERENCE_FRAME + 60
    tgt_action.pose_markers.new("by hand").frame = REFERENCE_FRAME + 64
    s.tolerance = 0.1  # the keyframe corridor's, a setting of another name's meaning
    result = invoke("sync_point_tolerance", name="by hand")
    key = sync_points.tolerance_key("by hand")
    got = tgt_action.get(key)
    check("a hand-made point's ± 0 pins it", result == {"FINISHED"} and got == 0.0, f"{got}")
    sync_points.remove_sync_point(ref_action, tgt_action, "by hand")


def _snapshot(target) -> tuple:
    """What the target plays and its result's warp: compared before Adjust and after its undo."""
    stored = actions.aligned_result(target)
    playing = compat.object_action(target)[0]
    marker = next(m.frame for m in takes()[0].pose_markers if m.name == "sync 1")
    return (
        playing.name if playing else None,
        actions.time_track(target) is None,
        tuple(np.round(stored.warp.samples, 6)),
        marker,
    )


def move_marker():
    ref_action, _ = takes()
    marker = next(m for m in ref_action.pose_markers if m.name == "sync 1")
    marker.frame = REFERENCE_FRAME + 30  # the same target frame, now 30 frames later
    bpy.ops.ed.undo_push(message="Move Markers")  # as a drag in the Action editor pushes
    target = bpy.context.scene.motion_align.target
    wait_until(lambda: abs(_warp_at(target, REFERENCE_FRAME + 30) - (REFERENCE_FRAME + STEPS))
               <= 0.5, after_move, "Adjust to re-solve through the moved marker",
               timed_out)  # fmt: skip


def _warp_at(target, frame: int) -> float:
    stored = actions.aligned_result(target)
    (r0, _), (t0, _) = stored.reference_range, stored.target_range
    samples = stored.warp.samples
    return t0 + float(np.interp(frame - r0, np.arange(len(samples)), samples))


def after_move():
    target = bpy.context.scene.motion_align.target
    changed = np.abs(pose_at(target, REFERENCE_FRAME + 30) - state["pose"]).max()
    check("moving a marker in Adjust changes the target's pose", changed > 1e-3, f"{changed}")
    at = _warp_at(target, REFERENCE_FRAME + 30)
    check("the warp passes the moved point", abs(at - (REFERENCE_FRAME + STEPS)) <= 0.5, f"{at}")
    check("while adjusting the target plays through the time curve",
          actions.time_track(target) is not None)  # fmt: skip
    press("RET")
    wait_until(lambda: finished("MOTION_ALIGN_OT_adjust"), after_adjust, "Enter to end Adjust",
               timed_out)  # fmt: skip


def after_adjust():
    target = bpy.context.scene.motion_align.target
    ended = actions.time_track(target) is None and actions.aligned_result(target) is not None
    check("Enter ends Adjust in the panel's retime mode", ended)
    at = _warp_at(target, REFERENCE_FRAME + 30)
    check("the result after Adjust passes the moved point",
          abs(at - (REFERENCE_FRAME + STEPS)) <= 0.5, f"{at}")  # fmt: skip
    win, area, region = context()
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.ed.undo()
    target = bpy.context.scene.motion_align.target  # undo reloads the data
    now = _snapshot(target)
    check("one undo takes Adjust back whole", now == state["before_adjust"],
          f"{now[:2]}, marker {now[3]} (before: {state['before_adjust'][:2]}, marker "
          f"{state['before_adjust'][3]})")  # fmt: skip
    common_timing()


def common_timing():
    """To Their Common Timing from the window: modal, the takes retimed when it ends."""
    from motion_align.blender import retiming

    ref = bpy.data.objects["karate_1"]
    names = [ref.name]
    for i in range(2):
        copy = ref.copy()
        copy.name = f"group_take_{i}"
        bpy.context.scene.collection.objects.link(copy)
        retiming.reparameterize(copy, seed=i, strength=0.5)
        names.append(copy.name)
    state["group"] = names
    win, area, region = context()
    with bpy.context.temp_override(window=win, area=area, region=region):
        result = bpy.ops.motion_align.align_common("INVOKE_DEFAULT", targets=",".join(names))
    check("To Their Common Timing runs modally", result == {"RUNNING_MODAL"}, str(result))
    wait_until(lambda: finished("MOTION_ALIGN_OT_align_common"), after_the_group,
               "To Their Common Timing to finish", timed_out)  # fmt: skip


def after_the_group():
    done = [actions.aligned_result(bpy.data.objects[n]) for n in state["group"]]
    check("the common timing retimes every take",
          all(r is not None and r.group == tuple(state["group"]) for r in done))  # fmt: skip
    check("every take of the group has a result with a verdict and its time",
          all(r is not None and r.result is not None and r.verdict.level in ("good", "check")
              and r.seconds > 0 for r in done))  # fmt: skip
    s = bpy.context.scene.motion_align
    s.target = bpy.data.objects[state["group"][1]]
    shown = panels.current_result(s)
    check("the Result sub-panel shows a group take's result", shown is not None and bool(
        shown.group), str(shown))  # fmt: skip
    rows = [(r.target, r.level) for r in s.batch_results]
    check("the group's takes are listed with their verdicts",
          [t for t, _ in rows] == state["group"] and all(lv != "none" for _, lv in rows),
          str(rows))  # fmt: skip
    finish()


def finish():
    for name, detail in state["failures"]:
        print(f"FAILED: {name} {detail}")
    print(f"{state['passed']} passed, {len(state['failures'])} failed", flush=True)
    os._exit(1 if state["failures"] else 0)


def guarded(fn):
    def run(*args):
        try:
            return fn(*args)
        except Exception:
            print(traceback.format_exc(), flush=True)
            os._exit(1)

    return run


for _name in ("start", "step", "after_enter", "after_escape", "move_marker", "after_move",
              "after_adjust", "after_the_group"):  # fmt: skip
    globals()[_name] = guarded(globals()[_name])
motion_align.register()
bpy.ops.wm.open_mainfile(filepath=os.path.join(ROOT, "blend_samples", "karate_pair.blend"))
bpy.context.scene.frame_set(REFERENCE_FRAME)
bpy.app.timers.register(start, first_interval=1.0)
