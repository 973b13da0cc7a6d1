"""A warp as an editable curve: few cubic Bezier keys (the compiled core's time_curve.hpp), as the
Blender add-on writes the Time Curve, and the warp a curve plays, however it was edited."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .native import _native
from .warp import Warp

#: The largest distance of a simplified curve from its warp, in target frames.
DEFAULT_TOLERANCE = 0.25


@dataclass(frozen=True)
class TimeCurve:
    """Keys of a monotone curve: at reference frame ``frames[i]`` (from 0) the target frame
    ``values[i]``; Bezier handles ``handle_left`` / ``handle_right`` (K, 2) of (frame, value);
    ``max_error``: its largest distance from the warp it was fitted to, in frames."""

    frames: np.ndarray
    values: np.ndarray
    handle_left: np.ndarray
    handle_right: np.ndarray
    max_error: float
    target_frames: int

    @property
    def keys(self) -> np.ndarray:
        """(K, 2): (frame, value) of each key."""
        return np.column_stack([self.frames, self.values])

    def warp(self) -> Warp:
        """The warp this curve plays (see warp_from_keys)."""
        return warp_from_keys(self.keys, self.handle_left, self.handle_right, self.target_frames)


def simplify(warp: Warp, tolerance: float = DEFAULT_TOLERANCE, max_keys: int = 0) -> TimeCurve:
    """`warp` as few keys, within `tolerance` target frames of it at every reference frame (each
    key's slope the warp's own there, limited so the curve never runs backwards).

    Raises:
        ValueError: tolerance not > 0, max_keys neither 0 nor >= 2.
    """
    o = _native.SimplifyOptions()
    o.tolerance, o.max_keys = float(tolerance), int(max_keys)
    c = _native.simplify_warp(warp._native, o)
    return TimeCurve(
        np.asarray(c.frames), np.asarray(c.values), np.asarray(c.handle_left),
        np.asarray(c.handle_right), float(c.max_error), int(c.target_frames),
    )  # fmt: skip


def warp_from_keys(
    keys: np.ndarray, handle_left: np.ndarray, handle_right: np.ndarray, target_frames: int
) -> Warp:
    """The warp a Bezier curve plays (keys and handles (K, 2) of (reference frame, target frame),
    frames from 0), evaluated at every reference frame as Blender evaluates an F-curve.

    Raises:
        ValueError: keys that do not run from reference frame 0 to the last, from target frame 0
            to target_frames - 1, or a curve that stops or runs backwards (the message names the
            frame).
    """
    curve = _native.time_curve_from_keys(
        np.asarray(keys, dtype=np.float64), np.asarray(handle_left, dtype=np.float64),
        np.asarray(handle_right, dtype=np.float64), int(target_frames),
    )  # fmt: skip
    return Warp(_native.warp_of_curve(curve))
