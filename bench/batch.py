"""align_many on one core against every core, in the same run (`make bench`): 16 seeded
reparameterisations of a 600-frame CMU take aligned to it."""

from __future__ import annotations

import os
import sys

from common import DATA, cpu_name, median_ms, timed

# isort: split

import motion_align as ma


def main() -> int:
    template = ma.load_bvh(DATA / "cmu_131_01_start_walk_stop.bvh").resampled(600)
    clips = [ma.reparameterize(template, ma.random_warp(600, 600, seed=s)) for s in range(16)]
    cores = len(os.sched_getaffinity(0))
    one = median_ms(timed(lambda: ma.align_many(template, clips, runner=1), 3))
    every = median_ms(timed(lambda: ma.align_many(template, clips, runner=cores), 3))
    print(f"CPU: {cpu_name()}")
    print(f"| clips | 1 worker ms | {cores} workers ms | speed-up |")
    print("|---:|---:|---:|---:|")
    print(f"| {len(clips)} | {one:.0f} | {every:.0f} | {one / every:.2f}× |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
