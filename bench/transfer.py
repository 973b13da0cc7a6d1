"""Motion transfer between rigs: a take performed by another skeleton, three ways side by side.

    python bench/transfer.py

Pairs: real takes (CMU walks and salsa at CMU's 1/0.45-inch unit, the RMoCap karate kick, the
boxing take of Debian's assimp-testmodels in centimetres, with toes) onto real skeletons (CMU's
BVH names, assimp's 01_01, RMoCap, the boxing skeleton) and onto variants of them made by
`testing.rig_variant` (Mixamo and Rigify names, bones changed by up to 10-15 %, centimetres and
inches, an A rest pose, a facing turned 120 degrees). Ways:

- **transfer**: `ma.transfer(take, rig)` (feet planted, root scaled);
- **take_onto_rig**: the path Import Take used before (`core/retarget.py`), on a rig of a bone per
  joint, its channels played back by the compiled forward kinematics (`pose_positions`);
- **rotation copy**: every canonical limb in the take's direction at the rig's length from a fixed
  pose, the hips by the leg ratio (the thirty-line copy of the issue).

Every way is scored by the same measure (`core.transfer_report.measure`, leg lengths so units
cancel) against the take's own contacts: foot slide in contact (result / take), skating (share of
contact frames faster than 0.1 leg/s, result minus take), contacts kept (start and end within a
frame), the worst limb's mean direction error and every limb's 95th percentile, the hips' height and
travel over the take's times the leg ratio, frames with a foot under z = 0. For the transfer also
the round trip A -> B -> A (mean squared joint error / height^2) and its time per frame (median of
3, the compiled transfer alone and with the report).
"""

from __future__ import annotations

import importlib
import statistics
import sys
import tempfile
import time
import types

import numpy as np

import motion_align as ma
from motion_align import _native, testing
from motion_align.core import retarget, transfer_report

from common import ASSIMP_BVH, DATA, cpu_name

transfer = importlib.import_module("motion_align.core.transfer")
CANONICAL = list(_native.canonical_joints())
#: Each canonical joint's parent in the body tree (the rotation copy walks it from the hips).
BODY_PARENT = {
    "spine": "hips", "chest": "spine", "neck": "chest", "head": "neck",
    **{f"{part}{s}": parent for s in (".L", ".R") for part, parent in (
        ("shoulder", "chest"), ("upper_arm", f"shoulder{s}"), ("forearm", f"upper_arm{s}"),
        ("hand", f"forearm{s}"), ("thigh", "hips"), ("shin", f"thigh{s}"),
        ("foot", f"shin{s}"), ("toe", f"foot{s}"))},
}  # fmt: skip


def canonical_map(names, mapped) -> dict[str, int]:
    """{canonical: index into names} from a JointMap's joint names."""
    return {c: list(names).index(j) for c, j in mapped.joints.items() if j in names}


def _fake_native(moved: transfer.Transfer) -> types.SimpleNamespace:
    """The compiled result's figures measure() reads (scale, legs, ground) for the other ways."""
    out = moved._native_result
    return types.SimpleNamespace(
        scale=out.scale, travel_scale=out.scale, take_leg=out.take_leg, rig_leg=out.rig_leg,
        take_ground=out.take_ground, heading=0.0, unreachable=0,
    )  # fmt: skip


def score(take, moved, motion, rig_map, native) -> transfer.TransferReport:
    """measure() of a result `motion` (its canonical map) against the take's contacts."""
    out = moved._native_result
    take_map = transfer_report._canonical(out.take_map)
    toes = all(f"toe{s}" in rig_map and f"toe{s}" in take_map for s in (".L", ".R"))
    rig_foot = [rig_map.get(f"{'toe' if toes else 'foot'}{s}", -1) for s in (".L", ".R")]
    take_foot = [take_map.get(f"{'toe' if toes else 'foot'}{s}", -1) for s in (".L", ".R")]
    rig_ankle = [rig_map.get(f"foot{s}", -1) for s in (".L", ".R")]
    return transfer_report.measure(
        take, take_map, motion, rig_map, out.contacts, take_foot, rig_foot, rig_ankle, native
    )


def onto_rig_today(take: ma.Motion, rig: transfer.Rig) -> ma.Motion:
    """The take on `rig` through take_onto_rig, played by the compiled forward kinematics: a
    bone per joint at its rest head, rest frames the identity."""
    count = len(rig.names)
    matrices = np.tile(np.eye(4), (count, 1, 1))
    matrices[:, :3, 3] = rig.rest
    lengths = np.full(count, 0.1)
    rest = retarget.RigRest(list(rig.names), list(rig.parents), matrices, lengths,
                            ["QUATERNION"] * count)  # fmt: skip
    posed = retarget.take_onto_rig(take, rest)
    frames = take.frames
    heads = _native.pose_positions(
        matrices, lengths, np.asarray(rig.parents, dtype=np.int32), ["QUATERNION"] * count,
        np.eye(4), posed.location.reshape(frames, 3 * count),
        posed.rotation.reshape(frames, 4 * count), np.ones((frames, 3 * count)),
        np.array([], dtype=np.int32),
    )  # fmt: skip
    return ma.Motion(heads.reshape(frames, count, 3), list(rig.names), take.fps,
                     parents=list(rig.parents))  # fmt: skip


def rotation_copy(take: ma.Motion, rig: transfer.Rig, moved: transfer.Transfer) -> tuple:
    """Every canonical limb in the take's direction at the rig's rest length, the hips scaled by
    the leg ratio: a Motion of the canonical joints both have, and its map."""
    out = moved._native_result
    tm, rm = transfer_report._canonical(out.take_map), transfer_report._canonical(out.rig_map)
    joints = [c for c in CANONICAL if c in tm and c in rm]
    s = out.scale
    p = np.zeros((take.frames, len(joints), 3))
    at = {c: i for i, c in enumerate(joints)}
    tp = take.positions
    start = tp[0, tm["hips"]]
    hips = tp[:, tm["hips"]]
    p[:, at["hips"]] = s * start + s * (hips - start)
    p[:, at["hips"], 2] = s * (hips[:, 2] - out.take_ground)
    for c in joints:
        if c == "hips":
            continue
        parent = BODY_PARENT.get(c)
        while parent is not None and parent not in at:
            parent = BODY_PARENT.get(parent)
        if parent is None:
            continue
        direction = tp[:, tm[c]] - tp[:, tm[parent]]
        norm = np.linalg.norm(direction, axis=1, keepdims=True)
        unit = np.divide(direction, norm, out=np.zeros_like(direction), where=norm > 0)
        length = np.linalg.norm(rig.rest[rm[c]] - rig.rest[rm[parent]])
        p[:, at[c]] = p[:, at[parent]] + length * unit
    return ma.Motion(p, joints, take.fps), at


def round_trip(take: ma.Motion, rig: transfer.Rig, moved: transfer.Transfer) -> float:
    """A -> B -> A: the result written as a BVH of the rig (its own layout; a rig without one
    gets the take's hierarchy renamed), read back and transferred onto the take's skeleton."""
    if rig.bvh is None:
        return float("nan")
    with tempfile.TemporaryDirectory() as folder:
        path = f"{folder}/there.bvh"
        moved.save_bvh(path)
        back = ma.transfer(ma.load_bvh(path), ma.rig_of(take))
    height = float(np.ptp(take.positions[..., 2]))
    return float(
        np.mean(np.sum((back.motion.positions - take.positions) ** 2, axis=-1)) / height**2
    )


def row(pair: str, way: str, r: transfer.TransferReport, trip: str, ms: str) -> str:
    legs = [v for k, v in r.limbs.items() if k.startswith(("thigh", "shin"))]
    others = {k: v for k, v in r.limbs.items() if not k.startswith(("thigh", "shin"))}
    worst = max(others.items(), key=lambda kv: kv[1][0], default=("-", (float("nan"),) * 2))
    leg_mean = max((v[0] for v in legs), default=float("nan"))
    p95 = max((v[1] for v in r.limbs.values()), default=float("nan"))
    ratio = r.slide / r.take_slide if r.take_slide > 0 else float("nan")
    return (
        f"| {pair} | {way} | {ratio:.2f} | {r.skating - r.take_skating:+.3f} | "
        f"{r.kept} of {len(r.contacts)} | {worst[0]} {worst[1][0]:.1f} | {leg_mean:.1f} | "
        f"{p95:.1f} | {r.hips_height:.3f} | {r.hips_travel:.3f} | {r.below_ground} | {trip} | "
        f"{ms} |"
    )


def main() -> None:
    rig_of = transfer.load_rig
    takes = {
        "CMU 131 walk": DATA / "cmu_131_01_start_walk_stop.bvh",
        "CMU 07 walk": DATA / "cmu_07_01_walk.bvh",
        "CMU salsa": DATA / "cmu_salsa_60_02_lead.bvh",
        "RMoCap karate": DATA / "karate_right_arm_1.bvh",
        "boxing (cm, toes)": ASSIMP_BVH / "Boxing_Toes.bvh",
    }
    rigs = {
        "CMU 07": lambda: rig_of(DATA / "cmu_07_01_walk.bvh"),
        "assimp 01_01": lambda: rig_of(ASSIMP_BVH / "01_01.bvh"),
        "RMoCap karate": lambda: rig_of(DATA / "karate_right_arm_1.bvh"),
        "boxing (cm)": lambda: rig_of(ASSIMP_BVH / "Boxing_Toes.bvh"),
        "Mixamo names, inches, +-15 %": lambda: testing.rig_variant(
            rig_of(DATA / "cmu_131_01_start_walk_stop.bvh"), "mixamo", seed=3,
            bone_change=0.15, scale=1 / 0.45),
        "Rigify names, cm, A pose": lambda: testing.rig_variant(
            rig_of(DATA / "cmu_08_02_walk.bvh"), "rigify", seed=5, bone_change=0.1,
            scale=2.54 / 0.45, arms_down=45),
        "CMU salsa turned 120 deg": lambda: testing.rig_variant(
            rig_of(DATA / "cmu_salsa_61_02_follow.bvh"), degrees=120),
    }  # fmt: skip
    print(f"Machine: {cpu_name()}. Slide: mean horizontal foot motion per frame in the take's "
          "contacts, result over take (in leg lengths). Limbs: mean direction error of the worst "
          "arm, spine or head limb, of the worst leg, and the worst 95th percentile (degrees). "
          "Hips: height and travel over the take's times the leg ratio. Round trip: A -> B -> A, "
          "mean squared joint error / height^2 (rigs read from a BVH file; nan: a variant has no "
          "BVH layout). ms/frame: the compiled transfer, median of 3 (in brackets with the "
          "report's measures in Python).\n")  # fmt: skip
    print(
        "| take -> rig | way | slide | skating | contacts kept | worst arm/spine/head (deg) | "
        "worst leg | p95 | hips height | travel | feet under ground | round trip | ms/frame |"
    )
    print("|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|")  # fmt: skip
    summary = {"transfer": [], "take_onto_rig": [], "rotation copy": []}
    for take_name, take_path in takes.items():
        if not take_path.exists():
            print(f"(skipped {take_name}: {take_path} not installed)")
            continue
        take = ma.load_bvh(take_path)
        for rig_name, make in rigs.items():
            if "assimp" in rig_name and not ASSIMP_BVH.is_dir():
                continue
            rig = make()
            times, core = [], []
            for _ in range(3):
                start = time.perf_counter()
                moved = ma.transfer(take, rig)
                times.append(time.perf_counter() - start)
                core.append(moved.report.seconds)
            ms = (f"{1e3 * statistics.median(core) / take.frames:.4f} "
                  f"({1e3 * statistics.median(times) / take.frames:.3f})")  # fmt: skip
            pair = f"{take_name} -> {rig_name}"
            trip = round_trip(take, rig, moved)
            summary["transfer"].append(moved.report)
            print(row(pair, "transfer", moved.report, f"{trip:.1e}", ms), flush=True)
            native = _fake_native(moved)
            try:
                today = onto_rig_today(take, rig)
                today_map = canonical_map(today.joint_names, ma.map_joints(today))
                r = score(take, moved, today, today_map, native)
                summary["take_onto_rig"].append(r)
                print(row(pair, "take_onto_rig", r, "-", "-"))
            except ValueError as error:
                print(f"| {pair} | take_onto_rig | {str(error)[:80]} |||||||||||")
            copy, copy_map = rotation_copy(take, rig, moved)
            r = score(take, moved, copy, copy_map, native)
            summary["rotation copy"].append(r)
            print(row(pair, "rotation copy", r, "-", "-"))
    print("\nOver every pair:\n")
    print(
        "| way | pairs | contacts kept | slide over the take's, worst | worst limb mean | "
        "worst p95 | hips height, worst off 1 | feet under ground (frames) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")  # fmt: skip
    for way, reports in summary.items():
        if not reports:
            continue
        kept = sum(r.kept for r in reports)
        total = sum(len(r.contacts) for r in reports)
        slide = max(r.slide / r.take_slide for r in reports if r.take_slide > 0)
        limb = max(v[0] for r in reports for v in r.limbs.values())
        p95 = max(v[1] for r in reports for v in r.limbs.values())
        height = max(abs(r.hips_height - 1) for r in reports)
        under = sum(r.below_ground for r in reports)
        print(f"| {way} | {len(reports)} | {kept} of {total} | {slide:.2f} | {limb:.1f} | "
              f"{p95:.1f} | {height:.3f} | {under} |")  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
