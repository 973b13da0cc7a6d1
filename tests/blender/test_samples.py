"""The .blend samples reproduce the BVH files: sampling an armature gives the BVH's joints."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma
from motion_align.blender.sampling import sample_armature

from conftest import DATA

FLOAT32_HEIGHTS = 1e-4  # positions round-trip through float32 F-curves: tolerance x height

CASES = [
    ("karate_pair.blend", "karate_right_arm_1.bvh", "karate_right_arm_2.bvh"),
    ("cmu_131_pair.blend", "cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh"),
    ("cmu_07_08_walks.blend", "cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh"),
]


@pytest.mark.parametrize(("blend", "ref_bvh", "tgt_bvh"), CASES)
def test_sampled_armatures_match_the_bvh(open_sample, blend, ref_bvh, tgt_bvh):
    scene, ref, tgt = open_sample(blend)
    for obj, bvh_name in ((ref, ref_bvh), (tgt, tgt_bvh)):
        bvh = ma.load_bvh(DATA / bvh_name)
        frames = min(bvh.frames, 120)
        sampled = sample_armature(obj, 1, frames, scene)
        names = [n for n in bvh.joint_names if n in sampled.joint_names]
        assert len(names) >= bvh.joints - 3
        got = sampled.select(names).positions
        expected = bvh.select(names).positions[:frames]
        # The armature is the BVH scaled and moved: fit scale and offset, then compare.
        scale = np.ptp(got[0, :, 2]) / np.ptp(expected[0, :, 2])
        offset = (got - scale * expected).reshape(-1, 3).mean(axis=0)
        height = np.ptp(got[0, :, 2])
        assert np.abs(got - (scale * expected + offset)).max() < FLOAT32_HEIGHTS * 10 * height
        assert scene.frame_current == 1  # restored
