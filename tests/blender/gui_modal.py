"""Align Selected from the window, as a button press runs it (modal: a timer, the warp in a worker
thread, "take i of n" in the status bar), under a virtual screen with simulated events:

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --enable-event-simulate \\
        --python tests/blender/gui_modal.py

- The operator runs modally and the window keeps handling events while it works.
- Esc after the first take stops between takes: the finished takes keep their results, the
  others are untouched; one undo step takes the whole batch back.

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
from gui_window import wait_until  # noqa: E402
from gui_window import window_context as context  # noqa: E402

import motion_align  # noqa: E402
from motion_align.blender import actions, retiming  # noqa: E402

TAKES = 8
state: dict = {"failures": [], "passed": 0}


def aligned() -> list[str]:
    return [n for n in state["names"] if actions.aligned_result(bpy.data.objects[n])]


def fail(name: str) -> None:
    state["failures"].append((name, traceback.format_exc()))


def timed_out(message: str) -> None:
    state["failures"].append((message, ""))


def start():
    ref = bpy.data.objects["karate_1"]
    names = []
    for i in range(TAKES):
        copy = ref.copy()
        copy.name = f"take_{i}"
        bpy.context.scene.collection.objects.link(copy)
        retiming.reparameterize(copy, seed=i, strength=0.5)
        names.append(copy.name)
    state["names"] = names
    state["before"] = {n: bpy.data.objects[n].animation_data.action.name for n in names}
    win, area, region = context()
    bpy.ops.ed.undo_push(message="before the batch")
    state["operators"] = len(bpy.context.window_manager.operators)
    with bpy.context.temp_override(window=win, area=area, region=region):
        state["invoke"] = bpy.ops.motion_align.align_selected(
            "INVOKE_DEFAULT", reference="karate_1", targets=",".join(names)
        )
    wait_until(aligned, press_escape, "the first take to be aligned", timed_out)


def finished(idname: str) -> bool:
    """Whether the operator `idname` (as the window manager spells it: MOTION_ALIGN_OT_...)
    has finished since the batch began (a finished operator is registered in its list)."""
    ops = bpy.context.window_manager.operators
    return len(ops) > state["operators"] and ops[-1].bl_idname == idname


def press_escape():
    context()[0].event_simulate(type="ESC", value="PRESS")
    wait_until(lambda: finished("MOTION_ALIGN_OT_align_selected"), after_escape,
               "Align Selected to stop after Esc", timed_out)  # fmt: skip


def after_escape():
    try:
        assert state["invoke"] == {"RUNNING_MODAL"}, state["invoke"]
        state["passed"] += 1
    except AssertionError:
        fail("Align Selected runs modally from the window")
    done = aligned()
    try:
        assert 1 <= len(done) < TAKES, f"{len(done)} of {TAKES} aligned after Esc"
        assert done == state["names"][: len(done)], done  # in order, the finished ones kept
        for name in state["names"][len(done) :]:
            assert bpy.data.objects[name].animation_data.action.name == state["before"][name]
        state["passed"] += 1
        print(f"Esc after the first take: {len(done)} of {TAKES} takes aligned, the rest untouched")
    except AssertionError:
        fail("Esc stops between takes, keeping the finished ones")
    try:
        win, area, region = context()
        with bpy.context.temp_override(window=win, area=area, region=region):
            bpy.ops.ed.undo()
        assert not aligned(), aligned()
        state["passed"] += 1
    except AssertionError:
        fail("one undo step takes the batch back")
    for name, tb in state["failures"]:
        print(f"FAILED: {name}\n{tb}")
    print(f"{state['passed']} passed, {len(state['failures'])} failed", flush=True)
    os._exit(1 if state["failures"] else 0)


motion_align.register()
bpy.ops.wm.open_mainfile(filepath=os.path.join(ROOT, "blend_samples", "karate_pair.blend"))
bpy.app.timers.register(start, first_interval=1.0)
