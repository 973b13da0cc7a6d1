"""align(): the alignment procedures of the paper, through the compiled core."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native
from .rig import JointMap, joint_map_overrides, normalization_dict, normalize_steps
from .warp import Warp

#: Alignment procedures implemented by the core.
METHODS: tuple[str, ...] = tuple(_native.method_names())
#: Ways to combine per-joint warps (paper section 3.2).
COMBINES: tuple[str, ...] = tuple(
    _native.combine_name(v) for v in _native.Combine.__members__.values()
)
#: How joints correspond (align's ``match``).
MATCHES: tuple[str, ...] = tuple(_native.match_name(v) for v in _native.Match.__members__.values())

#: align()'s options that are fields of the C++ AlignOptions: where each lives (a dotted path;
#: several for one Python option that sets them alike) and its kind: a Python type, or the
#: name of the C++ enum, whose values are spelled as here ("srvt_r3").
_FIELDS: dict[str, tuple[tuple[str, ...], Any]] = {
    "match": (("match",), "match"),
    "combine": (("combine",), "combine"),
    "frame": (("frame",), "feature_frame"),
    "mirror": (("mirror",), "mirror"),
    "ends": (("ends",), "ends"),
    "reference_ends": (("reference_ends",), "ends"),
    "ctw_dimensions": (("ctw.dimensions",), int),
    "ctw_regularization": (("ctw.regularization",), float),
    "ctw_iterations": (("ctw.iterations",), int),
    "ctw_refine_band": (("ctw.refine_band",), int),
    "keyframe_events": (("keyframe_events",), "keyframe_events"),
    "coarse_to_fine": (("coarse_to_fine",), "coarse_to_fine"),
    "anchored": (("anchored",), bool),
    "anchor_checks": (("anchor_checks",), bool),
    "keep_energy_field": (("dp.keep_energy_field",), bool),
    "neighbourhood": (("dp.neighbourhood",), int),
    "smoothing": (("srvt.smoothing",), int),
    "frame_smoothing": (("moving.smoothing",), int),
    "keyframe_smoothing": (("keyframe_smoothing",), int),
    "threads": (("dp.threads",), int),
    "coarse_to_fine_cells": (("coarse_to_fine_cells",), int),
    "band": (("band",), int),
    "speed_guard": (("srvt.speed_guard", "moving.speed_guard"), float),
    "torsion_guard": (("moving.torsion_guard",), float),
    "tolerance": (("dp.tolerance",), float),
    "spread": (("dp.spread",), float),
    "anchor_confidence": (("anchor_confidence",), float),
    "anchor_energy_rise": (("anchor_energy_rise",), float),
    "anchor_spacing": (("anchor_spacing",), float),
    "keyframe_swing": (("keyframe_swing",), float),
    "max_memory_mb": (("max_memory_mb",), float),
}


def _get(o: Any, path: str) -> Any:
    for part in path.split("."):
        o = getattr(o, part)
    return o


def _set(o: Any, path: str, value: Any) -> None:
    *parents, last = path.split(".")
    for part in parents:
        o = getattr(o, part)
    setattr(o, last, value)


def _native_defaults() -> dict[str, Any]:
    """The defaults of the options that are AlignOptions fields, read from the C++ struct (one
    source of truth; enums by name)."""
    o = _native.AlignOptions()
    out = {}
    for name, (paths, kind) in _FIELDS.items():
        value = _get(o, paths[0])
        out[name] = getattr(_native, f"{kind}_name")(value) if isinstance(kind, str) else value
    return out


#: Options of align() with their defaults (see README, "Options"): the C++ AlignOptions' own,
#: and those the Python layer turns into them.
DEFAULT_OPTIONS: dict[str, Any] = {
    **_native_defaults(),
    "mirror": False,  # the C++ default "off", spelled as the Python API takes it
    "reference_map": None,
    "target_map": None,
    "normalize": True,
    "anchors": None,
    "keyframe_joints": None,
    "window": None,
}


def _resolve_options(method: str, options: dict[str, Any]) -> dict[str, Any]:
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; valid methods: {', '.join(METHODS)}")
    unknown = sorted(set(options) - set(DEFAULT_OPTIONS))
    if unknown:
        raise ValueError(
            f"unknown option(s) {', '.join(unknown)}; valid options: "
            f"{', '.join(sorted(DEFAULT_OPTIONS))}"
        )
    resolved = {**DEFAULT_OPTIONS, **options}
    if isinstance(resolved["mirror"], (bool, np.bool_)):  # mirror=False | True | "auto"
        resolved["mirror"] = "on" if resolved["mirror"] else "off"
    for name, (_, kind) in _FIELDS.items():
        value = resolved[name]
        if kind is int and (isinstance(value, bool) or not isinstance(value, (int, np.integer))):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        if kind is float and (
            isinstance(value, bool) or not isinstance(value, (int, float, np.number))
        ):
            raise ValueError(f"{name} must be a number, got {value!r}")
    return resolved


def _names(value: Any, what: str) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        raise ValueError(f"{what} must be a list of names, not one string")
    names = [str(j) for j in value]
    if not names:
        raise ValueError(f"{what} is empty")
    return names


def _anchors(value: Any) -> list[tuple[float, float]]:
    if value is None:
        return []
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError("anchors must be (reference frame, target frame) pairs") from None
    if array.size == 0:
        return []
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"anchors must be (reference frame, target frame) pairs, got {value!r}")
    return [(float(a), float(b)) for a, b in array]


def native_options(method: str, joints: Sequence[str] | None, **options: Any) -> Any:
    """The C++ AlignOptions for align()'s arguments (validated; ValueError otherwise)."""
    opts = _resolve_options(method, options)
    o = _native.AlignOptions()
    o.method = _native.parse_method(method)
    o.joints = _names(joints, "joints")
    for name, (paths, kind) in _FIELDS.items():
        value = opts[name]
        if isinstance(kind, str):
            value = getattr(_native, f"parse_{kind}")(str(value))
        else:
            value = kind(value)
        for path in paths:
            _set(o, path, value)
    o.reference_map = joint_map_overrides(opts["reference_map"], "reference_map")
    o.target_map = joint_map_overrides(opts["target_map"], "target_map")
    n = o.normalize
    (n.scale, n.proportions, n.translation, n.heading) = normalize_steps(opts["normalize"])
    o.dp.anchors = _anchors(opts["anchors"])
    o.keyframe_joints = _names(opts["keyframe_joints"], "keyframe_joints")
    if opts["window"] is not None:
        try:
            lo, hi = opts["window"]
            window = _native.Window()
            window.lo, window.hi = [int(v) for v in lo], [int(v) for v in hi]
        except (TypeError, ValueError):
            raise ValueError("window must be (lo, hi): two lists of column bounds") from None
        o.dp.window = window
    valid, error = o.is_valid()
    if not valid:
        raise ValueError(error)
    return o


def _labels(names: Sequence[str], motion: Motion) -> list[str]:
    """The core's joint labels with an unnamed motion's "#j" given its generated name."""
    if motion.named:
        return list(names)
    return [motion.joint_names[int(n[1:])] if n.startswith("#") else n for n in names]


#: Who the two motions show (align's ``performers``).
PERFORMERS: tuple[str, ...] = ("same", "different")
#: What ``performers="different"`` chooses where the call does not: measured best on the salsa
#: protocol (README, "Two performers"): CTW on the joints' heights, mirror images tried, without
#: the final refinement on the joints' own features (which differ between two people: it
#: lowers the mean error but raises the worst segment's).
DIFFERENT_PERFORMERS: dict[str, Any] = {
    "method": "ctw",
    "frame": "height",
    "mirror": "auto",
    "ctw_refine_band": 0,
}


def performer_defaults(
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


def native_pair(reference: Motion, target: Motion, o: Any) -> tuple[Any, Any]:
    """The two motions as the compiled align() takes them for options `o` (native_options):
    unnamed motions with joints chosen by their generated names carry those names, the same
    index on both sides (ValueError when their joint counts differ)."""
    if (o.joints or o.keyframe_joints) and not (reference.named and target.named):
        if reference.joints != target.joints:
            raise ValueError(
                f"reference has {reference.joints} joints and target {target.joints}: the joint "
                "counts differ and the motions do not both name their joints, so `joints` cannot "
                "say which joints correspond; give both motions joint names"
            )
        return reference.core(names=True), target.core(names=True)
    return reference.core(), target.core()


def alignment_energy(reference: Motion, target: Motion, o: Any) -> float:
    """The energy align() reports, for options already made by native_options (no warp, no
    info: the distance of library jobs, called for many pairs with one `o`)."""
    return float(_native.align(*native_pair(reference, target, o), o).energy)


def align(
    reference: Motion,
    target: Motion,
    method: str | None = None,
    joints: Sequence[str] | None = None,
    performers: str = "same",
    **options: Any,
) -> Warp:
    """Aligns `target` to `reference` in time.

    Returns the warp gamma with ``target o gamma ~ reference``: ``warp.samples[k]`` is the
    fractional target frame that plays at reference frame k (shape (K_ref,)).

    Args:
        reference: the motion whose timing is kept.
        target: the motion to retime.
        method: one of METHODS (keyframes, srvt_r3, gram, moving_frames, srvt_s2, ctw); default
            srvt_r3, or ctw for different performers.
        joints: joint names used on both sides; default: every reference joint, matched by name
            (for gram: the paper's active set where names allow). With two different skeletons,
            canonical joint names (CANONICAL_JOINTS); default: all those both have.
        **options: see DEFAULT_OPTIONS and the README: match ("auto": by name when the joints
            are shared, else both skeletons mapped onto the canonical joints; "names";
            "canonical"), reference_map / target_map ({canonical: joint name} overrides of
            map_joints), normalize (True, False or steps of "scale", "proportions",
            "translation", "heading":
            bring the target onto the reference before features, with "canonical"), combine,
            neighbourhood, smoothing,
            speed_guard, frame_smoothing, torsion_guard, anchored, tolerance, anchors
            ([(ref_frame, tgt_frame), ...]), keyframe_joints, keyframe_smoothing, threads, window,
            keep_energy_field, frame ("world", "body", "height"), mirror (False, True, "auto"),
            ctw_dimensions, ctw_regularization, ctw_iterations, ends / reference_ends
            ("pinned", "free_start", "free_end", "free": the warp may match part of the target /
            reference; info["target_range"] / info["reference_range"] say which frames; the warp
            runs over those frames, counted from their first).
        performers: "same" (default) or "different": two people (a double, a partner); fills
            method, frame and mirror where not given (DIFFERENT_PERFORMERS).

    Raises:
        ValueError: unknown method or option, or invalid motions (the message names the problem).
    """
    if not isinstance(reference, Motion) or not isinstance(target, Motion):
        raise ValueError("reference and target must be motion_align.Motion objects")
    method, options = performer_defaults(method, performers, options)
    o = native_options(method, joints, **options)
    ref_core, tgt_core = native_pair(reference, target, o)
    start = time.perf_counter()
    out = _native.align(ref_core, tgt_core, o)
    seconds = time.perf_counter() - start
    match = _native.match_name(out.match)
    info = {
        "method": method,
        "combine": _native.combine_name(o.combine),
        "performers": performers,
        "anchored": bool(o.anchored or o.dp.anchors),
        "tolerance": o.dp.tolerance,
        "joints": _labels(out.joints_used, reference),
        "match": match,
        "reference_joints": _labels(out.reference_joints, reference),
        "target_joints": _labels(out.target_joints, target),
        "keyframes": [list(k) for k in out.keyframes],
        "keyframe_confidence": list(out.keyframe_confidence),
        "dropped_anchors": [_dropped(d) for d in out.dropped_anchors],
        "energy_scale": float(out.energy_scale),
        "frame": _native.feature_frame_name(o.frame),
        "mirrored": bool(out.mirrored),
        "ends": _native.ends_name(o.ends),
        "reference_ends": _native.ends_name(o.reference_ends),
        "reference_range": [int(v) for v in out.reference_range],
        "target_range": [int(v) for v in out.target_range],
        "normalized_energy": float(out.normalized_energy),
        "ctw_rounds": int(out.ctw_rounds),
        "ctw_correlations": [float(c) for c in out.ctw_correlations],
        "keyframe_joints": list(out.keyframe_joints),
        "cells": int(out.cells),
        "coarse_levels": int(out.coarse_levels),
        "seconds": seconds,
        "reference_frames": reference.frames,
        "target_frames": target.frames,
    }
    if match == "canonical":
        info["reference_map"] = JointMap._from_native(out.reference_map, reference.joint_names)
        info["target_map"] = JointMap._from_native(out.target_map, target.joint_names)
        info["normalization"] = normalization_dict(out.normalization)
    warp = Warp(out.warp, energy=out.energy, info=info)
    warp.joint_warps = [Warp(w) for w in out.joint_warps]
    field = out.energy_field
    warp.energy_field = field if field.size else None
    return warp


def _dropped(d: Any) -> dict[str, Any]:
    """A dropped anchor as plain values (energy_rise only for reason "energy")."""
    out = {
        "reference_frame": float(d.reference),
        "target_frame": float(d.target),
        "confidence": float(d.confidence),
        "reason": d.reason,
    }
    if d.reason == "energy":
        out["energy_rise"] = float(d.energy_rise)
    return out


def anchors_text(info: dict[str, Any]) -> str:
    """What an anchored alignment's info says of its anchors, for one-line summaries:
    "3 anchors (5 crowded, 2 weak left out)"; empty when the alignment was not anchored."""
    if not info.get("anchored"):
        return ""
    reasons: dict[str, int] = {}
    for d in info.get("dropped_anchors", []):
        reasons[d["reason"]] = reasons.get(d["reason"], 0) + 1
    left_out = ", ".join(f"{n} {r}" for r, n in sorted(reasons.items()))
    count = len(info.get("keyframes", []))
    return f"{count} anchor{'s' if count != 1 else ''}" + (
        f" ({left_out} left out)" if left_out else ""
    )


def resolved_match(
    reference: Motion, target: Motion, joints: Sequence[str] | None = None, match: str = "auto"
) -> str:
    """How align() pairs the joints of these motions, "names" or "canonical": `match` with
    "auto" resolved by the core's rule (every wanted reference joint found in the target: by
    name; else through the canonical body joints). Every surface asks this one rule."""
    o = _native.AlignOptions()
    o.match = _native.parse_match(str(match))
    o.joints = _names(joints, "joints")
    return _native.match_name(_native.resolved_match(reference.core(), target.core(), o))
