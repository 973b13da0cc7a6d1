"""Keyframed curves and forward kinematics (bpy-free): the add-on reads an action's keys and an
armature's rest pose with foreach_get and hands them here, so that sampling a take needs no
``frame_set`` per frame."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .native import _native

#: Interpolation codes evaluate_curves knows (Blender's: CONSTANT, LINEAR, BEZIER).
INTERPOLATIONS = {"CONSTANT": 0, "LINEAR": 1, "BEZIER": 2}
#: Extrapolation codes (Blender's: CONSTANT, LINEAR).
EXTRAPOLATIONS = {"CONSTANT": 0, "LINEAR": 1}
#: Rotation modes of pose_positions, by the name Blender gives them.
ROTATION_MODES = ("QUATERNION", "AXIS_ANGLE", "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


@dataclass
class Curves:
    """Keys of many curves, concatenated: curve c owns keys offsets[c] .. offsets[c + 1] - 1."""

    co: list[np.ndarray] = field(default_factory=list)
    handle_left: list[np.ndarray] = field(default_factory=list)
    handle_right: list[np.ndarray] = field(default_factory=list)
    interpolation: list[np.ndarray] = field(default_factory=list)
    extrapolation: list[int] = field(default_factory=list)

    def add(self, co, handle_left, handle_right, interpolation, extrapolation: int) -> int:
        """Adds one curve's keys ((n, 2) arrays, (n,) codes); returns the curve's index."""
        self.co.append(np.asarray(co, dtype=np.float64).reshape(-1, 2))
        self.handle_left.append(np.asarray(handle_left, dtype=np.float64).reshape(-1, 2))
        self.handle_right.append(np.asarray(handle_right, dtype=np.float64).reshape(-1, 2))
        self.interpolation.append(np.asarray(interpolation, dtype=np.int32).ravel())
        self.extrapolation.append(int(extrapolation))
        return len(self.co) - 1

    def evaluate(self, frames: np.ndarray) -> np.ndarray:
        """Every curve at `frames`: (F, C), as Blender evaluates F-curves."""
        sizes = [c.shape[0] for c in self.co]
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int32)
        empty = np.empty((0, 2))
        return evaluate_curves(
            np.concatenate(self.co) if self.co else empty,
            np.concatenate(self.handle_left) if self.co else empty,
            np.concatenate(self.handle_right) if self.co else empty,
            np.concatenate(self.interpolation) if self.co else np.empty(0, np.int32),
            offsets,
            self.extrapolation,
            frames,
        )


def evaluate_curves(
    co: np.ndarray,
    handle_left: np.ndarray,
    handle_right: np.ndarray,
    interpolation: np.ndarray,
    offsets: np.ndarray,
    extrapolation: Sequence[int],
    frames: np.ndarray,
) -> np.ndarray:
    """Curves given as concatenated keys at `frames`: (F, C). co, handle_left, handle_right:
    (n, 2) (frame, value) of every key; interpolation (n,) codes of INTERPOLATIONS; offsets
    (C + 1,): curve c owns keys offsets[c] .. offsets[c + 1] - 1; extrapolation (C,) codes of
    EXTRAPOLATIONS. ValueError for inconsistent or non-finite input."""
    return _native.evaluate_curves(
        np.asarray(co, dtype=np.float64).reshape(-1, 2),
        np.asarray(handle_left, dtype=np.float64).reshape(-1, 2),
        np.asarray(handle_right, dtype=np.float64).reshape(-1, 2),
        np.asarray(interpolation, dtype=np.int32).ravel(),
        np.asarray(offsets, dtype=np.int32).ravel(),
        np.asarray(extrapolation, dtype=np.int32).ravel(),
        np.asarray(frames, dtype=np.float64).ravel(),
    )


def pose_positions(
    rest: np.ndarray,
    lengths: np.ndarray,
    parents: Sequence[int],
    rotation_modes: Sequence[str],
    object_matrix: np.ndarray,
    location: np.ndarray,
    rotation: np.ndarray,
    scale: np.ndarray,
    tail_bones: Sequence[int],
) -> np.ndarray:
    """World positions (F, B + T, 3): every bone's head, then the tails of `tail_bones`.

    rest: (B, 4, 4) rest matrices in armature space (head at the origin, Y along the bone);
    lengths (B,); parents (B,), -1 for roots; rotation_modes: B names of ROTATION_MODES;
    object_matrix (4, 4) armature -> world; location (F, B, 3), rotation (F, B, 4): quaternion
    (w, x, y, z), axis-angle (angle, x, y, z) or Euler (x, y, z, unused) radians; scale (F, B, 3).
    """
    frames = np.asarray(location).shape[0]
    return _native.pose_positions(
        np.asarray(rest, dtype=np.float64),
        np.asarray(lengths, dtype=np.float64),
        np.asarray(parents, dtype=np.int32),
        list(rotation_modes),
        np.asarray(object_matrix, dtype=np.float64),
        np.asarray(location, dtype=np.float64).reshape(frames, -1),
        np.asarray(rotation, dtype=np.float64).reshape(frames, -1),
        np.asarray(scale, dtype=np.float64).reshape(frames, -1),
        np.asarray(tail_bones, dtype=np.int32),
    )
