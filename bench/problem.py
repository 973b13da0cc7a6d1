"""Prepare once, solve many times (`make bench`): on the CMU 131 pair (994 x 1247 frames), the
time of align() against re-solving a prepared problem with two anchors (the sync points an
animator moves), medians of repeated runs in one run; and that both give the same warp.

    python bench/problem.py
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from common import DATA, cpu_name

# isort: split

import motion_align as ma

REPEATS = 7
ANCHORS = [(300.0, 420.0), (700.0, 860.0)]


def median_ms(fn) -> float:
    fn()
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main() -> int:
    reference = ma.load_bvh(DATA / "cmu_131_01_start_walk_stop.bvh")
    target = ma.load_bvh(DATA / "cmu_131_02_start_walk_stop.bvh")
    print(f"CPU: {cpu_name()}")
    print(f"CMU 131 pair, {reference.frames} x {target.frames} frames, medians of {REPEATS}\n")
    problem = ma.prepare(reference, target)
    same = np.array_equal(
        problem.solve(anchors=ANCHORS).samples,
        ma.align(reference, target, anchors=ANCHORS).samples,
    )
    align_plain = median_ms(lambda: ma.align(reference, target))
    align_anchored = median_ms(lambda: ma.align(reference, target, anchors=ANCHORS))
    prepare = median_ms(lambda: ma.prepare(reference, target))
    solve_plain = median_ms(lambda: problem.solve())
    solve_anchored = median_ms(lambda: problem.solve(anchors=ANCHORS))
    print("| step | median ms | share of align() with the anchors |")
    print("|---|---:|---:|")
    for label, ms in (
        ("align(), no anchors", align_plain),
        ("align(), two anchors", align_anchored),
        ("prepare()", prepare),
        ("problem.solve(), no anchors", solve_plain),
        ("problem.solve(anchors=...), two anchors", solve_anchored),
    ):
        print(f"| {label} | {ms:.1f} | {ms / align_anchored:.2f} |")
    print(f"\nre-solved warp equal to align()'s with the same anchors: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
