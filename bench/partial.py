"""Partial alignment (`make bench`): a real clip embedded between unrelated real material (a held
pose or a stretch of another take of the same skeleton, 0-100 % of the clip's length on each
side), warped by a seeded random warp (strength 0.5) and aligned with free and with pinned ends;
and find() locating clips cut from a long capture, with its time against a 10,000-frame take.

Per case: the error of the recovered target range at each end (% of the embedded clip's
length) and the warp's L1 error on the matched part (% of the clip). Measured in one run.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from common import ASSIMP_BVH, DATA, cpu_name

# isort: split

import motion_align as ma

#: (clip, other take of the same skeleton) pairs.
CLIPS = [
    ("karate_right_arm_1.bvh", "karate_right_arm_2.bvh"),
    ("cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh"),
    ("cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh"),
]
SEEDS = range(8)  # per clip: 24 cases
CLIP_FRAMES = 150


def embedded(clip: ma.Motion, other: ma.Motion, seed: int):
    """The target: `clip` warped (to 0.8-1.25 of its frames), between material of `other` of
    random lengths; returns (target, first, last frame of the embedded clip, true warp)."""
    rng = np.random.default_rng(seed)
    n = clip.frames
    frames = round(n * rng.uniform(0.8, 1.25))
    psi = ma.random_warp(frames, n, strength=0.5, seed=seed)
    core = psi.apply(clip).positions
    before, after = round(rng.uniform(0, 1) * frames), round(rng.uniform(0, 1) * frames)
    source = other.positions
    parts = []
    if before:
        if rng.uniform() < 0.5:  # a held pose
            held = source[rng.integers(source.shape[0])]
            piece = np.repeat(held[None], before, axis=0)
        else:
            piece = _stretch(source, rng, before)
        parts.append(piece + (core[0, 0] - piece[-1, 0]))  # its hips where the clip begins
    parts.append(core)
    if after:
        piece = _stretch(source, rng, after)
        parts.append(piece + (core[-1, 0] - piece[0, 0]))
    target = clip.with_positions(np.concatenate(parts))
    return target, before, before + frames - 1, psi.inverse()


def _stretch(source: np.ndarray, rng: np.random.Generator, frames: int) -> np.ndarray:
    start = int(rng.integers(0, max(1, source.shape[0] - frames)))
    piece = source[start : start + frames]
    if piece.shape[0] < frames:
        piece = np.concatenate([piece, np.repeat(piece[-1:], frames - piece.shape[0], axis=0)])
    return piece


def cases():
    """(clip name, reference, target, first, last, true warp) for every clip and seed."""
    out = []
    for clip_file, other_file in CLIPS:
        take, other = ma.load_bvh(DATA / clip_file), ma.load_bvh(DATA / other_file)
        other = other.select(take.joint_names)
        clip = take.resampled(CLIP_FRAMES)
        other = other.resampled(round(other.frames * CLIP_FRAMES / take.frames))
        for seed in SEEDS:
            out.append((clip_file.removesuffix(".bvh"), clip, *embedded(clip, other, seed)))
    return out


def errors(warp: ma.Warp, first: int, last: int, truth: ma.Warp) -> tuple[float, float, float]:
    """Start and end errors (% of the embedded clip) and the warp's L1 error on the matched part
    (against the true warp, in % of the clip)."""
    t0, t1 = warp.result.target_range
    length = last - first + 1
    found = warp.samples + t0
    true = truth.samples + first
    return (
        100 * abs(t0 - first) / length,
        100 * abs(t1 - last) / length,
        100 * float(np.abs(found - true).mean()) / (length - 1),
    )


def main() -> int:
    print(f"CPU: {cpu_name()}")
    print(
        f"Partial alignment: {len(CLIPS)} clips x {len(SEEDS)} seeds, clip {CLIP_FRAMES} frames "
        "warped to 0.8-1.25 of it, 0-100 % unrelated material on each side\n"
    )
    print("| ends | cases | start error % (mean / worst) | end error % (mean / worst) "
          "| warp L1 % on the clip (mean / worst) | median ms |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|")
    all_cases = cases()
    for ends in ("free", "pinned"):
        rows, times = [], []
        for _, reference, target, first, last, truth in all_cases:
            start = time.perf_counter()
            warp = ma.align(reference, target, ends=ends)
            times.append(time.perf_counter() - start)
            rows.append(errors(warp, first, last, truth))  # pinned: the whole take matched
        a = np.array(rows)
        print(
            f"| {ends} | {len(rows)} | {a[:, 0].mean():.2f} / {a[:, 0].max():.2f} | "
            f"{a[:, 1].mean():.2f} / {a[:, 1].max():.2f} | {a[:, 2].mean():.2f} / "
            f"{a[:, 2].max():.2f} | {1e3 * statistics.median(times):.0f} |",
            flush=True,
        )
    find_table()
    return 0


def find_table() -> None:
    """find(): clips cut from the 4,511-frame CMU 01_03 (assimp-testmodels), warped, searched
    in it; then one query against a 10,000-frame take (the capture, reversed, again)."""
    capture = ma.load_bvh(ASSIMP_BVH / "01_03.bvh")
    positions = capture.positions
    long_take = capture.with_positions(
        np.concatenate([positions, positions[::-1], positions[: 10_000 - 2 * capture.frames]])
    )
    print(
        f"\nfind() in CMU 01_03 ({capture.frames} frames) and in a {long_take.frames}-frame take:\n"
    )
    print("| clip | frames | found | start / end error % | ms (4,511) | ms (10,000) |")
    print("|---|---:|---|---:|---:|---:|")
    for start, frames in ((300, 200), (1200, 180), (2000, 150), (3500, 250), (4100, 300)):
        clip = capture.with_positions(positions[start : start + frames])
        reference = ma.random_warp(round(0.9 * frames), frames, strength=0.5, seed=start).apply(
            clip
        )
        t = time.perf_counter()
        best = ma.find(reference, capture, k=1)[0]
        short_ms = 1e3 * (time.perf_counter() - t)
        t = time.perf_counter()
        ma.find(reference, long_take, k=1)
        long_ms = 1e3 * (time.perf_counter() - t)
        last = start + frames - 1
        e0, e1 = 100 * abs(best.start - start) / frames, 100 * abs(best.end - last) / frames
        print(
            f"| [{start}, {last}] | {frames} | [{best.start}, {best.end}] | {e0:.1f} / {e1:.1f} "
            f"| {short_ms:.0f} | {long_ms:.0f} |",
            flush=True,
        )


if __name__ == "__main__":
    sys.exit(main())
