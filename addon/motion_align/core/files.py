"""Aligning BVH files: the pipeline of the command line and the demo (read, align, write), and
its one-line summary."""

from __future__ import annotations

import os

from .align import align, anchors_text
from .bvh import load_motion, save_retimed_bvh
from .motion import Motion
from .verdict import verdict
from .warp import Warp


def summary(reference: Motion, target: Motion, warp: Warp, ref_name: str, tgt_name: str) -> str:
    """One line: what was aligned, how, the energy and the time."""
    info = warp.info
    levels = info.get("coarse_levels", 0)
    how = f", coarse-to-fine ({levels} coarser levels)" if levels else ""
    if info.get("match") == "canonical":
        how += ", canonical joints (different skeletons)"
    if info.get("anchored"):
        how += ", " + anchors_text(info)
    if info.get("ends", "pinned") != "pinned" or info.get("reference_ends", "pinned") != "pinned":
        (r0, r1), (t0, t1) = info["reference_range"], info["target_range"]
        how += (
            f", free ends: reference frames {r0}-{r1} matched target frames {t0}-{t1} "
            f"(normalised energy {info['normalized_energy']:.4f})"
        )
    return (
        f"aligned {tgt_name} ({target.frames} frames) to {ref_name} ({reference.frames} frames): "
        f"{info['method']}/{info['combine']}{how} over {len(info['joints'])} joints, "
        f"energy {warp.energy:.4g}, {info['cells']} DP cells, {1e3 * info['seconds']:.1f} ms; "
        f"{verdict(warp).text}"
    )


def align_files(
    reference_path: str,
    target_path: str,
    warp_out: str | None,
    bvh_out: str | None,
    **kwargs,
) -> str:
    """Aligns two motion files (BVH or C3D), writes the outputs asked for and returns the
    summary line."""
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
        t0 = warp.info["target_range"][0]  # free ends: the matched frames only
        save_retimed_bvh(target, warp, bvh_out, frame_time=1.0 / reference.fps, target_start=t0)
    return summary(
        reference, target, warp, os.path.basename(reference_path), os.path.basename(target_path)
    )
