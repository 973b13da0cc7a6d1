"""load_bvh against Blender's own BVH importer (io_anim_bvh): every file of tests/data and
generated variants in other BVH conventions, bone by bone and frame by frame, and a retimed BVH
written by save_retimed_bvh read back by the importer.

Debian's Blender 3.4 importer is broken on Python 3.11 (it opens files with mode 'rU'), so this
runs in the bpy modules (4.5, 5.0, 5.3).
"""

from __future__ import annotations

import pathlib

import bpy
import numpy as np
import pytest

import motion_align as ma
from motion_align.blender.sampling import sample_armature

from conftest import DATA

pytestmark = pytest.mark.skipif(
    bpy.app.version < (4, 0, 0),
    reason="Debian's Blender 3.4 importer opens files with mode 'rU', which Python 3.11 refuses",
)

#: Blender keeps F-curve values and bone matrices in float32: with quaternion rotations the worst
#: bone is 3.6e-7 of the motion's extent away (karate, CMU). With the importer's default Euler
#: curves (in each joint's own order) the float32 Euler angles lose more near gimbal lock: 1.1e-5
#: (a CMU 131 thumb tip at the end of a 9-bone chain; the mean stays 6e-8).
IMPORTER_EXTENT = 7e-7  # measured 4.7e-7 at worst over the samples and variants
IMPORTER_EULER_EXTENT = 1.7e-5  # measured 1.1e-5
IMPORT_OPTIONS: dict = {"rotate_mode": "QUATERNION"}
ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


def write_bvh(path: pathlib.Path, joints: list[dict], values: np.ndarray, frame_time: float):
    """A BVH file of `joints` (dicts: name, parent, offset, channels, end_site; parents first)
    and F x C channel values."""
    children: dict[int, list[int]] = {}
    for j, joint in enumerate(joints):
        children.setdefault(joint["parent"], []).append(j)
    lines = ["HIERARCHY"]

    def emit(j: int, depth: int) -> None:
        joint, pad = joints[j], "\t" * depth
        if joint["end_site"]:
            lines.append(f"{pad}End Site")
        else:
            lines.append(f"{pad}{'ROOT' if joint['parent'] < 0 else 'JOINT'} {joint['name']}")
        lines.append(pad + "{")
        lines.append(f"{pad}\tOFFSET " + " ".join(f"{v:.6f}" for v in joint["offset"]))
        if not joint["end_site"]:
            channels = joint["channels"]
            lines.append(f"{pad}\tCHANNELS {len(channels)} " + " ".join(channels))
        for c in children.get(j, []):
            emit(c, depth + 1)
        lines.append(pad + "}")

    for root in children[-1]:
        emit(root, 0)
    lines += ["MOTION", f"Frames: {len(values)}", f"Frame Time: {frame_time:.8f}"]
    lines += [" ".join(f"{v:.6f}" for v in row) for row in values]
    path.write_text("\n".join(lines) + "\n")


def columns(joints: list[dict]) -> list[tuple[int, str]]:
    """(joint, channel) of each column of the MOTION section."""
    return [
        (j, c) for j, joint in enumerate(joints) if not joint["end_site"] for c in joint["channels"]
    ]


def variant_root_offset(source: ma.Motion, path: pathlib.Path) -> None:
    """The root's OFFSET far from zero (as in files exported with the skeleton away from the
    origin): its position channels replace it."""
    bvh = source._bvh
    joints = [dict(j) for j in bvh.joints]
    joints[0]["offset"] = [12.5, 93.0, -7.25]
    write_bvh(path, joints, bvh.channels, bvh.frame_time)


def variant_channels6(source: ma.Motion, path: pathlib.Path, frames: int = 80) -> None:
    """CHANNELS 6 on every joint (MotionBuilder's exports): each joint's position channels hold
    its OFFSET, stretched over time by a seeded wobble so that a reader adding them to the OFFSET
    or ignoring them both fail."""
    bvh = source._bvh
    rng = np.random.default_rng(6)
    joints, old = [], columns(bvh.joints)
    values = []
    for joint in bvh.joints:
        joint = dict(joint)
        if not joint["end_site"] and joint["parent"] >= 0:
            rotations = [c for c in joint["channels"] if c.endswith("rotation")]
            joint["channels"] = ["Xposition", "Yposition", "Zposition", *rotations]
        joints.append(joint)
    t = np.linspace(0, 1, frames)
    for j, c in columns(joints):
        if (j, c) in old:
            values.append(bvh.channels[:frames, old.index((j, c))])
        else:
            axis = "XYZ".index(c[0])
            wobble = 1 + 0.1 * np.sin(2 * np.pi * (t * rng.uniform(1, 3) + rng.uniform()))
            values.append(joints[j]["offset"][axis] * wobble)
    write_bvh(path, joints, np.column_stack(values), bvh.frame_time)


def variant_rotation_orders(source: ma.Motion, path: pathlib.Path, frames: int = 80) -> None:
    """Every joint's rotations in one of the six orders in turn, with seeded smooth angles, and
    the root's position channels listed after its rotations."""
    bvh = source._bvh
    rng = np.random.default_rng(3)
    joints = [dict(j) for j in bvh.joints]
    for j, joint in enumerate(joints):
        if joint["end_site"]:
            continue
        rotations = [f"{axis}rotation" for axis in ORDERS[j % len(ORDERS)]]
        positions = ["Xposition", "Yposition", "Zposition"] if joint["parent"] < 0 else []
        joint["channels"] = rotations + positions
    t = np.linspace(0, 1, frames)
    values = []
    for _, c in columns(joints):
        if c.endswith("rotation"):
            values.append(rng.uniform(-60, 60) * np.sin(2 * np.pi * (t + rng.uniform())))
        else:
            values.append(rng.uniform(-20, 20) + 30 * t * rng.uniform(-1, 1))
    write_bvh(path, joints, np.column_stack(values), bvh.frame_time)


def import_with_blender(path: pathlib.Path, **options) -> ma.Motion:
    """Blender's importer (its defaults, Y up to Z up, scale 1, keys from frame 1, but for
    quaternion rotations unless `options` say otherwise), sampled."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    options = {**IMPORT_OPTIONS, **options}
    assert bpy.ops.import_anim.bvh(filepath=str(path), **options) == {"FINISHED"}
    obj = bpy.context.active_object
    assert obj.type == "ARMATURE"
    frames = ma.load_bvh(path).frames
    return sample_armature(obj, 1, frames, scene)


def compare(path: pathlib.Path, **options) -> float:
    """Worst distance between Blender's bone heads (and End Site tails) and load_bvh's joints,
    over every frame, as a fraction of the motion's extent."""
    ours = ma.load_bvh(path)
    theirs = import_with_blender(path, **options)
    names = [n for n in ours.joint_names if n in theirs.joint_names]
    assert len(names) == ours.joints  # every joint, End Sites as the leaf bones' tails
    a, b = ours.select(names).positions, theirs.select(names).positions
    extent = np.ptp(a.reshape(-1, 3), axis=0).max()
    return float(np.abs(a - b).max() / extent)


@pytest.mark.parametrize("name", sorted(p.name for p in DATA.glob("*.bvh")))
def test_every_sample_reads_as_blender_reads_it(name):
    assert compare(DATA / name) < IMPORTER_EXTENT
    assert compare(DATA / name, rotate_mode="NATIVE") < IMPORTER_EULER_EXTENT


@pytest.mark.parametrize(
    ("variant", "source"),
    [
        (variant_root_offset, "karate_right_arm_1.bvh"),
        (variant_channels6, "cmu_131_01_start_walk_stop.bvh"),
        (variant_channels6, "karate_right_arm_2.bvh"),
        (variant_rotation_orders, "cmu_07_01_walk.bvh"),
    ],
)
def test_other_conventions_read_as_blender_reads_them(tmp_path, variant, source):
    path = tmp_path / f"{variant.__name__}.bvh"
    variant(ma.load_bvh(DATA / source), path)
    assert compare(path) < IMPORTER_EXTENT


def test_channels6_bones_are_as_long_as_their_channels_say(tmp_path):
    """On a CHANNELS 6 file each bone is as long as its position channels (an OFFSET added to
    them would double every bone, one ignoring them would keep the rest length)."""
    path = tmp_path / "channels6.bvh"
    variant_channels6(ma.load_bvh(DATA / "karate_right_arm_2.bvh"), path)
    ours = ma.load_bvh(path)
    cols = columns(ours._bvh.joints)
    for j, joint in enumerate(ours._bvh.joints):
        if joint["end_site"] or joint["parent"] < 0:
            continue
        channels = ours._bvh.channels[:, [cols.index((j, f"{a}position")) for a in "XYZ"]]
        length = np.linalg.norm(ours.positions[:, j] - ours.positions[:, joint["parent"]], axis=1)
        np.testing.assert_allclose(length, np.linalg.norm(channels, axis=1), atol=1e-9)
        assert np.ptp(length) > 0.05 * np.linalg.norm(joint["offset"])  # the wobble is read


def test_a_retimed_bvh_reads_back_retimed(tmp_path):
    reference = ma.load_bvh(DATA / "karate_right_arm_1.bvh")
    target = ma.load_bvh(DATA / "karate_right_arm_2.bvh")
    warp = ma.align(reference, target)
    path = tmp_path / "retimed.bvh"
    ma.save_retimed_bvh(target, warp, path, frame_time=1 / reference.fps)
    assert compare(path) < IMPORTER_EXTENT
    theirs = import_with_blender(path)
    assert theirs.frames == reference.frames
    names = target.joint_names
    played = ma.reparameterize(target, warp).select(names).positions
    stretched = ma.Warp.linear(reference.frames, target.frames).apply(target).positions
    got = theirs.select(names).positions
    extent = np.ptp(played.reshape(-1, 3), axis=0).max()
    retimed_error = np.abs(got - played).max() / extent
    # Between frames the file slerps rotations where reparameterize interpolates positions.
    assert retimed_error < RETIMED_EXTENT
    assert np.abs(got - stretched).max() / extent > 10 * retimed_error


RETIMED_EXTENT = 4.5e-5  # a retimed BVH read back by Blender's importer: 3.0e-5 measured
