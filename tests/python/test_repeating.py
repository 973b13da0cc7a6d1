"""Keyframes and the anchored DP on motions that repeat, under the consistency protocol (7 frame
counts 50-185, seeded warps of strength 0.5): walks of several steps, the CMU 131 start-walk-stop
takes, the four salsa clips and a long CMU clip of Debian's assimp-testmodels cut into pieces.

The paper pairs three elevation events by their order, which on cycles that look alike pairs
the wrong ones; the keyframes here are every prominent extremum of each keyframe joint matched
elastically, kept where the joints' warps agree, and an anchor is used only when it is confident,
spaced, reachable and does not raise the energy of the best coarse path through it.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import motion_align as ma

from conftest import ASSIMP_BVH, DATA, SALSA

#: The paper's keyframe figure (Table 1): the mean to beat.
PAPER_KEYFRAMES_PERCENT = 4.57
#: keyframes' mean over these clips: 0.50 % measured; worst clip 1.2 % against 9.05 % unaligned.
KEYFRAMES_MEAN_PERCENT = 0.75
KEYFRAMES_VS_IDENTITY = 0.2  # worst clip's keyframes / identity: 0.133 measured
#: The paper's three events against the matched extrema on the CMU 131 take (0.097 measured).
MATCHED_VS_THREE = 0.15
#: keyframes' symmetry gap, L1 % of align(b, a) against align(a, b)'s inverse (0.0004 measured).
KEYFRAMES_SYMMETRY_PERCENT = 0.01
#: The bound on the anchored DP's error against the plain DP's, per clip: 1.00 measured (the
#: checked anchors only bound the corridor, and a corridor that bends the path is dropped).
ANCHORED_VS_DP = 1.25

WALKS = ["cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh"]
CMU_131 = ["cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh"]
PIECES = 4  # CMU 01_03 (4,511 frames: jumps, turns, walks) cut into four clips


def clips() -> dict[str, ma.Motion]:
    out = {n: ma.load_bvh(DATA / n) for n in WALKS + CMU_131 + [n for pair in SALSA for n in pair]}
    long_clip = ASSIMP_BVH / "01_03.bvh"
    if long_clip.exists():
        m = ma.load_bvh(long_clip)
        size = m.frames // PIECES
        for p in range(PIECES):
            out[f"01_03[{p}]"] = m.with_positions(m.positions[p * size : (p + 1) * size])
    return out


def protocol(motion: ma.Motion, **options) -> tuple[float, int]:
    """Mean L1 error and total cells of align() under the consistency protocol; `identity=True`
    scores the identity warp instead."""
    identity = options.pop("identity", False)
    errors, cells = [], 0
    for n, k in enumerate(ma.core.consistency.consistency_frames(7, (50, 185))):
        reference = motion.resampled(k)
        psi = ma.random_warp(k, k, strength=0.5, seed=n)
        if identity:
            warp = ma.Warp.identity(k)
        else:
            warp = ma.align(reference, ma.reparameterize(reference, psi), **options)
            cells += warp.result.cells
        errors.append(ma.l1_error(warp, psi.inverse()))
    return float(np.mean(errors)), cells


@pytest.fixture(scope="module")
def measured() -> dict[str, dict[str, tuple[float, int]]]:
    out = {}
    for name, motion in clips().items():
        out[name] = {
            "identity": protocol(motion, identity=True),
            "keyframes": protocol(motion, method="keyframes"),
            "dp": protocol(motion),
            "anchored": protocol(motion, anchored=True),
        }
    return out


def test_the_clips_are_there(measured):
    assert len(measured) >= 6
    if ASSIMP_BVH.exists():
        assert len(measured) == 8 + PIECES


def test_keyframes_beat_no_alignment_on_every_clip_and_the_paper_on_average(measured):
    for name, m in measured.items():
        assert m["keyframes"][0] < KEYFRAMES_VS_IDENTITY * m["identity"][0], name
    mean = np.mean([m["keyframes"][0] for m in measured.values()])
    assert mean < KEYFRAMES_MEAN_PERCENT < PAPER_KEYFRAMES_PERCENT


def test_the_anchored_dp_costs_little_accuracy_and_visits_fewer_cells(measured):
    for name, m in measured.items():
        assert m["anchored"][0] <= ANCHORED_VS_DP * m["dp"][0], name
        assert m["anchored"][1] < m["dp"][1], name


def test_the_papers_three_events_pair_the_wrong_cycles():
    """The measurement behind the default: on a long walk the paper's three events, paired in
    order, are far worse than the matched extrema."""
    walk = ma.load_bvh(DATA / "cmu_131_02_start_walk_stop.bvh")
    three, _ = protocol(walk, method="keyframes", keyframe_events="three")
    matched, _ = protocol(walk, method="keyframes")
    assert matched < MATCHED_VS_THREE * three


def shifted_arm(frames: int = 150) -> tuple[ma.Motion, ma.Motion, ma.Warp, list[str]]:
    """A warped copy of a CMU 131 take whose left arm moves a sixth of the clip late: the arm's
    elevation events disagree with the other 30 joints."""
    reference = ma.load_bvh(DATA / "cmu_131_01_start_walk_stop.bvh").resampled(frames)
    psi = ma.random_warp(frames, frames, strength=0.5, seed=3)
    target = ma.reparameterize(reference, psi)
    arm = [n for n in reference.joint_names if n.startswith(("LeftShoulder", "LeftElbow",
                                                             "LeftWrist", "lhand", "LFingers",
                                                             "LThumb"))]  # fmt: skip
    positions = target.positions.copy()
    shift = frames // 6
    for name in arm:
        j = target.index(name)
        positions[:, j] = np.roll(positions[:, j], shift, axis=0)
        positions[:shift, j] = positions[shift, j]
    return reference, target.with_positions(positions), psi.inverse(), arm


@pytest.mark.parametrize("method", ["srvt_r3", "gram"])
def test_anchors_the_whole_motion_disagrees_with_are_refused(method):
    reference, target, truth, arm = shifted_arm()
    plain = ma.align(reference, target, method=method)
    anchored = ma.align(reference, target, method=method, anchored=True, keyframe_joints=arm)
    energy = [d for d in anchored.result.dropped_anchors if d.reason == "energy"]
    assert energy and all(d.energy_rise > 0.005 for d in energy)
    assert ma.l1_error(anchored, truth) <= ANCHORED_VS_DP * ma.l1_error(plain, truth)
    # Forced through them (the paper's anchored DP), it is several times worse (35-38x measured).
    forced = ma.align(reference, target, method=method, anchored=True, keyframe_joints=arm,
                      anchor_checks=False)  # fmt: skip
    assert ma.l1_error(forced, truth) > 2 * ma.l1_error(plain, truth)


def test_anchors_whose_corridor_bends_the_path_are_dropped_and_the_dp_runs_again():
    """Without the energy check the wrong anchors are kept, the DP's path runs along the
    corridor's edge near them, and they go: the second safety net."""
    reference, target, truth, arm = shifted_arm()
    plain = ma.align(reference, target)
    w = ma.align(reference, target, anchored=True, keyframe_joints=arm,
                 anchor_energy_rise=float("inf"))  # fmt: skip
    assert "corridor" in {d.reason for d in w.result.dropped_anchors}
    assert ma.l1_error(w, truth) <= ANCHORED_VS_DP * ma.l1_error(plain, truth)


def test_user_anchors_are_kept_as_given():
    reference, target, _, _ = shifted_arm()
    wrong = [(40.0, 20.0), (100.0, 60.0)]
    w = ma.align(reference, target, anchors=wrong, tolerance=0.0)
    assert w.result.keyframes == tuple(tuple(a) for a in wrong)
    assert w.result.dropped_anchors == ()
    assert w.samples[40] == pytest.approx(20.0) and w.samples[100] == pytest.approx(60.0)


def test_the_warp_says_which_anchors_were_used_and_why_others_were_not():
    walk = ma.load_bvh(DATA / "cmu_07_01_walk.bvh").resampled(150)
    target = ma.reparameterize(walk, ma.random_warp(150, 150, strength=0.5, seed=4))
    w = ma.align(walk, target, anchored=True)
    used, dropped = w.result.keyframes, w.result.dropped_anchors
    assert used and dropped
    assert len(w.result.keyframe_confidence) == len(used)
    assert all(c >= ma.DEFAULT_OPTIONS["anchor_confidence"] for c in w.result.keyframe_confidence)
    spacing = ma.DEFAULT_OPTIONS["anchor_spacing"] * 149
    assert all(b[0] - a[0] >= spacing for a, b in itertools.pairwise(used))
    assert {d.reason for d in dropped} <= {
        "weak",
        "crowded",
        "unreachable",
        "energy",
        "corridor",
    }
    for d in dropped:
        assert 0 <= d.reference_frame <= 149 and 0 <= d.target_frame <= 149
        assert 0 < d.confidence <= 1


def test_keyframes_are_the_same_whichever_motion_is_the_reference():
    a = ma.load_bvh(DATA / "cmu_131_01_start_walk_stop.bvh")
    b = ma.load_bvh(DATA / "cmu_131_02_start_walk_stop.bvh")
    forward = ma.align(a, b, method="keyframes")
    backward = ma.align(b, a, method="keyframes")
    assert forward.result.keyframe_joints == backward.result.keyframe_joints
    assert ma.l1_error(backward, forward.inverse()) < KEYFRAMES_SYMMETRY_PERCENT
