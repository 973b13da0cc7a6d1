"""Partial alignment: free ends recover a real clip embedded between unrelated real material
(24 seeded cases on three clips), find() locates clips cut from a long capture, and the options
are checked."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import motion_align as ma

from conftest import ASSIMP_BVH, DATA, ROOT

sys.path.insert(0, str(ROOT / "bench"))
import partial as protocol  # bench/partial.py: one protocol for the bench and here

END_PERCENT = 0.5  # each end of the embedded clip, % of its length (measured: 0.00; a frame: 0.7)
WARP_PERCENT = 0.17  # the warp on the matched part, L1 % (measured: 0.113 at worst)
FIND_PERCENT = 0.5  # find(): each end, % of the clip (measured: 0.0; a frame: 0.3-0.5)


@pytest.fixture(scope="module")
def cases():
    return protocol.cases()


def test_free_ends_recover_an_embedded_clip(cases):
    assert len(cases) >= 20 and len({c[0] for c in cases}) >= 3
    for name, reference, target, first, last, truth in cases:
        warp = ma.align(reference, target, ends="free")
        start_error, end_error, l1 = protocol.errors(warp, first, last, truth)
        assert start_error <= END_PERCENT and end_error <= END_PERCENT, (name, first, last)
        assert l1 <= WARP_PERCENT, name
        assert warp.result.ends == "free" and 0 <= warp.result.normalized_energy < 1


def test_pinned_ends_bend_the_warp_instead(cases):
    """The same cases with pinned ends (the paper's): the extra material is matched too."""
    worse = 0
    for _, reference, target, first, last, truth in cases:
        warp = ma.align(reference, target)
        assert warp.result.target_range == (0, target.frames - 1)
        worse += max(protocol.errors(warp, first, last, truth)[:2]) > END_PERCENT
    assert worse >= len(cases) // 2


def test_one_free_end_leaves_the_other_pinned(cases):
    _, reference, target, *_ = cases[1]
    warp = ma.align(reference, target, ends="free_start")
    assert warp.result.target_range[1] == target.frames - 1
    warp = ma.align(reference, target, ends="free_end")
    assert warp.result.target_range[0] == 0


def test_the_reference_may_leave_frames_unmatched(cases):
    """Swapped roles: the embedded clip as the reference, the clip as the target."""
    _, clip, embedding, first, last, _ = cases[2]
    warp = ma.align(embedding, clip, reference_ends="free")
    r0, r1 = warp.result.reference_range
    length = last - first + 1
    assert abs(r0 - first) <= END_PERCENT / 100 * length  # measured: 0
    assert abs(r1 - last) <= END_PERCENT / 100 * length
    assert warp.reference_frames == r1 - r0 + 1
    assert warp.result.target_range == (0, clip.frames - 1)


def test_find_locates_clips_in_a_long_capture():
    lead = [ma.load_bvh(DATA / f) for f in ("cmu_salsa_60_02_lead.bvh", "cmu_salsa_60_03_lead.bvh")]
    capture = lead[0].with_positions(np.concatenate([m.positions for m in lead]))
    for seed, (start, frames) in enumerate(((150, 240), (1500, 200), (2600, 300))):
        clip = capture.with_positions(capture.positions[start : start + frames])
        reference = ma.random_warp(round(0.9 * frames), frames, strength=0.5, seed=seed).apply(clip)
        segments = ma.find(reference, capture, k=2)
        best = segments[0]
        assert abs(best.start - start) <= FIND_PERCENT / 100 * frames
        assert abs(best.end - (start + frames - 1)) <= FIND_PERCENT / 100 * frames
        assert best.energy <= segments[-1].energy
        assert len(segments) == 2 and (segments[1].end < best.start or segments[1].start > best.end)


def test_find_with_stiffness_keeps_the_takes_own_speed():
    """With free ends the stiffness' even speed is the motions' own rate: the linear warp over
    the whole take (22 target frames per reference frame here) made find() match 1,198 frames
    of CMU 01_03 for a 200-frame clip (measured before the fix: 664 % / 1163 % off; after: 0.0 /
    0.5)."""
    path = ASSIMP_BVH / "01_03.bvh"
    if not path.exists():
        pytest.skip("assimp-testmodels is not installed")
    capture = ma.load_bvh(path)
    for start, frames in ((300, 200), (2000, 150)):
        clip = capture.with_positions(capture.positions[start : start + frames])
        reference = ma.random_warp(round(0.9 * frames), frames, strength=0.5, seed=start).apply(
            clip
        )
        best = ma.find(reference, capture, k=1)[0]
        assert abs(best.start - start) <= FIND_PERCENT / 100 * frames, (start, best)
        assert abs(best.end - (start + frames - 1)) <= FIND_PERCENT / 100 * frames, (start, best)
        assert best.warp.result.slope_penalty > 0  # the stiffness was on


#: Free ends with every DP method on the 24 cases: the worst end error and warp L1 (% of the
#: clip), measured (start / end / L1): srvt_r3, srvt_s2, ctw and combine median 0.00 / 0.00 /
#: 0.11; the different-performers preset 0.00 / 0.64 / 0.16; gram 0.64 / 0.58 / 0.26; moving
#: frames 3.07 / 9.77 / 1.59 (its features are the noisiest); 0.64 is one frame of the clip.
#: Limits: 1.5x the measured, at least 0.5 points.
FREE_ENDS_WORST = {
    "srvt_r3": (0.5, 0.5, 0.17),
    "srvt_s2": (0.5, 0.5, 0.17),
    "ctw": (0.5, 0.5, 0.17),
    "different": (0.5, 0.96, 0.24),
    "gram": (0.96, 0.87, 0.39),
    "moving_frames": (4.6, 14.7, 2.4),
}


@pytest.mark.parametrize(("method", "options"), [
    *((m, {}) for m in FREE_ENDS_WORST if m != "different"), ("srvt_r3", {"combine": "median"}),
    ("ctw", {"performers": "different"}),
])  # fmt: skip
def test_free_ends_for_every_dp_method(cases, method, options):
    limits = FREE_ENDS_WORST[options.get("performers", method)]
    worst = np.zeros(3)
    for _name, reference, target, first, last, truth in cases:
        warp = ma.align(reference, target, method=method, ends="free", **options)
        worst = np.maximum(worst, protocol.errors(warp, first, last, truth))
    assert np.all(worst <= limits), worst


def test_the_keyframe_method_extends_its_keyframes_with_free_ends(cases):
    """Keyframes have no DP: with free ends the warp through the keyframes is extended at their
    mean rate, a coarse guess (measured on the cases: ends 19 % / 33 % off on average)."""
    _, reference, target, *_ = cases[0]
    warp = ma.align(reference, target, method="keyframes", ends="free")
    t0, t1 = warp.result.target_range
    assert 0 <= t0 < t1 <= target.frames - 1 and warp.target_frames == t1 - t0 + 1


def test_partial_options_are_checked(cases):
    _, reference, target, *_ = cases[0]
    with pytest.raises(ValueError, match="do not go with anchors"):
        ma.align(reference, target, ends="free", anchored=True)
    with pytest.raises(ValueError, match="unknown ends 'open'"):
        ma.align(reference, target, ends="open")
    with pytest.raises(ValueError, match="k must be an integer"):
        ma.find(reference, target, k=0)
    with pytest.raises(ValueError, match="frees the take's ends itself"):
        ma.find(reference, target, ends="free")
