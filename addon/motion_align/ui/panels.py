"""The sidebar panel: View3D > Sidebar (N) > Motion Align, with sub-panels in the order of the
work: Takes, Method, Retime, the Align buttons, Sync Points, Result, Joint Mapping, Tools."""

from __future__ import annotations

import bpy

from ..blender import actions, sync_points
from ..blender.plot import image_name
from . import align_settings
from .align_settings import WORDS

#: The Result sub-panel's icon for each verdict level.
VERDICT_ICONS = {"good": "CHECKMARK", "check": "QUESTION", "poor": "ERROR", "none": "INFO"}
#: Characters per line of wrapped text at the sidebar's default width (gui_checks measures it).
LINE_CHARACTERS = 20
#: The share of a row a field's label takes beside it (Armature, Action).
FIELD_LABEL = 0.35


def _wrapped(layout, text: str, icon: str = "NONE") -> None:
    """`text` as labels of at most LINE_CHARACTERS, the icon on the first: a long line would be
    cut at the sidebar's default width."""
    lines, line = [], ""
    for word in text.split():
        if line and len(line) + 1 + len(word) > LINE_CHARACTERS:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    lines.append(line)
    for i, part in enumerate(lines):
        layout.label(text=part, icon=icon if i == 0 else "BLANK1")


def _take_label(obj, action) -> str:
    """The take Align reads (the original after an earlier align) and its range."""
    if obj is None:
        return "no armature"
    try:
        take = actions.take_of(obj, action, "")
    except ValueError:
        return "no animation: choose an action"
    start, end = actions.action_range(take.action)
    return f"Frames {start}-{end}" + ("" if action else " (active action)")


def _same_take(settings) -> bool:
    """Whether the panel's reference and target are one take (one armature, one action)."""
    if settings.reference is None or settings.reference != settings.target:
        return False
    try:
        ref = actions.take_of(settings.reference, settings.reference_action, "")
        tgt = actions.take_of(settings.target, settings.target_action, "")
    except ValueError:
        return False
    return ref.action == tgt.action


def current_result(settings):
    """The target's last result (actions.StoredResult) when it was aligned to the chosen
    reference take or onto a group's common timing, else None (a result of another pair is not
    shown as this pair's)."""
    target = settings.target
    if target is None:
        return None
    if settings.target_action is not None:
        stored = actions.take_result(target, actions.source_action(settings.target_action))
    else:
        stored = actions.aligned_result(target)
    if stored is None or stored.group:
        return stored
    if settings.reference is None or stored.reference != settings.reference.name:
        return None
    if settings.reference_action and stored.reference_action != settings.reference_action.name:
        return None
    return stored


def summary_text(stored) -> str:
    """The Details box of the Result sub-panel: the result's one-line summary, as the command
    line and the headless tool print it (AlignResult.summary)."""
    return stored.summary()


def result_lines(stored) -> list[str]:
    """The Result sub-panel's lines above the verdict: how it aligned, the frames, the joints
    and the time."""
    result = stored.result
    method = WORDS["method"].get(result.method, (result.method,))[0]
    if result.anchored:
        method += ", anchored"
    (r0, r1), (t0, t1) = stored.reference_range, stored.target_range
    joints = f"{len(result.joints)} joints"
    if result.match == "canonical":
        joints += " (body joints)"
    first = f"Common timing of {len(stored.group)} takes" if stored.group else method
    where = (
        f"Template {r0}-{r1}, take {t0}-{t1}" if stored.group else
        f"Reference {r0}-{r1}, target {t0}-{t1}"
    )  # fmt: skip
    return [first, where, f"{joints}, {1e3 * stored.seconds:.0f} ms"]


class _Sub:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Motion Align"
    bl_parent_id = "MOTIONALIGN_PT_main"


class MOTIONALIGN_UL_joint_map(bpy.types.UIList):
    """Rows of the joint mapping: the canonical joint and how its bones were found (the active
    row's bones are shown, and edited, below the list: bone names do not fit the sidebar)."""

    bl_idname = "MOTIONALIGN_UL_joint_map"

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname):
        split = layout.split(factor=0.62, align=True)
        split.active = not item.removed
        split.label(text=item.canonical)
        split.label(text="removed" if item.removed else (item.source or "edited"))


class MOTIONALIGN_UL_batch(bpy.types.UIList):
    """The takes of the last batch with their verdicts; a row chosen is shown by the panel."""

    bl_idname = "MOTIONALIGN_UL_batch"

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname):
        name = item.take if item.target == item.take else f"{item.target} / {item.take}"
        layout.label(text=name, icon=VERDICT_ICONS.get(item.level, "INFO"))


def _bone_field(layout, item, prop: str, obj, text: str) -> None:
    if obj is not None and obj.type == "ARMATURE":
        layout.prop_search(item, prop, obj.data, "bones", text=text)
    else:
        layout.prop(item, prop, text=text)


class MOTIONALIGN_PT_main(bpy.types.Panel):
    """Align two takes in time"""

    bl_label = "Motion Align"
    bl_idname = "MOTIONALIGN_PT_main"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Motion Align"

    def draw(self, context):
        pass


class MOTIONALIGN_PT_takes(_Sub, bpy.types.Panel):
    """The reference and the target: each an armature and an action"""

    bl_label = "Takes"
    bl_idname = "MOTIONALIGN_PT_takes"

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        layout.use_property_decorate = False
        # The label above each field: names fill the sidebar's width instead of being cut.
        for side, icon in (("reference", "PINNED"), ("target", "MOD_TIME")):
            col = layout.column(align=True)
            col.label(text=f"{side.title()} (kept)" if side == "reference" else "Target (retimed)",
                      icon=icon)  # fmt: skip
            for prop, label in ((side, "Armature"), (f"{side}_action", "Action")):
                split = col.split(factor=FIELD_LABEL, align=True)
                split.label(text=label)
                split.prop(s, prop, text="")
            if not s.use_custom_ranges:
                row = col.row()
                row.alignment = "RIGHT"
                row.label(text=_take_label(getattr(s, side), getattr(s, f"{side}_action")))
        if _same_take(s):
            _wrapped(layout.box().column(align=True),
                     "Reference and Target are the same take: choose another action for the "
                     "target", "ERROR")  # fmt: skip
        col = layout.column(align=True)
        col.operator("motion_align.import_take", icon="IMPORT")
        col.operator("motion_align.find_in_target", icon="VIEWZOOM")
        col.operator("motion_align.transfer", icon="ARMATURE_DATA")
        row = layout.row()
        row.use_property_split = False  # a checkbox with its label in full
        row.prop(s, "use_custom_ranges", text="Custom Frame Ranges")
        if s.use_custom_ranges:
            for side in ("reference", "target"):
                col = layout.column(align=True)
                col.prop(s, f"{side}_start", text=f"{side.title()} Start")
                col.prop(s, f"{side}_end", text="End")


class MOTIONALIGN_PT_method(_Sub, bpy.types.Panel):
    """How the takes are compared"""

    bl_label = "Method"
    bl_idname = "MOTIONALIGN_PT_method"

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(s, "performers")
        layout.prop(s, "method")
        layout.prop(s, "frame")
        layout.prop(s, "match")
        layout.prop(s, "joints_mode")
        layout.prop(s, "ends")
        method = align_settings.value_of(s, "method")
        if align_settings.METHOD_TRAITS[method].per_joint:
            layout.prop(s, "combine")
        layout.prop(s, "mirror")
        layout.prop(s, "anchored")
        col = layout.column()
        col.enabled = s.anchored or method == "keyframes"
        col.prop(s, "tolerance")
        col.prop(s, "keyframe_joints")


class MOTIONALIGN_PT_retime(_Sub, bpy.types.Panel):
    """How the target is made to play in sync"""

    bl_label = "Retime"
    bl_idname = "MOTIONALIGN_PT_retime"

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(s, "retime_mode", text="Mode")
        layout.prop(s, "batch_source", text="Batch")
        if s.batch_source == "ACTIONS":
            layout.prop(s, "batch_filter")


class MOTIONALIGN_PT_align(_Sub, bpy.types.Panel):
    """The Align buttons"""

    bl_label = "Align"
    bl_idname = "MOTIONALIGN_PT_align"
    bl_options = {"HIDE_HEADER"}

    def draw(self, context):
        layout = self.layout
        row = layout.row(align=True)
        row.scale_y = 1.4
        row.operator("motion_align.align", icon="PLAY")
        row.operator("motion_align.align_selected", text="Selected", icon="SEQ_SEQUENCER")
        layout.operator("motion_align.align_common", icon="NLA")
        s = context.scene.motion_align
        showing = s.target is not None and actions.showing_original(s.target)
        row = layout.row(align=True)
        row.operator("motion_align.toggle_original", icon="ARROW_LEFTRIGHT", depress=showing)
        row.operator("motion_align.revert", icon="LOOP_BACK")
        layout.operator("motion_align.apply_warp", icon="LINKED")
        if s.target is not None and actions.time_track(s.target) is not None:
            layout.operator("motion_align.simplify_time_curve", icon="IPO_BEZIER")


class MOTIONALIGN_PT_sync_points(_Sub, bpy.types.Panel):
    """The animator's sync points (pose markers of one name on both takes) and how much the
    timing may bend between them"""

    bl_label = "Sync Points"
    bl_idname = "MOTIONALIGN_PT_sync_points"

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        col = layout.column()
        col.use_property_split = True
        col.use_property_decorate = False
        col.prop(s, "stiffness")
        if s.reference is None or s.target is None:
            _wrapped(layout, "Choose both takes to see their sync points", "INFO")
            return
        try:
            ref_action, tgt_action = sync_points.panel_takes(
                s.reference, s.target, s.target_action, s.reference_action
            )
        except ValueError as exc:
            _wrapped(layout, str(exc), "ERROR")
            return
        points = sync_points.sync_points(ref_action, tgt_action)
        if not points:
            _wrapped(layout, "None yet: pose markers of one name on both takes pair up", "INFO")
        else:
            layout.label(text="Reference → target, ± frames")
            for p in points:
                box = layout.box()
                row = box.row(align=True)
                row.label(text=p.name, icon="MARKER")
                row.operator("motion_align.remove_sync_point", text="", icon="X").name = p.name
                split = box.split(factor=0.55, align=True)
                split.label(text=f"{p.reference_frame} → {p.target_frame}")
                key = sync_points.tolerance_key(p.name)
                if key in tgt_action:
                    split.prop(tgt_action, f'["{key}"]', text="±")
                else:  # a marker pair made by hand: pinned until given a tolerance
                    op = split.operator("motion_align.sync_point_tolerance", text="± 0")
                    op.name = p.name
        row = layout.row(align=True)
        row.operator("motion_align.add_sync_point", text="Add Point", icon="MARKER_HLT")
        row.operator("motion_align.adjust", icon="TIME")


class MOTIONALIGN_PT_result(_Sub, bpy.types.Panel):
    """The target's last alignment to this reference"""

    bl_label = "Result"
    bl_idname = "MOTIONALIGN_PT_result"

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        stored = current_result(s)
        if stored is None or stored.result is None:
            _wrapped(layout, "Not aligned to this reference yet: press Align", "INFO")
            return
        col = layout.column(align=True)
        for i, line in enumerate(result_lines(stored)):
            col.label(text=line, icon="IPO_EASE_IN_OUT" if i == 0 else "NONE")
        verdict = stored.verdict
        box = layout.box().column(align=True)
        _wrapped(box, verdict.text[0].upper() + verdict.text[1:], VERDICT_ICONS[verdict.level])
        for line in verdict.advice:
            _wrapped(box, "Next: " + line, "BLANK1")
        if stored.curve_error:
            _wrapped(layout.box().column(align=True), stored.curve_error, "ERROR")
        if actions.showing_original(s.target):
            col.label(text="Playing the original take", icon="INFO")
        row = layout.row()
        row.use_property_split = False
        row.prop(s, "show_details", icon="TRIA_DOWN" if s.show_details else "TRIA_RIGHT")
        if s.show_details:
            _wrapped(layout.box().column(align=True), summary_text(stored))
        (r0, r1), (t0, t1) = stored.reference_range, stored.target_range
        image = bpy.data.images.get(image_name(s.target.name))
        if image is not None:
            if image.preview is None:
                image.preview_ensure()
            layout.template_icon(icon_value=image.preview.icon_id, scale=8.0)
            col = layout.column(align=True)
            col.label(text=f"→ reference frame {r0} … {r1}")
            col.label(text=f"↑ target frame {t0} … {t1}")
            col.label(text="Blue: the warp")
            col.label(text="Grey dashes: no change")
            if stored.sync_points:
                col.label(text="Yellow: sync points")
            elif stored.result.keyframes:
                col.label(text="Red: keyframes")


class MOTIONALIGN_PT_batch(_Sub, bpy.types.Panel):
    """The takes of the last Align Selected, each with its verdict: choose one to see it"""

    bl_label = "Batch"
    bl_idname = "MOTIONALIGN_PT_batch"

    @classmethod
    def poll(cls, context):
        return len(context.scene.motion_align.batch_results) > 0

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        row = layout.row()
        row.template_list("MOTIONALIGN_UL_batch", "", s, "batch_results", s, "batch_index", rows=4)
        row.column(align=True).operator("motion_align.revert_batch_take", text="", icon="LOOP_BACK")
        if 0 <= s.batch_index < len(s.batch_results):
            _wrapped(layout.column(align=True), s.batch_results[s.batch_index].text)


class MOTIONALIGN_PT_mapping(_Sub, bpy.types.Panel):
    """Which bone plays each body joint on either rig"""

    bl_label = "Joint Mapping"
    bl_idname = "MOTIONALIGN_PT_mapping"

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        layout.operator("motion_align.map_joints", text="Detect", icon="VIEWZOOM")
        if not len(s.joint_map):
            layout.label(text="Other rigs map onto body joints")
            return
        layout.prop(s, "use_joint_map")
        header = layout.row().split(factor=0.62)
        header.label(text="Body Joint")
        header.label(text="Found By")
        row = layout.row()
        row.template_list(
            "MOTIONALIGN_UL_joint_map", "", s, "joint_map", s, "joint_map_index", rows=6
        )
        buttons = row.column(align=True)
        buttons.operator("motion_align.joint_map_restore", text="", icon="ADD")
        buttons.operator("motion_align.joint_map_remove", text="", icon="REMOVE")
        if 0 <= s.joint_map_index < len(s.joint_map):
            item = s.joint_map[s.joint_map_index]
            col = layout.column(align=True)
            col.label(text=f"{item.canonical}:")
            col.label(text="Reference bone:")
            _bone_field(col, item, "reference_bone", s.reference, "")
            col.label(text="Target bone:")
            _bone_field(col, item, "target_bone", s.target, "")


class MOTIONALIGN_PT_tools(_Sub, bpy.types.Panel):
    """Checks and test material"""

    bl_label = "Tools"
    bl_idname = "MOTIONALIGN_PT_tools"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        s = context.scene.motion_align
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.operator("motion_align.consistency_check", icon="CHECKMARK")
        layout.prop(s, "seed")
        if s.check_text:
            layout.label(text=s.check_text, icon="INFO")
        layout.operator("motion_align.reparameterize", icon="MOD_TIME")
        layout.operator("motion_align.save_warp", icon="EXPORT")


classes = (
    MOTIONALIGN_UL_joint_map,
    MOTIONALIGN_UL_batch,
    MOTIONALIGN_PT_main,
    MOTIONALIGN_PT_takes,
    MOTIONALIGN_PT_method,
    MOTIONALIGN_PT_retime,
    MOTIONALIGN_PT_align,
    MOTIONALIGN_PT_sync_points,
    MOTIONALIGN_PT_result,
    MOTIONALIGN_PT_batch,
    MOTIONALIGN_PT_mapping,
    MOTIONALIGN_PT_tools,
)
