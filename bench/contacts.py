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

Variants: the default (`performers="different"` on two people, as an animator would call it;
the stiffness it ran with beside it), stiffness 8 fixed (the default before `stiffness_rise`),
stiffness 0, the body and floor frames with the default stiffness, the world frame without
stiffness, and the linear stretch; and the chance level: the same figure for random warps
(`ma.random_warp`, strength 1, seeds 0-199; median and 5th percentile). A warp no better than
the random ones says nothing of the feet. The C3D trials' labelled events sit beside it in
bench/events.py.

Third table: the CMU 131 takes start walking, walk and stop. Each take's start and stop (the first
and last frame whose hips move faster on the floor than a quarter of the take's 95th-percentile
speed, over 0.25 s) is a kinematic truth that needs no foot detector: the reference's, mapped
through each warp, against the target's, in target frames. `docs/cmu131_warps.png` draws the
warps over the contact starts and these events.

    python bench/contacts.py
"""

from __future__ import annotations

import numpy as np

from common import DATA, ROOT, cpu_name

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
RANDOM_WARPS = 200  #: the chance level: random warps of strength 1, seeds 0 ..
MOVING_SHARE = 0.25  #: of the hips' 95th-percentile speed on the floor: a take walks (third table)
MOVING_WINDOW = 0.25  #: seconds over which the hips' speed is measured (third table)
PLOT = ROOT / "docs" / "cmu131_warps.png"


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


def chance(reference: ma.Motion, target: ma.Motion, ref_starts, tgt_starts, both_ways: bool):
    """The median and 5th percentile of timing_error() over random warps."""
    errors = [
        timing_error(
            ma.random_warp(reference.frames, target.frames, strength=1.0, seed=seed),
            ref_starts,
            tgt_starts,
            both_ways,
        )
        for seed in range(RANDOM_WARPS)
    ]
    errors = [e for e in errors if e is not None]
    return (float(np.median(errors)), float(np.percentile(errors, 5))) if errors else None


def walking(motion: ma.Motion) -> tuple[int, int]:
    """The first and last frame whose hips move on the floor faster than MOVING_SHARE of the
    take's 95th-percentile speed (over MOVING_WINDOW seconds)."""
    body = ma.canonical_motion(motion)
    hips = body.positions[:, body.joint_names.index("hips"), :2]
    k = max(1, round(MOVING_WINDOW * motion.fps))
    speed = np.linalg.norm(hips[k:] - hips[:-k], axis=1)
    fast = np.flatnonzero(speed > MOVING_SHARE * np.percentile(speed, 95))
    return int(fast[0]) + k // 2, int(fast[-1]) + k // 2


def variants(performers: str):
    extra = {"performers": "different"} if performers == "different" else {}

    def call(**kwargs):
        return lambda r, t: ma.align(r, t, **extra, **kwargs)

    def linear(r, t):
        return ma.Warp(events.linear(r, t), t.frames)

    return [
        ("default", call()),
        ("stiffness 8", call(stiffness=8)),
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
        print(
            "| pair | performers | contacts (ref / tgt) | default's stiffness | "
            + " | ".join(names)
            + " | random warps: median / 5 % |"
        )
        print("|---|---|---:|---:|" + "---:|" * (len(names) + 1))
        for (ref_name, tgt_name, performers), (ref_runs, tgt_runs, reference, target, found) in zip(
            PAIRS, warps, strict=True
        ):
            ref_starts = contact_starts(ref_runs, reference.fps, steady)
            tgt_starts = contact_starts(tgt_runs, target.fps, steady)
            cells = []
            for warp in found:
                e = timing_error(warp, ref_starts, tgt_starts, both_ways=steady)
                cells.append("—" if e is None else f"{e:.1f}")
            level = chance(reference, target, ref_starts, tgt_starts, steady)
            cells.append("—" if level is None else f"{level[0]:.1f} / {level[1]:.1f}")
            count = f"{sum(map(len, ref_starts))} / {sum(map(len, tgt_starts))}"
            label = f"{ref_name.removesuffix('.bvh')} → {tgt_name.removesuffix('.bvh')}"
            used = f"{found[0].result.stiffness:g}"
            print(f"| {label} | {performers} | {count} | {used} | " + " | ".join(cells) + " |")
    reference, target, found = warps[0][2], warps[0][3], warps[0][4]
    (r0, r1), (t0, t1) = walking(reference), walking(target)
    print()
    print("CMU 131: the hips' start and stop (frames), the reference's through each warp against")
    print(f"the target's (start {t0}, stop {t1}; the reference's {r0} and {r1}).")
    print()
    print("| warp | start | stop | start off | stop off |")
    print("|---|---:|---:|---:|---:|")
    for name, warp in zip(names, found, strict=True):
        a, b = float(warp(r0)), float(warp(r1))
        print(f"| {name} | {a:.0f} | {b:.0f} | {a - t0:+.0f} | {b - t1:+.0f} |")
    plot_cmu131(warps[0], names, (r0, r1), (t0, t1))
    print(f"\nplotted: {PLOT.relative_to(ROOT)}")
    return 0


def plot_cmu131(pair, names, reference_walk, target_walk) -> None:
    """The CMU 131 warps over the steady contact starts (left blue, right red) and the hips'
    start and stop (black dashes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref_runs, tgt_runs, reference, target, found = pair
    ref_starts = contact_starts(ref_runs, reference.fps, True)
    tgt_starts = contact_starts(tgt_runs, target.fps, True)
    fig, ax = plt.subplots(figsize=(8, 7))
    for foot, colour in ((0, "tab:blue"), (1, "tab:red")):
        for x in ref_starts[foot]:
            ax.axvline(x, color=colour, lw=0.5, alpha=0.5)
        for y in tgt_starts[foot]:
            ax.axhline(y, color=colour, lw=0.5, alpha=0.5)
    for x in reference_walk:
        ax.axvline(x, color="k", lw=1.2, ls="--")
    for y in target_walk:
        ax.axhline(y, color="k", lw=1.2, ls="--")
    styles = {"default": "tab:green", "stiffness 8": "tab:orange", "stiffness 0": "k"}
    for name, warp in zip(names, found, strict=True):
        if name in styles:
            label = f"{name} (stiffness {warp.result.stiffness:g})" if name == "default" else name
            ax.plot(np.arange(reference.frames), warp.samples, color=styles[name], lw=1.6,
                    label=label)  # fmt: skip
    ax.set_xlabel("reference frame (cmu_131_01); thin lines: contact starts, left blue, right red")
    ax.set_ylabel("target frame (cmu_131_02); dashed: the hips start and stop")
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(PLOT, dpi=80)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
