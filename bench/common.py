"""Shared helpers of the benchmarks: timing, the CPU's name, sample paths."""

from __future__ import annotations

import os
import pathlib
import platform
import statistics
import sys
import time
from collections.abc import Callable

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "addon"))
DATA = ROOT / "tests" / "data"
#: Long CMU clips from Debian's assimp-testmodels package (installed by scripts/setup.sh).
ASSIMP_BVH = pathlib.Path("/usr/share/assimp/models/BVH")


def cpu_name() -> str:
    """The CPU model and the cores this process may use."""
    name = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    name = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{name}, {len(os.sched_getaffinity(0))} cores"


def timed(fn: Callable[[], object], repeats: int, warmup: int = 1) -> list[float]:
    """Seconds of `repeats` calls of fn after `warmup` calls."""
    for _ in range(warmup):
        fn()
    out = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        out.append(time.perf_counter() - start)
    return out


def median_ms(times: list[float]) -> float:
    """Median in milliseconds."""
    return 1e3 * statistics.median(times)


def assimp_pieces(name: str, count: int) -> list:
    """A capture of Debian's assimp-testmodels (ASSIMP_BVH / name) cut into `count` pieces of
    equal length (frames past the last whole piece left out): held-out clips for the benches."""
    import motion_align as ma

    motion = ma.load_bvh(ASSIMP_BVH / name)
    size = motion.frames // count
    cuts = [slice(k * size, (k + 1) * size) for k in range(count)]
    return [motion.with_positions(motion.positions[cut]) for cut in cuts]
