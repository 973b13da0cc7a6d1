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
    return 0


if __name__ == "__main__":
    sys.exit(main())
