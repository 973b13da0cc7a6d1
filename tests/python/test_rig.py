"""Across rigs: joint mapping by name and by topology, normalisation, and alignment
of a motion with itself on another rig (renamed, re-proportioned, turned, moved, retimed)."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma
from motion_align import testing
from motion_align.core import rig

from conftest import PAIRS, SAMPLES

#: L1 error after rename, +-20 % bones, turn, move and a warp (measured: 0.32 % srvt_r3, 0.48 gram).
CROSS_RIG_PERCENT = 0.72
#: Kinect v2 names have no clavicle: the source's clavicle becomes an unnamed bone whose changed
#: length bends the chest-to-shoulder segment, which no normalisation can undo (measured: up to
#: 1.35 % for gram, 0.26 % for srvt_r3).
CROSS_RIG_NO_CLAVICLE_PERCENT = 2.0
#: A turned, renamed rig without normalisation: the default frame 0.116 % measured, the world
#: frame 11.9 % (a lower bound there: world must stay that bad for the measurement to hold).
TURNED_RIG_PERCENT = 0.17
TURNED_RIG_WORLD_PERCENT = 7.9
#: The same take on a renamed, rescaled, turned rig against the same rig: 0.165 % measured.
RENAMED_RIG_PERCENT = 0.25
#: Two skeletons of one family, by name against through the canonical joints: 0.25 % worst,
#: but the CMU 131 pair 2.52 %: the stiffness halved there (stiffness_rise) leaves the stretch
#: where the reference turns while the target walks on (reference frames 350-620) to the data,
#: which the two joint sets read a little differently (both map the stop within 0.2 s).
NAMES_VS_CANONICAL_PERCENT = {"cmu_131_01_start_walk_stop.bvh": 3.0}
NAMES_VS_CANONICAL_DEFAULT_PERCENT = 0.37
#: normalize() puts the turned rig back within this share of its size (0.00054 measured).
NORMALIZED_POSE_SHARE = 0.0008
CROSS_RIG_SEED = 20261213
FAMILIES = tuple(testing.NAMING_FAMILIES)
HEADING_TOLERANCE_DEG = 1.0
POSE_TOLERANCE = 1e-9

#: What the mapping must find on the samples, by hand from the files (both CMU conventions).
EXPECTED = {
    "cmu_07_01_walk.bvh": {
        "hips": "Hips", "chest": "Spine1", "neck": "Neck", "head": "Head",
        "shoulder.L": "LeftShoulder", "upper_arm.L": "LeftArm", "forearm.L": "LeftForeArm",
        "hand.L": "LeftHand", "thigh.R": "RightUpLeg", "shin.R": "RightLeg",
        "foot.R": "RightFoot", "toe.R": "RightToeBase",
    },
    "cmu_131_01_start_walk_stop.bvh": {
        "hips": "Hips", "chest": "Chest2", "neck": "lowerneck", "head": "Head",
        "shoulder.L": "LeftCollar", "upper_arm.L": "LeftShoulder", "forearm.L": "LeftElbow",
        "hand.L": "LeftWrist", "thigh.R": "RightHip", "shin.R": "RightKnee",
        "foot.R": "RightAnkle", "toe.R": "RightToe",
    },
    "karate_right_arm_1.bvh": {
        "hips": "Hips", "chest": "Chest", "neck": "Neck", "head": "Head",
        "shoulder.L": "LeftShoulder", "upper_arm.L": "LeftArm", "forearm.L": "LeftForearm",
        "hand.L": "LeftHand", "thigh.R": "RightThigh", "shin.R": "RightLeg",
        "foot.R": "RightFoot",
    },
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_mapping_by_name_reads_each_convention(samples, name):
    mapping = ma.map_joints(samples[name])
    assert mapping.method == "names"
    for canonical, joint in EXPECTED[name].items():
        assert mapping[canonical] == joint, canonical


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("name", SAMPLES)
def test_every_family_maps_back_to_the_same_joints(samples, name, family):
    motion = samples[name]
    original = ma.map_joints(motion)
    renamed = testing.rename_to_family(motion, family, original)
    mapping = ma.map_joints(renamed)
    expected = {
        c: renamed.joint_names[motion.index(j)]
        for c, j in original.joints.items()
        if testing.NAMING_FAMILIES[family][c] is not None
    }
    found = {c: j for c, j in mapping.joints.items() if c in expected}
    assert found == expected


@pytest.mark.parametrize("name", SAMPLES)
def test_topology_maps_unnamed_bones_like_the_names_do(samples, name):
    motion = samples[name]
    by_name = ma.map_joints(motion)
    bones = [f"Bone.{j:03d}" for j in range(motion.joints)]
    anonymous = ma.Motion(motion.positions, bones, motion.fps, parents=motion.parents)
    by_topology = ma.map_joints(anonymous)
    assert by_topology.method == "topology"
    limbs = [c for c in ma.CANONICAL_JOINTS if c.endswith((".L", ".R"))]
    for canonical in [*limbs, "hips", "chest", "neck"]:
        if canonical in by_name:
            assert by_topology[canonical] == bones[motion.index(by_name[canonical])], canonical


def test_topology_tells_left_from_right_in_a_mirror(samples):
    motion = samples["cmu_07_01_walk.bvh"]
    mirrored = motion.positions * np.array([-1.0, 1.0, 1.0])
    bones = [f"b{j}" for j in range(motion.joints)]
    mapping = ma.map_joints(ma.Motion(mirrored, bones, motion.fps, parents=motion.parents))
    assert mapping["hand.L"] == bones[motion.index("RightHand")]
    assert mapping["thigh.R"] == bones[motion.index("LeftUpLeg")]


def test_overrides_replace_and_unmap(samples):
    motion = samples["karate_right_arm_1.bvh"]
    mapping = ma.map_joints(motion, {"spine": "SpineLow", "toe.L": None, "head": ""})
    assert mapping["spine"] == "SpineLow" and mapping.sources["spine"] == "override"
    assert "head" not in mapping and "head" in mapping.missing
    with pytest.raises(ValueError, match="unknown canonical joint 'elbow.L'"):
        ma.map_joints(motion, {"elbow.L": "LeftForearm"})
    with pytest.raises(ValueError, match="unknown joint name"):
        ma.map_joints(motion, {"hand.L": "LeftPaw"})
    with pytest.raises(ValueError, match="mapped to both"):
        ma.map_joints(motion, {"hand.L": "LeftForearm"})
    with pytest.raises(ValueError, match="mapping"):
        ma.map_joints(motion, ["hand.L"])


def test_canonical_motion_has_the_canonical_hierarchy(samples):
    motion = samples["cmu_131_01_start_walk_stop.bvh"]
    canon = ma.canonical_motion(motion)
    assert canon.joint_names == list(ma.CANONICAL_JOINTS)
    assert canon.parents[canon.index("forearm.L")] == canon.index("upper_arm.L")
    assert canon.parents[canon.index("thigh.R")] == canon.index("hips")
    np.testing.assert_array_equal(canon.joint("hand.R"), motion.joint("RightWrist"))


def test_normalize_undoes_a_turn_a_move_and_other_proportions(samples):
    reference = ma.canonical_motion(samples["karate_right_arm_1.bvh"])
    other = testing.other_rig(reference, "rmocap", seed=CROSS_RIG_SEED, degrees=70.0)
    other = ma.canonical_motion(other)
    back, applied = ma.normalize(other, reference)
    assert applied["heading_known"]
    assert abs(np.degrees(applied["heading"]) + 70.0) < HEADING_TOLERANCE_DEG
    # Bone lengths are the reference's again; the pose differs only by the rotation's error.
    assert abs(rig.skeleton_size(back) - rig.skeleton_size(reference)) < 1e-6
    assert ma.pose_distance(back, reference) < NORMALIZED_POSE_SHARE * rig.skeleton_size(reference)


@pytest.mark.parametrize("method", ["srvt_r3", "gram"])
@pytest.mark.parametrize("name", SAMPLES)
def test_cross_rig_alignment_recovers_the_warp(samples, name, method):
    """Every family, bones +-20 %, a seeded turn and move, a seeded warp (CROSS_RIG_PERCENT)."""
    motion = samples[name]
    for family in FAMILIES:
        result = testing.cross_rig_check(motion, family, method=method, seed=CROSS_RIG_SEED)
        limit = CROSS_RIG_NO_CLAVICLE_PERCENT if family == "kinect" else CROSS_RIG_PERCENT
        assert max(result.errors) <= limit, (family, result.errors)
        aligned = result.runs[0].warp.result
        assert aligned.match == "canonical"
        assert aligned.target_map.method == "names"


def test_without_heading_normalisation_srvt_fails_across_a_turn_in_the_world_frame(samples):
    """The measurement behind the defaults: a turned rig defeats srvt_r3 in the world frame
    unless normalised; the default frame (the body's own) is blind to the turn."""
    motion = samples["cmu_131_01_start_walk_stop.bvh"]

    def check(**options):
        return ma.consistency_check(
            motion, runs=1, frames=(120, 120), seed=CROSS_RIG_SEED, normalize=False,
            transform=lambda t: testing.other_rig(t, "bandai", seed=1, degrees=120.0), **options,
        ).mean_error  # fmt: skip

    assert check(frame="world") > TURNED_RIG_WORLD_PERCENT
    assert check() <= TURNED_RIG_PERCENT


def test_align_reports_the_joints_of_both_rigs(samples):
    reference = samples["karate_right_arm_1.bvh"]
    target = testing.other_rig(samples["karate_right_arm_2.bvh"], "rigify", seed=3, scale=1.3)
    warp = ma.align(reference, target)
    result = warp.result
    assert result.match == "canonical"
    sides = zip(result.reference_joints, result.target_joints, strict=True)
    pairs = dict(zip(result.joints, sides, strict=True))
    assert pairs["forearm.R"] == ("RightForearm", "DEF-forearm.R")
    assert pairs["hips"] == ("Hips", "DEF-spine")
    assert result.target_map.sources["hips"] == "name"  # Rigify: "spine" before "spine.001"
    assert 0.5 < 1 / result.normalization["bone_scale"][1] < 2.0
    # Same names: matched by name, as before.
    same = ma.align(reference, samples["karate_right_arm_2.bvh"])
    assert same.result.match == "names"
    assert same.result.reference_joints == same.result.target_joints


def test_unmappable_skeletons_are_refused_with_the_mappings(samples):
    reference = samples["karate_right_arm_1.bvh"]
    blob = ma.Motion(reference.positions[:, :4], ["a", "b", "c", "d"], reference.fps)
    with pytest.raises(ValueError, match="only 0 body joints were found on both"):
        ma.align(reference, blob)
    with pytest.raises(ValueError, match="unknown match"):
        ma.align(reference, reference, match="bones")
    with pytest.raises(ValueError, match="unknown normalize step"):
        ma.align(reference, blob, normalize=["shear"])


#: Pose distance drop through the canonical joints on real pairs (measured: CMU 07/08 68 %, CMU
#: 131 26.2 % (12.9 % at stiffness 8, whose warp misses the takes' stop by 1.45 s: halved by
#: stiffness_rise), karate 3 %: its takes differ in stance more than in timing: 3.7 %).
POSE_DROP = {"cmu_07_01_walk.bvh": 0.5, "cmu_131_01_start_walk_stop.bvh": 0.2,
             "karate_right_arm_1.bvh": 0.025}  # fmt: skip


@pytest.mark.parametrize(("ref_name", "tgt_name"), PAIRS)
def test_real_pairs_align_through_the_canonical_joints(samples, ref_name, tgt_name):
    reference, target = samples[ref_name], samples[tgt_name]
    by_name = ma.align(reference, target)
    canonical = ma.align(reference, target, match="canonical")
    assert canonical.result.match == "canonical"
    # Two skeletons of one family: the canonical joints give (nearly) the same timing.
    limit = NAMES_VS_CANONICAL_PERCENT.get(ref_name, NAMES_VS_CANONICAL_DEFAULT_PERCENT)
    assert ma.l1_error(by_name, canonical) < limit
    linear = ma.Warp.linear(reference.frames, target.frames)
    before = ma.pose_distance(reference, linear.apply(target), match="canonical")
    after = ma.pose_distance(reference, canonical.apply(target), match="canonical")
    assert after < (1 - POSE_DROP[ref_name]) * before


def test_karate_against_a_renamed_rescaled_take(samples):
    """The karate take against the other take as a Mixamo rig 1.3 times larger, turned
    and moved: aligned as well as the two takes on one rig."""
    reference = samples["karate_right_arm_1.bvh"]
    same_rig = samples["karate_right_arm_2.bvh"]
    other = testing.other_rig(same_rig, "mixamo", seed=7, scale=1.3)
    warp = ma.align(reference, other)
    assert warp.result.match == "canonical"
    assert ma.l1_error(warp, ma.align(reference, same_rig)) < RENAMED_RIG_PERCENT
    # Pose distance (auto: no shared names, so canonical and normalised), before and after.
    before = ma.pose_distance(
        reference, ma.Warp.linear(reference.frames, other.frames).apply(other)
    )
    after = ma.pose_distance(reference, warp.apply(other))
    assert after < before
    with pytest.raises(ValueError, match="unknown match"):
        ma.pose_distance(reference, reference, match="bones")


def test_align_many_across_rigs(samples):
    template = samples["karate_right_arm_1.bvh"]
    clips = [
        testing.other_rig(samples["karate_right_arm_2.bvh"], family, seed=n)
        for n, family in enumerate(("mixamo", "bandai", "rigify"))
    ]
    warps = ma.align_many(template, clips, runner=2)
    same = ma.align(template, samples["karate_right_arm_2.bvh"])
    for warp in warps:
        assert warp.result.match == "canonical"
        assert ma.l1_error(warp, same) < RENAMED_RIG_PERCENT
