"""Align and Align Selected, and the tools around them (Find in Target, the consistency check):
thin wrappers that read the panel's settings, call motion_align.blender and report.

Align and Align Selected run modally from the window (a timer; the warp is computed in a worker
thread so the window stays alive; "take i of n" in the status bar; Esc stops between takes,
keeping the finished ones) and synchronously from scripts, headless runs and the redo panel, two
lines per take on the terminal (what was aligned and written, the result's summary).
"""

from __future__ import annotations

import threading

import bpy
from bpy.props import CollectionProperty, FloatProperty, IntProperty, StringProperty

from ..blender import curves, jobs
from . import align_settings
from .common import (
    MotionAlignSyncPoint,
    Takes,
    TargetTakes,
    error_text,
    given_points,
    list_batch,
    mapping_overrides,
    names,
    object_named,
    reports_errors,
    show_mapping,
)
from .properties import fill_ranges


def _range(start: int, end: int):
    return None if start < 0 or end < 0 else (start, end)


class Aligning(Takes):
    """Align's properties and its runner: a list of (target armature, action) aligned one after
    the other to the reference take, with the panel's settings."""

    reference_start: IntProperty(
        name="Reference Start", default=-1, description="-1: the panel's range, else the action's"
    )
    reference_end: IntProperty(name="Reference End", default=-1, description="-1: as the start")
    target_start: IntProperty(
        name="Target Start", default=-1, description="-1: the panel's range, else the action's"
    )
    target_end: IntProperty(name="Target End", default=-1, description="-1: as the start")
    anchors: CollectionProperty(
        type=MotionAlignSyncPoint,
        name="Sync Points",
        options={"SKIP_SAVE", "HIDDEN"},
        description="Sync points beside the takes' marker pairs (scripts, the headless tool), "
        "in the takes' frames",
    )

    def takes(self, context) -> list[tuple[bpy.types.Object, bpy.types.Action | None]]:
        raise NotImplementedError

    def _ranges(self, context) -> tuple:
        """The frame ranges: the operator's, else the panel's custom ranges when on."""
        s = context.scene.motion_align
        ranges = []
        for side in ("reference", "target"):
            own = _range(getattr(self, f"{side}_start"), getattr(self, f"{side}_end"))
            if own is None and s.use_custom_ranges:
                own = (getattr(s, f"{side}_start"), getattr(s, f"{side}_end"))
            ranges.append(own)
        return tuple(ranges)

    def _prepare(self, context, target, action, retime_mode: str | None = None):
        """The first step of one take's align (jobs.prepare_align) with the panel's settings;
        `retime_mode` replaces the panel's (Adjust's time curve)."""
        s = context.scene.motion_align
        reference = self.reference_armature(context)
        reference_range, target_range = self._ranges(context)
        takes = jobs.TakePair(
            reference, target, self.reference_take(context), action, reference_range,
            target_range,
        )  # fmt: skip
        arguments = align_settings.align_arguments(s)
        if retime_mode is not None:
            arguments["retime_mode"] = retime_mode
        if len(self.anchors):
            arguments["anchors"] = given_points(self.anchors)
        if arguments["match"] != "names":
            arguments.update(mapping_overrides(s, reference, target))
        return jobs.prepare_align(context.scene, takes, **arguments)

    def _finish_take(self, context, prepared, warp, seconds) -> str:
        report = jobs.write_align(prepared, warp, seconds)
        self._warnings.extend(report.warnings())
        verdict = report.verdict
        self._taken.append(
            (prepared.target.obj.name, prepared.target.action.name, report.action, verdict.level,
             verdict.text)
        )  # fmt: skip
        if report.result.match == "canonical":
            show_mapping(
                context.scene.motion_align, report.mapping, prepared.reference.obj,
                prepared.target.obj,
            )  # fmt: skip
        curves.redraw_plot(prepared.target.obj)  # from the result kept, the curve seen
        return report.summary()

    def _start(self, context) -> None:
        self._jobs = self.takes(context)
        self._lines: list[str] = []
        self._warnings: list[str] = []
        self._taken: list[tuple[str, str, str, str, str]] = []

    def _progress(self, index: int, lines: str) -> None:
        """A batch's lines per take on the terminal as it goes (a single take's summary is the
        operator's report)."""
        if len(self._jobs) > 1:
            for line in lines.split("\n"):
                print(f"take {index + 1} of {len(self._jobs)}: {line}", flush=True)

    def _batch_list(self, context) -> None:
        """A batch's takes in the panel's list, with their verdicts (a single align leaves the
        list of the last batch)."""
        if len(self._jobs) < 2 or not self._taken:
            return
        list_batch(context.scene.motion_align, self._taken)

    def _done(self, stopped: bool = False) -> set[str]:
        self._batch_list(bpy.context)
        n, done = len(self._jobs), len(self._lines)
        for lines in self._lines:
            for line in lines.split("\n"):
                self.report({"INFO"}, line)
        for line in getattr(self, "_warnings", []):
            self.report({"WARNING"}, line)
        if stopped:
            self.report({"WARNING"}, f"stopped after {done} of {n} takes; the finished ones stay")
        elif n > 1:
            self.report({"INFO"}, f"aligned {n} takes")
        return {"FINISHED"} if done else {"CANCELLED"}

    def execute(self, context):
        self._jobs, self._lines, self._warnings, self._taken = [], [], [], []
        try:
            self._start(context)
            for i, (target, action) in enumerate(self._jobs):
                prepared = self._prepare(context, target, action)
                warp, seconds = jobs.compute_warp(prepared)
                lines = self._finish_take(context, prepared, warp, seconds)
                self._lines.append(lines)
                self._progress(i, lines)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
        return self._done()

    # Modal: one take at a time, the warp in a worker thread.
    def invoke(self, context, _event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            self._start(context)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        self._index, self._thread, self._stop = 0, None, False
        self._timer = context.window_manager.event_timer_add(0.05, window=context.window)
        context.window_manager.modal_handler_add(self)
        self._status(context)
        return {"RUNNING_MODAL"}

    def _status(self, context) -> None:
        n = len(self._jobs)
        target, action = self._jobs[min(self._index, n - 1)]
        what = target.name + (f" / {action.name}" if action is not None else "")
        context.workspace.status_text_set(
            f"Motion Align: take {self._index + 1} of {n} ({what}); Esc stops after this take"
        )

    def _end(self, context, stopped=False, error=None) -> set[str]:
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        if error is not None:
            self.report({"ERROR"}, error)
        return self._done(stopped)

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._stop = True
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if self._thread is not None and self._thread.is_alive():
            return {"RUNNING_MODAL"}
        try:
            if self._thread is not None:  # a warp is ready: write it
                self._thread = None
                if "error" in self._out:
                    raise self._out["error"]
                lines = self._finish_take(context, self._prepared, *self._out["warp"])
                self._lines.append(lines)
                self._progress(self._index, lines)
                self._index += 1
            if self._stop and self._index < len(self._jobs):
                return self._end(context, stopped=True)
            if self._index >= len(self._jobs):
                return self._end(context)
            self._status(context)
            self._prepared = self._prepare(context, *self._jobs[self._index])
            self._out = {}
            self._thread = threading.Thread(target=self._compute, daemon=True)
            self._thread.start()
        except Exception as exc:
            return self._end(context, error=error_text(exc))
        return {"RUNNING_MODAL"}

    def _compute(self) -> None:
        try:
            self._out["warp"] = jobs.compute_warp(self._prepared)
        except Exception as exc:
            self._out["error"] = exc


class MOTIONALIGN_OT_align(Aligning, bpy.types.Operator):
    """Align the target take to the reference take in time and retime the target"""

    bl_idname = "motion_align.align"
    bl_label = "Align"
    bl_options = {"REGISTER", "UNDO"}

    def takes(self, context):
        return [(self.target_armature(context), self.target_take(context))]


class MOTIONALIGN_OT_align_selected(TargetTakes, Aligning, bpy.types.Operator):
    """Align every selected armature (or every listed take of the target) to the reference, one
    after the other, in one undo step"""

    bl_idname = "motion_align.align_selected"
    bl_label = "Align Selected"
    bl_options = {"REGISTER", "UNDO"}

    targets: StringProperty(
        name="Targets",
        description="Comma-separated armatures (empty: the selected ones, or the listed actions)",
    )

    def takes(self, context):
        s = context.scene.motion_align
        reference = self.reference_armature(context)
        target = object_named(self.target, s.target)
        if self.targets:
            objects, listed = [object_named(n, None) for n in names(self.targets)], []
        else:
            listed = self.listed_takes(context, target)
            objects = (
                [] if listed else [o for o in context.selected_objects if o.type == "ARMATURE"]
            )
            if not listed and not objects:
                raise ValueError("select the armatures to align (besides the reference)")
        return jobs.batch_takes(reference, objects, target, listed, self.reference_take(context))


class MOTIONALIGN_OT_find_in_target(Takes, bpy.types.Operator):
    """Find where in the target take the reference's motion happens: set the target's custom
    range to the best segment (the report lists the others), then align"""

    bl_idname = "motion_align.find_in_target"
    bl_label = "Find in Target"
    bl_options = {"REGISTER", "UNDO"}

    segments: IntProperty(
        name="Segments", default=3, min=1, max=20, description="How many segments to list"
    )
    align: bpy.props.BoolProperty(
        name="Align", default=True, description="Align to the best segment"
    )

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        arguments = align_settings.align_arguments(s)
        for name in ("ends", "anchored", "tolerance", "retime_mode"):
            arguments.pop(name, None)
        found = jobs.find_in_target(context.scene, self.take_pair(context), k=self.segments,
                                    **arguments)  # fmt: skip
        for rank, (first, last, energy) in enumerate(found, 1):
            self.report(
                {"INFO"}, f"segment {rank}: frames {first}-{last} (normalised energy {energy:.3f})"
            )
        first, last, _ = found[0]
        fill_ranges(s)
        s.use_custom_ranges = True
        s.target_start, s.target_end = first, last
        if not self.align:
            return {"FINISHED"}
        # Align with the panel's settings, on the segment found (now the panel's range).
        reference, target = self.armatures(context)
        return bpy.ops.motion_align.align(
            reference=reference.name, reference_action=self.reference_action,
            target=target.name, target_action=self.target_action,
        )  # fmt: skip


class MOTIONALIGN_OT_consistency_check(Takes, bpy.types.Operator):
    """Align the reference take with a seeded reparameterised copy of itself and report the error
    against the known warp (paper 3.3)"""

    bl_idname = "motion_align.consistency_check"
    bl_label = "Consistency Check"
    bl_options = {"REGISTER"}

    seed: IntProperty(
        name="Seed", default=-1, min=-1, description="Seed of the random warp (-1: the panel's)"
    )
    strength: FloatProperty(
        name="Strength", default=0.5, min=0.0, max=3.0, description="How far the warp bends"
    )

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        reference = self.reference_armature(context)
        arguments = align_settings.align_arguments(s)
        # One take, compared with itself: no pairing of two rigs, no ends, one performer.
        for name in ("match", "ends", "performers", "mirror", "selected_only", "retime_mode"):
            arguments.pop(name, None)
        seed = s.seed if self.seed < 0 else self.seed
        result = jobs.consistency_check(
            context.scene, reference, seed=seed, strength=self.strength,
            reference_action=self.reference_take(context), **arguments,
        )  # fmt: skip
        run = result.runs[0]
        label = align_settings.WORDS["method"][result.method][0]
        s.check_text = (
            f"{label}: L1 error {run.error:.3f} % over {run.frames} frames "
            f"(seed {run.seed}), {1e3 * run.seconds:.1f} ms"
        )
        self.report({"INFO"}, f"consistency check: {s.check_text}")
        return {"FINISHED"}


classes = (
    MOTIONALIGN_OT_align,
    MOTIONALIGN_OT_align_selected,
    MOTIONALIGN_OT_find_in_target,
    MOTIONALIGN_OT_consistency_check,
)
