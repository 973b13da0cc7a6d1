"""Keyframes and the anchored DP on motions that repeat (`make bench`): per clip, under the
consistency protocol (7 frame counts 50-185, seeds 0-6, warps of strength 0.5), the mean L1
error of no alignment (the identity warp), of the keyframes, of the plain DP and of the anchored
DP (srvt_r3), with median times, before and after in one run.

"Before" is the paper's procedure as the project had it, reproduced by options: its three
elevation events of the most vertical arm paired in order (keyframe_events="three") and every
reachable anchor a node of the path (anchor_checks=False). "After" is the default: every
prominent extremum of the most moving joints, matched elastically and kept where the joints'
warps agree, and checked anchors that bound the corridor. Not a test: timings on shared machines
are noisy.
"""

from __future__ import annotations

import statistics
import sys

import numpy as np

from common import DATA, assimp_pieces, cpu_name

# isort: split

import motion_align as ma

CLIPS = [
    "cmu_07_01_walk.bvh",
    "cmu_08_02_walk.bvh",
    "cmu_131_01_start_walk_stop.bvh",
    "cmu_131_02_start_walk_stop.bvh",
    "cmu_salsa_60_02_lead.bvh",
    "cmu_salsa_61_02_follow.bvh",
    "cmu_salsa_60_03_lead.bvh",
    "cmu_salsa_61_03_follow.bvh",
    "karate_right_arm_1.bvh",
    "karate_right_arm_2.bvh",
]
PIECES = 4  # CMU 01_03 of assimp-testmodels (4,511 frames) cut into four clips
BEFORE = {"keyframe_events": "three", "anchor_checks": False}


def clips() -> dict[str, ma.Motion]:
    out = {name.removesuffix(".bvh"): ma.load_bvh(DATA / name) for name in CLIPS}
    for p, piece in enumerate(assimp_pieces("01_03.bvh", PIECES)):
        size = piece.frames
        out[f"assimp 01_03 [{p * size}, {(p + 1) * size})"] = piece
    return out


def protocol(motion: ma.Motion, **options) -> tuple[float, float]:
    """Mean L1 error % and median ms of align() under the consistency protocol."""
    result = ma.consistency_check(motion, runs=7, frames=(50, 185), seed=0, **options)
    return result.mean_error, 1e3 * result.median_time


def identity_error(motion: ma.Motion) -> float:
    errors = []
    for n, k in enumerate(ma.core.consistency.consistency_frames(7, (50, 185))):
        psi = ma.random_warp(k, k, strength=0.5, seed=n)
        errors.append(ma.l1_error(ma.Warp.identity(k), psi.inverse()))
    return float(np.mean(errors))


def main() -> int:
    print(f"CPU: {cpu_name()}")
    print("Repeating motions, consistency protocol (mean L1 error %, median ms; before -> after)\n")
    print(
        "| clip | frames | identity | keyframes | DP | anchored DP | anchored / DP "
        "| DP ms | anchored ms |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    rows = []
    for name, motion in clips().items():
        identity = identity_error(motion)
        kf_before, _ = protocol(motion, method="keyframes", **BEFORE)
        kf_after, _ = protocol(motion, method="keyframes")
        dp, dp_ms = protocol(motion)
        an_before, an_before_ms = protocol(motion, anchored=True, **BEFORE)
        an_after, an_after_ms = protocol(motion, anchored=True)
        rows.append((identity, kf_before, kf_after, dp, an_before, an_after, dp_ms, an_after_ms))
        print(
            f"| {name} | {motion.frames} | {identity:.2f} | {kf_before:.2f} → {kf_after:.2f} "
            f"| {dp:.3f} | {an_before:.3f} → {an_after:.3f} "
            f"| {an_before / dp:.2f} → {an_after / dp:.2f} | {dp_ms:.2f} "
            f"| {an_before_ms:.2f} → {an_after_ms:.2f} |"
        )
    a = np.array(rows)
    print(
        f"| mean | | {a[:, 0].mean():.2f} | {a[:, 1].mean():.2f} → {a[:, 2].mean():.2f} "
        f"| {a[:, 3].mean():.3f} | {a[:, 4].mean():.3f} → {a[:, 5].mean():.3f} "
        f"| {np.max(a[:, 4] / a[:, 3]):.2f} → {np.max(a[:, 5] / a[:, 3]):.2f} (worst) "
        f"| {statistics.median(a[:, 6]):.2f} | → {statistics.median(a[:, 7]):.2f} |"
    )
    worse = [n for n, r in zip(clips(), rows, strict=True) if r[2] >= r[0]]
    print(f"\nkeyframes worse than no alignment after: {', '.join(worse) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
