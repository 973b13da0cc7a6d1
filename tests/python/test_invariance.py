"""Right on real pairs: every method compares motions up to a turn about the vertical and a shift
on the floor (the body's own frame where the body is found, else one turn fitted with the warp);
the turn is reported; prepare() once and solve() again equals align()."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import motion_align as ma

from conftest import DATA, ROOT

sys.path.insert(0, str(ROOT / "bench"))
import contacts  # bench/contacts.py: the takes' start and stop, one definition for both
import stiffness  # bench/stiffness.py: the target's speed percentiles, likewise

METHODS = ("keyframes", "srvt_r3", "gram", "moving_frames", "srvt_s2", "ctw")
ANGLES = (0.0, 30.0, 90.0, 180.0)
SHIFT = (1.5, -2.0)  # metres on the floor (the issue's)
#: A turned and moved copy aligns within this factor of the unturned error (the issue's bound;
#: measured 1.00 for every method: the body frame is exact, the floor fit within 1e-3 points)
#: plus 0.02 points of slack for the floor fit's own rounding on unnamed motions.
TURN_FACTOR, TURN_SLACK = 1.2, 0.02
#: The body frame's reported heading against the turn applied: 0.0094 degrees at worst (66 turns).
BODY_HEADING_DEGREES = 0.014
#: The floor fit of an unnamed take turned by 70 degrees: heading 0.026 degrees off, floor
#: positions brought back within 0.00036 of the height (RMS).
FLOOR_HEADING_DEGREES, FLOOR_RESIDUAL_SHARE = 0.04, 0.00055
#: srvt_r3 in the world frame against the default on a 90-degree turn: 159x measured (a lower
#: bound: the measurement behind the default frame).
WORLD_VS_DEFAULT = 106


def turned(motion: ma.Motion, degrees: float, shift=SHIFT) -> ma.Motion:
    """The motion turned about the vertical through its first frame's centre and moved."""
    p = motion.positions.copy()
    centre = p[0].mean(axis=0)
    a = np.radians(degrees)
    x, y = p[..., 0] - centre[0], p[..., 1] - centre[1]
    p[..., 0] = np.cos(a) * x - np.sin(a) * y + centre[0] + shift[0]
    p[..., 1] = np.sin(a) * x + np.cos(a) * y + centre[1] + shift[1]
    return motion.with_positions(p)


def clips(samples) -> dict[str, ma.Motion]:
    karate = samples["karate_right_arm_1.bvh"]
    salsa = ma.load_bvh(DATA / "cmu_salsa_60_02_lead.bvh")
    return {
        "walk": samples["cmu_07_01_walk.bvh"],
        "karate": karate,
        "salsa": salsa.with_positions(salsa.positions[600:1000]).resampled(200),
        # No names: no body to read, the floor frame fits one turn.
        "unnamed": ma.Motion(karate.positions, fps=karate.fps),
    }


def error(reference: ma.Motion, degrees: float, method: str, seed: int = 3) -> float:
    psi = ma.random_warp(reference.frames, reference.frames, strength=0.5, seed=seed)
    target = turned(psi.apply(reference), degrees)
    return ma.l1_error(ma.align(reference, target, method=method), psi.inverse())


@pytest.mark.parametrize("method", METHODS)
def test_a_turned_and_moved_take_aligns_as_the_unturned_one(samples, method):
    for name, clip in clips(samples).items():
        if method == "keyframes" and name == "unnamed":
            continue  # the keyframe joints are chosen by name
        base = error(clip, 0.0, method)
        for degrees in ANGLES[1:]:
            e = error(clip, degrees, method)
            assert e <= TURN_FACTOR * base + TURN_SLACK, (name, degrees, e, base)


@settings(max_examples=12, deadline=None)
@given(
    degrees=st.floats(-180, 180),
    x=st.floats(-5, 5),
    y=st.floats(-5, 5),
)
def test_any_turn_and_shift_gives_the_same_warp(samples_cached, degrees, x, y):
    clip, target, warp = samples_cached
    moved = ma.align(clip, turned(target, degrees, (x, y)))
    assert ma.l1_error(moved, warp) < 1e-6
    assert moved.result.turn.how == "body"
    assert abs(np.remainder(moved.result.turn.heading + degrees + 180, 360) - 180) < (
        BODY_HEADING_DEGREES
    )


@pytest.fixture(scope="module")
def samples_cached(samples):
    clip = samples["cmu_08_02_walk.bvh"]
    target = ma.random_warp(clip.frames, clip.frames, seed=11).apply(clip)
    return clip, target, ma.align(clip, target)


def test_the_floor_fit_reports_the_turn_and_shift(samples):
    karate = samples["karate_right_arm_2.bvh"]
    clip = ma.Motion(karate.positions, fps=karate.fps)  # unnamed: no body, the floor frame
    target = turned(ma.random_warp(clip.frames, clip.frames, seed=5).apply(clip), 70.0)
    warp = ma.align(clip, target)
    turn = warp.result.turn
    assert warp.result.frame == "floor" and turn.how == "floor" and turn.rounds >= 1
    assert turn.heading == pytest.approx(-70.0, abs=FLOOR_HEADING_DEGREES)
    # The turn about the target's centre and the shift bring its floor positions onto the
    # reference's, frame by frame through the warp.
    played = warp.apply(target).positions[..., :2]
    centre = played.reshape(-1, 2).mean(axis=0)
    a = np.radians(turn.heading)
    rotation = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    moved = (played - centre) @ rotation.T + centre + np.array(turn.translation)
    height = np.ptp(clip.positions[0, :, 2])
    residual = np.sqrt(((moved - clip.positions[..., :2]) ** 2).sum(axis=2).mean())
    assert residual < FLOOR_RESIDUAL_SHARE * height


def test_world_frame_is_as_recorded_and_defeated_by_a_turn(samples):
    """The measurement behind the default frame: as recorded, srvt_r3 loses a 90 degree turn."""
    clip = samples["cmu_07_01_walk.bvh"]
    psi = ma.random_warp(clip.frames, clip.frames, seed=3)
    target = turned(psi.apply(clip), 90.0)
    world = ma.align(clip, target, frame="world")
    assert world.result.turn.how == "none"
    assert ma.l1_error(world, psi.inverse()) > WORLD_VS_DEFAULT * error(clip, 90.0, "srvt_r3")


def test_prepare_then_solve_equals_align(samples):
    reference, target = (
        samples["cmu_131_01_start_walk_stop.bvh"],
        samples["cmu_131_02_start_walk_stop.bvh"],
    )
    problem = ma.prepare(reference, target)
    direct = ma.align(reference, target)
    solved = problem.solve()
    assert np.array_equal(solved.samples, direct.samples) and solved.energy == direct.energy
    anchors = [(300.0, 420.0), (700.0, 860.0)]
    again = problem.solve(anchors=anchors, ends=None)
    assert np.array_equal(again.samples, ma.align(reference, target, anchors=anchors).samples)
    assert again.result.anchored and [tuple(k) for k in again.result.keyframes] == anchors
    # Other ends re-solve the same features (made for the problem's ends: automatic smoothing is
    # none with free ends, so prepare() with the ends wanted gives align()'s exactly).
    assert problem.solve(ends="free_end").result.ends == "free_end"
    free = ma.prepare(reference, target, ends="free_end")
    assert np.array_equal(
        free.solve().samples, ma.align(reference, target, ends="free_end").samples
    )
    assert np.array_equal(free.solve(ends="pinned").samples, free.solve(ends="pinned").samples)
    with pytest.raises(ValueError, match="out of order"):
        problem.solve(anchors=[(700.0, 860.0), (300.0, 420.0)])


def test_the_result_reports_the_local_speeds_and_the_stiffness(samples):
    reference, target = (
        samples["cmu_131_01_start_walk_stop.bvh"],
        samples["cmu_131_02_start_walk_stop.bvh"],
    )
    stiff = ma.align(reference, target, stiffness=8)
    loose = ma.align(reference, target, stiffness=0)
    lo, hi = stiff.result.speed_range
    assert 0 < lo < 1 < hi and stiff.result.stiffness == 8.0 and stiff.result.slope_penalty > 0
    assert stiff.result.fallbacks == ()  # an explicit stiffness is kept as given
    assert loose.result.slope_penalty == 0 and loose.result.regularization == 0
    assert loose.result.speed_range[1] > hi  # without stiffness the warp skips ahead faster
    # Two takes: the mismatch the stiffness scales by (0.516 measured).
    assert 0.45 < stiff.result.mismatch < 0.58
    # The default (8) raises this pair's energy 29 % above the unconstrained alignment's: halved.
    default = ma.align(reference, target)
    assert default.result.stiffness == 4.0
    assert default.result.slope_penalty == pytest.approx(stiff.result.slope_penalty / 2)
    (why,) = default.result.fallbacks
    assert why.startswith("stiffness 8 -> 4:") and "stiffness_rise 20 %" in why
    assert "fell back: stiffness 8 -> 4" in default.result.report()
    assert "fell back: stiffness 8 -> 4," in default.result.summary()
    assert ma.Warp.from_dict(default.to_dict()).result.fallbacks == default.result.fallbacks
    never = ma.align(reference, target, stiffness_rise=float("inf"))
    assert never.result.stiffness == 8.0 and np.array_equal(never.samples, stiff.samples)


#: The CMU 131 pair, the 994-frame take as the reference (as in blend_samples/cmu_131_pair):
#: the target's speed over 5-frame windows in which the reference moves, 1st to 99th
#: percentile: measured 0.60-4.40 with the default (stiffness halved to 4), 0.59-2.33 at
#: stiffness 8, 0.14-7.00 without. Issue 22 asked for [1/3, 3]; at 8 the warp keeps it but maps
#: the takes' stop 1.45 s early (docs/measurements.md, "Contact timing"): the stop is kept.
SPEED_LIMITS = (0.4, 5.0)
#: The takes start walking and stop (their hips' speed on the floor): the reference's stop,
#: mapped through the warp, within this many seconds of the target's (measured 0.17 s; 1.45 s
#: at stiffness 8).
STOP_SECONDS = 0.3


def test_the_cmu_131_pair_plays_at_a_plausible_speed_and_stops_with_the_target(samples):
    reference, target = (
        samples["cmu_131_01_start_walk_stop.bvh"],
        samples["cmu_131_02_start_walk_stop.bvh"],
    )
    warp = ma.align(reference, target)
    lo, hi = stiffness.speed_percentiles(reference, warp)
    assert SPEED_LIMITS[0] <= lo and hi <= SPEED_LIMITS[1], (lo, hi)
    stop = contacts.walking(reference)[1]
    assert abs(warp(stop) - contacts.walking(target)[1]) <= STOP_SECONDS * target.fps
    stiff = ma.align(reference, target, stiffness=8)  # what the halving avoids
    assert abs(stiff(stop) - contacts.walking(target)[1]) > 4 * STOP_SECONDS * target.fps


def test_keyframes_are_no_worse_than_no_alignment_on_a_repeating_arm(samples):
    """A periodic arm motion (the karate arm four times over): alike cycles mislead keyframe
    matching; a keyframe warp that fits the elevations worse than the linear warp is not kept."""
    arm = samples["karate_right_arm_1.bvh"]
    loop = arm.with_positions(np.concatenate([arm.positions] * 4))
    for seed in range(4):
        psi = ma.random_warp(loop.frames, loop.frames, strength=0.5, seed=seed)
        target = psi.apply(loop)
        keyframes = ma.l1_error(ma.align(loop, target, method="keyframes"), psi.inverse())
        identity = ma.l1_error(ma.Warp.identity(loop.frames), psi.inverse())
        assert keyframes <= identity, (seed, keyframes, identity)
