"""Sync points (`make bench`): the salsa two-performer protocol (bench/performers.py: lead and
follower captured together, so the true warp is the identity; the follower retimed by seeded
random warps) with 0, 1, 2 and 4 sync points at the true correspondences of each segment
(evenly spaced: at a third and two thirds for two), exact (pinned) and placed 3 frames off
(alternately early and late) as soft points of tolerance 3; performers="different" with its
sync evidence, beside the same points as constraints only (sync_evidence=False). Measured also
on held-out segments (starting 2.5 s later) and seeds the tests do not use, and on another
lab's captures no test tunes to: the C3D gait pairs of bench/events.py with one labelled event
(the middle matched one) given as a sync point, the other events scored (ms).

    python bench/sync_points.py
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from performers import PAIRS, REFERENCE_FRAMES, SECONDS, STRENGTH, TARGET_FRAMES

from common import DATA, cpu_name

# isort: split

import motion_align as ma

#: (label, first segment start in seconds, seeds): the protocol's, and the held-out ones.
PROTOCOLS = (("protocol (tests' segments, seeds 0-2)", 0.0, (0, 1, 2)),
             ("held out (segments 2.5 s later, seeds 7-9)", 2.5, (7, 8, 9)))  # fmt: skip
OFF_FRAMES = 3.0


def cases(start_seconds: float, seeds: tuple[int, ...]) -> list:
    """(segment, lead, warped follower, true warp) of every whole segment from start_seconds."""
    out = []
    segment = 0
    for lead_file, follow_file in PAIRS:
        lead, follow = ma.load_bvh(DATA / lead_file), ma.load_bvh(DATA / follow_file)
        size = round(SECONDS * lead.fps)
        first = round(start_seconds * lead.fps)
        for start in range(first, lead.frames - size + 1, size):
            cut = slice(start, start + size)
            a = lead.with_positions(lead.positions[cut]).resampled(REFERENCE_FRAMES)
            b = follow.with_positions(follow.positions[cut]).resampled(REFERENCE_FRAMES)
            for seed in seeds:
                psi = ma.random_warp(
                    TARGET_FRAMES, REFERENCE_FRAMES, strength=STRENGTH, seed=100 * segment + seed
                )
                out.append((segment, a, psi.apply(b), psi.inverse()))
            segment += 1
    return out


def points(count: int, truth: ma.Warp, off: float = 0.0) -> list[tuple[float, ...]]:
    """`count` sync points at the true correspondences, evenly spaced; `off` > 0: moved off by
    that many target frames (alternately later and earlier), soft with tolerance `off`."""
    n = truth.reference_frames
    out = []
    for i in range(count):
        ref = round((i + 1) * (n - 1) / (count + 1))
        tgt = float(truth.samples[ref])
        out.append((ref, tgt) if off == 0 else (ref, tgt + off * (-1) ** i, off))
    return out


def measure(all_cases: list, count: int, off: float, evidence: bool) -> tuple[np.ndarray, float]:
    errors: dict[int, list[float]] = {}
    times = []
    for segment, lead, target, truth in all_cases:
        start = time.perf_counter()
        warp = ma.align(
            lead,
            target,
            performers="different",
            anchors=points(count, truth, off) or None,
            sync_evidence=evidence,
        )
        times.append(time.perf_counter() - start)
        errors.setdefault(segment, []).append(ma.l1_error(warp, truth))
    return np.array([np.mean(errors[s]) for s in sorted(errors)]), statistics.median(times)


def main() -> int:
    print(f"CPU: {cpu_name()}")
    print(
        'performers="different", mean L1 error % against the known warp over the segments '
        "(worst segment; segments above their error without points), median ms per alignment\n"
    )
    for label, start, seeds in PROTOCOLS:
        all_cases = cases(start, seeds)
        print(f"\n{label}: {len(all_cases) // len(seeds)} segments x {len(seeds)} seeds\n")
        print("| sync points | exact | 3 frames off, tolerance 3 | exact, constraints only | ms |")
        print("|---:|---:|---:|---:|---:|")
        free, seconds = measure(all_cases, 0, 0.0, True)
        print(f"| 0 | {free.mean():.2f} ({free.max():.2f}) | — | — | {1e3 * seconds:.0f} |")
        for count in (1, 2, 4):
            cells = []
            for off, evidence in ((0.0, True), (OFF_FRAMES, True), (0.0, False)):
                e, seconds_ = measure(all_cases, count, off, evidence)
                above = int((e > free + 1e-9).sum())
                cells.append(f"{e.mean():.2f} ({e.max():.2f}; {above} above)")
                if off == 0 and evidence:
                    seconds = seconds_
            print(f"| {count} | {' | '.join(cells)} | {1e3 * seconds:.0f} |", flush=True)
    events_table()
    return 0


def events_table() -> None:
    """The C3D gait pairs (bench/events.py: five people, four labs, cut to the same strides):
    each pair's mean error (ms) on its labelled events but the middle one, without and with
    that one as a sync point."""
    import warnings

    import events

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pairs = events.cases()
    print(
        "\nC3D gait pairs (other labs' captures, their labelled events), one event as a sync "
        "point; mean error on the other events, ms (worst pair; pairs worse with it)\n"
    )
    print("| configuration | no point | one labelled event as a sync point |")
    print("|---|---:|---:|")
    for label, options in (
        ("default", {}),
        ('performers="different"', {"performers": "different"}),
    ):
        scores = {False: [], True: []}
        for _name, reference, target, _ in pairs:
            matched = events.matched(reference.events, target.events)
            k = len(matched) // 2
            held = matched[:k] + matched[k + 1 :]
            if not held:
                continue
            for use in (False, True):
                anchors = [tuple(map(float, matched[k]))] if use else None
                warp = ma.align(reference, target, anchors=anchors, **options)
                frames = np.arange(warp.reference_frames)
                ms = [
                    abs(np.interp(x, frames, warp.samples) - y) / target.fps * 1e3 for x, y in held
                ]
                scores[use].append(np.mean(ms))
        without, with_point = np.array(scores[False]), np.array(scores[True])
        worse = int((with_point > without + 1e-9).sum())
        print(
            f"| {label} | {without.mean():.1f} ({without.max():.1f}) | {with_point.mean():.1f} "
            f"({with_point.max():.1f}; {worse} of {len(without)} worse) |",
            flush=True,
        )


if __name__ == "__main__":
    sys.exit(main())
