"""Turned and moved takes (`make bench`): a take against its retimed copy turned about the
vertical by 0, 30, 90 and 180 degrees and moved (1.5 m, -2 m), the L1 error % against the known
warp (two seeds), for every method with the default frame (the body's own where the body is
found, else one turn fitted on the floor) and for srvt_r3 in the world frame (as recorded).
Clips: two of tests/data and three the tests do not use (CMU 01_01 and boxing of Debian's
assimp-testmodels, a CMU walk turned into an unnamed point cloud: the floor fit), and a walk
with a 90 degree corner against the straight one (the body frame follows turns on the way).

    python bench/invariance.py
"""

from __future__ import annotations

import sys

import numpy as np

from common import ASSIMP_BVH, DATA, cpu_name

# isort: split

import motion_align as ma

ANGLES = (0, 30, 90, 180)
SEEDS = (0, 1)


def turned(motion: ma.Motion, degrees: float, shift=(1.5, -2.0)) -> ma.Motion:
    p = motion.positions.copy()
    centre = p[0].mean(axis=0)
    a = np.radians(degrees)
    x, y = p[..., 0] - centre[0], p[..., 1] - centre[1]
    p[..., 0] = np.cos(a) * x - np.sin(a) * y + centre[0] + shift[0]
    p[..., 1] = np.sin(a) * x + np.cos(a) * y + centre[1] + shift[1]
    return motion.with_positions(p)


def cornered(motion: ma.Motion, degrees: float = 90.0) -> ma.Motion:
    """The take turning by `degrees` over its middle fifth (a corner): each frame turned about
    the root by a heading that ramps up, the root's path bending with it."""
    p = motion.positions
    k = len(p)
    heading = np.clip((np.arange(k) / (k - 1) - 0.4) / 0.2, 0, 1) * np.radians(degrees)
    root = p[:, 0, :2]
    step = np.diff(root, axis=0)
    path = np.zeros_like(root)
    path[0] = root[0]
    for i in range(1, k):
        c, s = np.cos(heading[i]), np.sin(heading[i])
        path[i] = path[i - 1] + np.array([c * step[i - 1, 0] - s * step[i - 1, 1],
                                          s * step[i - 1, 0] + c * step[i - 1, 1]])  # fmt: skip
    q = p.copy()
    for i in range(k):
        c, s = np.cos(heading[i]), np.sin(heading[i])
        x, y = p[i, :, 0] - root[i, 0], p[i, :, 1] - root[i, 1]
        q[i, :, 0], q[i, :, 1] = c * x - s * y + path[i, 0], s * x + c * y + path[i, 1]
    return motion.with_positions(q)


def clips() -> dict[str, ma.Motion]:
    out = {
        "walk (CMU 07_01)": ma.load_bvh(DATA / "cmu_07_01_walk.bvh"),
        "karate arm": ma.load_bvh(DATA / "karate_right_arm_1.bvh"),
    }
    if ASSIMP_BVH.exists():
        jumps = ma.load_bvh(ASSIMP_BVH / "01_01.bvh")
        out["held out: CMU 01_01 (jumps)"] = jumps.with_positions(jumps.positions[:900:3])
        boxing = ma.load_bvh(ASSIMP_BVH / "Boxing_Toes.bvh")
        out["held out: boxing"] = boxing.with_positions(boxing.positions[::2])
    walk = ma.load_bvh(DATA / "cmu_08_02_walk.bvh")
    out["held out: a walk as unnamed points"] = ma.Motion(walk.positions, fps=walk.fps)
    return out


def error(reference, method, degrees, transform=None, **options) -> float:
    errors = []
    for seed in SEEDS:
        psi = ma.random_warp(reference.frames, reference.frames, strength=0.5, seed=seed)
        target = psi.apply(reference)
        target = transform(target) if transform else turned(target, degrees)
        w = ma.align(reference, target, method=method, **options)
        errors.append(ma.l1_error(w, psi.inverse()))
    return float(np.mean(errors))


def main() -> int:
    print(f"CPU: {cpu_name()}")
    print("L1 error % against the known warp, mean of two seeds; the target turned and moved\n")
    header = " | ".join(f"{a} deg" for a in ANGLES)
    print(f"| clip | method, frame | {header} | worst / unturned |")
    print("|---|---|" + "---:|" * (len(ANGLES) + 1))
    for name, clip in clips().items():
        runs = [(m, {}) for m in ma.METHODS] + [("srvt_r3", {"frame": "world"})]
        for method, options in runs:
            if method == "keyframes" and name.endswith("points"):
                continue  # keyframe joints are chosen by name
            errors = [error(clip, method, a, **options) for a in ANGLES]
            frame = options.get("frame", "default")
            ratio = max(errors) / max(errors[0], 1e-9)
            cells = " | ".join(f"{e:.3f}" for e in errors)
            print(f"| {name} | {method}, {frame} | {cells} | {ratio:.2f} |", flush=True)
    print("\nA walk with a 90 degree corner against the straight walk (L1 %):\n")
    print("| clip | default (body) | floor | world |")
    print("|---|---:|---:|---:|")
    for path in ("cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh"):
        walk = ma.load_bvh(DATA / path)
        cells = [
            f"{error(walk, 'srvt_r3', 0, cornered, **o):.3f}"
            for o in ({}, {"frame": "floor"}, {"frame": "world"})
        ]
        print(f"| {path[:-4]} | {' | '.join(cells)} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
