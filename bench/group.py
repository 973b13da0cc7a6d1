"""Group timing (`make bench`): ma.align_group against aligning every take to one of them
(pairwise to the best single take) and fdasrsf's group alignment, measured in one run.

- Known warps: copies of a take, each retimed by its own seeded random warp (strength 0.5) and
  given its own smoothed noise (2 % of the height): the relative warps' L1 error (% of the unit
  interval) against the truth, the group's beside direct pairwise alignment of the same pairs,
  the warps' mean against the identity, and the template's pose distance to the noiseless take
  beside the nearest copy's. On the walk the tests use and on takes they do not.
- Real groups (the salsa clips, the walks, karate): the takes' spread around the template (mean
  pose distance after alignment) beside the spread after aligning all to the best single take.
- Cost: 8 takes of 300 frames, rounds and seconds.

    python bench/group.py
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from common import DATA, cpu_name

# isort: split

import motion_align as ma

NOISE = 0.02  # of the take's height
SMOOTH_FRAMES = 5.0  # the noise's Gaussian smoothing
STRENGTH = 0.5


def known_warps(path, count: int = 8, seed: int = 0, frames: int = 300):
    """(the take resampled to `frames`, its `count` noisy retimed copies, each copy's true warp
    copy -> take)."""
    take = ma.load_bvh(path).resampled(frames)
    height = float(np.ptp(take.positions[..., 2]))
    rng = np.random.default_rng(seed)
    copies, truths = [], []
    for i in range(count):
        warp = ma.random_warp(frames, frames, strength=STRENGTH, seed=1000 * seed + i)
        copy = warp.apply(take)
        noise = smoothed(rng.normal(size=copy.positions.shape), SMOOTH_FRAMES)
        noise *= NOISE * height / noise.std()
        copies.append(copy.with_positions(copy.positions + noise))
        truths.append(warp)
    return take, copies, truths


def smoothed(values: np.ndarray, sigma: float) -> np.ndarray:
    """`values` smoothed along the first axis by a Gaussian of `sigma` samples (ends reflected),
    in numpy alone (the Python 3.10 test venv has no scipy)."""
    radius = int(4 * sigma)
    x = np.arange(-radius, radius + 1)
    kernel = np.exp(-0.5 * (x / sigma) ** 2)
    kernel /= kernel.sum()
    padded = np.pad(values, [(radius, radius)] + [(0, 0)] * (values.ndim - 1), mode="reflect")
    return np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="valid"), 0, padded)


def relative_errors(group, copies, truths) -> tuple[float, float]:
    """Mean L1 error of the group's relative warps and of direct alignment, over every ordered
    pair of copies (the truth from copy i to copy j: truths[j]^-1 o truths[i])."""
    grouped, direct = [], []
    for i in range(len(copies)):
        for j in range(len(copies)):
            if i != j:
                truth = truths[j].inverse().compose(truths[i])
                grouped.append(ma.l1_error(group.warp(i, j), truth))
                direct.append(ma.l1_error(ma.align(copies[i], copies[j]), truth))
    return float(np.mean(grouped)), float(np.mean(direct))


def distance_to(take: ma.Motion, motion: ma.Motion) -> float:
    """Pose distance of `motion`, aligned to `take`, from it."""
    return ma.pose_distance(take, ma.align(take, motion).apply(motion))


def spread_to_one(takes: list[ma.Motion]) -> tuple[float, int]:
    """The smallest spread (mean pose distance to the reference after alignment) over the
    choices of one take as the reference, and which."""
    best = (np.inf, -1)
    for r, reference in enumerate(takes):
        spreads = [ma.pose_distance(reference, ma.align(reference, t).apply(t))
                   for k, t in enumerate(takes) if k != r]  # fmt: skip
        best = min(best, (float(np.mean(spreads)), r))
    return best


def fdasrsf_relative(copies, truths, joint: int) -> float:
    """fdasrsf's fdawarp.srsf_align on one joint's height per copy (the 1-D functions it
    aligns): its relative warps' L1 error, as relative_errors measures the group's."""
    import fdasrsf as fs

    frames = copies[0].frames
    t = np.linspace(0, 1, frames)
    f = np.array([c.positions[:, joint, 2] for c in copies]).T
    obj = fs.fdawarp(f, t)
    obj.srsf_align(parallel=False, verbose=False)
    gam = obj.gam.T  # (copies, frames): template time -> copy time, normalised
    errors = []
    for i in range(len(copies)):
        for j in range(len(copies)):
            if i != j:
                inv_i = np.interp(t, gam[i], t)
                samples = np.interp(inv_i, t, gam[j]) * (frames - 1)
                warp = ma.Warp(np.maximum.accumulate(samples) + np.arange(frames) * 1e-9,
                               frames)  # fmt: skip
                truth = truths[j].inverse().compose(truths[i])
                errors.append(ma.l1_error(warp, truth))
    return float(np.mean(errors))


def main() -> int:
    print(f"CPU: {cpu_name()}")
    print(f"\nKnown warps: copies retimed (strength {STRENGTH}) with {100 * NOISE:.0f} % smoothed "
          "noise; relative warps' L1 error %, every ordered pair\n")  # fmt: skip
    print(
        "| take | copies x frames | group | pairwise | fdasrsf (one joint's height) | mean "
        "warp off identity % | template / nearest copy distance | rounds | s |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")  # fmt: skip
    cases = (("cmu_07_01_walk", False), ("cmu_08_02_walk", True), ("karate_right_arm_2", True),
             ("cmu_salsa_60_03_lead", True))  # fmt: skip
    for name, held_out in cases:
        take, copies, truths = known_warps(DATA / f"{name}.bvh", count=8, seed=1)
        start = time.perf_counter()
        group = ma.align_group(copies)
        seconds = time.perf_counter() - start
        grouped, direct = relative_errors(group, copies, truths)
        joint = int(np.argmax(take.positions[..., 2].std(axis=0)))
        peer = fdasrsf_relative(copies, truths, joint)
        frames = group.template.frames
        mean = np.mean([w.samples / (w.target_frames - 1) for w in group.warps], axis=0)
        off = 100 * np.abs(mean - np.linspace(0, 1, frames)).max()
        near = min(distance_to(take, c) for c in copies)
        label = f"{name}{' (held out)' if held_out else ''}"
        print(f"| {label} | 8 x {frames} | {grouped:.2f} | {direct:.2f} | {peer:.2f} | "
              f"{off:.1e} | {distance_to(take, group.template):.3f} / {near:.3f} | "
              f"{group.info['iterations']} | {seconds:.2f} |", flush=True)  # fmt: skip
    print("\nReal groups: spread (mean pose distance to the template after alignment) beside the "
          "best single take as the reference\n")  # fmt: skip
    print("| group | takes | group spread | best single take | rounds | s |")
    print("|---|---:|---:|---:|---:|---:|")
    salsa = []
    for lead in ("cmu_salsa_60_02_lead", "cmu_salsa_60_03_lead"):
        m = ma.load_bvh(DATA / f"{lead}.bvh")
        salsa += [m.with_positions(m.positions[s : s + 360]) for s in range(0, 1440, 360)]
    walks = [ma.load_bvh(DATA / f"{n}.bvh") for n in ("cmu_07_01_walk", "cmu_08_02_walk")]
    karate = [ma.load_bvh(DATA / f"karate_right_arm_{k}.bvh") for k in (1, 2)]
    for label, takes in (("salsa lead, 3 s clips", salsa), ("walks, two people", walks),
                         ("karate, two takes", karate)):  # fmt: skip
        start = time.perf_counter()
        group = ma.align_group(takes)
        seconds = time.perf_counter() - start
        one, which = spread_to_one(takes)
        print(f"| {label} | {len(takes)} | {np.mean(group.info['take_spread']):.3f} | "
              f"{one:.3f} (take {which}) | {group.info['iterations']} | {seconds:.2f} |",
              flush=True)  # fmt: skip
    times = []
    for _ in range(3):
        _, copies, _ = known_warps(DATA / "cmu_07_01_walk.bvh", count=8, seed=2)
        start = time.perf_counter()
        group = ma.align_group(copies)
        times.append(time.perf_counter() - start)
    print(f"\nCost: 8 takes of 300 frames, {group.info['iterations']} rounds, median "
          f"{statistics.median(times):.2f} s of 3")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
