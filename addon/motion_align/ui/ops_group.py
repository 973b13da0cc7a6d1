"""To Their Common Timing: every selected armature (or every listed take of the target)
retimed onto the group's mean timing, no take the reference; modal from the window (the group
in a worker thread, its rounds in the status bar, Esc stops after a round)."""

from __future__ import annotations

import threading

import bpy
from bpy.props import BoolProperty, StringProperty

from ..blender import curves, group
from . import align_settings
from .common import (
    Target,
    TargetTakes,
    error_text,
    list_batch,
    names,
    object_named,
    reports_errors,
)


class MOTIONALIGN_OT_align_common(TargetTakes, Target, bpy.types.Operator):
    """Retime every selected armature (or every listed take of the target) onto the group's
    common timing: no take is the reference; one undo step"""

    bl_idname = "motion_align.align_common"
    bl_label = "To Their Common Timing"
    bl_options = {"REGISTER", "UNDO"}

    targets: StringProperty(
        name="Takes", description="Comma-separated armatures (empty: the selected ones)"
    )
    add_template: BoolProperty(
        name="Add Template",
        default=False,
        description="Add a copy of the first take's armature playing the group's mean motion",
    )

    def takes(self, context) -> list:
        target = object_named(self.target, context.scene.motion_align.target)
        if self.targets:
            return [(object_named(n, None), None) for n in names(self.targets)]
        if target is None and names(self.target_actions):
            raise ValueError("choose the target armature that plays the listed actions")
        listed = self.listed_takes(context, target) if target is not None else []
        if listed:
            return [(target, a) for a in listed]
        objects = [o for o in context.selected_objects if o.type == "ARMATURE"]
        if len(objects) < 2:
            raise ValueError("select two armatures or more (or list the target's actions)")
        return [(o, None) for o in sorted(objects, key=lambda o: o.name)]

    def _arguments(self, context) -> dict:
        return align_settings.align_arguments(context.scene.motion_align)

    def _finish(self, context, report) -> set[str]:
        self.report({"INFO"}, report.summary())
        rows = []
        for (name, take, written), warp in zip(report.takes, report.group.warps, strict=True):
            verdict = warp.result.verdict
            rows.append((name, take, written, verdict.level, verdict.text))
            curves.redraw_plot(bpy.data.objects[name])
        list_batch(context.scene.motion_align, rows)
        return {"FINISHED"}

    @reports_errors
    def execute(self, context):
        report = group.common_timing(
            context.scene, self.takes(context), add_template=self.add_template,
            **self._arguments(context),
        )  # fmt: skip
        return self._finish(context, report)

    # Modal from the window: the group in a worker thread, its rounds in the status bar; Esc
    # stops after the current round (its template kept).
    def invoke(self, context, _event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            takes = self.takes(context)
            self._takes, self._sampled = takes, group.sample_group(context.scene, takes)
            arguments = self._arguments(context)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        self._retime_mode = arguments.pop("retime_mode")
        self._stop, self._round, self._out = False, 0, {}
        self._thread = threading.Thread(target=self._compute, args=(arguments,), daemon=True)
        self._thread.start()
        self._timer = context.window_manager.event_timer_add(0.05, window=context.window)
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set(
            f"Motion Align: common timing of {len(takes)} takes; Esc stops after this round"
        )
        return {"RUNNING_MODAL"}

    def _on_round(self, number: int, spread: float):
        self._round = number
        return not self._stop

    def _compute(self, arguments: dict) -> None:
        try:
            self._out["group"] = group.group_warps(
                self._sampled, on_round=self._on_round, **arguments
            )
        except Exception as exc:
            self._out["error"] = exc

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._stop = True
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if self._thread.is_alive():
            context.workspace.status_text_set(
                f"Motion Align: common timing of {len(self._takes)} takes, round "
                f"{self._round + 1}{' (stopping)' if self._stop else ''}; Esc stops after it"
            )
            return {"RUNNING_MODAL"}
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        try:
            if "error" in self._out:
                raise self._out["error"]
            aligned, seconds = self._out["group"]
            report = group.write_common_timing(
                context.scene, self._sampled, aligned, self._retime_mode, self.add_template,
                seconds,
            )  # fmt: skip
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        return self._finish(context, report)


classes = (MOTIONALIGN_OT_align_common,)
