"""The alignment settings of the panel, made from the options table (core/options.py): one
Blender property per option the panel exposes, its enum items the bound enum's values
(identifiers upper case, core.options.blender_identifier), its default the compiled core's, its
tooltip in an animator's words; and the Blender-only settings beside them. They live on the
scene's settings (properties.py) and nowhere else: every operator reads them there, built into
a job's arguments in one step (align_arguments), as Blender's FBX importer builds its own.
"""

from __future__ import annotations

from typing import Any

from bpy.props import BoolProperty, EnumProperty, FloatProperty, StringProperty

from ..blender.vocabulary import (
    BY_NAME,
    DEFAULTS,
    METHOD_TRAITS,
    OPTIONS,
    blender_identifier,
    from_blender_identifier,
    with_performers,
)

#: The options of the panel, in the order it shows them.
PANEL_OPTIONS = tuple(o for o in OPTIONS if "blender" in o.surfaces)

#: What each value of the panel's enum options is called and what it does (the paper's names are
#: in docs/methods.md).
WORDS: dict[str, dict[str, tuple[str, str]]] = {
    "method": {t.name: (t.label, t.summary) for t in METHOD_TRAITS.values()},
    "performers": {
        "same": ("Same", "Two takes of one performer"),
        "different": (
            "Different",
            "Two people (a double, a dance partner): compares what they share, blind to place, "
            "facing and size, with mirror images tried (a partner stepping with the other foot)",
        ),
    },
    "frame": {
        "auto": (
            "Automatic",
            "Blind to where each take stands and faces: the body's own frame where hips and "
            "sides are found (also through turns on the way), else one turn fitted on the floor",
        ),
        "world": ("As Recorded", "Positions as they are: a turned or moved take compares badly"),
        "floor": ("One Turn", "The target turned and moved once, as a whole, onto the reference"),
        "body": ("Body Frame", "Each frame seen from the body: blind to place, facing and turns"),
        "height": ("Heights Only", "Only how high each joint is: blind to place, facing, mirror"),
    },
    "mirror": {
        "off": ("As Recorded", "Compare the target as recorded"),
        "on": ("Mirrored", "Compare the target's mirror image (a kick with the other leg)"),
        "auto": ("Either", "Try both, keep the closer"),
    },
    "ends": {
        "pinned": ("Both Ends", "The first and last frames of both takes correspond"),
        "free_start": ("Free Start", "The target's match may begin after its first frame"),
        "free_end": ("Free End", "The target's match may end before its last frame"),
        "free": (
            "Free",
            "The match may begin and end anywhere in the target (a T-pose before, a longer hold "
            "after); its other frames keep their timing, shifted",
        ),
    },
    "match": {
        "auto": (
            "Automatic",
            "By bone name for two takes of one rig, else through the body joints",
        ),
        "names": ("Bone Names", "Bones with the same name on both armatures"),
        "canonical": (
            "Body Joints",
            "Both rigs mapped onto 21 body joints (hips, spine, ..., toes), compared after "
            "evening out size, proportions, place and facing",
        ),
    },
    "combine": {
        "stacked": ("All Joints", "One alignment over every joint at once (the default)"),
        "median": ("Joint Median", "One alignment per joint, the median of their timings"),
        "mean": ("Joint Mean", "One alignment per joint, the weighted mean of their timings"),
    },
}

#: Each option's label in the panel.
LABELS = {
    "method": "Method",
    "performers": "Performers",
    "frame": "Compare",
    "stiffness": "Stiffness",
    "mirror": "Mirror",
    "ends": "Target Ends",
    "match": "Match",
    "combine": "Joints As",
    "anchored": "Anchored",
    "tolerance": "Tolerance",
}

#: Blender-only settings of the panel: which bones, the keyframe bones, how the target is
#: retimed.
JOINT_ITEMS = [
    ("SHARED", "Shared Bones", "Every bone both armatures have by name"),
    ("SELECTED", "Selected Bones", "The target's selected bones that the reference also has"),
]
RETIME_ITEMS = [
    (
        "AUTO",
        "Automatic",
        "Resample a take with a key on most frames (mocap, baked), Remap Keys for hand keys; "
        "the report says which",
        3,
    ),
    (
        "REMAP",
        "Remap Keys",
        "Write <action>_aligned: every key moved through the warp; keeps the key count and "
        "interpolation (hand-keyed animation)",
        0,
    ),
    (
        "RESAMPLE",
        "Resample",
        "Write <action>_aligned: one key per reference frame, valued from the original curve "
        "(dense mocap)",
        1,
    ),
    (
        "TIME_CURVE",
        "Time Curve",
        "Write no keys: the original action plays in an NLA strip whose strip time follows the "
        "warp (editable in the Graph Editor, Simplify leaves a few keys; Revert removes it)",
        2,
    ),
]
#: The retime modes that write keys, for tools that retime test material.
KEY_RETIME_ITEMS = [item for item in RETIME_ITEMS if item[0] in ("REMAP", "RESAMPLE")]


#: The numbers earlier versions stored for an enum's values (a .blend file keeps the number):
#: the method's items were listed in another order.
STORED_NUMBERS = {
    "method": {"srvt_r3": 0, "srvt_s2": 1, "gram": 2, "moving_frames": 3, "ctw": 4, "keyframes": 5}
}


def enum_items(name: str) -> list[tuple[str, str, str, int]]:
    """A panel enum option's items: (identifier, label, tooltip, number) per value of its bound
    enum; the number is what a .blend file stores (kept as earlier versions wrote it)."""
    opt = BY_NAME[name]
    words = WORDS[name]
    numbers = STORED_NUMBERS.get(name, {})
    return [
        (blender_identifier(v), *words.get(v, (v, v)), numbers.get(v, i))
        for i, v in enumerate(opt.choices)
    ]


def _default(name: str) -> Any:
    value = DEFAULTS[name]
    if name == "method":
        return blender_identifier("srvt_r3")
    if name == "mirror":
        return "OFF"
    if isinstance(value, str):
        return blender_identifier(value)
    return value


def option_property(name: str, update=None) -> Any:
    """The Blender property of a panel option (core/options.py's table)."""
    opt = BY_NAME[name]
    extra = {"update": update} if update is not None else {}
    label, tooltip = LABELS[name], opt.help[0].upper() + opt.help[1:]
    if opt.kind in ("enum", "performers", "mirror"):
        return EnumProperty(
            name=label, items=enum_items(name), default=_default(name), description=tooltip,
            **extra,
        )  # fmt: skip
    if opt.kind == "bool":
        return BoolProperty(name=label, default=_default(name), description=tooltip, **extra)
    if opt.kind == "float":
        limits = {"min": 0.0, "max": 1.0} if name == "tolerance" else {"min": -1.0, "soft_max": 30}
        return FloatProperty(
            name=label, default=_default(name), description=tooltip, **limits, **extra
        )
    raise AssertionError(f"no Blender property for {name} ({opt.kind})")


def setting_properties(updates: dict | None = None) -> dict[str, Any]:
    """Every alignment setting as a Blender property (`updates`: name -> update callback)."""
    updates = updates or {}
    out = {o.name: option_property(o.name, updates.get(o.name)) for o in PANEL_OPTIONS}
    out["joints_mode"] = EnumProperty(
        name="Bones", items=JOINT_ITEMS, default="SHARED", description="Which bones are compared"
    )
    out["keyframe_joints"] = StringProperty(
        name="Key Bones",
        default="",
        description="Comma-separated bones for the key poses (empty: the bones that move most "
        "vertically, up to 8)",
    )
    out["retime_mode"] = EnumProperty(
        name="Retime", items=RETIME_ITEMS, default="AUTO",
        description="How the target is made to play in sync",
    )  # fmt: skip
    return out


#: The names of the panel's alignment settings.
SETTINGS = (*(o.name for o in PANEL_OPTIONS), "joints_mode", "keyframe_joints", "retime_mode")


def annotate(cls: type, updates: dict | None = None, names=SETTINGS) -> type:
    """Adds the alignment settings (or those of `names`) to a class's Blender properties."""
    props = setting_properties(updates)
    annotations = dict(getattr(cls, "__annotations__", {}))
    annotations.update({n: props[n] for n in names})
    cls.__annotations__ = annotations
    return cls


def value_of(holder: Any, name: str) -> Any:
    """A panel option's value, as align() takes it."""
    value = getattr(holder, name)
    opt = BY_NAME[name]
    if opt.kind in ("enum", "performers", "mirror"):
        return from_blender_identifier(value)
    return value


def core_options(holder: Any) -> dict[str, Any]:
    """align()'s options from the panel's settings: every panel option (combine only for
    per-joint methods), the keyframe bones; `method` and `performers` included."""
    out = {o.name: value_of(holder, o.name) for o in PANEL_OPTIONS}
    if not METHOD_TRAITS[out["method"]].per_joint:
        out.pop("combine")
    names = [n.strip() for n in holder.keyframe_joints.split(",") if n.strip()]
    if names:
        out["keyframe_joints"] = names
    return out


def align_arguments(settings: Any, **replaced: Any) -> dict[str, Any]:
    """An align job's arguments from the panel's settings, in one step: the method, the bones
    (selected_only), the retime mode and align()'s options; `replaced` overrides some (a mode
    an operator runs in, the options a job does not take)."""
    options = core_options(settings)
    out = {
        "method": options.pop("method"),
        "selected_only": settings.joints_mode == "SELECTED",
        "retime_mode": settings.retime_mode,
        **options,
    }
    out.update(replaced)
    return out


def performer_method(performers: str) -> str:
    """The Blender identifier of the method a choice of performers takes by default."""
    return blender_identifier(with_performers(None, from_blender_identifier(performers), {})[0])
