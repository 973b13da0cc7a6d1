"""The mocap library at scale (`make bench`), in one run: a library of 1,000 distinct clips cut,
resampled and warped from the bundled salsa takes (one rig, 57 joints), then

- align_many to one template: clips/s on 1 thread, on every thread, on a 2-worker Dask
  LocalCluster (worker processes; the clips travel as paths, each worker reads its own);
- distance_matrix: pairs/s on the first DISTANCE_CLIPS clips, on threads and on the cluster;
- search: index build, queries/s and pruning rate of the coarse-to-full search, recall@10
  against the exhaustive search (every clip aligned in full), on this library and on a held-out
  one cut from the CMU walks (another rig).
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time

import numpy as np

from common import DATA, cpu_name

# isort: split

import motion_align as ma
from motion_align.core.library import CANDIDATES_PER_HIT as CANDIDATES
from motion_align.testing import make_library

CLIPS = 1000
DISTANCE_CLIPS = 100
QUERIES = 10
K = 10
REPEATS = 3


def seconds(fn, repeats: int = REPEATS) -> float:
    """Median wall time of `repeats` calls."""
    out = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        out.append(time.perf_counter() - start)
    return statistics.median(out)


def search_row(name: str, paths: list[str], queries: list[int], exhaustive: bool, **where):
    """The pruned search (and, with `exhaustive`, the exhaustive one) on `paths`: (name, clips,
    index s, pruned queries/s, exhaustive queries/s, mean recall, worst recall, pruning rate,
    coarse share of the pruned search's time)."""
    start = time.perf_counter()
    index = ma.SearchIndex(paths, **where)
    built = time.perf_counter() - start
    pruned, full, recalls, rates, coarse = [], [], [], [], []
    for q in queries:
        fast = ma.search(paths[q], index, k=K, **where)
        pruned.append(fast.seconds)
        coarse.append(fast.coarse_seconds / fast.seconds)
        rates.append(fast.pruning_rate)
        if exhaustive:
            exact = ma.search(paths[q], index, k=K, prune=False, **where)
            full.append(exact.seconds)
            recalls.append(len({h.index for h in fast.hits} & {h.index for h in exact.hits}) / K)
    return (
        name, len(paths), built, 1 / statistics.median(pruned),
        1 / statistics.median(full) if full else None,
        float(np.mean(recalls)) if recalls else None, min(recalls) if recalls else None,
        float(np.mean(rates)), float(np.mean(coarse)),
    )  # fmt: skip


def projection(pair_rate: float, coarse_rate: float, full_rate: float, frames: int) -> None:
    """The cost model applied to 10^4 and 10^5 clips (per-core rates measured above)."""
    print()
    print(
        f"Projection (cost model: all pairs = n(n-1)/2 / ({pair_rate:.0f} pairs/s per core); a "
        f"query = n / ({coarse_rate:.0f} coarse clips/s per core) + {CANDIDATES * K} full "
        f"alignments / ({full_rate:.0f}/s per core); clips like these, median "
        f"{frames} frames, 57 joints; time grows with the product of the frame counts):"
    )
    print(
        "| clips | all pairs, core-hours | on 320 cores | matrix | query, core-s | on 320 cores |"
    )
    print("|---:|---:|---:|---:|---:|---:|")
    for n in (10**4, 10**5):
        pair_hours = n * (n - 1) / 2 / pair_rate / 3600
        query = n / coarse_rate + CANDIDATES * K / full_rate
        print(
            f"| {n:,} | {pair_hours:,.0f} | {pair_hours * 60 / 320:,.0f} min | "
            f"{n * n * 8 / 1e9:,.1f} GB | {query:.1f} | {1e3 * query / 320:.0f} ms |"
        )


def main() -> int:
    from distributed import Client, LocalCluster

    cores = len(os.sched_getaffinity(0))
    print(f"CPU: {cpu_name()}")
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        salsa = sorted(str(p) for p in DATA.glob("cmu_salsa_*.bvh"))
        paths = make_library(salsa, CLIPS, os.path.join(tmp, "salsa"), seed=0)
        frames = [ma.load_bvh(p).frames for p in paths]
        walks = [str(DATA / "cmu_07_01_walk.bvh"), str(DATA / "cmu_08_02_walk.bvh")]
        held_out = make_library(walks, 300, os.path.join(tmp, "walks"), seed=5)
        print(
            f"library: {CLIPS} clips of {len(salsa)} salsa takes (57 joints), "
            f"{min(frames)}-{max(frames)} frames (median {statistics.median(frames):.0f}), "
            f"written in {time.perf_counter() - start:.1f} s; held out: 300 clips of 2 CMU walks "
            f"(45 joints)"
        )
        template = paths[0]
        with LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, Client(cluster) as client:  # fmt: skip
            ma.align_many(template, paths[:20], runner=client)  # workers warm
            one = seconds(lambda: ma.align_many(template, paths, runner=1))
            every = seconds(lambda: ma.align_many(template, paths, runner=cores))
            dask = seconds(lambda: ma.align_many(template, paths, runner=client))
            print()
            print(f"align_many, {CLIPS} clips (BVH paths) to one template, median of {REPEATS}:")
            print("| where | s | clips/s | vs 1 thread |")
            print("|---|---:|---:|---:|")
            for name, s in (
                ("1 thread", one),
                (f"{cores} threads", every),
                ("LocalCluster, 2 worker processes", dask),
            ):
                print(f"| {name} | {s:.2f} | {CLIPS / s:.0f} | {one / s:.2f}× |")

            subset = paths[:DISTANCE_CLIPS]
            pairs = DISTANCE_CLIPS * (DISTANCE_CLIPS - 1) // 2
            start = time.perf_counter()
            local = ma.distance_matrix(subset, runner=1)
            t1 = time.perf_counter() - start
            start = time.perf_counter()
            ma.distance_matrix(subset, runner=cores)
            tn = time.perf_counter() - start
            start = time.perf_counter()
            remote = ma.distance_matrix(subset, runner=client)
            td = time.perf_counter() - start
            assert np.array_equal(local.values, remote.values)
            print()
            print(f"distance_matrix, {DISTANCE_CLIPS} clips = {pairs} pairs (one run each):")
            print("| where | s | pairs/s | vs 1 thread |")
            print("|---|---:|---:|---:|")
            for name, s in (
                ("1 thread", t1),
                (f"{cores} threads", tn),
                ("LocalCluster, 2 worker processes", td),
            ):
                print(f"| {name} | {s:.2f} | {pairs / s:.0f} | {t1 / s:.2f}× |")

            rng = np.random.default_rng(1)
            salsa_queries = [int(q) for q in rng.choice(CLIPS, QUERIES, replace=False)]
            walk_queries = [int(q) for q in rng.choice(300, QUERIES, replace=False)]
            rows = [
                search_row("salsa library", paths, salsa_queries, True, runner=cores),
                search_row("the same, on the LocalCluster", paths, salsa_queries, False,
                           runner=client),
                search_row("held-out walks", held_out, walk_queries, True, runner=cores),
            ]  # fmt: skip
            print()
            print(
                f"search, k = {K}, {QUERIES} queries each (clips of the library); recall@k "
                "against the exhaustive search (every clip aligned in full):"
            )
            print(
                "| library | clips | index s | queries/s | exhaustive queries/s | speed-up | "
                "recall@10 mean | worst | pruned | coarse share of time |"
            )
            print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
            for name, n, built, fast, full, mean, worst, rate, coarse in rows:
                extra = (
                    f"{full:.2f} | {fast / full:.1f}× | {mean:.3f} | {worst:.2f}"
                    if full
                    else "| | |"
                )
                print(
                    f"| {name} | {n} | {built:.2f} | {fast:.2f} | {extra} | {100 * rate:.1f} % "
                    f"| {100 * coarse:.0f} % |"
                )
        # Per-core rates for the cost model: pairs/s of one thread; the coarse and full stages of
        # the salsa search, from its time split, on `cores` threads.
        fast, coarse = rows[0][3], rows[0][8]
        coarse_rate = CLIPS * fast / coarse / cores
        full_rate = CANDIDATES * K * fast / (1 - coarse) / cores
        projection(pairs / t1, coarse_rate, full_rate, int(statistics.median(frames)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
