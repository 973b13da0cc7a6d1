"""Two different performers (`make bench`): the CMU salsa pairs, lead and follower captured
together (the true warp is the identity). Per segment: 5 seconds of both, resampled to 300
frames; the follower warped by seeded random warps (strength 0.5) to 280 frames and aligned back
to the lead; the L1 error against the known warp (% of the unit interval), mean over the seeds.
Every method x frame x mirror of align(), the identity warp, and tslearn's dtw_path and
ctw_path on the joint positions (the peers a user would try), measured in one run.

    python bench/performers.py [--quick]    # --quick: the best configurations and the peers only

Prints one markdown table: mean error over the segments, the worst segment's error, the worst
ratio to the identity warp's error, and the median time per alignment.
"""

from __future__ import annotations

import statistics
import sys
import time
import warnings

import numpy as np

from common import DATA, cpu_name

# isort: split

import motion_align as ma

PAIRS = [
    ("cmu_salsa_60_02_lead.bvh", "cmu_salsa_61_02_follow.bvh"),
    ("cmu_salsa_60_03_lead.bvh", "cmu_salsa_61_03_follow.bvh"),
]
SECONDS = 5.0
REFERENCE_FRAMES, TARGET_FRAMES = 300, 280
SEEDS = (0, 1, 2)
STRENGTH = 0.5


def segments() -> list[tuple[str, ma.Motion, ma.Motion]]:
    """(name, lead, follower) of every whole 5-second segment of both pairs."""
    out = []
    for lead_file, follow_file in PAIRS:
        lead, follow = ma.load_bvh(DATA / lead_file), ma.load_bvh(DATA / follow_file)
        size = round(SECONDS * lead.fps)
        for start in range(0, lead.frames - size + 1, size):
            cut = slice(start, start + size)
            out.append(
                (
                    f"{lead_file[10:15]} [{start}, {start + size})",
                    lead.with_positions(lead.positions[cut]).resampled(REFERENCE_FRAMES),
                    follow.with_positions(follow.positions[cut]).resampled(REFERENCE_FRAMES),
                )
            )
    return out


def cases() -> list[tuple[int, ma.Motion, ma.Motion, ma.Warp]]:
    """(segment, lead, warped follower, true warp) for every segment and seed."""
    out = []
    for i, (_, lead, follow) in enumerate(segments()):
        for seed in SEEDS:
            psi = ma.random_warp(
                TARGET_FRAMES, REFERENCE_FRAMES, strength=STRENGTH, seed=100 * i + seed
            )
            out.append((i, lead, psi.apply(follow), psi.inverse()))
    return out


def path_warp(path: list[tuple[int, int]], n: int, m: int) -> ma.Warp:
    """A DTW path as a warp: the mean target frame matched to each reference frame, made
    strictly increasing."""
    sums, counts = np.zeros(n), np.zeros(n)
    for i, j in path:
        sums[i] += j
        counts[i] += 1
    samples = sums / np.maximum(counts, 1)
    samples = np.maximum.accumulate(samples) + np.arange(n) * 1e-6
    samples = (samples - samples[0]) / (samples[-1] - samples[0]) * (m - 1)
    return ma.Warp(samples, m)


def evaluate(fn, all_cases) -> tuple[np.ndarray, float]:
    """Per-segment mean errors and the median seconds per alignment."""
    errors: dict[int, list[float]] = {}
    times = []
    for segment, lead, target, truth in all_cases:
        start = time.perf_counter()
        warp = fn(lead, target)
        times.append(time.perf_counter() - start)
        errors.setdefault(segment, []).append(ma.l1_error(warp, truth))
    return np.array([np.mean(errors[s]) for s in sorted(errors)]), statistics.median(times)


def flat(m: ma.Motion) -> np.ndarray:
    return m.positions.reshape(m.frames, -1)


def main(quick: bool) -> int:
    from tslearn.metrics import ctw_path, dtw_path

    all_cases = cases()
    print(f"CPU: {cpu_name()}")
    print(
        f"Salsa protocol: {len(segments())} segments x {len(SEEDS)} seeds, lead {REFERENCE_FRAMES} "
        f"frames, follower warped to {TARGET_FRAMES} (strength {STRENGTH}); L1 error % against "
        "the known warp\n"
    )
    identity, _ = evaluate(lambda r, t: ma.Warp.linear(r.frames, t.frames), all_cases)
    print("| configuration | mean | worst segment | worst ratio to identity | median ms |")
    print("|---|---:|---:|---:|---:|")

    def row(label: str, fn) -> None:
        errors, seconds = evaluate(fn, all_cases)
        print(
            f"| {label} | {errors.mean():.2f} | {errors.max():.2f} | "
            f"{(errors / identity).max():.2f} | {1e3 * seconds:.0f} |",
            flush=True,
        )

    print(f"| identity (no alignment) | {identity.mean():.2f} | {identity.max():.2f} | 1.00 | 0 |")
    row(
        'performers="different" (ctw, height, mirror auto)',
        lambda r, t: ma.align(r, t, performers="different"),
    )
    methods = (
        ["ctw", "srvt_r3"] if quick else ["ctw", "srvt_r3", "srvt_s2", "gram", "moving_frames"]
    )
    frames = ["height"] if quick else ["world", "body", "height"]
    mirrors = [True] if quick else [False, True, "auto"]
    for method in methods:
        for frame in frames:
            for mirror in mirrors:
                row(
                    f"{method}, {frame}, mirror {mirror}",
                    lambda r, t, m=method, f=frame, x=mirror: ma.align(
                        r, t, method=m, frame=f, mirror=x
                    ),
                )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scikit-learn's CCA convergence warnings inside ctw_path
        dtw_path(flat(all_cases[0][1])[:5], flat(all_cases[0][2])[:5])  # numba compiles once
        row(
            "tslearn dtw_path (world positions)",
            lambda r, t: path_warp(dtw_path(flat(r), flat(t))[0], r.frames, t.frames),
        )
        row(
            "tslearn ctw_path (world positions)",
            lambda r, t: path_warp(ctw_path(flat(r), flat(t))[0], r.frames, t.frames),
        )
    cost()
    single_performer()
    return 0


def single_performer() -> None:
    """Table 1's protocol (one performer: each take against a seeded warped copy of itself, 7
    frame counts 50-185, seeds 0-6) on every bundled take: ctw beside srvt_r3, and what
    performers="different" costs when the performers are in fact the same."""
    print("\nOne performer, Table 1's protocol (mean L1 error %, median ms):\n")
    print('| take | srvt_r3 | ctw | performers="different" |')
    print("|---|---:|---:|---:|")
    totals: dict[str, list[float]] = {}
    for path in sorted(DATA.glob("*.bvh")):
        motion = ma.load_bvh(path)
        cells = []
        for label, options in (
            ("srvt_r3", {"method": "srvt_r3"}),
            ("ctw", {"method": "ctw"}),
            ("different", {"performers": "different"}),
        ):
            result = ma.consistency_check(motion, runs=7, frames=(50, 185), seed=0, **options)
            totals.setdefault(label, []).append(result.mean_error)
            cells.append(f"{result.mean_error:.3f} ({1e3 * result.median_time:.0f})")
        print(f"| {path.stem} | {' | '.join(cells)} |", flush=True)
    means = " | ".join(f"**{np.mean(v):.3f}**" for v in totals.values())
    print(f"| mean | {means} |")


def cost() -> None:
    """CTW's time per alignment beside srvt_r3, at 185 and 1000 frames (a take against its own
    warped copy; medians of 3)."""
    print("\nCost per alignment (median of 3, ms; a salsa take against a warped copy of itself):\n")
    print("| frames | srvt_r3 | ctw (world) | ctw (height, mirror auto) |")
    print("|---:|---:|---:|---:|")
    take = ma.load_bvh(DATA / PAIRS[0][0])
    for frames in (185, 1000):
        clip = take.with_positions(take.positions[:frames])
        target = ma.random_warp(frames, frames, strength=STRENGTH, seed=1).apply(clip)
        cells = []
        for options in ({}, {"method": "ctw"}, {"performers": "different"}):
            times = []
            for _ in range(3):
                start = time.perf_counter()
                ma.align(clip, target, **options)
                times.append(time.perf_counter() - start)
            cells.append(f"{1e3 * statistics.median(times):.0f}")
        print(f"| {frames} | {' | '.join(cells)} |", flush=True)


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv))
