"""Smooth where the truth is smooth (`make bench`): ways to keep a warp's speed plausible,
measured side by side in one run on the same data.

- the paper's DP (no regulariser);
- the default: a penalty lambda int (sqrt(gamma') - 1)^2 per step (fdasrsf's `lam`, no extra DP
  state) whose weight is stiffness x mismatch^2, the mismatch being what an unconstrained
  alignment leaves (a retimed copy ~0.01-0.1, two takes ~0.5), halved where the warp's energy
  rises more than stiffness_rise (20 %) above the mismatch; and the same with stiffness 8 kept;
- the same penalty at a fixed weight (lambda = 0.3 x the energy scale, as fdasrsf's `lam`);
- Kovar and Gleicher's slope limits: the DP's slopes within [1/3, 3] (neighbourhood 3) or [1/4,
  4] (neighbourhood 4);
- a smoothing of the path: the paper's warp, its log-speed smoothed (Gaussian, 2 % of the
  frames);
- a penalty on the change of slope between consecutive steps, (mu (log m_out - log m_in)^2): the
  incoming slope joins the DP state (35 states per cell). The library has no such DP (35x the
  state, several times the time); this is a numpy reference implementation of it, run here at a
  third of the frames, on the positions as recorded (world frame; other marker sets on their
  shared body joints).

Rows: Table 1's protocol (srvt_r3, each take against a seeded retimed copy of itself, 3 frame
counts x 2 seeds over the ten takes; L1 %), the CMU salsa whole takes (performers="different",
the true warp is the identity: mean / worst frames off), the CMU 131 pair (the target's speed
over 5-frame windows in which the reference moves, 1st-99th percentile, and how much closer
its poses play than through the linear warp), the C3D gait events (bench/events.py, cycles
pinned, mean ms) and the time of one CMU 131 alignment. Then held out: stiffness_rise on every
ordered pair of four segments of three captures of Debian's assimp-testmodels (the defaults were
set on none of them).

    python bench/stiffness.py
"""

from __future__ import annotations

import sys
import time
import warnings
from itertools import permutations
from math import gcd

import numpy as np

from common import DATA, assimp_pieces, cpu_name

# isort: split

import events
import motion_align as ma

SALSA = [
    ("cmu_salsa_60_02_lead.bvh", "cmu_salsa_61_02_follow.bvh"),
    ("cmu_salsa_60_03_lead.bvh", "cmu_salsa_61_03_follow.bvh"),
]


def table1(align) -> float:
    errors = []
    for path in sorted(DATA.glob("*.bvh")):
        motion = ma.load_bvh(path)
        for frames in (50, 117, 185):
            clip = motion.resampled(frames)
            for seed in (0, 1):
                psi = ma.random_warp(frames, frames, strength=0.5, seed=seed)
                errors.append(ma.l1_error(align(clip, psi.apply(clip)), psi.inverse()))
    return float(np.mean(errors))


def salsa(align) -> list[tuple[float, float]]:
    out = []
    for lead, follow in SALSA:
        w = align(ma.load_bvh(DATA / lead), ma.load_bvh(DATA / follow), different=True)
        off = np.abs(w.samples - np.arange(w.reference_frames))
        out.append((float(off.mean()), float(off.max())))
    return out


def speeds(align) -> tuple[float, float, float, float]:
    """The CMU 131 pair: the target's speed (1st and 99th percentile), the pose distance's drop
    against the linear warp (canonical joints, %) and the seconds of the alignment."""
    reference = ma.load_bvh(DATA / "cmu_131_01_start_walk_stop.bvh")
    target = ma.load_bvh(DATA / "cmu_131_02_start_walk_stop.bvh")
    start = time.perf_counter()
    warp = align(reference, target)
    seconds = time.perf_counter() - start
    lo, hi = speed_percentiles(reference, warp)
    return lo, hi, pose_drop(reference, target, warp), seconds


def speed_percentiles(reference: ma.Motion, warp: ma.Warp) -> tuple[float, float]:
    """The target's speed as the warp plays it, over 5-frame windows in which the reference moves
    (its joints' mean travel above a quarter of its median): the 1st and 99th percentile."""
    s = warp.samples
    p = reference.positions
    moved = np.linalg.norm(p[5:] - p[:-5], axis=2).mean(axis=1)
    speed = ((s[5:] - s[:-5]) / 5)[moved > 0.25 * np.median(moved)]
    lo, hi = np.percentile(speed, [1, 99])
    return float(lo), float(hi)


def pose_drop(reference: ma.Motion, target: ma.Motion, warp: ma.Warp) -> float:
    """How much closer the poses play through the warp than through the linear one, %."""
    linear = ma.Warp.linear(reference.frames, target.frames)
    before = ma.pose_distance(reference, linear.apply(target), match="canonical")
    return 100 * (1 - ma.pose_distance(reference, warp.apply(target), match="canonical") / before)


#: Held-out captures (Debian's assimp-testmodels) cut into four segments each; every ordered pair
#: of one capture's segments is aligned with the default and with stiffness 8 kept.
HELD_OUT = ("01_01.bvh", "01_03.bvh", "Boxing_Toes.bvh")


def held_out() -> None:
    """stiffness_rise on pairs the defaults were not set on: how many pairs it halves the
    stiffness on, and what that does to the pose distance."""
    print("\nHeld out: stiffness_rise on every ordered pair of four segments of each capture")
    print("(pose distance drop against the linear warp, canonical joints, %)\n")
    print("| capture | pairs | halved | pose drop, stiffness 8 kept | default | change min / max |")
    print("|---|---:|---:|---:|---:|---:|")
    for name in HELD_OUT:
        segments = assimp_pieces(name, 4)
        kept, default, changes = [], [], []
        for a, b in permutations(segments, 2):
            w = ma.align(a, b)
            stiff = ma.align(a, b, stiffness=8)
            kept.append(pose_drop(a, b, stiff))
            default.append(pose_drop(a, b, w))
            if w.result.fallbacks:
                changes.append(default[-1] - kept[-1])
        spread = f"{min(changes):+.1f} / {max(changes):+.1f}" if changes else "—"
        print(f"| {name} | {len(kept)} | {len(changes)} | {np.mean(kept):.1f} | "
              f"{np.mean(default):.1f} | {spread} |")  # fmt: skip


def gait(align, cases) -> float:
    e, _ = events.errors(lambda r, t: align(r, t), cases)
    return float(e.mean())


def options(**kwargs):
    def align(reference, target, different=False):
        extra = {"performers": "different"} if different else {}
        return ma.align(reference, target, **extra, **kwargs)

    return align


def smoothed(reference, target, different=False):
    """The paper's warp, its log-speed smoothed over 2 % of the frames."""
    from scipy.ndimage import gaussian_filter1d

    extra = {"performers": "different"} if different else {}
    w = ma.align(reference, target, stiffness=0, **extra)
    slope = np.log(np.maximum(np.diff(w.samples), 1e-6))
    slope = np.exp(gaussian_filter1d(slope, max(1.0, 0.02 * len(slope)), mode="nearest"))
    s = np.concatenate([[0.0], np.cumsum(slope)])
    return ma.Warp(s * (w.target_frames - 1) / s[-1], w.target_frames)


def second_order(mu: float):
    """The DP with a penalty on the change of log-slope between steps (numpy), on the body frame
    as the default reads it; grids above 40,000 cells on fewer frames, the warp resampled back."""

    def align(reference, target, different=False):
        if different:
            return None
        n, m = reference.frames, target.frames
        if reference.joint_names != target.joint_names:  # other marker sets: the body joints
            reference, target = ma.canonical_motion(reference), ma.canonical_motion(target)
            shared = [j for j in reference.joint_names if j in target.joint_names]
            reference, target = reference.select(shared), target.select(shared)
        a, b = body_frame(reference), body_frame(target)
        factor = max(1.0, np.sqrt(n * m / 40_000))
        a, b = a.resampled(max(16, round(n / factor))), b.resampled(max(16, round(m / factor)))
        return slope_change_dp(features(a), features(b), mu).resample(n, m)

    return align


def body_frame(motion: ma.Motion) -> ma.Motion:
    from motion_align import _native

    body = _native.motion_in_frame(motion.core(), _native.parse_feature_frame("body"), [])
    return motion.with_positions(body.positions)


def features(motion: ma.Motion) -> np.ndarray:
    from motion_align import _native

    p = motion.positions
    return np.concatenate(
        [np.asarray(_native.srvt(p[:, j, :], _native.SrvtOptions())) for j in range(p.shape[1])],
        axis=1,
    )


def slope_change_dp(q1: np.ndarray, q2: np.ndarray, mu: float, size: int = 7) -> ma.Warp:
    """The elastic DP with the incoming slope in its state and mu S (log m' - log m)^2 per
    change of slope (S the energy scale); the same stencils as the library's kernel."""
    n, m = len(q1) + 1, len(q2) + 1
    h1, h2 = 1 / (n - 1), 1 / (m - 1)
    gram = q1 @ q2.T
    scale = h1 * (q1**2).sum() + h2 * (q2**2).sum()
    slopes = [(1, 1)] + [(a, b) for a in range(1, size + 1) for b in range(1, size + 1)
                         if (a, b) != (1, 1) and gcd(a, b) == 1]  # fmt: skip
    ratio = np.array([b * h2 / (a * h1) for a, b in slopes])
    stencils = []
    for a, b in slopes:
        factor = np.sqrt(b * h2 / (a * h1))
        terms = []
        for u in range(a):
            for v in range(b):
                overlap = min((u + 1) * b, (v + 1) * a) - max(u * b, v * a)
                if overlap > 0:
                    terms.append((u, v, h1 * factor * overlap / b))
        stencils.append(terms)
    change = 0.5 * mu * scale * (np.log(ratio)[None, :] - np.log(ratio)[:, None]) ** 2
    k = len(slopes)
    best = np.full((n, k, m), -np.inf)
    arrive = np.full((n, k, m), -np.inf)  # best value entering (i, j) to leave by slope s'
    leave = np.zeros((n, k, m), dtype=np.int16)
    arrive[0, :, 0] = 0.0
    for i in range(1, n):
        for s, (a, b) in enumerate(slopes):
            if i - a < 0:
                continue
            j = np.arange(b, m)
            score = arrive[i - a, s, j - b].copy()
            for u, v, w in stencils[s]:
                score += w * gram[i - a + u, j - b + v]
            best[i, s, j] = score
        values = best[i][:, None, :] - change[:, :, None]
        arrive[i], leave[i] = values.max(axis=0), values.argmax(axis=0)
    s = int(np.argmax(best[n - 1, :, m - 1]))
    path, i, j = [(n - 1, m - 1)], n - 1, m - 1
    while (i, j) != (0, 0):
        a, b = slopes[s]
        s = int(leave[i - a, s, j - b])
        i, j = i - a, j - b
        path.append((i, j))
    path = np.array(path[::-1], dtype=float)
    return ma.Warp(np.interp(np.arange(n), path[:, 0], path[:, 1]), m)


def main() -> int:
    print(f"CPU: {cpu_name()}")
    print("Regularisers side by side (one run; see the docstring for the protocol)\n")
    print("| regulariser | Table 1 L1 % | salsa 60_02 mean / worst frames | salsa 60_03 | "
          "CMU 131 speed 1-99 % | CMU 131 pose drop % | gait events ms | CMU 131 ms |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cases = events.cases()
    rows = [
        ("none (the paper's DP)", options(stiffness=0)),
        ("default: stiffness 8 x mismatch^2, halved past stiffness_rise", options()),
        ("stiffness 8 kept (stiffness_rise inf)", options(stiffness_rise=float("inf"))),
        ("slope penalty at a fixed weight (0.3)", fixed_weight(0.3)),
        ("slope limits [1/3, 3] (neighbourhood 3)", options(stiffness=0, neighbourhood=3)),
        ("slope limits [1/4, 4] (neighbourhood 4)", options(stiffness=0, neighbourhood=4)),
        ("path smoothed (log-speed, 2 % of the frames)", smoothed),
        ("slope-change penalty, mu 0.001 (numpy, <= 40k cells)", second_order(0.001)),
        ("slope-change penalty, mu 0.01 (numpy, <= 40k cells)", second_order(0.01)),
    ]
    for label, align in rows:
        t1 = table1(align)
        pairs = salsa(align) if align(*_tiny(), different=True) is not None else None
        lo, hi, drop, seconds = speeds(align)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ms = gait(align, cases)
        cells = [f"{t1:.3f}"]
        cells += [f"{m:.1f} / {x:.0f}" for m, x in pairs] if pairs else ["—", "—"]
        cells += [f"{lo:.2f} - {hi:.2f}", f"{drop:.1f}", f"{ms:.0f}", f"{1e3 * seconds:.0f}"]
        print(f"| {label} | {' | '.join(cells)} |", flush=True)
    held_out()
    return 0


def fixed_weight(lam: float):
    """The slope penalty at a weight that does not look at the mismatch: lambda = lam x S."""

    def align(reference, target, different=False):
        from motion_align import _native
        from motion_align.core.align import native_pair
        from motion_align.core.options import native_options, with_performers

        method, opts = with_performers(None, "different" if different else "same", {})
        # The slope penalty is stiffness x mismatch^2: the stiffness that gives lam here.
        probe = native_options(method, None, stiffness=1, **opts)
        mismatch = _native.prepare(*native_pair(reference, target, probe), probe).mismatch
        stiffness = lam / mismatch**2 if mismatch > 0 else 0.0
        o = native_options(method, None, stiffness=stiffness, **opts)
        out = _native.align(*native_pair(reference, target, o), o)
        return ma.Warp(out.warp)

    return align


def _tiny():
    clip = ma.load_bvh(DATA / "karate_right_arm_1.bvh").resampled(20)
    return clip, clip


if __name__ == "__main__":
    sys.exit(main())
