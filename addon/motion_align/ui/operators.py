"""Operators (``motion_align.*``): thin wrappers that read settings, call motion_align.blender
and report. All are callable headlessly with their properties, e.g.
``bpy.ops.motion_align.align(reference="Ref", target="Tgt", method="srvt_r3")``.

Align and Align Selected run modally from the window (a timer; the warp is computed in a worker
thread so the window stays alive; "take i of n" in the status bar; Esc stops between takes,
keeping the finished ones) and synchronously from scripts, headless runs and the redo panel, one
line per take on the terminal.
"""

from __future__ import annotations

import os
import threading
import traceback

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    StringProperty,
)
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..blender import actions, curves, import_take, jobs, mapping, sync_points
from ..blender.vocabulary import parse_sync_points
from . import align_settings
from .align_settings import KEY_RETIME_ITEMS, RETIME_ITEMS, core_options
from .properties import fill_ranges

#: Settings an operator property of the same name takes from the panel (and gives back): the
#: shared alignment settings (align_settings) and the consistency check's seed.
_SHARED = (*align_settings.SHARED, "seed")


def error_text(exc: BaseException) -> str:
    """What the user reads for an error: the message of a wrong set-up or an unreadable file
    (ValueError, OSError); for anything else, that it is the add-on's fault (the traceback goes
    to the terminal)."""
    if isinstance(exc, (ValueError, OSError)):
        return str(exc)
    traceback.print_exception(type(exc), exc, exc.__traceback__)
    return f"Motion Align failed ({type(exc).__name__}: {exc}); nothing was changed after it"


def reports_errors(execute):
    """An operator's execute that reports any error as the operator's error and cancels, instead
    of raising to the user (error_text)."""

    def wrapped(self, context):
        try:
            return execute(self, context)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}

    wrapped.__doc__, wrapped.__name__ = execute.__doc__, execute.__name__
    return wrapped


def _object(name: str, fallback):
    if not name:
        return fallback
    obj = bpy.data.objects.get(name)
    if obj is None:
        raise ValueError(f"no object named '{name}'")
    return obj


def _action(name: str, fallback=None):
    if not name:
        return fallback
    action = bpy.data.actions.get(name)
    if action is None:
        raise ValueError(f"no action named '{name}'")
    return action


def _armature_property(role: str):
    return StringProperty(
        name=role.title(), description=f"The {role} armature (object name; empty: the panel's)"
    )


def _action_property(role: str):
    return StringProperty(
        name=f"{role.title()} Action",
        description=f"The {role} take (action name; empty: the action the {role} plays)",
    )


def _names(text: str) -> list[str]:
    return [n.strip() for n in text.split(",") if n.strip()]


class _FromSettings:
    """Operator properties default to the panel's settings when invoked from the UI."""

    def take_settings(self, context) -> None:
        s = context.scene.motion_align
        for name in _SHARED:
            if hasattr(self, name):
                setattr(self, name, getattr(s, name))
        for side in ("reference", "target"):
            if hasattr(self, side):
                obj = getattr(s, side)
                setattr(self, side, obj.name if obj else "")
            if hasattr(self, f"{side}_action"):
                action = getattr(s, f"{side}_action")
                setattr(self, f"{side}_action", action.name if action else "")
        if hasattr(self, "reference_start") and s.use_custom_ranges:
            self.reference_start, self.reference_end = s.reference_start, s.reference_end
            self.target_start, self.target_end = s.target_start, s.target_end

    def armatures(self, context) -> tuple:
        """The reference and target armatures: the operator's, else the panel's (ValueError
        when either is missing)."""
        s = context.scene.motion_align
        reference = _object(self.reference, s.reference)
        target = _object(self.target, s.target)
        if reference is None or target is None:
            raise ValueError("choose a reference and a target armature")
        return reference, target

    def target_armature(self, context):
        """The target armature: the operator's, else the panel's (ValueError when missing)."""
        target = _object(self.target, context.scene.motion_align.target)
        if target is None:
            raise ValueError("choose a target armature")
        return target

    def give_settings(self, context) -> None:
        """What ran is what the panel shows (also after a change in the redo panel)."""
        s = context.scene.motion_align
        for name in _SHARED:
            if hasattr(self, name) and getattr(s, name) != getattr(self, name):
                setattr(s, name, getattr(self, name))

    def invoke(self, context, _event):
        self.take_settings(context)
        return self.execute(context)


def _in_the_viewport(context) -> bool:
    """Whether an operator is run from the 3D viewport (its panel, menu or search), where poll
    greys out what cannot act; from scripts, the console and headless runs (which name their
    target) execute decides, and reports what is missing."""
    area = getattr(context, "area", None)
    return area is not None and area.type == "VIEW_3D"


def _panel_target_has_result(context) -> bool:
    """poll of the buttons that act on the target's result: greyed out until it has one."""
    if not _in_the_viewport(context):
        return True
    target = context.scene.motion_align.target
    return target is not None and actions.ORIGINAL_ACTION in target


def _panel_target_has_time_curve(context) -> bool:
    if not _in_the_viewport(context):
        return True
    target = context.scene.motion_align.target
    return target is not None and actions.time_track(target) is not None


def _range(start: int, end: int):
    return None if start < 0 or end < 0 else (start, end)


def _pair_key(reference, target) -> str:
    return f"{reference.name}\x1f{target.name}"


def show_mapping(settings, rows, reference, target) -> None:
    """Fills the panel's mapping list with `rows` (mapping.JointPair) for this pair."""
    settings.joint_map.clear()
    for row in rows:
        item = settings.joint_map.add()
        item.canonical = row.canonical
        item.reference_bone = row.reference
        item.target_bone = row.target
        item.source = row.source
    settings.joint_map_for = _pair_key(reference, target)


def mapping_overrides(settings, reference, target) -> dict:
    """reference_map / target_map from the panel's list, when it was made for this pair and is
    in use; {} otherwise (automatic mapping)."""
    if not settings.use_joint_map or settings.joint_map_for != _pair_key(reference, target):
        return {}
    if not len(settings.joint_map):
        return {}
    rows = {r.canonical: r for r in settings.joint_map if not r.removed}
    # Every canonical joint: the list's bone, or none for a row taken out of the list.
    return {
        f"{side}_map": {
            c: (getattr(rows[c], f"{side}_bone") or None) if c in rows else None
            for c in mapping.CANONICAL_JOINTS
        }
        for side in ("reference", "target")
    }


class _Aligning(_FromSettings):
    """Align's properties and its runner: a list of (target armature, action) aligned one after
    the other to the reference take."""

    reference: _armature_property("reference")
    reference_action: _action_property("reference")
    reference_start: IntProperty(
        name="Reference Start", default=-1, description="-1: the reference action's range"
    )
    reference_end: IntProperty(name="Reference End", default=-1, description="-1: the action's")
    target_start: IntProperty(
        name="Target Start", default=-1, description="-1: the target action's range"
    )
    target_end: IntProperty(name="Target End", default=-1, description="-1: the action's")
    anchors: StringProperty(
        name="Sync Points",
        default="",
        options={"SKIP_SAVE", "HIDDEN"},
        description="sync points beside the takes' marker pairs (scripts, the headless tool): "
        "REF:TGT[:TOL],... in the takes' frames",
    )

    def takes(self, context) -> list[tuple[bpy.types.Object, bpy.types.Action | None]]:
        raise NotImplementedError

    def _options(self, settings, reference, target) -> dict:
        """align()'s options: the shared settings (core_options) and, across rigs, the panel's
        joint mapping."""
        options = core_options(self)
        options.pop("method")
        if self.anchors.strip():
            options["anchors"] = parse_sync_points(self.anchors)
        if options["match"] != "names":
            options.update(mapping_overrides(settings, reference, target))
        return options

    def _prepare(self, context, target, action) -> jobs.PreparedAlign:
        s = context.scene.motion_align
        reference = _object(self.reference, s.reference)
        takes = jobs.TakePair(
            reference,
            target,
            _action(self.reference_action),
            action,
            _range(self.reference_start, self.reference_end),
            _range(self.target_start, self.target_end),
        )
        return jobs.prepare_align(
            context.scene,
            takes,
            method=align_settings.value_of(self, "method"),
            selected_only=self.joints_mode == "SELECTED",
            retime_mode=self.retime_mode,
            **self._options(s, reference, target),
        )

    def _finish_take(self, context, prepared, warp, seconds) -> str:
        report = jobs.write_align(prepared, warp, seconds)
        self._warnings.extend(report.warnings())
        verdict = report.verdict
        self._taken.append(
            (prepared.target.obj.name, prepared.target.action.name, report.action, verdict.level,
             verdict.text)
        )  # fmt: skip
        s = context.scene.motion_align
        if report.match == "canonical":
            show_mapping(s, report.mapping, prepared.reference.obj, prepared.target.obj)
        curves.redraw_plot(prepared.target.obj)  # from the result kept, the curve seen
        return report.summary()

    def _start(self, context) -> None:
        self.give_settings(context)
        self._jobs = self.takes(context)
        self._lines: list[str] = []
        self._warnings: list[str] = []
        self._taken: list[tuple[str, str, str, str, str]] = []

    def _progress(self, index: int, line: str) -> None:
        """A batch's line per take on the terminal as it goes (a single take's summary is the
        operator's report)."""
        if len(self._jobs) > 1:
            print(f"take {index + 1} of {len(self._jobs)}: {line}", flush=True)

    def _batch_list(self, context) -> None:
        """A batch's takes in the panel's list, with their verdicts (a single align leaves the
        list of the last batch)."""
        if len(self._jobs) < 2 or not self._taken:
            return
        s = context.scene.motion_align
        s.batch_results.clear()
        for target, take, result, level, text in self._taken:
            row = s.batch_results.add()
            row.target, row.take, row.result, row.level, row.text = (
                target, take, result, level, text
            )  # fmt: skip
        s["batch_index"] = -1  # no row chosen yet (without running its update)

    def _done(self, stopped: bool = False) -> set[str]:
        self._batch_list(bpy.context)
        n, done = len(self._jobs), len(self._lines)
        for line in self._lines:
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
                line = self._finish_take(context, prepared, warp, seconds)
                self._lines.append(line)
                self._progress(i, line)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
        return self._done()

    # Modal: one take at a time, the warp in a worker thread.
    def invoke(self, context, _event):
        self.take_settings(context)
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
                line = self._finish_take(context, self._prepared, *self._out["warp"])
                self._lines.append(line)
                self._progress(self._index, line)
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


align_settings.annotate(_Aligning)


class MOTIONALIGN_OT_align(_Aligning, bpy.types.Operator):
    """Align the target take to the reference take in time and retime the target"""

    bl_idname = "motion_align.align"
    bl_label = "Align"
    bl_options = {"REGISTER", "UNDO"}

    target: _armature_property("target")
    target_action: _action_property("target")

    def takes(self, context):
        return [(self.target_armature(context), _action(self.target_action))]


class MOTIONALIGN_OT_adjust(_Aligning, bpy.types.Operator):
    """Re-solve and retime the target whenever a sync point changes: drag a marker in the Action
    editor or the timeline and watch both takes (Enter or Esc ends; the target then plays in the
    panel's retime mode)"""

    bl_idname = "motion_align.adjust"
    bl_label = "Adjust"
    bl_options = {"REGISTER", "UNDO"}

    target: _armature_property("target")
    target_action: _action_property("target")
    interval: FloatProperty(
        name="Interval", default=0.05, min=0.01, description="seconds between looks at markers"
    )

    def takes(self, context):
        return [(self.target_armature(context), _action(self.target_action))]

    def _align_once(self, context, retime_mode: str) -> str:
        self.retime_mode = retime_mode
        prepared = self._prepare(context, *self._jobs[0])
        warp, seconds = jobs.compute_warp(prepared)
        return self._finish_take(context, prepared, warp, seconds)

    def _signature(self):
        target, action = self._jobs[0]
        return sync_points.signature(
            *sync_points.panel_takes(
                self._reference, target, action, _action(self.reference_action)
            )
        )

    def invoke(self, context, _event):
        self.take_settings(context)
        self._final_mode = self.retime_mode
        try:
            self._start(context)
            self._reference = _object(self.reference, context.scene.motion_align.reference)
            self._seen = None
            self._line = ""
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        self._timer = context.window_manager.event_timer_add(self.interval, window=context.window)
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set(
            "Motion Align: adjusting - move a sync point's marker and the target follows; "
            "Enter or Esc ends"
        )
        return {"RUNNING_MODAL"}

    def execute(self, context):
        """Without a window (scripts, headless): one re-solve through the current points."""
        self._start(context)
        try:
            self.report({"INFO"}, self._align_once(context, self.retime_mode))
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        return {"FINISHED"}

    def _stop(self, context) -> set[str]:
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        try:
            if self._seen is not None and self._final_mode != "TIME_CURVE":
                self._line = self._align_once(context, self._final_mode)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
        if self._line:
            self.report({"INFO"}, self._line)
        return {"FINISHED"}

    def modal(self, context, event):
        if event.type in {"ESC", "RET", "NUMPAD_ENTER"} and event.value == "PRESS":
            return self._stop(context)
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        try:
            seen = self._signature()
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


class MOTIONALIGN_OT_add_sync_point(_FromSettings, bpy.types.Operator):
    """Mark the reference's current frame, then scrub to the target's matching pose and press
    Enter: a pair of pose markers of a fresh name on both takes (Esc cancels)"""

    bl_idname = "motion_align.add_sync_point"
    bl_label = "Add Sync Point"
    bl_options = {"REGISTER", "UNDO"}

    reference: _armature_property("reference")
    reference_action: _action_property("reference")
    target: _armature_property("target")
    target_action: _action_property("target")
    reference_frame: IntProperty(
        name="Reference Frame", default=-1, description="-1: the current frame when it starts"
    )
    target_frame: IntProperty(
        name="Target Frame", default=-1, description="-1: the frame shown when confirmed"
    )
    tolerance: FloatProperty(
        name="Tolerance", default=0.0, min=0.0, description="target frames the warp may miss by"
    )

    @classmethod
    def poll(cls, context):
        s = context.scene.motion_align
        return not _in_the_viewport(context) or (s.reference is not None and s.target is not None)

    def _takes(self, context):
        reference, target = self.armatures(context)
        return sync_points.panel_takes(
            reference, target, _action(self.target_action), _action(self.reference_action)
        ), target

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
        self.take_settings(context)
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            (self._ref_action, self._tgt_action), target = self._takes(context)
            take = actions.take_of(target, self._tgt_action, "target")
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        if self.reference_frame < 0:
            self.reference_frame = context.scene.frame_current
        # The target shows its original take while the animator looks for the matching pose.
        self._playing = actions.Playing(take.obj, take.action, take.slot)
        self._playing.__enter__()
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set(
            f"Motion Align: reference frame {self.reference_frame} marked - scrub to the target's "
            "matching pose, Enter confirms, Esc cancels"
        )
        return {"RUNNING_MODAL"}

    def _end(self, context) -> None:
        self._playing.__exit__(None, None, None)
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


class MOTIONALIGN_OT_sync_point_tolerance(_FromSettings, bpy.types.Operator):
    """Give this sync point a tolerance (target frames the warp may miss it by; 0: pinned),
    editable in the list from then on"""

    bl_idname = "motion_align.sync_point_tolerance"
    bl_label = "Sync Point Tolerance"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Name", description="the markers' name")
    tolerance: FloatProperty(
        name="Tolerance", default=0.0, min=0.0, description="target frames the warp may miss by"
    )
    reference: _armature_property("reference")
    target: _armature_property("target")
    target_action: _action_property("target")

    def execute(self, context):
        try:
            reference, target = self.armatures(context)
            _ref_action, tgt_action = sync_points.panel_takes(
                reference, target, _action(self.target_action)
            )
            sync_points.set_tolerance(tgt_action, self.name, self.tolerance)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, _event):
        name, tolerance = self.name, self.tolerance
        self.take_settings(context)
        self.name, self.tolerance = name, tolerance
        return self.execute(context)


class MOTIONALIGN_OT_remove_sync_point(_FromSettings, bpy.types.Operator):
    """Remove this sync point's markers from both takes"""

    bl_idname = "motion_align.remove_sync_point"
    bl_label = "Remove Sync Point"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Name", description="the markers' name")
    reference: _armature_property("reference")
    reference_action: _action_property("reference")
    target: _armature_property("target")
    target_action: _action_property("target")

    def execute(self, context):
        try:
            reference, target = self.armatures(context)
            ref_action, tgt_action = sync_points.panel_takes(
                reference, target, _action(self.target_action), _action(self.reference_action)
            )
            sync_points.remove_sync_point(ref_action, tgt_action, self.name)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, _event):
        name = self.name
        self.take_settings(context)
        self.name = name
        return self.execute(context)


class _TargetTakes:
    """The batch's choice of takes on the target, shared by Align Selected and To Their Common
    Timing: listed actions, or (the panel's batch source) every take of the target, filtered."""

    target: _armature_property("target")
    target_actions: StringProperty(
        name="Target Actions",
        description="Comma-separated actions of the target, as the takes, one after the other",
    )
    use_rig_actions: BoolProperty(
        name="Actions of the Target",
        default=False,
        description="Every take of the target (actions animating its bones, name filtered)",
    )
    action_filter: StringProperty(name="Filter", description="Only actions containing this text")

    def take_settings(self, context) -> None:
        super().take_settings(context)
        s = context.scene.motion_align
        self.use_rig_actions = s.batch_source == "ACTIONS"
        self.action_filter = s.batch_filter

    def listed_takes(self, target) -> list:
        """The target's actions given by name, else with use_rig_actions its takes (ValueError
        without a target then)."""
        listed = [_action(n) for n in _names(self.target_actions)]
        if self.use_rig_actions and not listed:
            if target is None:
                raise ValueError("choose the target armature whose takes are aligned")
            listed = [
                a for a in jobs.rig_actions(target) if self.action_filter.lower() in a.name.lower()
            ]
        return listed


class MOTIONALIGN_OT_align_selected(_TargetTakes, _Aligning, bpy.types.Operator):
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
        reference = _object(self.reference, s.reference)
        if reference is None:
            raise ValueError("choose a reference armature")
        target = _object(self.target, s.target)
        ref_action = _action(self.reference_action)
        listed = self.listed_takes(target)
        if self.targets:
            objects = [_object(n, None) for n in _names(self.targets)]
        elif listed:
            objects = []
        else:
            objects = [o for o in context.selected_objects if o.type == "ARMATURE"]
            if not objects:
                raise ValueError("select the armatures to align (besides the reference)")
        return jobs.batch_takes(reference, objects, target, listed, ref_action)


class MOTIONALIGN_OT_align_common(_TargetTakes, _FromSettings, bpy.types.Operator):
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
        target = _object(self.target, context.scene.motion_align.target)
        if target is None and _names(self.target_actions):
            raise ValueError("choose the target armature that plays the listed actions")
        listed = self.listed_takes(target) if target is not None else []
        if listed:
            return [(target, a) for a in listed]
        if self.targets:
            return [(_object(n, None), None) for n in _names(self.targets)]
        objects = [o for o in context.selected_objects if o.type == "ARMATURE"]
        if len(objects) < 2:
            raise ValueError("select two armatures or more (or list the target's actions)")
        return [(o, None) for o in sorted(objects, key=lambda o: o.name)]

    def _arguments(self) -> dict:
        options = core_options(self)
        return {"method": options.pop("method"), "retime_mode": self.retime_mode, **options}

    def _finish(self, report) -> set[str]:
        self.report({"INFO"}, report.summary())
        for name, _take, _written in report.takes:
            curves.redraw_plot(bpy.data.objects[name])
        return {"FINISHED"}

    @reports_errors
    def execute(self, context):
        report = jobs.common_timing(
            context.scene, self.takes(context), add_template=self.add_template,
            **self._arguments(),
        )  # fmt: skip
        return self._finish(report)

    # Modal from the window: the group in a worker thread, its rounds in the status bar; Esc
    # stops after the current round (its template kept).
    def invoke(self, context, _event):
        self.take_settings(context)
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            takes = self.takes(context)
            self._takes, self._motions = takes, jobs.sample_group(context.scene, takes)
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        self._stop, self._round, self._out = False, 0, {}
        self._thread = threading.Thread(target=self._compute, daemon=True)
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

    def _compute(self) -> None:
        try:
            _takes, _ranges, motions, _ = self._motions
            options = self._arguments()
            options.pop("retime_mode")
            method = options.pop("method")
            for key in ("match", "anchors"):
                options.pop(key, None)
            self._out["group"] = jobs.core.align_group(
                motions, method, on_round=self._on_round, **options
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
            report = jobs.write_common_timing(
                context.scene, self._motions, self._out["group"], self.retime_mode,
                self.add_template,
            )  # fmt: skip
        except Exception as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
        return self._finish(report)


align_settings.annotate(MOTIONALIGN_OT_align_common)


class MOTIONALIGN_OT_find_in_target(_FromSettings, bpy.types.Operator):
    """Find where in the target take the reference's motion happens: set the target's custom
    range to the best segment (the report lists the others), then align"""

    bl_idname = "motion_align.find_in_target"
    bl_label = "Find in Target"
    bl_options = {"REGISTER", "UNDO"}

    reference: _armature_property("reference")
    reference_action: _action_property("reference")
    target: _armature_property("target")
    target_action: _action_property("target")
    segments: IntProperty(
        name="Segments", default=3, min=1, max=20, description="How many segments to list"
    )
    align: BoolProperty(name="Align", default=True, description="Align to the best segment")

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        reference, target = self.armatures(context)
        options = core_options(s)
        takes = jobs.TakePair(
            reference, target, _action(self.reference_action), _action(self.target_action)
        )
        found = jobs.find_in_target(
            context.scene,
            takes,
            k=self.segments,
            method=options.pop("method"),
            selected_only=s.joints_mode == "SELECTED",
            **{k: v for k, v in options.items() if k not in ("ends", "anchored", "tolerance")},
        )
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
        # Align with exactly the panel's settings (every shared one), on the segment found.
        shared = {name: getattr(s, name) for name in align_settings.SHARED}
        return bpy.ops.motion_align.align(
            reference=reference.name,
            reference_action=self.reference_action,
            target=target.name,
            target_action=self.target_action,
            reference_start=s.reference_start,
            reference_end=s.reference_end,
            target_start=first,
            target_end=last,
            **shared,
        )


class MOTIONALIGN_OT_apply_warp(_FromSettings, bpy.types.Operator):
    """Retime the other selected objects (props, cameras, shape keys) through the target's last
    warp, so they stay in sync with it"""

    bl_idname = "motion_align.apply_warp"
    bl_label = "Apply Warp to Selected"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _panel_target_has_result(context)

    target: _armature_property("target")
    objects: StringProperty(
        name="Objects", description="Comma-separated objects (empty: the selected ones)"
    )
    retime_mode: EnumProperty(
        name="Retime", items=RETIME_ITEMS, default="AUTO",
        description="How they are retimed (Automatic: their keys moved, as hand keys)",
    )  # fmt: skip

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        target = _object(self.target, s.target)
        if self.objects:
            objects = [_object(n, None) for n in _names(self.objects)]
        else:
            objects = list(context.selected_objects)
        lines = jobs.apply_warp(target, objects, self.retime_mode)
        for line in lines:
            self.report({"INFO"}, line)
        return {"FINISHED"}


class MOTIONALIGN_OT_toggle_original(_FromSettings, bpy.types.Operator):
    """Play the target's original take instead of its aligned one, or back (keeps both)"""

    bl_idname = "motion_align.toggle_original"
    bl_label = "Original"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _panel_target_has_result(context)

    target: _armature_property("target")

    @reports_errors
    def execute(self, context):
        target = self.target_armature(context)
        original = actions.toggle_original(target)
        for follower in actions.followers(target):
            if actions.showing_original(follower) != original:
                actions.toggle_original(follower)
        shown = "the original take" if original else "the aligned take"
        self.report({"INFO"}, f"'{target.name}' plays {shown}")
        return {"FINISHED"}


class MOTIONALIGN_OT_save_warp(_FromSettings, ExportHelper, bpy.types.Operator):
    """Save the target's last warp as JSON (the command line and Reparameterize read it)"""

    bl_idname = "motion_align.save_warp"
    bl_label = "Save Warp"
    bl_options = {"REGISTER"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})
    target: _armature_property("target")

    @classmethod
    def poll(cls, context):
        return _panel_target_has_result(context)

    def invoke(self, context, event):
        self.take_settings(context)
        if not self.filepath and self.target:
            self.filepath = bpy.path.clean_name(self.target) + "_warp.json"
        return ExportHelper.invoke(self, context, event)

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        target = _object(self.target, s.target)
        warp = actions.result_warp(target)  # the time curve as edited, in that mode
        warp.save(bpy.path.abspath(self.filepath))
        self.report({"INFO"}, f"saved the warp of '{target.name}' to {self.filepath}")
        return {"FINISHED"}


class MOTIONALIGN_OT_import_take(ImportHelper, bpy.types.Operator):
    """Import BVH takes as new actions on the selected armature (bones by name, or through the
    body joints onto another rig), or on a new armature; C3D marker takes as animated empties;
    earlier takes are kept"""

    bl_idname = "motion_align.import_take"
    bl_label = "Import Take"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh;*.c3d", options={"HIDDEN"})
    files: CollectionProperty(type=bpy.types.OperatorFileListElement, options={"HIDDEN"})
    directory: StringProperty(subtype="DIR_PATH", options={"HIDDEN"})
    armature: StringProperty(
        name="Armature",
        description="The armature the takes go onto (empty: the active armature, else a new one)",
    )
    new_armature: BoolProperty(
        name="New Armature", default=False,
        description="Build a new armature from the first file instead (the others go onto it)",
    )  # fmt: skip
    real_time: BoolProperty(
        name="Real Time", default=False,
        description="Key the take at its own frame rate on the scene's timeline (else one key "
        "per frame of the file, as Blender's importer does)",
    )  # fmt: skip
    match: EnumProperty(
        name="Match",
        items=[
            ("AUTO", "Automatic", "By bone name when the rig has the take's joints, else through "
             "the body joints"),
            ("NAMES", "Bone Names", "Bones named as the take's joints"),
            ("CANONICAL", "Body Joints", "Both mapped onto 21 body joints: another rig"),
        ],
        default="AUTO",
        description="How the take's joints find the rig's bones",
    )  # fmt: skip

    def _paths(self) -> list[str]:
        if self.files and self.directory and any(f.name for f in self.files):
            return [os.path.join(self.directory, f.name) for f in self.files if f.name]
        return [self.filepath] if self.filepath else []

    @reports_errors
    def execute(self, context):
        paths = [bpy.path.abspath(p) for p in self._paths()]
        if not paths:
            raise ValueError("choose one or more BVH files")
        target = None
        if not self.new_armature:
            target = _object(self.armature, None)
            active = context.view_layer.objects.active
            if target is None and active is not None and active.type == "ARMATURE":
                target = active
        lines = []
        for path in paths:
            done = import_take.import_take(
                context.scene, path, target, self.match.lower(), self.real_time
            )
            target = bpy.data.objects[done.armature]  # later files onto the same rig
            lines.append(done.summary())
        for line in lines:
            self.report({"INFO"}, line)
        if len(lines) > 1:
            self.report({"INFO"}, f"imported {len(lines)} takes onto '{target.name}'")
        return {"FINISHED"}


class MOTIONALIGN_OT_simplify_time_curve(_FromSettings, bpy.types.Operator):
    """Leave a few keys on the target's time curve (within a tolerance of its warp), so that its
    timing can be edited by dragging them in the Graph Editor"""

    bl_idname = "motion_align.simplify_time_curve"
    bl_label = "Simplify Time Curve"
    bl_options = {"REGISTER", "UNDO"}

    target: _armature_property("target")
    tolerance: FloatProperty(
        name="Tolerance", default=0.25, min=0.01, max=10.0,
        description="Largest distance of the curve from the warp, in frames",
    )  # fmt: skip

    @classmethod
    def poll(cls, context):
        return _panel_target_has_time_curve(context)

    @reports_errors
    def execute(self, context):
        target = self.target_armature(context)
        self.report({"INFO"}, curves.simplify(target, self.tolerance))
        return {"FINISHED"}


class MOTIONALIGN_OT_map_joints(_FromSettings, bpy.types.Operator):
    """Map both armatures' bones onto the canonical body joints and show the mapping in the
    panel, where each bone can be changed"""

    bl_idname = "motion_align.map_joints"
    bl_label = "Detect Mapping"
    bl_options = {"REGISTER", "UNDO"}

    reference: _armature_property("reference")
    reference_action: _action_property("reference")
    target: _armature_property("target")
    target_action: _action_property("target")

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        reference, target = self.armatures(context)
        rows = mapping.detect_mapping(
            context.scene,
            jobs.TakePair(
                reference, target, _action(self.reference_action), _action(self.target_action)
            ),
        )
        show_mapping(s, rows, reference, target)
        both = sum(1 for r in rows if r.reference and r.target)
        self.report(
            {"INFO"}, f"{both} body joints mapped on both '{reference.name}' and '{target.name}'"
        )
        return {"FINISHED"}


class MOTIONALIGN_OT_joint_map_remove(bpy.types.Operator):
    """Take the active row out of the mapping (that body joint is not aligned; + restores it)"""

    bl_idname = "motion_align.joint_map_remove"
    bl_label = "Remove Mapping Row"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        s = context.scene.motion_align
        return 0 <= s.joint_map_index < len(s.joint_map) and not (
            s.joint_map[s.joint_map_index].removed
        )

    def execute(self, context):
        s = context.scene.motion_align
        s.joint_map[s.joint_map_index].removed = True
        return {"FINISHED"}


class MOTIONALIGN_OT_joint_map_restore(bpy.types.Operator):
    """Put the active row back into the mapping, with its bones"""

    bl_idname = "motion_align.joint_map_restore"
    bl_label = "Restore Mapping Row"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        s = context.scene.motion_align
        return 0 <= s.joint_map_index < len(s.joint_map) and s.joint_map[s.joint_map_index].removed

    def execute(self, context):
        s = context.scene.motion_align
        s.joint_map[s.joint_map_index].removed = False
        return {"FINISHED"}


class MOTIONALIGN_OT_revert_batch_take(bpy.types.Operator):
    """Revert one take of the last batch: the armature plays its original again if it played
    this take's result, else only this result is deleted"""

    bl_idname = "motion_align.revert_batch_take"
    bl_label = "Revert Take"
    bl_options = {"REGISTER", "UNDO"}

    index: IntProperty(name="Row", default=-1, description="-1: the active row of the list")

    @classmethod
    def poll(cls, context):
        s = context.scene.motion_align
        return len(s.batch_results) > 0

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        index = self.index if self.index >= 0 else s.batch_index
        if not 0 <= index < len(s.batch_results):
            raise ValueError("choose a take of the batch list")
        row = s.batch_results[index]
        self.report({"INFO"}, jobs.revert_take(row.target, row.take, row.result, context.scene))
        s.batch_results.remove(index)
        s.batch_index = min(index, len(s.batch_results) - 1)
        return {"FINISHED"}


class MOTIONALIGN_OT_consistency_check(_FromSettings, bpy.types.Operator):
    """Align the reference take with a seeded reparameterised copy of itself and report the error
    against the known warp (paper 3.3)"""

    bl_idname = "motion_align.consistency_check"
    bl_label = "Consistency Check"
    bl_options = {"REGISTER"}

    reference: _armature_property("reference")
    reference_action: _action_property("reference")
    seed: IntProperty(name="Seed", default=0, min=0, description="Seed of the random warp")
    strength: FloatProperty(
        name="Strength", default=0.5, min=0.0, max=3.0, description="How far the warp bends"
    )

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        reference = _object(self.reference, s.reference)
        options = core_options(self)
        for name in ("match", "ends", "performers", "mirror"):  # one take: compared with itself
            options.pop(name, None)
        result = jobs.consistency_check(
            context.scene,
            reference,
            seed=self.seed,
            strength=self.strength,
            reference_action=_action(self.reference_action),
            **options,
        )
        run = result.runs[0]
        label = align_settings.WORDS["method"][result.method][0]
        s.check_text = (
            f"{label}: L1 error {run.error:.3f} % over {run.frames} frames "
            f"(seed {run.seed}), {1e3 * run.seconds:.1f} ms"
        )
        self.report({"INFO"}, f"consistency check: {s.check_text}")
        return {"FINISHED"}


align_settings.annotate(
    MOTIONALIGN_OT_consistency_check,
    names=[o.name for o in align_settings.PANEL_OPTIONS] + ["keyframe_joints"],
)


class MOTIONALIGN_OT_reparameterize(bpy.types.Operator):
    """Play an armature's action through a seeded random warp, or a saved one (test material)"""

    bl_idname = "motion_align.reparameterize"
    bl_label = "Reparameterize"
    bl_options = {"REGISTER", "UNDO"}

    object: StringProperty(name="Armature", description="Object name (default: active)")
    seed: IntProperty(name="Seed", default=0, min=0, description="Seed of the random warp")
    strength: FloatProperty(
        name="Strength", default=0.5, min=0.0, max=3.0, description="How far the warp bends"
    )
    warp_file: StringProperty(
        name="Warp File",
        subtype="FILE_PATH",
        description="A warp JSON to apply instead of a random one",
    )
    retime_mode: EnumProperty(
        name="Retime", items=KEY_RETIME_ITEMS, default="RESAMPLE", description="How keys move"
    )

    @reports_errors
    def execute(self, context):
        obj = _object(self.object, context.active_object)
        warp = jobs.load_warp(bpy.path.abspath(self.warp_file)) if self.warp_file else None
        name, _ = jobs.reparameterize(
            obj, seed=self.seed, strength=self.strength, warp=warp, retime_mode=self.retime_mode
        )
        self.report({"INFO"}, f"'{obj.name}' now plays '{name}'")
        return {"FINISHED"}


class MOTIONALIGN_OT_revert(_FromSettings, bpy.types.Operator):
    """Put the target's original take back (and that of the objects following its warp) and
    delete the results"""

    bl_idname = "motion_align.revert"
    bl_label = "Revert"
    bl_options = {"REGISTER", "UNDO"}

    target: _armature_property("target")

    @classmethod
    def poll(cls, context):
        return _panel_target_has_result(context)

    @reports_errors
    def execute(self, context):
        s = context.scene.motion_align
        name = actions.revert(_object(self.target, s.target), context.scene)
        self.report({"INFO"}, f"restored action '{name}'")
        return {"FINISHED"}


classes = (
    MOTIONALIGN_OT_import_take,
    MOTIONALIGN_OT_align,
    MOTIONALIGN_OT_align_selected,
    MOTIONALIGN_OT_align_common,
    MOTIONALIGN_OT_adjust,
    MOTIONALIGN_OT_add_sync_point,
    MOTIONALIGN_OT_sync_point_tolerance,
    MOTIONALIGN_OT_remove_sync_point,
    MOTIONALIGN_OT_find_in_target,
    MOTIONALIGN_OT_apply_warp,
    MOTIONALIGN_OT_toggle_original,
    MOTIONALIGN_OT_save_warp,
    MOTIONALIGN_OT_simplify_time_curve,
    MOTIONALIGN_OT_map_joints,
    MOTIONALIGN_OT_joint_map_remove,
    MOTIONALIGN_OT_joint_map_restore,
    MOTIONALIGN_OT_revert_batch_take,
    MOTIONALIGN_OT_consistency_check,
    MOTIONALIGN_OT_reparameterize,
    MOTIONALIGN_OT_revert,
)

#: The operators Object > Animation lists (so that F3 search finds them).
MENU_OPERATORS = (
    "motion_align.import_take",
    "motion_align.align",
    "motion_align.align_selected",
    "motion_align.align_common",
    "motion_align.add_sync_point",
    "motion_align.adjust",
    "motion_align.find_in_target",
    "motion_align.apply_warp",
    "motion_align.toggle_original",
    "motion_align.simplify_time_curve",
    "motion_align.revert",
    "motion_align.consistency_check",
    "motion_align.reparameterize",
    "motion_align.save_warp",
)


def draw_menu(self, _context) -> None:
    """Object > Animation: the Motion Align operators."""
    layout = self.layout
    layout.separator()
    for idname in MENU_OPERATORS:
        label = getattr(bpy.types, _op_class(idname)).bl_label
        layout.operator(idname, text=f"Motion Align: {label}")


def _op_class(idname: str) -> str:
    module, name = idname.split(".")
    return f"{module.upper()}_OT_{name}"


def draw_import_menu(self, _context) -> None:
    """File > Import: Motion Align's take import."""
    self.layout.operator("motion_align.import_take", text="Motion Align Take (.bvh, .c3d)")


def register_hooks() -> None:
    """The menu entries, and the handler that redraws the plot of an edited time curve."""
    bpy.types.VIEW3D_MT_object_animation.append(draw_menu)
    bpy.types.TOPBAR_MT_file_import.append(draw_import_menu)
    curves.register_handlers()


def unregister_hooks() -> None:
    curves.unregister_handlers()
    bpy.types.TOPBAR_MT_file_import.remove(draw_import_menu)
    bpy.types.VIEW3D_MT_object_animation.remove(draw_menu)
