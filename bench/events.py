"""Real labelled events (`make bench`): the optical gait trials of tests/data/c3d (five people,
four labs, walking along +X, -X, +Y or -Y of their rooms) with the labs' own Foot Strike / Foot
Off events. For each ordered pair of trials, both are cut to the same number of strides of one
side (from a foot strike to the n-th next one of that foot: "cycles pinned"), the reference's
events are mapped through the warp, and each lands against the target's matching event (same
label, side and order; the cut's own end strikes left out). "Free target ends": the reference cut
as above against the whole target trial (ends="free"). Errors in ms.

Beside the default: no alignment (the identity in seconds), a linear stretch of the cut cycles,
and the peers a user would try on the same canonical joints: tslearn's dtw_path and fdasrsf's
SRVF DP (optimum_reparam_curve), measured in one run.

    python bench/events.py
"""

from __future__ import annotations

import itertools
import statistics
import sys
import time
import warnings

import numpy as np

from common import DATA, cpu_name

# isort: split

import motion_align as ma

TRIALS = sorted((DATA / "c3d").glob("*.c3d"))


def load(path) -> ma.Motion:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the loader's notes on gaps and dropped markers
        return ma.load_c3d(path)


def strikes(motion: ma.Motion, side: str) -> list[float]:
    return [e.frame for e in motion.events if e.label == "Foot Strike" and e.context == side]


def plan(a: ma.Motion, b: ma.Motion) -> tuple[str, int] | None:
    """The side and number of strides both trials have from a strike of that foot on."""
    best = None
    for side in ("Left", "Right"):
        n = min(len(strikes(a, side)), len(strikes(b, side))) - 1
        if n >= 1 and (best is None or n > best[1]):
            best = (side, n)
    return best


def cut(motion: ma.Motion, side: str, strides: int) -> ma.Motion:
    """The trial from its first strike of `side` to the `strides`-th next one, with the events
    strictly between (frames of the cut)."""
    s = strikes(motion, side)
    first, last = int(np.floor(s[0])), min(int(np.ceil(s[strides])), motion.frames - 1)
    out = motion.with_positions(motion.positions[first : last + 1])
    out.events = [
        ma.Event(e.label, e.context, e.frame - first)
        for e in motion.events
        if s[0] < e.frame < s[strides]
    ]
    return out


def matched(a: list[ma.Event], b: list[ma.Event]) -> list[tuple[float, float]]:
    """(a frame, b frame) of the events of the same label and side, in order."""
    out = []
    for key in sorted({(e.label, e.context) for e in a}):
        fa = [e.frame for e in a if (e.label, e.context) == key]
        fb = [e.frame for e in b if (e.label, e.context) == key]
        out += list(zip(fa, fb, strict=False))
    return out


def cases(free: bool = False) -> list[tuple[str, ma.Motion, ma.Motion, float]]:
    """(pair name, reference cut, target, target frame offset) for every ordered pair: the target
    cut alike (pinned), or the whole trial with its events from its first strike of the side on,
    offset to the cut's numbering (free)."""
    trials = [load(p) for p in TRIALS]
    out = []
    for i, j in itertools.permutations(range(len(trials)), 2):
        a, b = trials[i], trials[j]
        p = plan(a, b)
        if p is None:
            continue
        side, n = p
        reference = cut(a, side, n)
        if free:
            target = b.with_positions(b.positions)
            target.events = list(b.events)
        else:
            target = cut(b, side, n)
        name = f"{TRIALS[i].stem} -> {TRIALS[j].stem}"
        out.append((name, reference, target, 0.0))
    return out


def errors(warp_of, all_cases, free: bool = False) -> tuple[np.ndarray, float]:
    """Each pair's mean event error (ms) and the median seconds per alignment. `warp_of(ref,
    tgt)` returns (fractional target frame per reference frame, array) or a Warp; with free ends
    its result's target_range gives the offset. With `free` the target is a whole trial whose
    strides repeat, so which stride the reference's matches is not an error: each mapped event is
    scored against the nearest target event of the same label and side."""
    per_pair, times = [], []
    for _name, reference, target, _ in all_cases:
        start = time.perf_counter()
        warp = warp_of(reference, target)
        times.append(time.perf_counter() - start)
        offset = 0.0
        if isinstance(warp, ma.Warp):
            if warp.result is not None:
                offset = warp.result.target_range[0]
            samples = warp.samples
        else:
            samples = np.asarray(warp)
        frames = np.arange(len(samples))
        if free:
            errs = []
            for e in reference.events:
                mapped = np.interp(e.frame, frames, samples) + offset
                same = [
                    f.frame for f in target.events if (f.label, f.context) == (e.label, e.context)
                ]
                if same:
                    errs.append(min(abs(mapped - y) for y in same) / target.fps * 1e3)
        else:
            errs = [
                abs(np.interp(x, frames, samples) + offset - y) / target.fps * 1e3
                for x, y in matched(reference.events, target.events)
            ]
        per_pair.append(float(np.mean(errs)))
    return np.array(per_pair), statistics.median(times)


def identity(reference: ma.Motion, target: ma.Motion) -> np.ndarray:
    """No alignment: the same time in seconds from both starts."""
    seconds = np.arange(reference.frames) / reference.fps
    return np.minimum(seconds * target.fps, target.frames - 1)


def linear(reference: ma.Motion, target: ma.Motion) -> np.ndarray:
    return np.linspace(0, target.frames - 1, reference.frames)


def canonical_pair(reference: ma.Motion, target: ma.Motion) -> tuple[np.ndarray, np.ndarray]:
    """Both trials on the canonical joints they share (the peers read positions)."""
    a, b = ma.canonical_motion(reference), ma.canonical_motion(target)
    shared = [n for n in a.joint_names if n in b.joint_names]
    a, b = a.select(shared), b.select(shared)
    return a.positions.reshape(a.frames, -1), b.positions.reshape(b.frames, -1)


def tslearn_dtw(reference: ma.Motion, target: ma.Motion) -> np.ndarray:
    from tslearn.metrics import dtw_path

    x, y = canonical_pair(reference, target)
    x, y = x - x.mean(axis=0), y - y.mean(axis=0)
    path, _ = dtw_path(x, y)
    sums, counts = np.zeros(len(x)), np.zeros(len(x))
    for i, j in path:
        sums[i] += j
        counts[i] += 1
    return sums / np.maximum(counts, 1)


def fdasrsf_dp(reference: ma.Motion, target: ma.Motion) -> np.ndarray:
    """fdasrsf's SRVF DP on the canonical joints' positions (both resampled to the reference's
    frames: its DP takes curves on one grid), mapped back to target frames."""
    import fdasrsf.curve_functions as cf

    x, y = canonical_pair(reference, target)
    n = len(x)
    t = np.linspace(0, 1, n)
    yr = np.stack([np.interp(t, np.linspace(0, 1, len(y)), y[:, d]) for d in range(y.shape[1])])
    q1 = _srvf(x.T)
    q2 = _srvf(yr)
    gam = cf.optimum_reparam_curve(q2, q1)
    return gam * (target.frames - 1)


def _srvf(curve: np.ndarray) -> np.ndarray:
    """fdasrsf's SRVF of a (d, N) curve on [0, 1]."""
    v = np.gradient(curve, 1.0 / (curve.shape[1] - 1), axis=1)
    speed = np.linalg.norm(v, axis=0)
    return v / np.sqrt(np.maximum(speed, 1e-12))


def main() -> int:
    print(f"CPU: {cpu_name()}")
    print(
        f"Gait events: {len(TRIALS)} C3D trials (five people, four labs), every ordered pair cut "
        "to the same strides; mean event error in ms (per-pair mean, then over pairs)\n"
    )
    print("| method | cycles pinned: mean ms | worst pair ms | pairs worse than identity "
          "(by more than a frame) | "
          "free target ends: mean ms | worst pair ms | median ms per alignment |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|")
    pinned, free = cases(), cases(free=True)
    base_pinned, _ = errors(identity, pinned)
    base_free, _ = errors(identity, free)
    frame_ms = np.array([1e3 / target.fps for _, _, target, _ in pinned])  # a target frame
    rows = [
        ("no alignment (identity)", identity, identity),
        ("linear stretch of the cycles", linear, None),
        ("motion_align default", lambda r, t: ma.align(r, t),
         lambda r, t: ma.align(r, t, ends="free")),
        ('performers="different"', lambda r, t: ma.align(r, t, performers="different"),
         lambda r, t: ma.align(r, t, performers="different", ends="free")),
        ('frame="world" (as recorded)', lambda r, t: ma.align(r, t, frame="world"), None),
        ("tslearn dtw_path (canonical joints)", tslearn_dtw, None),
        ("fdasrsf SRVF DP (canonical joints)", fdasrsf_dp, None),
    ]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for label, fn_pinned, fn_free in rows:
            e, seconds = errors(fn_pinned, pinned)
            worse = int(np.sum(e > base_pinned + 1e-9))
            by_a_frame = int(np.sum(e > base_pinned + frame_ms))
            cells = [f"{e.mean():.0f}", f"{e.max():.0f}", f"{worse} ({by_a_frame})"]
            if fn_free is not None:
                f, seconds_free = errors(fn_free, free, free=True)
                cells += [f"{f.mean():.0f}", f"{f.max():.0f}"]
                seconds = max(seconds, seconds_free)
            else:
                cells += ["", ""]
            print(f"| {label} | {' | '.join(cells)} | {1e3 * seconds:.0f} |", flush=True)
    print(f"\npairs: {len(pinned)}; the free ends' identity: {base_free.mean():.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
