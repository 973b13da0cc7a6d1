"""What the operators share: errors reported as the operator's own, the takes an operator is
given (object and action names, else the panel's), the greying-out of buttons that need a
result, the panel's joint-mapping list, and the sync points a script passes.

The panel's settings (``scene.motion_align``) are the one home of every alignment setting: an
operator reads them there (align_settings.align_arguments) and takes as its own properties only
what a script must name: the takes, frame ranges, extra sync points.
"""

from __future__ import annotations

import traceback

import bpy
from bpy.props import BoolProperty, FloatProperty, StringProperty

from ..blender import actions, jobs, mapping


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


def object_named(name: str, fallback):
    """The object called `name`, or `fallback` for ""; ValueError when there is none."""
    if not name:
        return fallback
    obj = bpy.data.objects.get(name)
    if obj is None:
        raise ValueError(f"no object named '{name}'")
    return obj


def action_named(name: str, fallback=None):
    """The action called `name`, or `fallback` for ""; ValueError when there is none."""
    if not name:
        return fallback
    action = bpy.data.actions.get(name)
    if action is None:
        raise ValueError(f"no action named '{name}'")
    return action


def names(text: str) -> list[str]:
    """The comma-separated names of `text`."""
    return [n.strip() for n in text.split(",") if n.strip()]


def armature_property(role: str):
    return StringProperty(
        name=role.title(), description=f"The {role} armature (object name; empty: the panel's)"
    )


def action_property(role: str):
    return StringProperty(
        name=f"{role.title()} Action",
        description=f"The {role} take (action name; empty: the panel's, else the action the "
        f"{role} plays)",
    )


class Target:
    """The target armature an operator acts on: its own property when a script names it, else
    the panel's."""

    target: armature_property("target")

    def target_armature(self, context):
        """The target armature (ValueError when there is none)."""
        target = object_named(self.target, context.scene.motion_align.target)
        if target is None:
            raise ValueError("choose a target armature")
        return target


class Takes(Target):
    """The takes an operator acts on: its own properties when a script names them, else the
    panel's."""

    reference: armature_property("reference")
    reference_action: action_property("reference")
    target_action: action_property("target")

    def reference_armature(self, context):
        """The reference armature (ValueError when there is none)."""
        reference = object_named(self.reference, context.scene.motion_align.reference)
        if reference is None:
            raise ValueError("choose a reference armature")
        return reference

    def armatures(self, context) -> tuple:
        """The reference and target armatures (ValueError when either is missing)."""
        s = context.scene.motion_align
        reference = object_named(self.reference, s.reference)
        target = object_named(self.target, s.target)
        if reference is None or target is None:
            raise ValueError("choose a reference and a target armature")
        return reference, target

    def _own_action(self, context, side: str):
        """The operator's action for `side`; the panel's when the operator names neither the
        armature nor the action (a panel action belongs to the panel's armature)."""
        name = getattr(self, f"{side}_action")
        if name:
            return action_named(name)
        if getattr(self, side):
            return None  # another armature than the panel's: the action it plays
        return getattr(context.scene.motion_align, f"{side}_action")

    def reference_take(self, context):
        return self._own_action(context, "reference")

    def target_take(self, context):
        return self._own_action(context, "target")

    def take_pair(self, context, reference_range=None, target_range=None) -> jobs.TakePair:
        """Both takes as the jobs take them."""
        reference, target = self.armatures(context)
        return jobs.TakePair(
            reference,
            target,
            self.reference_take(context),
            self.target_take(context),
            reference_range,
            target_range,
        )


def in_the_viewport(context) -> bool:
    """Whether an operator is run from the 3D viewport (its panel, menu or search), where poll
    greys out what cannot act; from scripts, the console and headless runs (which name their
    target) execute decides, and reports what is missing."""
    area = getattr(context, "area", None)
    return area is not None and area.type == "VIEW_3D"


def panel_target_has_result(context) -> bool:
    """poll of the buttons that act on the target's result: greyed out until it has one."""
    if not in_the_viewport(context):
        return True
    target = context.scene.motion_align.target
    return target is not None and actions.ORIGINAL_ACTION in target


def panel_target_has_time_curve(context) -> bool:
    if not in_the_viewport(context):
        return True
    target = context.scene.motion_align.target
    return target is not None and actions.time_track(target) is not None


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


def list_batch(settings, rows) -> None:
    """The panel's batch list: (armature, take, what was written, verdict level, verdict text)
    per take of the last batch or group; no row chosen yet."""
    settings.batch_results.clear()
    for target, take, result, level, text in rows:
        row = settings.batch_results.add()
        row.target, row.take, row.result, row.level, row.text = (
            target, take, result, level, text
        )  # fmt: skip
    settings["batch_index"] = -1  # (without running its update)


class MotionAlignSyncPoint(bpy.types.PropertyGroup):
    """A sync point a script gives an operator: reference frame, target frame (the takes'
    frames) and tolerance in target frames (0: through it)."""

    reference: FloatProperty(name="Reference Frame", description="Frame of the reference take")
    target: FloatProperty(name="Target Frame", description="Frame of the target take")
    tolerance: FloatProperty(
        name="Tolerance", default=0.0, min=0.0, description="target frames the warp may miss by"
    )


def given_points(collection) -> list[tuple[float, float, float]]:
    """The points of an operator's sync-point collection, as (reference, target, tolerance)."""
    return [(p.reference, p.target, p.tolerance) for p in collection]


class TargetTakes:
    """The batch's choice of takes on the target, shared by Align Selected and To Their Common
    Timing: listed actions, or (the panel's batch source) every take of the target, filtered."""

    target_actions: StringProperty(
        name="Target Actions",
        description="Comma-separated actions of the target, as the takes, one after the other",
    )
    use_rig_actions: BoolProperty(
        name="Actions of the Target",
        default=False,
        options={"SKIP_SAVE"},
        description="Every take of the target (actions animating its bones, the panel's filter); "
        "the panel's Batch setting turns it on",
    )

    def listed_takes(self, context, target) -> list:
        """The target's actions given by name, else (this property or the panel's batch source)
        its takes, filtered by the panel's filter (ValueError without a target then)."""
        s = context.scene.motion_align
        listed = [action_named(n) for n in names(self.target_actions)]
        if (self.use_rig_actions or s.batch_source == "ACTIONS") and not listed:
            if target is None:
                raise ValueError("choose the target armature whose takes are aligned")
            wanted = s.batch_filter.lower()
            listed = [a for a in jobs.rig_actions(target) if wanted in a.name.lower()]
        return listed


classes = (MotionAlignSyncPoint,)
