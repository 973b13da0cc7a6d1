"""Contact timing (`make bench`): does a warp land the reference's foot contacts on the target's?

A kinematic truth that needs no labels (issue 32), on every pair of walks and dances the project
has, same performer and different:

- on each take a foot (its ankle joint, `foot.L` / `foot.R` through the body joints, which every
  take here has) is in contact where its height is within 8 % of the body's height (the take's
  vertical extent over all joints and frames) above its lowest, and its horizontal speed is below
  15 % of its 95th-percentile speed;
- a contact starts on the first frame of each run of contact frames; a contact under way on a
  take's first frame is no foot strike and does not count;
- each reference contact start is mapped through the warp (`warp.samples`, fractional target
  frames) and its error is the distance, in target frames, to the nearest target contact start
  of the same foot; a pair's figure is the mean over both feet's reference contact starts.

That is issue 32's measure (it gives the issue's 16.3 frames for the default and 18.4 for the
linear stretch on the CMU 131 pair). Its detector flickers on 120 fps captures (a foot hovering
at the thresholds: 51 contact starts on the 1247-frame CMU 131 take for about 20 steps), and a
target with more starts than its reference lowers the figure by the chance of a near one. The
second table is the same with the flicker taken out: runs of contact frames less than
`MERGE_GAP` seconds apart joined, runs shorter than `MIN_CONTACT` seconds left out, and the
error taken both ways (the target's starts through the inverse warp too).

Variants: the default (`performers="different"` on two people, as an animator would call it),
stiffness 0, the body and floor frames with the default stiffness, the world frame without
stiffness, and the linear stretch. The C3D trials' labelled events sit beside it in
bench/events.py.

    python bench/contacts.py
"""

from __future__ import annotations

import numpy as np

from common import DATA, cpu_name

# isort: split

import events
import motion_align as ma

#: (reference, target, performers): every pair of walks and dances of tests/data.
PAIRS = [
    ("cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh", "same"),
    ("cmu_salsa_60_02_lead.bvh", "cmu_salsa_60_03_lead.bvh", "same"),
    ("cmu_salsa_61_02_follow.bvh", "cmu_salsa_61_03_follow.bvh", "same"),
    ("cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh", "different"),
    ("cmu_salsa_60_02_lead.bvh", "cmu_salsa_61_02_follow.bvh", "different"),
    ("cmu_salsa_60_03_lead.bvh", "cmu_salsa_61_03_follow.bvh", "different"),
]
HEIGHT_SHARE = 0.08  #: of the body's height, above the foot's lowest
SPEED_SHARE = 0.15  #: of the foot's 95th-percentile horizontal speed
MERGE_GAP = 0.05  #: seconds: contact runs closer than this are one contact (second table)
MIN_CONTACT = 0.1  #: seconds: the shortest contact that counts (second table)
FEET = ("foot.L", "foot.R")


def contact_runs(motion: ma.Motion) -> list[list[tuple[int, int]]]:
    """Per foot (left, right): its runs of contact frames, [first, past the last)."""
    body = ma.canonical_motion(motion)
    p = body.positions
    extent = float(p[..., 2].max() - p[..., 2].min())
    out = []
    for name in FEET:
        track = p[:, body.joint_names.index(name)]
        low = track[:, 2] - track[:, 2].min() <= HEIGHT_SHARE * extent
        speed = np.linalg.norm(np.diff(track[:, :2], axis=0), axis=1)
        speed = np.concatenate([speed[:1], speed])
        slow = speed < SPEED_SHARE * np.percentile(speed, 95)
        on = np.concatenate([[False], low & slow, [False]])
        edges = np.flatnonzero(np.diff(on.astype(int)))
        out.append([(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2], strict=True)])
    return out


def contact_starts(runs: list[list[tuple[int, int]]], fps: float, steady: bool) -> list[np.ndarray]:
    """Per foot: the first frames of its contacts (steady: without flicker)."""
    out = []
    for foot in runs:
        joined: list[list[int]] = []
        for first, end in foot:
            if steady and joined and first - joined[-1][1] < MERGE_GAP * fps:
                joined[-1][1] = end
            else:
                joined.append([first, end])
        shortest = MIN_CONTACT * fps if steady else 0
        starts = [a for a, b in joined if b - a >= shortest and a > 0]
        out.append(np.array(starts, dtype=float))
    return out


def one_way(samples: np.ndarray, reference: list[np.ndarray], target: list[np.ndarray]):
    """Distances (target frames) from each mapped reference contact start to the nearest
    target contact start of the same foot (feet with none on either side left out)."""
    errors: list[float] = []
    for ref, tgt in zip(reference, target, strict=True):
        if len(ref) and len(tgt):
            mapped = np.interp(ref, np.arange(len(samples)), samples)
            errors.extend(np.abs(mapped[:, None] - tgt[None, :]).min(axis=1))
    return errors


def timing_error(
    warp: ma.Warp, reference: list[np.ndarray], target: list[np.ndarray], both_ways: bool
) -> float | None:
    """The pair's contact timing: the mean of one_way(), with both_ways also from the target
    through the inverse warp; None where no foot has contacts on both takes."""
    errors = one_way(warp.samples, reference, target)
    if both_ways:
        errors += one_way(warp.inverse().samples, target, reference)
    return float(np.mean(errors)) if errors else None


def variants(performers: str):
    extra = {"performers": "different"} if performers == "different" else {}

    def call(**kwargs):
        return lambda r, t: ma.align(r, t, **extra, **kwargs)

    def linear(r, t):
        return ma.Warp(events.linear(r, t), t.frames)

    return [
        ("default", call()),
        ("stiffness 0", call(stiffness=0)),
        ("body", call(frame="body")),
        ("floor", call(frame="floor")),
        ("world, stiffness 0", call(frame="world", stiffness=0)),
        ("linear", linear),
    ]


def main() -> int:
    print(f"Machine: {cpu_name()}. Contact timing: mean frames from each reference contact start,")
    print("mapped through the warp, to the nearest target contact start of the same foot")
    print(f"(contact: ankle within {HEIGHT_SHARE:.0%} of the body's height above its lowest, ")
    print(f"horizontal speed under {SPEED_SHARE:.0%} of its 95th percentile).")
    names = [name for name, _ in variants("same")]
    warps = []
    for ref_name, tgt_name, performers in PAIRS:
        reference, target = ma.load_bvh(DATA / ref_name), ma.load_bvh(DATA / tgt_name)
        found = [warp_of(reference, target) for _, warp_of in variants(performers)]
        warps.append((contact_runs(reference), contact_runs(target), reference, target, found))
    for steady in (False, True):
        print()
        if steady:
            print(f"Without flicker: contacts under {MERGE_GAP} s apart joined, contacts under")
            print(f"{MIN_CONTACT} s left out, the error taken both ways.")
        else:
            print("Issue 32's measure: every run of contact frames, the reference's starts only.")
        print()
        print("| pair | performers | contacts (ref / tgt) | " + " | ".join(names) + " |")
        print("|---|---|---:|" + "---:|" * len(names))
        for (ref_name, tgt_name, performers), (ref_runs, tgt_runs, reference, target, found) in zip(
            PAIRS, warps, strict=True
        ):
            ref_starts = contact_starts(ref_runs, reference.fps, steady)
            tgt_starts = contact_starts(tgt_runs, target.fps, steady)
            cells = []
            for warp in found:
                e = timing_error(warp, ref_starts, tgt_starts, both_ways=steady)
                cells.append("—" if e is None else f"{e:.1f}")
            count = f"{sum(map(len, ref_starts))} / {sum(map(len, tgt_starts))}"
            label = f"{ref_name.removesuffix('.bvh')} → {tgt_name.removesuffix('.bvh')}"
            print(f"| {label} | {performers} | {count} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
