"""This project's elastic DP against fdasrsf's DP and dtaidistance's DTW, on the same inputs and in
the same run (`make bench`).

Input: the right hand of the first karate take, resampled to N frames (reference) and a seeded
reparameterisation of it (target), N = M. fdasrsf gets the SRVF sampled at the N frames
(`optimum_reparam_curve`, its DP at its default grid); ours gets the same samples
(`features_on_frames`: linear between frames, exact integrals), and, for the kernel's throughput,
its own SRVT on frame intervals; dtaidistance aligns the positions themselves (DTW with its
warping path: a simpler problem, three moves and no slopes; one thread, as ours). Energies are
compared on fdasrsf's discretisation: fdasrsf's group action of gamma on q2 and its inner
product (`group_action_by_gamma`, `innerprod_q2`), the same evaluator for both warps.

Then the DP on bands of a 2000 x 2000 grid (the finer levels of coarse-to-fine, the anchored
DP's corridor), against the baseline variant, which runs a band's edges slope by slope.

Then through `ma.align` (features, prepare()'s estimates, the DP, the warp), one thread: the raw
DP (srvt_r3 on the world frame, no stiffness) against the default, the anchored DP and keyframes,
on the Table 1 pair and the karate, CMU 131 and salsa pairs (issue 33's table); and one joint of
two 1000-frame takes against dtaidistance's DTW of the same frames.
"""

from __future__ import annotations

import sys

import numpy as np

from common import DATA, cpu_name, median_ms, timed

# isort: split

import motion_align as ma
from motion_align import _native

SIZES = (100, 185, 500, 1000, 2000)
REPEATS = {100: 15, 185: 15, 500: 5, 1000: 5, 2000: 3}
#: fdasrsf takes seconds per call above this size: left out there.
FDASRSF_MAX = 1000


def srvf(curve: np.ndarray) -> np.ndarray:
    """fdasrsf's SRVF of a (N, d) curve on [0, 1]: (d, N)."""
    v = np.gradient(curve, 1.0 / (len(curve) - 1), axis=0)
    speed = np.linalg.norm(v, axis=1)
    return (v / np.sqrt(np.maximum(speed, 1e-12))[:, None]).T


def energy(q1: np.ndarray, q2: np.ndarray, gam: np.ndarray) -> float:
    """fdasrsf's own measure of an alignment: |q1 - (q2, gamma)|^2 with its group action
    (spline interpolation, gradient of gamma) and its inner product, both unit-normalised."""
    import fdasrsf.curve_functions as cf

    q1n = q1 / np.sqrt(cf.innerprod_q2(q1, q1))
    d = q1n - cf.group_action_by_gamma(q2, gam)
    return float(cf.innerprod_q2(d, d))


def main() -> int:
    import fdasrsf.curve_functions as cf
    from dtaidistance import dtw_ndim

    motion = ma.load_bvh(DATA / "karate_right_arm_1.bvh").select(["RightHand"])
    isa = _native.dp_instruction_set()
    print(f"CPU: {cpu_name()}; the DP's inner loop runs on {isa} (dp_instruction_set())")
    print(
        "elastic DP (35 slopes, d = 3) vs fdasrsf optimum_reparam_curve (DP) and dtaidistance "
        "DTW warping_path; medians in one run; ours on one thread, as dtaidistance. '2 threads': "
        "one DP on two (a full window of at least 250,000 cells splits its columns), × one "
        "thread. 'baseline': one thread on x86-64's SSE2 variant (set_dp_instruction_set("
        "'default')), what a CPU without AVX2 runs. The same bits on every variant\n"
    )
    print(
        "| N = M | ours, intervals ms | Mcells/s | ours / dtaidistance | 2 threads ms | "
        "baseline ms | ours, fdasrsf's samples ms | fdasrsf ms | × faster | "
        "dtaidistance DTW ms | energy ours / fdasrsf |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    srvt = _native.SrvtOptions()
    srvt.smoothing, srvt.speed_guard = 0, 1e-3
    model, on_frames = _native.DpOptions(), _native.DpTerms()
    model.neighbourhood = 7
    model.threads = 1  # one thread, as dtaidistance; `two` below
    two = _native.DpOptions()
    two.neighbourhood, two.threads = 7, 2
    on_frames.features_on_frames = True
    for n in SIZES:
        ref = motion.resampled(n)
        tgt = ma.reparameterize(ref, ma.random_warp(n, n, strength=0.5, seed=1))
        c1, c2 = ref.positions[:, 0], tgt.positions[:, 0]
        f1, f2 = srvf(c1), srvf(c2)
        # The library's own model: SRVT constant on frame intervals (the kernel's throughput).
        q1c, q2c = _native.srvt(c1, srvt), _native.srvt(c2, srvt)
        cells_model = timed(lambda a=q1c, b=q2c: _native.elastic_dp(a, b, model), REPEATS[n])
        cells = _native.elastic_dp(q1c, q2c, model).cells
        threads2 = timed(lambda a=q1c, b=q2c: _native.elastic_dp(a, b, two), REPEATS[n])
        _native.set_dp_instruction_set("default")
        baseline = timed(lambda a=q1c, b=q2c: _native.elastic_dp(a, b, model), REPEATS[n])
        _native.set_dp_instruction_set("")
        dtw = timed(lambda a=c1, b=c2: dtw_ndim.warping_path(a, b, use_c=True), REPEATS[n])
        t_cells, t_dtw = median_ms(cells_model), median_ms(dtw)
        head = (
            f"| {n} | {t_cells:.2f} | {cells / t_cells / 1e3:.1f} | {t_cells / t_dtw:.1f} | "
            f"{median_ms(threads2):.2f} ({t_cells / median_ms(threads2):.2f}×) | "
            f"{median_ms(baseline):.2f} |"
        )
        if n > FDASRSF_MAX:
            print(f"{head} — | — | — | {t_dtw:.2f} | — |")
            continue
        # fdasrsf's discretisation: its SRVF samples, linear between frames, for both DPs.
        s1, s2 = np.ascontiguousarray(f1.T), np.ascontiguousarray(f2.T)
        ours = timed(lambda a=s1, b=s2: _native.elastic_dp(a, b, model, on_frames), REPEATS[n])
        theirs = timed(lambda a=f1, b=f2: cf.optimum_reparam_curve(a, b), REPEATS[n])
        gam_ours = _native.elastic_dp(s1, s2, model, on_frames).warp.samples / (n - 1)
        gam_theirs = cf.optimum_reparam_curve(f1, f2)
        e_ours, e_theirs = energy(f1, f2, gam_ours), energy(f1, f2, gam_theirs)
        t_ours, t_theirs = median_ms(ours), median_ms(theirs)
        verdict = "no worse" if e_ours <= e_theirs else "WORSE"
        print(
            f"{head} {t_ours:.2f} | {t_theirs:.1f} | {t_theirs / t_ours:.0f} | {t_dtw:.2f} | "
            f"{e_ours:.4g} / {e_theirs:.4g} ({verdict}) |"
        )
    bands(motion)
    through_align(motion, dtw_ndim)
    return 0


#: The bands of the bands table: target frames either side of the diagonal.
BAND_RADII = (4, 8, 16, 64)


def bands(motion: ma.Motion) -> None:
    """The DP on a band around the diagonal of a 2000 x 2000 grid (what coarse-to-fine's finer
    levels, the anchored DP's corridor and ctw's refinement run), one thread: the columns only
    some slopes reach, and a row narrower than a vector, run in masked register blocks on AVX-512
    and AVX2; the baseline runs them slope by slope."""
    n = 2000
    ref = motion.resampled(n)
    tgt = ma.reparameterize(ref, ma.random_warp(n, n, strength=0.5, seed=1))
    srvt = _native.SrvtOptions()
    srvt.smoothing, srvt.speed_guard = 0, 1e-3
    q1, q2 = _native.srvt(ref.positions[:, 0], srvt), _native.srvt(tgt.positions[:, 0], srvt)
    print(f"\nA band of ±r target frames around the diagonal, N = M = {n}, one thread, medians\n")
    print("| r | cells | ms | Mcells/s | baseline ms | baseline Mcells/s |")
    print("|---:|---:|---:|---:|---:|---:|")
    for r in BAND_RADII:
        o = _native.DpOptions()
        o.neighbourhood, o.threads = 7, 1
        w = _native.Window()
        w.lo = [max(0, i - r) for i in range(n)]
        w.hi = [min(n - 1, i + r) for i in range(n)]
        w.lo[0], w.hi[n - 1] = 0, n - 1
        o.window = w
        cells = _native.elastic_dp(q1, q2, o).cells
        t = median_ms(timed(lambda o=o: _native.elastic_dp(q1, q2, o), 9))
        _native.set_dp_instruction_set("default")
        base = median_ms(timed(lambda o=o: _native.elastic_dp(q1, q2, o), 9))
        _native.set_dp_instruction_set("")
        print(f"| {r} | {cells} | {t:.2f} | {cells / t / 1e3:.1f} | {base:.2f} | "
              f"{cells / base / 1e3:.1f} |")  # fmt: skip


#: The pairs of issue 33's table and Table 1's, through ma.align (what a user calls).
ALIGN_PAIRS = (
    ("karate arm, 202 x 238", "karate_right_arm_1.bvh", "karate_right_arm_2.bvh"),
    ("CMU 131, 994 x 1247", "cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh"),
    ("salsa 60_02 / 61_02, 2101 x 2101", "cmu_salsa_60_02_lead.bvh", "cmu_salsa_61_02_follow.bvh"),
)
RAW = {"method": "srvt_r3", "frame": "world", "stiffness": 0}


def through_align(motion: ma.Motion, dtw_ndim) -> None:
    """ma.align's medians, one thread: raw (the DP on the world frame, no stiffness) against the
    default (the turn fit and the stiffness' estimates on top), the anchored DP and keyframes;
    and one joint of two 1000-frame takes against dtaidistance's DTW of the same frames."""
    import table1_times

    print("\nThrough ma.align, one thread (threads=1), medians in the same run; raw: "
          f"{', '.join(f'{k}={v!r}' for k, v in RAW.items())}\n")  # fmt: skip
    print("| pair | raw ms | default ms | default / raw | anchored ms | anchored / default | "
          "keyframes ms |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|")
    karate = ma.load_bvh(DATA / "karate_right_arm_1.bvh")
    t1 = karate.select(table1_times.JOINTS).resampled(table1_times.FRAMES)
    t1_target = ma.reparameterize(
        t1, ma.random_warp(table1_times.FRAMES, table1_times.FRAMES, strength=0.5, seed=1)
    )
    pairs = [("Table 1 pair, 185 x 185, 10 joints", t1, t1_target, 31)]
    for label, a, b in ALIGN_PAIRS:
        pairs.append((label, ma.load_bvh(DATA / a), ma.load_bvh(DATA / b), 7))

    def ms(a: ma.Motion, b: ma.Motion, repeats: int, **kw) -> float:
        return median_ms(timed(lambda: ma.align(a, b, threads=1, **kw), repeats))

    for label, a, b, repeats in pairs:
        raw, default = ms(a, b, repeats, **RAW), ms(a, b, repeats)
        anchored = ms(a, b, repeats, anchored=True)
        keyframes = ms(a, b, repeats, method="keyframes")
        print(f"| {label} | {raw:.2f} | {default:.2f} | {default / raw:.2f} | {anchored:.2f} | "
              f"{anchored / default:.2f} | {keyframes:.2f} |")  # fmt: skip
    ref = motion.resampled(1000)
    tgt = ma.reparameterize(ref, ma.random_warp(1000, 1000, strength=0.5, seed=1))
    c1, c2 = ref.positions[:, 0], tgt.positions[:, 0]
    dtw = median_ms(timed(lambda: dtw_ndim.warping_path(c1, c2, use_c=True), 5))
    default = median_ms(timed(lambda: ma.align(ref, tgt, threads=1), 5))
    raw = median_ms(timed(lambda: ma.align(ref, tgt, threads=1, **RAW), 5))
    print(f"\nOne joint (the right hand), two 1000-frame takes: ma.align default {default:.2f} ms "
          f"({default / dtw:.1f}x dtaidistance's DTW, {dtw:.2f} ms), raw {raw:.2f} ms "
          f"({raw / dtw:.1f}x)")  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
