"""Motion transfer between rigs (core/transfer.py, native transfer.cpp): a take performed by another
skeleton keeps its feet planted, its limbs' directions and its size by the leg ratio, on real takes
onto real and varied skeletons (other units, names, proportions, rest pose, facing); bad input is
named."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import motion_align as ma
from motion_align import testing
from motion_align.cli import main as cli_main

from conftest import ASSIMP_BVH, DATA

transfer_module = importlib.import_module("motion_align.core.transfer")

#: The issue's bounds (measured figures in the comments are the worst over the cases below).
SLIDE_MARGIN = 1.0 + 1e-6  # foot slide in contact <= the take's own (measured 1.000x)
SKATE_MARGIN = 0.02  # skating ratio <= the take's + 0.02 (measured +0.000)
ARM_SPINE_HEAD_DEG = 3.0  # mean limb direction error (measured 0.19)
LEG_DEG = 5.0  # mean on legs (measured 4.9)
P95_DEG = 15.0  # 95th percentile on every limb (measured 13.6)
SIZE_TOLERANCE = 0.05  # hips height and travel against the leg ratio (measured 1.2 %)
ANKLE_TOLERANCE = 0.02  # ankles in contact and lowest, leg lengths (measured 0.0119)
ROUND_TRIP = 1e-3  # A -> B -> A mean squared joint error / height^2 (measured 4e-4)
SAME_TRANSFER_DEG = 2.0  # a T rest pose against the same rig in A (measured 0.0)
EXACT = 1e-9  # a take onto its own skeleton: its own joints, leg lengths


def take_of(name: str) -> ma.Motion:
    return ma.load_bvh(DATA / name)


def rig_of(name: str) -> transfer_module.Rig:
    return ma.load_rig(DATA / name)


#: (take, rig builder): held-out takes onto other skeletons, units, names and proportions.
CMU_07, CMU_08, CMU_131 = (
    "cmu_07_01_walk.bvh",
    "cmu_08_02_walk.bvh",
    "cmu_131_01_start_walk_stop.bvh",
)
SALSA_LEAD, SALSA_FOLLOW = "cmu_salsa_60_02_lead.bvh", "cmu_salsa_61_02_follow.bvh"
KARATE = "karate_right_arm_1.bvh"
CASES = {
    "walk 131 -> CMU 07 skeleton": (CMU_131, lambda: rig_of(CMU_07)),
    "walk 07 -> 131 in Mixamo names, bones +-15 %": (
        CMU_07,
        lambda: testing.rig_variant(rig_of(CMU_131), "mixamo", seed=3, bone_change=0.15),
    ),
    "salsa -> the karate skeleton": (SALSA_LEAD, lambda: rig_of(KARATE)),
    "karate -> 08 in cm, Rigify names, A pose": (
        KARATE,
        lambda: testing.rig_variant(
            rig_of(CMU_08), "rigify", seed=5, bone_change=0.1, scale=2.54 / 0.45, arms_down=45
        ),
    ),
    "walk 08 -> salsa skeleton facing 120 deg away": (
        CMU_08,
        lambda: testing.rig_variant(rig_of(SALSA_FOLLOW), degrees=120),
    ),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    take_name, make_rig = CASES[request.param]
    take = take_of(take_name)
    rig = make_rig()
    return take, rig, ma.transfer(take, rig)


def test_feet_stay_planted_and_every_contact_is_kept(case):
    _, _, moved = case
    r = moved.report
    assert r.contacts, "the take has contacts"
    assert r.kept == len(r.contacts), [c for c in r.contacts if c.kept is None]
    assert r.slide <= r.take_slide * SLIDE_MARGIN + 1e-12
    assert r.skating <= r.take_skating + SKATE_MARGIN
    assert r.unreachable == 0


def test_limbs_point_as_the_take_s(case):
    _, _, moved = case
    limbs = moved.report.limbs
    assert {"spine", "upper_arm.L", "forearm.R", "thigh.L", "shin.R"} <= set(limbs)
    for name, (mean, p95) in limbs.items():
        bound = LEG_DEG if name.startswith(("thigh", "shin")) else ARM_SPINE_HEAD_DEG
        assert mean <= bound, (name, mean)
        assert p95 <= P95_DEG, (name, p95)


def test_head_and_hands_turn_with_the_take(case):
    _, _, moved = case
    for name, (error, take_turn) in moved.report.turns.items():
        assert error <= ARM_SPINE_HEAD_DEG, (name, error, take_turn)


def test_size_by_the_leg_ratio_and_feet_on_the_ground(case):
    _, rig, moved = case
    r = moved.report
    assert abs(r.hips_height - 1) <= SIZE_TOLERANCE
    assert abs(r.hips_travel - 1) <= SIZE_TOLERANCE
    assert r.ankle_contact <= ANKLE_TOLERANCE
    assert r.ankle_low <= ANKLE_TOLERANCE
    assert r.below_ground == 0
    assert np.isfinite(moved.motion.positions).all()
    assert moved.motion.joint_names == list(rig.names)


def test_a_take_onto_its_own_skeleton_is_itself():
    take = take_of("cmu_salsa_60_02_lead.bvh")
    moved = ma.transfer(take, ma.rig_of(take))
    assert moved.report.scale == pytest.approx(1.0, abs=EXACT)
    extent = np.ptp(take.positions.reshape(-1, 3), axis=0).max()
    assert np.abs(moved.motion.positions - take.positions).max() <= 1e-6 * extent


def test_round_trip_onto_another_skeleton_and_back(tmp_path):
    take = take_of("cmu_07_01_walk.bvh")
    other = rig_of("cmu_salsa_61_02_follow.bvh")
    there = ma.transfer(take, other)
    there.save_bvh(tmp_path / "there.bvh")
    back = ma.transfer(ma.load_bvh(tmp_path / "there.bvh"), ma.rig_of(take))
    height = np.ptp(take.positions[..., 2])
    error = np.mean(np.sum((back.motion.positions - take.positions) ** 2, axis=-1)) / height**2
    assert error <= ROUND_TRIP


def test_a_rest_pose_in_t_or_a_gives_the_same_transfer():
    take = take_of("cmu_131_01_start_walk_stop.bvh")
    base = rig_of("cmu_07_01_walk.bvh")
    t_pose = testing.rig_variant(base, "rigify", seed=1, bone_change=0.1)
    a_pose = testing.rig_variant(base, "rigify", seed=1, bone_change=0.1, arms_down=45)
    assert np.abs(t_pose.rest - a_pose.rest).max() > 1.0  # the arms did come down
    a, b = ma.transfer(take, t_pose).motion, ma.transfer(take, a_pose).motion
    worst = 0.0
    for j, p in enumerate(t_pose.parents):
        if p < 0:
            continue
        da, db = a.positions[:, j] - a.positions[:, p], b.positions[:, j] - b.positions[:, p]
        norms = np.linalg.norm(da, axis=1) * np.linalg.norm(db, axis=1)
        if norms.min() < 1e-9:
            continue
        cos = np.clip(np.sum(da * db, axis=1) / norms, -1, 1)
        worst = max(worst, float(np.degrees(np.arccos(cos)).max()))
    assert worst <= SAME_TRANSFER_DEG


def test_root_modes_scale_the_travel():
    take = take_of("cmu_08_02_walk.bvh")
    rig = testing.rig_variant(rig_of("cmu_08_02_walk.bvh"), scale=0.5)
    scaled = ma.transfer(take, rig)
    assert scaled.report.travel_scale == pytest.approx(0.5, rel=1e-9)
    assert scaled.report.hips_travel == pytest.approx(1.0, abs=SIZE_TOLERANCE)
    source = ma.transfer(take, rig, root="source")
    assert source.report.travel_scale == pytest.approx(1.0, rel=1e-9)  # same unit: CMU's
    hips = rig.names.index("Hips")
    in_place = ma.transfer(take, rig, root="in_place").motion.positions[:, hips, :2]
    assert np.ptp(in_place, axis=0).max() <= 1e-9
    free = ma.transfer(take, rig, feet="free")
    assert free.report.kept <= scaled.report.kept


@pytest.mark.skipif(not ASSIMP_BVH.is_dir(), reason="needs Debian's assimp-testmodels")
def test_a_take_whose_toes_dip_under_its_floor():
    """The boxing take of assimp-testmodels (toes, a floor its toes dip under): onto a CMU rig
    every contact is kept and no foot goes under the ground."""
    take = ma.load_bvh(ASSIMP_BVH / "Boxing_Toes.bvh")
    r = ma.transfer(take, rig_of("cmu_07_01_walk.bvh")).report
    assert r.kept == len(r.contacts) and r.below_ground == 0
    assert r.slide <= r.take_slide * SLIDE_MARGIN + 1e-12


def test_timing_plays_the_take_in_the_reference_s_time():
    reference, take = take_of("cmu_08_02_walk.bvh"), take_of("cmu_07_01_walk.bvh")
    moved = ma.transfer(take, rig_of("karate_right_arm_1.bvh"), timing=reference)
    assert moved.motion.frames == reference.frames
    assert moved.warp is not None and moved.warp.target_frames == take.frames
    assert moved.report.kept == len(moved.report.contacts)


def test_contact_sync_points_are_reachable():
    reference, take = take_of("cmu_07_01_walk.bvh"), take_of("cmu_08_02_walk.bvh")
    warp = ma.align(reference, take)
    points = transfer_module.contact_sync_points(reference, take, warp)
    last = (0.0, 0.0)
    for r, t, _ in points:
        assert r > last[0] and t > last[1]
        slope = (t - last[1]) / (r - last[0])
        assert 1 / transfer_module.CONTACT_SLOPE <= slope <= transfer_module.CONTACT_SLOPE
        last = (r, t)
    ma.align(reference, take, anchors=points or None)  # reachable: no error


def test_bad_input_is_named():
    take = take_of("cmu_07_01_walk.bvh")
    rig = rig_of("cmu_08_02_walk.bvh")
    with pytest.raises(ValueError, match="feet"):
        ma.transfer(take, rig, feet="glued")
    with pytest.raises(ValueError, match="root"):
        ma.transfer(take, rig, root="halved")
    no_rest = ma.Motion(take.positions, take.joint_names, take.fps, parents=take.parents)
    with pytest.raises(ValueError, match="rest pose"):
        ma.transfer(no_rest, rig)
    legless = [j for j, n in enumerate(rig.names) if "Leg" not in n and "Foot" not in n
               and "Toe" not in n]  # fmt: skip
    keep = {j: i for i, j in enumerate(legless)}
    cut = transfer_module.Rig(
        tuple(rig.names[j] for j in legless),
        tuple(keep.get(rig.parents[j], -1) for j in legless),
        rig.rest[legless],
    )
    with pytest.raises(ValueError, match="leg"):
        ma.transfer(take, cut)
    with pytest.raises(ValueError, match="Rig"):
        ma.transfer(take, "rig.bvh")
    with pytest.raises(ValueError, match="cannot|BVH|read|open|file"):
        ma.load_rig(DATA / "no_such_rig.bvh")


def test_cli_writes_the_take_on_the_rig_s_skeleton(tmp_path, capsys):
    out = tmp_path / "walk_on_karate.bvh"
    code = cli_main(
        ["transfer", str(DATA / CMU_07), "--onto", str(DATA / KARATE), "--out", str(out)]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "contacts" in printed and "kept" in printed
    written = ma.load_bvh(out)
    rig = rig_of("karate_right_arm_1.bvh")
    assert tuple(written.joint_names) == rig.names
    moved = ma.transfer(take_of("cmu_07_01_walk.bvh"), rig)
    extent = np.ptp(moved.motion.positions.reshape(-1, 3), axis=0).max()
    # The BVH keeps the rig's offsets: its joints are the transfer's (to the file's precision).
    assert np.abs(written.positions - moved.motion.positions).max() <= 1e-4 * extent


def test_bone_channels_play_the_transfer_back():
    """Onto an armature's rest (a bone per joint, rest frames turned by a seeded rotation each,
    mixed rotation modes): its channels, played by the compiled forward kinematics, put every
    bone's head where the transfer put its joint."""
    from motion_align import _native
    from motion_align.core import retarget

    take = take_of(CMU_07)
    rig = rig_of(KARATE)
    count = rig.joints
    rng = np.random.default_rng(4)
    matrices = np.tile(np.eye(4), (count, 1, 1))
    for b in range(count):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        matrices[b, :3, :3] = q * np.sign(np.linalg.det(q))
        matrices[b, :3, 3] = rig.rest[b]
    modes = [("QUATERNION", "XYZ", "ZXY", "AXIS_ANGLE")[b % 4] for b in range(count)]
    rest = retarget.RigRest(
        list(rig.names), list(rig.parents), matrices, np.full(count, 0.1), modes
    )
    armature = transfer_module.rig_of_rest(rest)
    assert np.allclose(armature.rest, rig.rest)
    moved = ma.transfer(take, armature)
    posed = transfer_module.bone_channels(rest, moved)
    frames = take.frames
    heads = _native.pose_positions(
        matrices, np.full(count, 0.1), np.asarray(rig.parents, dtype=np.int32), modes, np.eye(4),
        posed.location.reshape(frames, 3 * count), posed.rotation.reshape(frames, 4 * count),
        np.ones((frames, 3 * count)), np.array([], dtype=np.int32),
    )  # fmt: skip
    extent = np.ptp(moved.motion.positions.reshape(-1, 3), axis=0).max()
    assert np.abs(heads.reshape(frames, count, 3) - moved.motion.positions).max() <= EXACT * extent
    assert posed.moved == ("Hips",)
