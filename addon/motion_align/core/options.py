"""The options of align(), in one table: each option's one spelling, kind, default (read from the
compiled core's AlignOptions), choices (the bound enums' names) and help. The Python API checks
and converts through it; the command line's flags, the Blender properties (enum items, defaults,
tooltips) and the headless tool's flags are generated from it, and docs/python.md is checked
against it (tests/python/test_options.py).

Spelling: lower case everywhere (``srvt_r3``, ``free_end``); the command line writes
``--reference-ends`` for ``reference_ends``; Blender's enum identifiers are the upper-case values
(``FREE_END``), mapped by blender_identifier / from_blender_identifier.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .native import _native

#: Who the two motions show (align's ``performers``).
PERFORMERS: tuple[str, ...] = ("same", "different")
#: The surfaces an option can be exposed on.
SURFACES = ("cli", "blender", "headless")


def enum_names(enum: str) -> tuple[str, ...]:
    """The values of a bound C++ enum as the API spells them ("srvt_r3"), in declaration order.
    `enum` is its short name ("method", "feature_frame", ...)."""
    kind = {
        "method": "Method",
        "match": "Match",
        "combine": "Combine",
        "coarse_to_fine": "CoarseToFine",
        "keyframe_events": "KeyframeEvents",
        "feature_frame": "FeatureFrame",
        "ends": "Ends",
        "mirror": "Mirror",
    }[enum]
    members = getattr(_native, kind).__members__.values()
    return tuple(getattr(_native, f"{enum}_name")(v) for v in members)


@dataclass(frozen=True)
class Option:
    """One option of align().

    Attributes:
        name: its one spelling (a Python keyword; ``--name-with-dashes`` on the command line; the
            Blender property of the same name).
        kind: "enum", "int", "float", "bool", "names" (joint names), "anchors", "window",
            "joint_map", "normalize", "performers", "mirror" (False, True or "auto").
        help: one line, the command line's help and Blender's tooltip.
        paths: where it lives in the compiled AlignOptions (dotted; several set alike); empty for
            the options the Python layer turns into others.
        enum: for kind "enum": the bound enum's short name.
        surfaces: where it is exposed besides the Python API (SURFACES).
        group: the heading it is documented under (docs/python.md).
    """

    name: str
    kind: str
    help: str
    paths: tuple[str, ...] = ()
    enum: str | None = None
    surfaces: frozenset[str] = field(default_factory=lambda: frozenset({"cli"}))
    group: str = "method"

    @property
    def choices(self) -> tuple[str, ...]:
        """The values an enum option takes (the bound enum's names), else ()."""
        if self.kind == "enum":
            return enum_names(self.enum)
        if self.kind == "performers":
            return PERFORMERS
        if self.kind == "mirror":
            return enum_names("mirror")
        return ()

    @property
    def flag(self) -> str:
        """The command line's spelling: ``--reference-ends``."""
        return "--" + self.name.replace("_", "-")


ALL = frozenset(SURFACES)
PANEL = frozenset({"cli", "blender", "headless"})

#: Every option of align(), in the order the docs list them.
OPTIONS: tuple[Option, ...] = (
    Option("method", "enum", "how the two motions are compared (docs/methods.md); default "
           "srvt_r3, or ctw for different performers", ("method",), "method", ALL),
    Option("performers", "performers", "different: two people (a double, a dance partner): "
           "fills method ctw, frame height, mirror auto where the call does not say", (), None,
           ALL),
    Option("frame", "enum", "the coordinates compared: auto (the body's own frame where the "
           "body is found, else one turn and shift fitted on the floor), world (as recorded), "
           "floor, body, height (heights only)", ("frame",), "feature_frame", ALL, "frame"),
    Option("stiffness", "float", "how much the timing may bend: 0 lets it follow every detail "
           "(the paper's), higher keeps its speed steadier where the takes differ; -1: the "
           "method's default", ("stiffness",), None, ALL, "timing"),
    Option("stiffness_rise", "float", "the default stiffness is halved (up to 3 times) while "
           "its warp's energy rises more than this fraction above the unconstrained "
           "alignment's: the penalty then chose the route (inf: never)", ("stiffness_rise",),
           None, frozenset(), "timing"),
    Option("mirror", "mirror", "compare with the target's mirror image: off, on, or auto (both, "
           "the closer wins)", ("mirror",), None, ALL, "frame"),
    Option("ends", "enum", "which ends of the target must match: pinned (both), free_start, "
           "free_end or free (a take with extra material around the move)", ("ends",), "ends",
           ALL, "ends"),
    Option("reference_ends", "enum", "the same for the reference", ("reference_ends",), "ends",
           frozenset({"cli"}), "ends"),
    Option("match", "enum", "how joints correspond: auto (by name when shared, else through the "
           "body joints), names, canonical", ("match",), "match", ALL, "rigs"),
    Option("reference_map", "joint_map", "{canonical joint: joint name} overrides of the "
           "reference's joint mapping (the command line's --map)", (), None, frozenset(),
           "rigs"),
    Option("target_map", "joint_map", "the same for the target", (), None, frozenset(), "rigs"),
    Option("normalize", "normalize", "across rigs: True, False or steps of scale, proportions, "
           "translation, heading (canonical match)", (), None, frozenset({"cli"}), "rigs"),
    Option("joints", "names", "joint names used on both sides (default: every shared joint; "
           "gram: its active set)", (), None, frozenset({"cli"}), "method"),
    Option("combine", "enum", "per-joint methods: stacked (one DP over all joints), median or "
           "mean of per-joint warps", ("combine",), "combine", ALL, "method"),
    Option("anchored", "bool", "anchor the DP at the keyframe correspondences (paper 3.4)",
           ("anchored",), None, ALL, "anchors"),
    Option("anchors", "anchors", "sync points [(reference frame, target frame[, tolerance]), "
           "...], frames from 0 in each motion: the path passes each within +-tolerance target "
           "frames (none: through it), free in between", (), None,
           frozenset({"cli", "headless"}), "anchors"),
    Option("sync_evidence", "bool", "with sync points, weigh other methods and frames by how "
           "well each predicts every point from the others, and average their warps (default: on "
           "for performers=different)", (), None, frozenset({"cli"}), "anchors"),
    Option("tolerance", "float", "keyframe anchors (anchored): how far from each the path may "
           "pass, as a fraction of the target's frames (0: through it)", ("dp.tolerance",), None,
           ALL, "anchors"),
    Option("spread", "float", "anchored DP: how fast the corridor widens between anchors",
           ("dp.spread",), None, frozenset(), "anchors"),
    Option("anchor_checks", "bool", "check the keyframe anchors (confidence, spacing, energy, "
           "corridor) and let them bound the corridor only", ("anchor_checks",), None,
           frozenset(), "anchors"),
    Option("anchor_confidence", "float", "smallest confidence of a keyframe anchor, in [0, 1]",
           ("anchor_confidence",), None, frozenset(), "anchors"),
    Option("anchor_spacing", "float", "smallest distance between anchors, a fraction of the "
           "frames", ("anchor_spacing",), None, frozenset(), "anchors"),
    Option("anchor_energy_rise", "float", "largest coarse energy rise an anchor may cause, a "
           "fraction of the energy of matching nothing", ("anchor_energy_rise",), None,
           frozenset(), "anchors"),
    Option("keyframe_joints", "names", "joints of the keyframe procedure (default: the ones "
           "that move most)", (), None, frozenset({"cli"}), "keyframes"),
    Option("keyframe_events", "enum", "extrema: every prominent extremum, matched; three: the "
           "paper's three events, paired in order", ("keyframe_events",), "keyframe_events",
           frozenset({"cli"}), "keyframes"),
    Option("keyframe_smoothing", "int", "Savitzky-Golay half-window of the elevations (-1: "
           "automatic)", ("keyframe_smoothing",), None, frozenset(), "keyframes"),
    Option("keyframe_swing", "float", "smallest swing of a prominent extremum, a fraction of "
           "the joint's vertical range", ("keyframe_swing",), None, frozenset(), "keyframes"),
    Option("neighbourhood", "int", "DP slope neighbourhood size (7: 35 slopes in [1/7, 7])",
           ("dp.neighbourhood",), None, frozenset({"cli"}), "dp"),
    Option("window", "window", "the DP's window (lo, hi): per reference frame, the target "
           "frames it may pair with", (), None, frozenset(), "dp"),
    Option("threads", "int", "threads of the per-joint DPs, sub-grids and the two halves of one "
           "large DP (0: all cores)", ("dp.threads",), None, frozenset(), "dp"),
    Option("keep_energy_field", "bool", "keep the DP's energy field (warp.energy_field)",
           ("dp.keep_energy_field",), None, frozenset(), "dp"),
    Option("smoothing", "int", "Savitzky-Golay half-window in frames before differentiation "
           "(-1: automatic)", ("srvt.smoothing",), None, frozenset({"cli"}), "features"),
    Option("speed_guard", "float", "SRVT small-speed guard, relative to the RMS speed",
           ("srvt.speed_guard", "moving.speed_guard"), None, frozenset(), "features"),
    Option("frame_smoothing", "int", "moving frames: half-window of the derivatives (-1: "
           "automatic)", ("moving.smoothing",), None, frozenset(), "features"),
    Option("torsion_guard", "float", "moving frames: torsion regulariser", (
        "moving.torsion_guard",), None, frozenset(), "features"),
    Option("ctw_dimensions", "int", "ctw: canonical directions kept (a multiple of 3)",
           ("ctw.dimensions",), None, frozenset(), "ctw"),
    Option("ctw_regularization", "float", "ctw: ridge of the covariances",
           ("ctw.regularization",), None, frozenset(), "ctw"),
    Option("ctw_iterations", "int", "ctw: most CCA + DP rounds", ("ctw.iterations",), None,
           frozenset(), "ctw"),
    Option("ctw_refine_band", "int", "ctw: the final DP on the joints' own features within "
           "this many target frames of the CTW path (0: none)", ("ctw.refine_band",), None,
           frozenset(), "ctw"),
    Option("coarse_to_fine", "enum", "long clips: auto (above coarse_to_fine_cells), on, off",
           ("coarse_to_fine",), "coarse_to_fine", frozenset({"cli"}), "long"),
    Option("coarse_to_fine_cells", "int", "grid cells above which a DP runs coarse first, the "
           "one threshold of every coarse-first search", ("coarse_to_fine_cells",), None,
           frozenset(), "long"),
    Option("band", "int", "coarse-to-fine: target frames on either side of the coarser path",
           ("band",), None, frozenset(), "long"),
    Option("estimate_cells", "int", "at most this many cells (else 1/16 of the grid, at least "
           "62,500) for the coarse alignments behind the stiffness, the floor's turn, mirror auto",
           ("estimate_cells",), None, frozenset(), "long"),
    Option("max_memory_mb", "float", "a full DP that would allocate more is refused",
           ("max_memory_mb",), None, frozenset(), "long"),
)  # fmt: skip

BY_NAME: dict[str, Option] = {o.name: o for o in OPTIONS}


def _get(o: Any, path: str) -> Any:
    for part in path.split("."):
        o = getattr(o, part)
    return o


def _set(o: Any, path: str, value: Any) -> None:
    *parents, last = path.split(".")
    for part in parents:
        o = getattr(o, part)
    setattr(o, last, value)


def _defaults() -> dict[str, Any]:
    """Every option's default: the compiled AlignOptions' own (enums by name), None for the
    Python-level ones (and "same" performers)."""
    o = _native.AlignOptions()
    out: dict[str, Any] = {}
    for opt in OPTIONS:
        if opt.kind == "performers":
            out[opt.name] = "same"
        elif opt.kind == "mirror":
            out[opt.name] = False
        elif opt.kind == "normalize":
            out[opt.name] = True
        elif not opt.paths:
            out[opt.name] = None
        elif opt.kind == "enum":
            out[opt.name] = getattr(_native, f"{opt.enum}_name")(_get(o, opt.paths[0]))
        else:
            out[opt.name] = _get(o, opt.paths[0])
    out["method"] = None  # srvt_r3, or the performers' preset
    return out


#: Every option with its default.
DEFAULTS: dict[str, Any] = _defaults()

#: What ``performers="different"`` chooses where the call does not: measured best on the salsa
#: protocol (docs/measurements.md): CTW on the joints' heights, mirror images tried, without
#: the final refinement on the joints' own features.
DIFFERENT_PERFORMERS: dict[str, Any] = {
    "method": "ctw",
    "frame": "height",
    "mirror": "auto",
    "ctw_refine_band": 0,
}


def with_performers(
    method: str | None, performers: str, options: dict[str, Any]
) -> tuple[str, dict[str, Any]]:
    """The method and options align() runs: `method` and `options` as given, the rest filled by
    DIFFERENT_PERFORMERS when `performers` is "different" (method default: srvt_r3)."""
    if performers not in PERFORMERS:
        raise ValueError(f"performers must be one of {', '.join(PERFORMERS)}, got {performers!r}")
    if performers == "same":
        return method or "srvt_r3", dict(options)
    chosen = {k: v for k, v in DIFFERENT_PERFORMERS.items() if k != "method"}
    return method or DIFFERENT_PERFORMERS["method"], {**chosen, **options}


def check_names(options: dict[str, Any]) -> None:
    """ValueError naming the unknown options, with the valid ones."""
    unknown = sorted(set(options) - set(BY_NAME))
    if unknown:
        raise ValueError(
            f"unknown option(s) {', '.join(unknown)}; valid options: {', '.join(sorted(BY_NAME))}"
        )


def _names(value: Any, what: str) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        raise ValueError(f"{what} must be a list of names, not one string")
    names = [str(j) for j in value]
    if not names:
        raise ValueError(f"{what} is empty")
    return names


def sync_points(value: Any) -> tuple[list[tuple[float, float]], list[float]]:
    """Sync points (align's ``anchors``) as (reference frame, target frame) pairs and their
    tolerances in target frames: each point is (ref, tgt), pinned (tolerance 0), or
    (ref, tgt, tolerance), a soft point the path passes within +-tolerance target frames of.
    Frames count from 0, each in its own motion. ValueError names a malformed point."""
    if value is None:
        return [], []
    try:
        points = list(value)
    except TypeError:
        raise ValueError(
            "anchors must be (reference frame, target frame[, tolerance]) points"
        ) from None
    pairs, tolerances = [], []
    for k, point in enumerate(points):
        try:
            numbers = [float(v) for v in point]
        except (TypeError, ValueError):
            numbers = []
        if len(numbers) not in (2, 3):
            raise ValueError(
                f"sync point {k} {point!r}: expected (reference frame, target frame) or "
                "(reference frame, target frame, tolerance)"
            )
        tolerance = numbers[2] if len(numbers) == 3 else 0.0
        if not all(np.isfinite(numbers)) or tolerance < 0:
            raise ValueError(
                f"sync point {k} {point!r}: frames must be finite and the tolerance >= 0"
            )
        pairs.append((numbers[0], numbers[1]))
        tolerances.append(tolerance)
    return pairs, tolerances


def parse_sync_points(text: str) -> list[tuple[float, ...]]:
    """Sync points from the command line: "REF:TGT[:TOL]" points separated by commas, or the
    path of a JSON file holding a list of [ref, tgt] / [ref, tgt, tolerance] points or of
    {"reference": ref, "target": tgt, "tolerance": tol} objects (optionally under "anchors").
    ValueError names what it cannot read."""
    import json
    import os

    text = text.strip()
    if text.lower().endswith(".json") or os.path.isfile(text):
        try:
            with open(text, encoding="utf-8") as f:
                data = json.load(f)
        except OSError as exc:
            raise ValueError(f"{text}: cannot read sync points ({exc.strerror})") from None
        except json.JSONDecodeError as exc:
            raise ValueError(f"{text}: not JSON ({exc})") from None
        if isinstance(data, dict):
            data = data.get("anchors", data.get("sync_points"))
        if not isinstance(data, list):
            raise ValueError(f'{text}: expected a list of sync points (or {{"anchors": [...]}})')
        points = []
        for k, p in enumerate(data):
            if isinstance(p, dict):
                try:
                    p = [p["reference"], p["target"], p.get("tolerance", 0.0)]
                except KeyError as exc:
                    raise ValueError(f"{text}: sync point {k} has no {exc.args[0]!r}") from None
            points.append(tuple(p))
        sync_points(points)  # checked here, named by file
        return points
    points = []
    for k, part in enumerate(p for p in text.split(",") if p.strip()):
        try:
            values = tuple(float(v) for v in part.split(":"))
        except ValueError:
            values = ()
        if len(values) not in (2, 3):
            raise ValueError(
                f"sync point {k} {part.strip()!r}: expected REF:TGT or REF:TGT:TOLERANCE frames"
            )
        points.append(values)
    sync_points(points)
    return points


def native_window(value: Any) -> Any:
    """A (lo, hi) window as the bound Window (ValueError otherwise)."""
    try:
        lo, hi = value
        window = _native.Window()
        window.lo, window.hi = [int(v) for v in lo], [int(v) for v in hi]
    except (TypeError, ValueError):
        raise ValueError("window must be (lo, hi): two lists of column bounds") from None
    return window


def _checked(opt: Option, value: Any) -> Any:
    """`value` converted to what the compiled option takes (ValueError naming the option)."""
    if opt.kind == "int":
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"{opt.name} must be an integer, got {value!r}")
        return int(value)
    if opt.kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise ValueError(f"{opt.name} must be a number, got {value!r}")
        return float(value)
    if opt.kind == "bool":
        return bool(value)
    if opt.kind == "enum":
        return getattr(_native, f"parse_{opt.enum}")(str(value))
    if opt.kind == "mirror":
        if isinstance(value, (bool, np.bool_)):
            value = "on" if value else "off"
        return _native.parse_mirror(str(value))
    raise AssertionError(opt.kind)


def native_options(method: str, joints: Sequence[str] | None, **options: Any) -> Any:
    """The compiled AlignOptions for align()'s arguments, checked (ValueError otherwise)."""
    from .rig import joint_map_overrides, normalize_steps

    methods = enum_names("method")
    if method not in methods:
        raise ValueError(f"unknown method {method!r}; valid methods: {', '.join(methods)}")
    check_names(options)
    values = {**DEFAULTS, **options}
    o = _native.AlignOptions()
    o.method = _native.parse_method(method)
    o.joints = _names(joints, "joints")
    for opt in OPTIONS:
        # A fresh AlignOptions holds every default (DEFAULTS reads them from it): only what
        # the call gives is checked and set.
        if opt.paths and opt.name != "method" and opt.name in options:
            value = _checked(opt, values[opt.name])
            for path in opt.paths:
                _set(o, path, value)
    o.reference_map = joint_map_overrides(values["reference_map"], "reference_map")
    o.target_map = joint_map_overrides(values["target_map"], "target_map")
    n = o.normalize
    (n.scale, n.proportions, n.translation, n.heading) = normalize_steps(values["normalize"])
    o.dp.anchors, o.dp.anchor_tolerances = sync_points(values["anchors"])
    o.keyframe_joints = _names(values["keyframe_joints"], "keyframe_joints")
    if values["window"] is not None:
        o.dp.window = native_window(values["window"])
    valid, error = o.is_valid()
    if not valid:
        raise ValueError(error)
    return o


def blender_identifier(value: str) -> str:
    """Blender's enum identifier of an option value: upper case ("free_end" -> "FREE_END")."""
    return value.upper()


def from_blender_identifier(identifier: str) -> str:
    """The option value of a Blender enum identifier (lower case)."""
    return identifier.lower()


def option_table() -> str:
    """The options as the markdown table of docs/python.md (tests check the page against it)."""
    lines = ["| option | default | values | meaning |", "|---|---|---|---|"]
    for opt in OPTIONS:
        default = DEFAULTS[opt.name]
        shown = (
            "—" if default is None else f"`{default!r}`" if opt.kind != "enum" else (f"`{default}`")
        )
        values = ", ".join(f"`{c}`" for c in opt.choices) or opt.kind
        lines.append(f"| `{opt.name}` | {shown} | {values} | {opt.help} |")
    return "\n".join(lines)
