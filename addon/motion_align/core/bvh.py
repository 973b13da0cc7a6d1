"""BVH input and output through the compiled reader and writer."""

from __future__ import annotations

import os

import numpy as np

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
    """Writes `target` played on the warp's reference timeline.

    Frame k of the output is the target at fractional frame warp(k). A target read with
    load_bvh keeps its skeleton: position channels interpolate linearly, rotations by quaternion
    slerp, written in each joint's channel order. A motion without a hierarchy (the markers of
    a C3D file) is written as a BVH of points (write_point_bvh).
    `frame_time` defaults to the target's own; pass the reference's (1 / reference.fps) to play
    the result at the reference's rate. A warp of free ends (its target frames counted from
    `target_start`, as the result's target_range says) retimes those frames only.
    """
    if target._bvh is None and target.parents:
        raise ValueError(
            "save_retimed_bvh needs a target motion read with load_bvh to write its skeleton "
            "(this one has a hierarchy but not its file: read the file where it is written)"
        )
    if target._bvh is None:  # markers (a C3D file) or positions: a BVH of points
        played = target.with_positions(
            target.positions[target_start : target_start + warp.target_frames]
        )
        if played.frames != warp.target_frames:
            raise ValueError(
                f"the warp targets frames {target_start}-{target_start + warp.target_frames - 1}"
                f" but the target has {target.frames}"
            )
        write_point_bvh(warp.apply(played), path, frame_time or 1.0 / target.fps)
        return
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


def write_point_bvh(
    motion: Motion, path: str | os.PathLike, frame_time: float | None = None
) -> None:
    """Writes `motion` as a BVH of points: a root "points" at the origin with each joint a child
    joint of three position channels (BVH's Y up: (x, y, z) -> (x, z, -y), the inverse of
    load_bvh's), whose positions replace its offset as load_bvh and Blender's importer read them.
    `frame_time` defaults to 1 / fps."""
    frame_time = float(frame_time or 1.0 / motion.fps)
    if not frame_time > 0:
        raise ValueError(f"frame_time must be > 0, got {frame_time!r}")
    p = motion.positions
    yup = np.stack([p[..., 0], p[..., 2], -p[..., 1]], axis=2)
    lines = ["HIERARCHY", "ROOT points", "{", "  OFFSET 0 0 0", "  CHANNELS 0"]
    safe_names = [
        "".join(ch if ch.isalnum() or ch in "._-:" else "_" for ch in name) or "point"
        for name in motion.joint_names
    ]
    for safe in safe_names:
        # A reader names an End Site "<joint>_end": a point of that name (a motion read from a
        # BVH keeps its end sites as joints) goes without one, so that the names stay unique.
        end_site = ["    End Site", "    {", "      OFFSET 0 0 0", "    }"]
        lines += [
            f"  JOINT {safe}",
            "  {",
            "    OFFSET 0 0 0",
            "    CHANNELS 3 Xposition Yposition Zposition",
            *([] if f"{safe}_end" in safe_names else end_site),
            "  }",
        ]
    lines += ["}", "MOTION", f"Frames: {motion.frames}", f"Frame Time: {frame_time:.8g}"]
    for frame in yup.reshape(motion.frames, -1):
        lines.append(" ".join(f"{v:.6f}" for v in frame))
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


#: The motion files the library reads, by extension.
MOTION_EXTENSIONS = (".bvh", ".c3d")


def load_motion(path: str | os.PathLike) -> Motion:
    """A motion file by its extension: BVH (load_bvh) or C3D (load_c3d); ValueError otherwise."""
    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower()
    if ext == ".c3d":
        from .c3d import load_c3d

        return load_c3d(name)
    if ext == ".bvh":
        return load_bvh(name)
    raise ValueError(f"{name}: not a motion file (expected {' or '.join(MOTION_EXTENSIONS)})")
