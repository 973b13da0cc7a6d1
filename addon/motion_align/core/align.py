"""align(): the alignment procedures of the paper, through the compiled core."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from .motion import Motion
from .native import _native
from .warp import Warp

#: Alignment procedures implemented by the core.
METHODS: tuple[str, ...] = tuple(_native.method_names())
#: Ways to combine per-joint warps (paper section 3.2).
COMBINES: tuple[str, ...] = ("stacked", "median", "mean")

#: Options of align() with their defaults (see README, "Options").
DEFAULT_OPTIONS: dict[str, Any] = {
    "combine": "stacked",
    "neighbourhood": 7,
    "smoothing": -1,
    "speed_guard": 1e-3,
    "threads": 0,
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
    if resolved["combine"] not in COMBINES:
        raise ValueError(f"unknown combine {resolved['combine']!r}; valid: {', '.join(COMBINES)}")
    for name in ("neighbourhood", "smoothing", "threads"):
        value = resolved[name]
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{name} must be an integer, got {value!r}")
    return resolved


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
        method: one of METHODS.
        joints: joint names used on both sides; default: every reference joint, matched by name.
        **options: combine ('stacked', 'median' or 'mean'), neighbourhood (DP slope
            neighbourhood, default 7), smoothing (Savitzky-Golay half-window in frames, -1 =
            automatic), speed_guard, threads (0 = all cores), window ((lo, hi) lists of column
            bounds per reference frame).

    Raises:
        ValueError: unknown method or option, or invalid motions (the message names the problem).
    """
    if not isinstance(reference, Motion) or not isinstance(target, Motion):
        raise ValueError("reference and target must be motion_align.Motion objects")
    opts = _resolve_options(method, options)
    if joints is not None:
        if isinstance(joints, str):
            raise ValueError("joints must be a list of names, not one string")
        joints = [str(j) for j in joints]
        if not joints:
            raise ValueError("joints is empty")
    lo, hi = (
        ([], []) if opts["window"] is None else (list(opts["window"][0]), list(opts["window"][1]))
    )
    start = time.perf_counter()
    out = _native.align(
        reference.positions,
        reference.joint_names,
        reference.fps,
        target.positions,
        target.joint_names,
        target.fps,
        method,
        joints or [],
        opts["combine"],
        opts["neighbourhood"],
        opts["smoothing"],
        float(opts["speed_guard"]),
        opts["threads"],
        lo,
        hi,
    )
    seconds = time.perf_counter() - start
    info = {
        "method": method,
        "combine": opts["combine"],
        "joints": list(out["joints_used"]),
        "cells": int(out["cells"]),
        "seconds": seconds,
        "reference_frames": reference.frames,
        "target_frames": target.frames,
    }
    return Warp(out["warp"], energy=out["energy"], info=info)
