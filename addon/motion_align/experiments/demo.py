"""The demo: the bundled take pairs aligned, and the paper's report for the karate sample."""

from __future__ import annotations

import os
import time

from ..core.bvh import load_bvh
from ..core.files import align_files
from .report import write_report

DEMO_PAIRS = (
    ("karate_right_arm_1.bvh", "karate_right_arm_2.bvh", "karate"),
    ("cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh", "cmu_131"),
)


def run_demo(data: str, out: str) -> None:
    """Aligns the bundled take pairs into `out` and writes the karate report into out/report."""
    os.makedirs(out, exist_ok=True)
    start = time.perf_counter()
    for ref, tgt, name in DEMO_PAIRS:
        line = align_files(
            os.path.join(data, ref),
            os.path.join(data, tgt),
            os.path.join(out, f"{name}_warp.json"),
            os.path.join(out, f"{name}_aligned.bvh"),
            method="srvt_r3",
        )
        print(line)
        print(f"  wrote {out}/{name}_warp.json and {out}/{name}_aligned.bvh")
    name = DEMO_PAIRS[0][0]
    report = os.path.join(out, "report")
    paths = write_report({name: load_bvh(os.path.join(data, name))}, report)
    with open(paths[0], encoding="utf-8") as f:
        print(f.read())
    print(f"  wrote the paper's Table 1 and Figures 1, 3, 4 for {name} into {report}/")
    print(f"demo done in {time.perf_counter() - start:.1f} s")
