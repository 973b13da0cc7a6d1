"""Aligning BVH files: the pipeline of the command line and the demo (read, align, write)."""

from __future__ import annotations

import os

from .align import align
from .bvh import load_motion, save_retimed_bvh
from .motion import Motion


def take_line(reference: Motion, target: Motion, ref_name: str, tgt_name: str) -> str:
    """What was aligned: the files and their frame counts (the line above the summary)."""
    return f"aligned {tgt_name} ({target.frames} frames) to {ref_name} ({reference.frames} frames)"


def align_files(
    reference_path: str,
    target_path: str,
    warp_out: str | None,
    bvh_out: str | None,
    **kwargs,
) -> str:
    """Aligns two motion files (BVH or C3D), writes the outputs asked for and returns two lines:
    what was aligned, then the result's summary (AlignResult.summary)."""
    reference = load_motion(reference_path)
    target = load_motion(target_path)
    warp = align(reference, target, **kwargs)
    warp.metadata.update(
        reference=os.path.basename(reference_path), target=os.path.basename(target_path)
    )
    for out in (warp_out, bvh_out):
        if out and os.path.dirname(out):
            os.makedirs(os.path.dirname(out), exist_ok=True)
    if warp_out:
        warp.save(warp_out)
    if bvh_out:
        t0 = warp.result.target_range[0]  # free ends: the matched frames only
        save_retimed_bvh(target, warp, bvh_out, frame_time=1.0 / reference.fps, target_start=t0)
    names = os.path.basename(reference_path), os.path.basename(target_path)
    return f"{take_line(reference, target, *names)}\n{warp.result.summary()}"
