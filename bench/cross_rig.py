"""Across rigs on real pairs: symmetry gap and pose distance before / after alignment.

    python bench/cross_rig.py

Pairs: the CMU 07_01 / 08_02 walks (same naming family, two people), by name and through the
canonical mapping; the karate takes with the target renamed into Mixamo, its bones changed by
up to +-20 % and scaled by 1.3, turned and moved. Pose distance: mean joint distance on the
canonical joints, each frame centred, the target normalised onto the reference (proportions,
heading), in % of the reference's height; "before" plays the target stretched linearly.
"""

from __future__ import annotations

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "addon"))

import numpy as np  # noqa: E402

import motion_align as ma  # noqa: E402
from motion_align import testing  # noqa: E402

DATA = ROOT / "tests" / "data"


def canonical_pose_distance(reference: ma.Motion, target: ma.Motion, warp: ma.Warp) -> float:
    """Pose distance of the target played through `warp` (canonical joints, normalised)."""
    return ma.pose_distance(reference, warp.apply(target), match="canonical")


def measure(name: str, reference: ma.Motion, target: ma.Motion, **options) -> str:
    forward = ma.align(reference, target, **options)
    backward = ma.align(target, reference, **options)
    gap = ma.l1_error(forward, backward.inverse())
    linear = ma.Warp.linear(reference.frames, target.frames)
    height = float(np.ptp(reference.positions[0, :, 2])) / 100  # distances in % of the height
    before = canonical_pose_distance(reference, target, linear) / height
    after = canonical_pose_distance(reference, target, forward) / height
    result = forward.result
    return (
        f"| {name} | {options.get('method', 'srvt_r3')} | {result.match} | "
        f"{len(result.joints)} | {gap:.3f} % | {before:.2f} % | {after:.2f} % | "
        f"{100 * (1 - after / before):.0f} % | {1e3 * result.seconds:.1f} ms |"
    )


SEED = 20261213  # as tests/python/test_rig.py
VARIANTS = (
    ("srvt_r3", True, "srvt_r3"),
    ("srvt_r3", ["scale", "proportions", "translation"], "srvt_r3, no heading"),
    ("gram", True, "gram"),
    ("gram", ["scale", "translation", "heading"], "gram, no proportions"),
)


def suite() -> None:
    """The cross-rig suite: every sample renamed into every family, bones +-20 %, turned, moved
    and retimed by a seeded warp; worst and mean L1 error over the samples and runs."""
    samples = sorted(p for p in DATA.glob("*.bvh") if not p.name.startswith("cmu_salsa"))
    motions = [ma.load_bvh(p) for p in samples]
    print(f"cross-rig suite: {len(samples)} samples x 2 runs (70-150 frames) per family")
    print("| family | " + " | ".join(v[2] for v in VARIANTS) + " |")
    print("|---|" + "---:|" * len(VARIANTS))
    for family in testing.NAMING_FAMILIES:
        cells = []
        for method, normalize, _ in VARIANTS:
            errors = []
            for motion in motions:
                result = testing.cross_rig_check(
                    motion, family, method=method, seed=SEED, normalize=normalize
                )
                errors += result.errors
            cells.append(f"{max(errors):.2f} % (mean {sum(errors) / len(errors):.2f})")
        print(f"| {family} | " + " | ".join(cells) + " |")
    print()


def main() -> None:
    suite()
    walk_a = ma.load_bvh(DATA / "cmu_07_01_walk.bvh")
    walk_b = ma.load_bvh(DATA / "cmu_08_02_walk.bvh")
    karate_a = ma.load_bvh(DATA / "karate_right_arm_1.bvh")
    karate_same = ma.load_bvh(DATA / "karate_right_arm_2.bvh")
    karate_b = testing.other_rig(karate_same, "mixamo", seed=7, scale=1.3)
    print(
        "| pair | method | match | joints | symmetry gap | pose distance before | after | "
        "drop | align |"
    )
    print("|---|---|---|---:|---:|---:|---:|---:|---:|")
    for method in ("srvt_r3", "gram"):
        print(measure("CMU 07_01 / 08_02", walk_a, walk_b, method=method))
        print(measure("CMU 07_01 / 08_02", walk_a, walk_b, method=method, match="canonical"))
        print(measure("karate 1 / karate 2 (same rig)", karate_a, karate_same, method=method))
        print(measure("karate 1 / karate 2 as Mixamo x1.3", karate_a, karate_b, method=method))


if __name__ == "__main__":
    main()
