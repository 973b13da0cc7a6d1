"""Time and peak memory against frame count, for the full, anchored and coarse-to-fine DP
(`make bench`). Each measurement runs in a fresh process so that its peak resident memory is its
own. Input: CMU 01_03 (4511 frames, Debian's assimp-testmodels) resampled to K frames, against a
seeded reparameterisation of itself (srvt_r3, stacked)."""

from __future__ import annotations

import json
import subprocess
import sys

from common import ASSIMP_BVH, ROOT, cpu_name

SIZES = (100, 250, 500, 1000, 2000, 3000, 4500)
VARIANTS = {
    "full": {"coarse_to_fine": "off"},
    "anchored": {"coarse_to_fine": "off", "anchored": True},
    "coarse-to-fine": {"coarse_to_fine": "on"},
}
CHILD = """
import json, resource, sys, time
sys.path.insert(0, {addon!r})
import motion_align as ma
m = ma.load_bvh({bvh!r})
k = {k}
ref = m.resampled(k)
psi = ma.random_warp(k, k, strength=0.5, seed=1)
tgt = ma.reparameterize(ref, psi)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
times = []
for _ in range({repeats}):
    t = time.perf_counter()
    w = ma.align(ref, tgt, **{options!r})
    times.append(time.perf_counter() - t)
times.sort()
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({{"seconds": times[len(times) // 2], "peak_mb": peak / 1024,
                   "dp_mb": (peak - base) / 1024, "error": ma.l1_error(w, psi.inverse()),
                   "cells": w.result.cells}}))
"""


def measure(k: int, options: dict) -> dict:
    code = CHILD.format(
        addon=str(ROOT / "addon"),
        bvh=str(ASSIMP_BVH / "01_03.bvh"),
        k=k,
        repeats=3 if k >= 2000 else 5,
        options=options,
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main() -> int:
    if not (ASSIMP_BVH / "01_03.bvh").exists():
        print("bench/scaling.py needs Debian's assimp-testmodels (scripts/setup.sh installs it)")
        return 1
    print(f"CPU: {cpu_name()}")
    print(
        "srvt_r3 on CMU 01_03 resampled to K frames vs a seeded warp of itself; median time, "
        "peak resident memory of the process (its DP's share in brackets), L1 error\n"
    )
    print("| K | " + " | ".join(f"{v} s | {v} MB | {v} L1 %" for v in VARIANTS) + " |")
    print("|---:|" + "---:|---:|---:|" * len(VARIANTS))
    rows = []
    for k in SIZES:
        cells = [f"{k}"]
        row = {"frames": k}
        for name, options in VARIANTS.items():
            r = measure(k, options)
            row[name] = r
            cells += [
                f"{r['seconds']:.3f}",
                f"{r['peak_mb']:.0f} ({r['dp_mb']:.0f})",
                f"{r['error']:.3f}",
            ]
        rows.append(row)
        print("| " + " | ".join(cells) + " |", flush=True)
    out = ROOT / "out" / "scaling.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(rows, indent=1))
    plot(rows, ROOT / "docs" / "scaling.png")
    return 0


def plot(rows: list[dict], path) -> None:
    """Log-log plot of time and memory against frame count."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    k = [r["frames"] for r in rows]
    for name, style in zip(VARIANTS, ("o-", "s--", "^-."), strict=True):
        ax[0].loglog(k, [r[name]["seconds"] for r in rows], style, label=name)
        ax[1].loglog(k, [max(r[name]["dp_mb"], 0.1) for r in rows], style, label=name)
    ax[0].set_ylabel("time of one alignment (s)")
    ax[1].set_ylabel("memory the alignment added (MB)")
    for a in ax:
        a.set_xlabel("frames K (reference = target)")
        a.grid(alpha=0.3, which="both")
        a.legend()
    fig.suptitle("srvt_r3 on CMU 01_03: full, anchored and coarse-to-fine DP")
    fig.tight_layout()
    path.parent.mkdir(exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
