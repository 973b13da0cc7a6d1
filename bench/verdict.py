"""The verdict's thresholds (core/verdict.py), measured on held-out captures the tests never read:
CMU 01_01 (forward jumps), CMU 01_03 and a boxing take of Debian's assimp-testmodels, each cut
into pieces. Pieces of one activity are pairs that should be "good"; pieces of different files
should not. Then the samples of the tests, for what they say (not tuned on).

    python bench/verdict.py
"""

from __future__ import annotations

import itertools
import sys
import warnings

import numpy as np

import motion_align as ma
from motion_align.core.verdict import GOOD_BELOW, POOR_FROM

from common import ASSIMP_BVH, DATA, assimp_pieces, cpu_name


def pieces(name: str, count: int) -> list[tuple[str, ma.Motion]]:
    stem = name.removesuffix(".bvh")
    return [(f"{stem}[{i}]", piece) for i, piece in enumerate(assimp_pieces(name, count))]


def shares(pairs) -> list[tuple[str, str, float, str]]:
    out = []
    for (a, ma_), (b, mb) in pairs:
        w = ma.align(ma_, mb)
        v = ma.verdict(w)
        out.append((a, b, v.share, v.level))
    return out


def summary(label: str, rows, expect: str) -> str:
    s = np.array([r[2] for r in rows])
    levels = [r[3] for r in rows]
    counts = ", ".join(f"{lv} {levels.count(lv)}" for lv in ("good", "check", "poor"))
    return (
        f"| {label} | {len(rows)} | {s.min():.2f} - {s.max():.2f} | {np.median(s):.2f} | "
        f"{counts} | {expect} |"
    )


def main() -> int:
    warnings.simplefilter("ignore")
    print(f"CPU: {cpu_name()}")
    print(
        f"Verdict thresholds: good below {GOOD_BELOW:.2f}, poor from {POOR_FROM:.2f} (the share of "
        "the motion the warp leaves unexplained; srvt_r3, default options)\n"
    )
    if not ASSIMP_BVH.exists():
        print("assimp-testmodels is not installed: no held-out captures")
        return 0
    jumps = pieces("01_01.bvh", 4)
    other = pieces("01_03.bvh", 4)
    boxing = pieces("Boxing_Toes.bvh", 3)
    same = shares(itertools.combinations(jumps, 2))
    within = shares([*itertools.combinations(other, 2), *itertools.combinations(boxing, 2)])
    across = shares([*itertools.product(jumps, other), *itertools.product(jumps, boxing),
                     *itertools.product(other, boxing)])  # fmt: skip
    samples = [
        ("karate_right_arm_1.bvh", "karate_right_arm_2.bvh"),
        ("cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh"),
        ("cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh"),
        ("cmu_salsa_60_02_lead.bvh", "cmu_salsa_61_02_follow.bvh"),
    ]
    unrelated = [
        ("cmu_salsa_60_02_lead.bvh", "cmu_07_01_walk.bvh"),
        ("karate_right_arm_1.bvh", "cmu_07_01_walk.bvh"),
        ("cmu_salsa_60_03_lead.bvh", "cmu_131_01_start_walk_stop.bvh"),
    ]

    def load(pairs):
        return [((a, ma.load_bvh(DATA / a)), (b, ma.load_bvh(DATA / b))) for a, b in pairs]

    print("| pairs | n | share (min - max) | median | verdicts | should be |")
    print("|---|---:|---:|---:|---|---|")
    print(summary("held-out: pieces of one activity (CMU 01_01 jumps)", same, "good"))
    print(summary("held-out: pieces within CMU 01_03, within the boxing take", within,
                  "mixed (their activities change)"))  # fmt: skip
    print(summary("held-out: pieces of different files", across, "not good"))
    print(summary("samples: two takes of one action (tests)", shares(load(samples)), "good"))
    print(summary("samples: unrelated actions (tests)", shares(load(unrelated)), "poor"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
