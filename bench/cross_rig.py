"""Across rigs on real pairs: symmetry gap and pose distance before / after alignment.

    python bench/cross_rig.py

Pairs: the CMU 07_01 / 08_02 walks (same naming family, two people), by name and through the
canonical mapping; the karate takes with the target renamed into Mixamo, its bones changed by
up to +-20 % and scaled by 1.3, turned and moved. Pose distance: mean joint distance on the
canonical joints, each frame centred, the target normalised onto the reference (proportions,
heading), in the reference's units; "before" plays the target stretched linearly.
"""

from __future__ import annotations

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "addon"))

import motion_align as ma  # noqa: E402
from motion_align.core import rig  # noqa: E402

DATA = ROOT / "tests" / "data"


def canonical_pose_distance(reference: ma.Motion, target: ma.Motion, warp: ma.Warp) -> float:
    """Pose distance of the target played through `warp` (canonical joints, normalised)."""
    a, b = ma.canonical_motion(reference), ma.canonical_motion(target)
    shared = [n for n in a.joint_names if n in b.joint_names]
    a, b = a.select(shared), b.select(shared)
    b, _ = ma.normalize(b, a)
    return ma.pose_distance(a, warp.apply(b))


def measure(name: str, reference: ma.Motion, target: ma.Motion, **options) -> str:
    forward = ma.align(reference, target, **options)
    backward = ma.align(target, reference, **options)
    gap = ma.l1_error(forward, backward.inverse())
    linear = ma.Warp.linear(reference.frames, target.frames)
    before = canonical_pose_distance(reference, target, linear)
    after = canonical_pose_distance(reference, target, forward)
    info = forward.info
    return (
        f"| {name} | {options.get('method', 'srvt_r3')} | {info['match']} | "
        f"{len(info['joints'])} | {gap:.3f} % | {before:.3f} | {after:.3f} | "
        f"{100 * (1 - after / before):.0f} % | {1e3 * info['seconds']:.1f} ms |"
    )


def main() -> None:
    walk_a = ma.load_bvh(DATA / "cmu_07_01_walk.bvh")
    walk_b = ma.load_bvh(DATA / "cmu_08_02_walk.bvh")
    karate_a = ma.load_bvh(DATA / "karate_right_arm_1.bvh")
    karate_same = ma.load_bvh(DATA / "karate_right_arm_2.bvh")
    karate_b = rig.other_rig(karate_same, "mixamo", seed=7, scale=1.3)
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
