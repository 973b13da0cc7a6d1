"""Every method's time, with DP and anchored DP, on a 185-frame, 10-joint pair, beside the paper's
Table 1 figures; and srvt_r3's combine modes (`make bench`). Medians of repeated timings in one
run on this machine. Not a test: timings on shared machines are noisy.
"""

from __future__ import annotations

import statistics
import sys

from common import DATA, cpu_name, timed

# isort: split

import motion_align as ma

#: Ten joints comparable to the paper's active set (legs, hips, spine, the moving arm).
JOINTS = [
    "LeftFoot",
    "RightFoot",
    "LeftThigh",
    "RightThigh",
    "LeftLeg",
    "RightLeg",
    "SpineLow",
    "Chest",
    "RightForearm",
    "RightHand",
]
FRAMES = 185
REPEATS = 31


def main() -> int:
    motion = ma.load_bvh(DATA / "karate_right_arm_1.bvh")
    reference = motion.select(JOINTS).resampled(FRAMES)
    psi = ma.random_warp(FRAMES, FRAMES, strength=0.5, seed=1)
    target = ma.reparameterize(reference, psi)
    print(f"CPU: {cpu_name()}")
    print(f"srvt_r3, {FRAMES} x {FRAMES} frames, {len(JOINTS)} joints, {REPEATS} repeats\n")
    print("| combine | median ms | min ms | max ms | L1 error % |")
    print("|---|---:|---:|---:|---:|")
    for combine in ("stacked", "median", "mean"):
        times = timed(lambda c=combine: ma.align(reference, target, combine=c), REPEATS)
        err = ma.l1_error(ma.align(reference, target, combine=combine), psi.inverse())
        print(
            f"| {combine} | {1e3 * statistics.median(times):.2f} | {1e3 * min(times):.2f} | "
            f"{1e3 * max(times):.2f} | {err:.3f} |"
        )
    print(f"\nEvery method, same pair, {REPEATS} repeats (median ms; paper: Macbook M1, Python)\n")
    print("| method | DP ms | anchored DP ms | L1 % DP | L1 % anchored | paper DP / anchored |")
    print("|---|---:|---:|---:|---:|---|")
    paper = {
        "srvt_r3": "23.2 s / 7.7 s",
        "gram": "9 min 38 s / 2 min 49 s",
        "moving_frames": "23.8 s / 8.2 s",
        "srvt_s2": "23.3 s / 7.6 s",
        "keyframes": "5 ms",
    }
    for method in ma.METHODS:
        cols = []
        for anchored in (False, True):
            if method == "keyframes" and anchored:
                cols += ["", ""]
                continue
            run = lambda m=method, a=anchored: ma.align(reference, target, method=m, anchored=a)  # noqa: E731
            times = timed(run, REPEATS)
            cols += [
                f"{1e3 * statistics.median(times):.2f}",
                f"{ma.l1_error(run(), psi.inverse()):.3f}",
            ]
        published = paper.get(method, "—")  # the paper has no ctw
        print(f"| {method} | {cols[0]} | {cols[2]} | {cols[1]} | {cols[3]} | {published} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
