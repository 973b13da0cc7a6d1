"""align(): the alignment procedures of the paper, through the compiled core."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native
from .rig import JointMap, joint_map_overrides, normalize_steps
from .warp import Warp

#: Alignment procedures implemented by the core.
METHODS: tuple[str, ...] = tuple(_native.method_names())
#: Ways to combine per-joint warps (paper section 3.2).
COMBINES: tuple[str, ...] = ("stacked", "median", "mean")

#: How joints correspond (align's ``match``).
MATCHES: tuple[str, ...] = ("auto", "names", "canonical")

_INT_OPTIONS = (
    "neighbourhood",
    "smoothing",
    "frame_smoothing",
    "keyframe_smoothing",
    "threads",
    "coarse_to_fine_cells",
    "band",
)
_FLOAT_OPTIONS = (
    "speed_guard",
    "torsion_guard",
    "tolerance",
    "spread",
    "anchor_confidence",
    "anchor_energy_rise",
    "anchor_spacing",
    "keyframe_swing",
    "max_memory_mb",
)
_STRING_OPTIONS = ("match", "combine", "keyframe_events", "coarse_to_fine")
_BOOL_OPTIONS = ("anchored", "anchor_checks", "keep_energy_field")


def _native_defaults() -> dict[str, Any]:
    """The defaults of the options that pass through to the C++ AlignOptions, read from it."""
    o = _native.AlignOptions()
    return {
        n: getattr(o, n) for n in (*_STRING_OPTIONS, *_BOOL_OPTIONS, *_INT_OPTIONS, *_FLOAT_OPTIONS)
    }


#: Options of align() with their defaults (see README, "Options"): the C++ AlignOptions' own,
#: and those the Python layer turns into them.
DEFAULT_OPTIONS: dict[str, Any] = {
    **_native_defaults(),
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
    if resolved["match"] not in MATCHES:
        raise ValueError(f"unknown match {resolved['match']!r}; valid: {', '.join(MATCHES)}")
    if resolved["combine"] not in COMBINES:
        raise ValueError(f"unknown combine {resolved['combine']!r}; valid: {', '.join(COMBINES)}")
    for name in _INT_OPTIONS:
        value = resolved[name]
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"{name} must be an integer, got {value!r}")
    for name in _FLOAT_OPTIONS:
        value = resolved[name]
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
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
    o.method = method
    o.joints = _names(joints, "joints")
    # Options that pass through unchanged but for their type.
    for name, value in opts.items():
        if name in _INT_OPTIONS:
            setattr(o, name, int(value))
        elif name in _FLOAT_OPTIONS:
            setattr(o, name, float(value))
        elif name in _STRING_OPTIONS:
            setattr(o, name, str(value))
        elif name in _BOOL_OPTIONS:
            setattr(o, name, bool(value))
    o.reference_map = joint_map_overrides(opts["reference_map"], "reference_map")
    o.target_map = joint_map_overrides(opts["target_map"], "target_map")
    (
        o.normalize_scale,
        o.normalize_proportions,
        o.normalize_translation,
        o.normalize_heading,
    ) = normalize_steps(opts["normalize"])
    o.anchors = _anchors(opts["anchors"])
    o.keyframe_joints = _names(opts["keyframe_joints"], "keyframe_joints")
    if opts["window"] is not None:
        try:
            lo, hi = opts["window"]
            o.window = ([int(v) for v in lo], [int(v) for v in hi])
        except (TypeError, ValueError):
            raise ValueError("window must be (lo, hi): two lists of column bounds") from None
    return o


def _labels(names: Sequence[str], motion: Motion) -> list[str]:
    """The core's joint labels with an unnamed motion's "#j" given its generated name."""
    if motion.named:
        return list(names)
    return [motion.joint_names[int(n[1:])] if n.startswith("#") else n for n in names]


def align(
    reference: Motion,
    target: Motion,
    method: str = "srvt_r3",
    joints: Sequence[str] | None = None,
    **options: Any,
) -> Warp:
    """Aligns `target` to `reference` in time.

    Returns the warp gamma with ``target o gamma ~ reference``: ``warp.samples[k]`` is the
    fractional target frame that plays at reference frame k (shape (K_ref,)).

    Args:
        reference: the motion whose timing is kept.
        target: the motion to retime.
        method: one of METHODS (keyframes, srvt_r3, gram, moving_frames, srvt_s2).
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
            keep_energy_field.

    Raises:
        ValueError: unknown method or option, or invalid motions (the message names the problem).
    """
    if not isinstance(reference, Motion) or not isinstance(target, Motion):
        raise ValueError("reference and target must be motion_align.Motion objects")
    o = native_options(method, joints, **options)
    ref_names, tgt_names = reference.native_names, target.native_names
    if (o.joints or o.keyframe_joints) and not (reference.named and target.named):
        # Joints chosen by the generated names of unnamed motions: the same index on both sides.
        if reference.joints != target.joints:
            raise ValueError(
                f"reference has {reference.joints} joints and target {target.joints}: the joint "
                "counts differ and the motions do not both name their joints, so `joints` cannot "
                "say which joints correspond; give both motions joint names"
            )
        ref_names, tgt_names = reference.joint_names, target.joint_names
    start = time.perf_counter()
    out = _native.align(
        reference.positions,
        ref_names,
        reference.fps,
        reference.parents or [],
        target.positions,
        tgt_names,
        target.fps,
        target.parents or [],
        o,
    )
    seconds = time.perf_counter() - start
    info = {
        "method": method,
        "combine": o.combine,
        "anchored": bool(o.anchored or o.anchors),
        "tolerance": o.tolerance,
        "joints": _labels(out["joints_used"], reference),
        "match": out["match"],
        "reference_joints": _labels(out["reference_joints"], reference),
        "target_joints": _labels(out["target_joints"], target),
        "keyframes": [list(k) for k in out["keyframes"]],
        "keyframe_confidence": list(out["keyframe_confidence"]),
        "dropped_anchors": list(out["dropped_anchors"]),
        "energy_scale": float(out["energy_scale"]),
        "keyframe_joints": list(out["keyframe_joints"]),
        "cells": int(out["cells"]),
        "coarse_levels": int(out["coarse_levels"]),
        "seconds": seconds,
        "reference_frames": reference.frames,
        "target_frames": target.frames,
    }
    if out["match"] == "canonical":
        info["reference_map"] = JointMap._from_native(out["reference_map"], reference.joint_names)
        info["target_map"] = JointMap._from_native(out["target_map"], target.joint_names)
        info["normalization"] = dict(out["normalization"])
    warp = Warp(out["warp"], energy=out["energy"], info=info)
    warp.joint_warps = [Warp(w) for w in out["joint_warps"]]
    field = out["energy_field"]
    warp.energy_field = field if field.size else None
    return warp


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
