"""Regenerates the .blend samples of this folder from the project's BVH files.

    blender -b --factory-startup --python-exit-code 1 --python blend_samples/make_samples.py

Run it with the oldest supported Blender (Debian's 3.4) so that every newer Blender opens the
files. BVH files are read with motion_align's native reader (Debian's Blender 3.4 BVH importer is
broken on Python 3.11); each joint becomes a bone whose head is the joint, and the BVH rotations
become pose-bone quaternions, so that sampling the armature gives the BVH's joint positions.
Each file holds two armatures (reference and target) side by side, ready to align. In
karate_rigify_pair.blend the target is another rig: Rigify bone names, every bone's length
changed by a seeded factor within +-15 %, 1.2 times larger, turned by 90 degrees.
"""

from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "addon"))

import bpy  # noqa: E402
import numpy as np  # noqa: E402
from mathutils import Matrix  # noqa: E402

import motion_align  # noqa: E402
from motion_align import _native, testing  # noqa: E402
from motion_align.blender import compat  # noqa: E402

DATA = os.path.join(ROOT, "tests", "data")
#: (file, reference BVH, target BVH, reference name, target name)
PAIRS = (
    (
        "karate_pair.blend",
        "karate_right_arm_1.bvh",
        "karate_right_arm_2.bvh",
        "karate_1",
        "karate_2",
    ),
    (
        "cmu_131_pair.blend",
        "cmu_131_01_start_walk_stop.bvh",
        "cmu_131_02_start_walk_stop.bvh",
        "cmu_131_01",
        "cmu_131_02",
    ),
    ("cmu_07_08_walks.blend", "cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh", "cmu_07_01", "cmu_08_02"),
)
#: The cross-rig pair: (file, reference BVH, target BVH, names, naming family, seed, bone change,
#: target scale, target turn in degrees).
RIG_PAIR = (
    "karate_rigify_pair.blend",
    "karate_right_arm_1.bvh",
    "karate_right_arm_2.bvh",
    ("karate_1", "karate_2_rigify"),
    "rigify",
    7,
    0.15,
    1.2,
    90.0,
)
#: Samples are scaled so that the reference skeleton is this tall (metres).
HEIGHT = 1.7
AXES = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])  # BVH Y up -> Z up


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) quaternions (w, x, y, z)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def rest_positions(joints: list[dict]) -> np.ndarray:
    """Joint positions with every rotation at zero, Z up."""
    out = np.zeros((len(joints), 3))
    for j, joint in enumerate(joints):
        offset = AXES @ np.array(joint["offset"])
        out[j] = offset + (out[joint["parent"]] if joint["parent"] >= 0 else 0.0)
    return out


def build_armature(name: str, motion, scale: float, x_offset: float) -> bpy.types.Object:
    """An armature playing `motion` (a Motion read by motion_align.load_bvh)."""
    bvh = motion._bvh
    joints = bvh.joints
    rest = rest_positions(joints)
    height = np.ptp(rest[:, 2]) or 1.0
    arm = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, arm)
    bpy.context.scene.collection.objects.link(obj)
    obj.scale = (scale, scale, scale)
    obj.location.x = x_offset
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    children = {
        j: [c for c, jc in enumerate(joints) if jc["parent"] == j] for j in range(len(joints))
    }
    for j, joint in enumerate(joints):
        if joint["end_site"]:
            continue
        bone = arm.edit_bones.new(joint["name"])
        bone.head = rest[j]
        ends = [rest[c] for c in children[j] if np.linalg.norm(rest[c] - rest[j]) > 1e-6]
        bone.tail = ends[0] if ends else rest[j] + np.array([0.0, 0.0, 0.05 * height])
        if joint["parent"] >= 0:
            bone.parent = arm.edit_bones[joints[joint["parent"]]["name"]]
    bpy.ops.object.mode_set(mode="OBJECT")

    rotations, translations = _native.bvh_local_transforms(bvh)  # (F, J, 4), (F, J, 3), Z up
    frames = np.arange(1, bvh.frames + 1, dtype=np.float64)
    writer = compat.ActionWriter(f"{name}_action", name)

    def keys(data_path: str, index: int, group: str, values: np.ndarray) -> None:
        fc = writer.new_fcurve(data_path, index, group)
        fc.keyframe_points.add(frames.size)
        fc.keyframe_points.foreach_set("co", np.column_stack([frames, values]).ravel())
        fc.update()

    for j, joint in enumerate(joints):
        if joint["end_site"]:
            continue
        bone = arm.bones[joint["name"]]
        rest_q = np.array(Matrix(bone.matrix_local).to_3x3().to_quaternion())
        rest_inv = rest_q * np.array([1.0, -1, -1, -1])
        # Pose rotation in the bone's rest frame: R_b^T L R_b.
        pose = quaternion_product(quaternion_product(rest_inv, rotations[:, j]), rest_q)
        flip = np.cumprod(np.where(np.sum(pose[1:] * pose[:-1], axis=1) < 0, -1.0, 1.0))
        pose[1:] *= flip[:, None]
        path = f'pose.bones["{joint["name"]}"]'
        for i in range(4):
            keys(f"{path}.rotation_quaternion", i, joint["name"], pose[:, i])
        if joint["position_channels"]:
            rb = np.array(Matrix(bone.matrix_local).to_3x3())
            moved = translations[:, j] - AXES @ np.array(joint["offset"])
            loc = moved @ rb  # R_b^T t, row-wise
            for i in range(3):
                keys(f"{path}.location", i, joint["name"], loc[:, i])
    compat.assign_action(obj, writer.action, writer.slot)
    return obj


def other_rig_bvh(path: str, family: str, seed: int, bone_change: float):
    """The BVH as another rig: joints renamed into `family` (testing.rename_to_family) and every
    OFFSET below the root scaled by a seeded factor within +-bone_change. Returns a Motion."""
    motion = motion_align.load_bvh(path)
    names = testing.rename_to_family(motion, family).joint_names
    factors = np.random.default_rng(seed).uniform(1 - bone_change, 1 + bone_change, len(names))
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    out, joint = [], -1
    for n, line in enumerate(lines):
        words = line.split()
        indent = line[: len(line) - len(line.lstrip())]
        if words[:1] == ["MOTION"]:
            out.extend(lines[n:])
            break
        if words[:1] in (["ROOT"], ["JOINT"]):
            joint += 1
            line = f"{indent}{words[0]} {names[joint]}"
        elif words[:2] == ["End", "Site"]:
            joint += 1
        elif words[:1] == ["OFFSET"] and joint > 0:
            values = factors[joint] * np.array([float(v) for v in words[1:4]])
            line = indent + "OFFSET " + " ".join(f"{v:.6f}" for v in values)
        out.append(line)
    bvh = _native.parse_bvh("\n".join(out) + "\n", os.path.basename(path))
    core = _native.bvh_to_motion(bvh)
    return motion_align.Motion(
        core.positions, core.joint_names, core.fps, parents=core.parents, _bvh=bvh
    )


def make_pair(
    filename: str,
    ref_file: str,
    tgt_file: str,
    ref_name: str,
    tgt_name: str,
    other: tuple | None = None,
) -> None:
    """Writes `filename`; `other` = (family, seed, bone change, scale, turn) makes the target
    another rig."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    motion_align.register()
    ref = motion_align.load_bvh(os.path.join(DATA, ref_file))
    tgt_path = os.path.join(DATA, tgt_file)
    tgt = other_rig_bvh(tgt_path, *other[:3]) if other else motion_align.load_bvh(tgt_path)
    scale = HEIGHT / np.ptp(ref.positions[0, :, 2])
    scene = bpy.context.scene
    scene.render.fps = round(ref.fps)
    scene.render.fps_base = 1.0
    scene.frame_start = 1
    scene.frame_end = max(ref.frames, tgt.frames)
    a = build_armature(ref_name, ref, scale, 0.0)
    b = build_armature(tgt_name, tgt, scale * (other[3] if other else 1.0), 1.0)
    if other is not None:
        b.location.x = 1.5
        b.rotation_euler.z = np.radians(other[4])
    scene.motion_align.reference = a
    scene.motion_align.target = b
    path = os.path.join(HERE, filename)
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
    print(
        f"wrote {path} ({os.path.getsize(path) // 1024} KiB): {ref_name} {ref.frames} frames, "
        f"{tgt_name} {tgt.frames} frames, {ref.fps:g} fps"
    )
    motion_align.unregister()


def main() -> None:
    for pair in PAIRS:
        make_pair(*pair)
    filename, ref_file, tgt_file, (ref_name, tgt_name), *other = RIG_PAIR
    make_pair(filename, ref_file, tgt_file, ref_name, tgt_name, tuple(other))


if __name__ == "__main__":
    main()
