"""Sync points: Add Point (modal: the reference held on the marked frame while the animator
scrubs the target to its matching pose), a point's tolerance, Remove, and Adjust (modal: every
move of a marker re-solves and retimes at once; one undo step takes the whole of it back)."""

from __future__ import annotations

import bpy
from bpy.props import FloatProperty, IntProperty, StringProperty

from ..blender import actions, jobs, sync_points
from .common import Takes, error_text, in_the_viewport, reports_errors
from .ops_align import Aligning

#: A scene property that marks the undo step Adjust starts from (0 there, 1 after it).
ADJUST_MARK = "motion_align_adjusting"
#: Most undo steps Adjust goes back through to its start.
ADJUST_UNDO_STEPS = 256


class MOTIONALIGN_OT_adjust(Aligning, bpy.types.Operator):
    """Re-solve and retime the target whenever a sync point changes: drag a marker in the Action
    editor or the timeline and watch both takes (Enter or Esc ends; the target then plays in the
    panel's retime mode; one Ctrl+Z takes all of it back)"""

    bl_idname = "motion_align.adjust"
    bl_label = "Adjust"
    bl_options = {"REGISTER", "UNDO"}

    interval: FloatProperty(
        name="Interval", default=0.05, min=0.01, description="seconds between looks at markers"
    )

    def takes(self, context):
        return [(self.target_armature(context), self.target_take(context))]

    def _align_once(self, context, retime_mode: str | None = None) -> str:
        prepared = self._prepare(context, *self.takes(context)[0], retime_mode=retime_mode)
        warp, seconds = jobs.compute_warp(prepared)
        return self._finish_take(context, prepared, warp, seconds)

    def _marked_takes(self, context):
        target, action = self.takes(context)[0]
        return sync_points.panel_takes(
            self.reference_armature(context), target, action, self.reference_take(context)
        )

    def invoke(self, context, _event):
        try:
            self._start(context)
            self._marked_takes(context)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        self._seen, self._line = None, ""
        # The step Adjust returns to when it ends, so that one undo takes all of it back.
        context.scene[ADJUST_MARK] = 0
        bpy.ops.ed.undo_push(message="Motion Align: before Adjust")
        context.scene[ADJUST_MARK] = 1
        self._timer = context.window_manager.event_timer_add(self.interval, window=context.window)
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set(
            "Motion Align: adjusting - move a sync point's marker and the target follows; "
            "Enter or Esc ends"
        )
        return {"RUNNING_MODAL"}

    def execute(self, context):
        """Without a window (scripts, headless): one re-solve through the current points."""
        try:
            self._start(context)
            self.report({"INFO"}, self._align_once(context))
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        return {"FINISHED"}

    def _back_to_start(self, context) -> bool:
        """Undoes the steps taken while adjusting (marker moves push their own) down to the
        one pushed when Adjust started; False when it cannot be reached (the undo history was
        shorter)."""
        for _ in range(ADJUST_UNDO_STEPS):
            mark = context.scene.get(ADJUST_MARK)
            if mark == 0:
                return True
            if mark is None:  # one step too far: the start was the last step pushed
                bpy.ops.ed.redo()
                return context.scene.get(ADJUST_MARK) == 0
            if bpy.ops.ed.undo() != {"FINISHED"}:
                return False
        return False

    def _stop(self, context) -> set[str]:
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        try:
            if self._seen is not None:
                state = sync_points.marker_state(*self._marked_takes(context))
                if self._back_to_start(context):
                    sync_points.restore_marker_state(state)
                self._line = self._align_once(context)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
        if ADJUST_MARK in context.scene:
            del context.scene[ADJUST_MARK]
        for line in self._line.split("\n") if self._line else ():
            self.report({"INFO"}, line)
        return {"FINISHED"}

    def modal(self, context, event):
        if event.type in {"ESC", "RET", "NUMPAD_ENTER"} and event.value == "PRESS":
            return self._stop(context)
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        try:
            seen = sync_points.signature(*self._marked_takes(context))
        except Exception as exc:
            return self._stop_with(context, exc)
        if seen == self._seen:
            return {"PASS_THROUGH"}
        self._seen = seen
        try:
            # The time curve while adjusting: only the strip's time keys are rewritten.
            self._line = self._align_once(context, "TIME_CURVE")
            context.workspace.status_text_set(
                f"Motion Align: adjusting ({len(seen)} sync points) - Enter or Esc ends"
            )
        except Exception as exc:  # a point out of reach: say so, keep adjusting
            context.workspace.status_text_set(f"Motion Align: {error_text(exc)}")
        for area in context.screen.areas:
            area.tag_redraw()
        return {"PASS_THROUGH"}

    def _stop_with(self, context, exc: Exception) -> set[str]:
        self._seen = None  # nothing more is written
        self._stop(context)
        self.report({"ERROR"}, error_text(exc))
        return {"CANCELLED"}


class MOTIONALIGN_OT_add_sync_point(Takes, bpy.types.Operator):
    """Mark the reference's current frame (the reference holds that pose), then scrub to the
    target's matching pose and press Enter: a pair of pose markers of a fresh name on both takes
    (Esc cancels)"""

    bl_idname = "motion_align.add_sync_point"
    bl_label = "Add Sync Point"
    bl_options = {"REGISTER", "UNDO"}

    reference_frame: IntProperty(
        name="Reference Frame", default=-1, description="-1: the current frame when it starts"
    )
    target_frame: IntProperty(
        name="Target Frame", default=-1, description="-1: the frame shown when confirmed"
    )
    tolerance: FloatProperty(
        name="Tolerance", default=0.0, min=0.0,
        description="target frames the warp may miss by (0: pinned)",
    )  # fmt: skip

    @classmethod
    def poll(cls, context):
        s = context.scene.motion_align
        return not in_the_viewport(context) or (s.reference is not None and s.target is not None)

    def _takes(self, context):
        reference, target = self.armatures(context)
        return sync_points.panel_takes(
            reference, target, self.target_take(context), self.reference_take(context)
        ), (reference, target)

    def execute(self, context):
        """From scripts: both frames given (reference_frame, target_frame)."""
        try:
            (ref_action, tgt_action), _ = self._takes(context)
            if self.reference_frame < 0 or self.target_frame < 0:
                raise ValueError("give reference_frame and target_frame (or add it from the panel)")
            name = sync_points.add_sync_point(
                ref_action, tgt_action, self.reference_frame, self.target_frame, self.tolerance
            )
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"sync point '{name}': reference frame {self.reference_frame}, "
                              f"target frame {self.target_frame}")  # fmt: skip
        return {"FINISHED"}

    def invoke(self, context, _event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            (ref_action, tgt_action), (reference, target) = self._takes(context)
            take = actions.take_of(target, tgt_action, "target")
            held = actions.take_of(reference, ref_action, "reference")
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        if self.reference_frame < 0:
            self.reference_frame = context.scene.frame_current
        # The target shows its original take while the animator looks for the matching pose;
        # the reference holds the marked pose beside it (two takes of one rig: only the target).
        self._scope = [actions.Playing(take.obj, take.action, take.slot)]
        if reference != target:
            self._scope.append(actions.Holding(held, self.reference_frame))
        for scope in self._scope:
            scope.__enter__()
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set(
            f"Motion Align: reference frame {self.reference_frame} marked and held - scrub to "
            "the target's matching pose, Enter confirms, Esc cancels"
        )
        return {"RUNNING_MODAL"}

    def _end(self, context) -> None:
        for scope in reversed(self._scope):
            scope.__exit__(None, None, None)
        context.workspace.status_text_set(None)

    def modal(self, context, event):
        if event.value != "PRESS":
            return {"PASS_THROUGH"}
        if event.type in {"ESC", "RIGHTMOUSE"}:
            self._end(context)
            return {"CANCELLED"}
        if event.type in {"RET", "NUMPAD_ENTER"}:
            self._end(context)
            self.target_frame = context.scene.frame_current
            return self.execute(context)
        return {"PASS_THROUGH"}


class MOTIONALIGN_OT_sync_point_tolerance(Takes, bpy.types.Operator):
    """Give this sync point a tolerance (target frames the warp may miss it by; 0: pinned),
    editable in the list from then on"""

    bl_idname = "motion_align.sync_point_tolerance"
    bl_label = "Sync Point Tolerance"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Name", description="the markers' name")
    tolerance: FloatProperty(
        name="Tolerance", default=0.0, min=0.0,
        description="target frames the warp may miss by (0: pinned)",
    )  # fmt: skip

    @reports_errors
    def execute(self, context):
        reference, target = self.armatures(context)
        _ref_action, tgt_action = sync_points.panel_takes(
            reference, target, self.target_take(context)
        )
        sync_points.set_tolerance(tgt_action, self.name, self.tolerance)
        return {"FINISHED"}


class MOTIONALIGN_OT_remove_sync_point(Takes, bpy.types.Operator):
    """Remove this sync point's markers from both takes"""

    bl_idname = "motion_align.remove_sync_point"
    bl_label = "Remove Sync Point"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Name", description="the markers' name")

    @reports_errors
    def execute(self, context):
        reference, target = self.armatures(context)
        ref_action, tgt_action = sync_points.panel_takes(
            reference, target, self.target_take(context), self.reference_take(context)
        )
        sync_points.remove_sync_point(ref_action, tgt_action, self.name)
        return {"FINISHED"}


classes = (
    MOTIONALIGN_OT_adjust,
    MOTIONALIGN_OT_add_sync_point,
    MOTIONALIGN_OT_sync_point_tolerance,
    MOTIONALIGN_OT_remove_sync_point,
)
