"""A take onto a rig (core/retarget.py): a rig of the take's own skeleton plays its poses exactly,
whatever its bones' rotation modes; bad input is named."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma
from motion_align import _native
from motion_align.core import retarget

#: The rig's bone heads against the take's joints, a share of the extent (measured 6.6e-16).
EXACT_EXTENT = 1e-12


def own_rig(take: ma.Motion, mode: str) -> retarget.RigRest:
    """A rig of the take's skeleton: a bone per joint but the End Sites, at its rest head, with
    rest frames turned by a seeded rotation each (rest orientations must not matter)."""
    rest = retarget.rest_positions(take)
    ends = {j for j, joint in enumerate(take._bvh.joints) if joint["end_site"]}
    keep = [j for j in range(take.joints) if j not in ends]
    names = [take.joint_names[j] for j in keep]
    parents = [names.index(take.joint_names[take.parents[j]]) if take.parents[j] >= 0 else -1
               for j in keep]  # fmt: skip
    rng = np.random.default_rng(2)
    matrices = np.tile(np.eye(4), (len(keep), 1, 1))
    for i, j in enumerate(keep):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        matrices[i, :3, :3] = q * np.sign(np.linalg.det(q))
        matrices[i, :3, 3] = rest[j]
    return retarget.RigRest(names, parents, matrices, np.full(len(keep), 0.1), [mode] * len(keep))


@pytest.mark.parametrize("mode", ["QUATERNION", "XYZ", "ZXY", "AXIS_ANGLE"])
@pytest.mark.parametrize("name", ["karate_right_arm_1.bvh", "cmu_07_01_walk.bvh"])
def test_a_rig_of_the_takes_skeleton_plays_it_exactly(samples, name, mode):
    take = samples[name]
    rig = own_rig(take, mode)
    posed = retarget.take_onto_rig(take, rig)
    assert posed.match == "names" and posed.scale == 1.0 and len(posed.moved) == 1
    n = len(rig.names)
    heads = _native.pose_positions(
        np.asarray(rig.rest), np.asarray(rig.lengths), np.asarray(rig.parents, dtype=np.int32),
        list(rig.rotation_modes), np.eye(4), posed.location.reshape(take.frames, 3 * n),
        posed.rotation.reshape(take.frames, 4 * n), np.ones((take.frames, 3 * n)),
        np.array([], dtype=np.int32),
    )  # fmt: skip
    expected = take.select(list(rig.names)).positions
    assert np.abs(heads - expected).max() / np.ptp(expected) < EXACT_EXTENT


def test_bad_input_is_named(samples):
    take = samples["karate_right_arm_1.bvh"]
    rig = own_rig(take, "QUATERNION")
    with pytest.raises(ValueError, match="unknown match"):
        retarget.take_onto_rig(take, rig, "bones")
    with pytest.raises(ValueError, match="no rest pose"):
        retarget.take_onto_rig(ma.Motion(take.positions, take.joint_names), rig)
    other = retarget.RigRest(["a", "b"], [-1, 0], np.tile(np.eye(4), (2, 1, 1)),
                             np.ones(2), ["QUATERNION"] * 2)  # fmt: skip
    with pytest.raises(ValueError, match="body joints"):
        retarget.take_onto_rig(take, other)
