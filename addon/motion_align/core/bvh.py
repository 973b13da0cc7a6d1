"""BVH input and output through the compiled reader and writer."""

from __future__ import annotations

import os

from .motion import Motion
from .native import _native
from .warp import Warp


def load_bvh(path: str | os.PathLike) -> Motion:
    """Reads a BVH file into a Motion (joint positions by forward kinematics, Z up).

    End Sites become joints named ``<parent>_end``. The parsed file is kept on the motion so that
    `save_retimed_bvh` can write it back retimed.

    Raises:
        ValueError: unreadable or malformed file; the message gives the file and line.
    """
    path = os.fspath(path)
    bvh = _native.read_bvh(path)
    core = _native.bvh_to_motion(bvh)
    return Motion(core.positions, core.joint_names, core.fps, parents=core.parents, _bvh=bvh)


def save_retimed_bvh(
    target: Motion,
    warp: Warp,
    path: str | os.PathLike,
    frame_time: float | None = None,
    target_start: int = 0,
) -> None:
    """Writes `target` (loaded with load_bvh) played on the warp's reference timeline.

    Frame k of the output is the target at fractional frame warp(k): position channels
    interpolate linearly, rotations by quaternion slerp, written in each joint's channel order.
    `frame_time` defaults to the target's own; pass the reference's (1 / reference.fps) to play
    the result at the reference's rate. A warp of free ends (its target frames counted from
    `target_start`, as align()'s info["target_range"] says) retimes those frames only.
    """
    if target._bvh is None:
        raise ValueError("save_retimed_bvh needs a target motion read with load_bvh")
    bvh = target._bvh
    if target_start or warp.target_frames != target.frames:  # a partial match's frames
        if target_start < 0 or target_start + warp.target_frames > target.frames:
            raise ValueError(
                f"the warp targets frames {target_start}-{target_start + warp.target_frames - 1}"
                f" but the target has {target.frames}"
            )
        bvh = _native.crop_bvh(bvh, int(target_start), int(target_start + warp.target_frames - 1))
    retimed = _native.retime_bvh(bvh, warp._native, float(frame_time or 0.0))
    _native.write_bvh(os.fspath(path), retimed)
