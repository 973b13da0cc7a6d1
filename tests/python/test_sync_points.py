"""Sync points (align's ``anchors``): hard points pinned within half a frame, soft ones within
their tolerance, refused points named; on the salsa two-performer protocol (bench/sync_points.py,
the protocol of test_performers) two and four points at the true correspondences settle most
of the timing, and the same points 3 frames off as soft points stay close."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import motion_align as ma

from conftest import DATA, NEEDS_EZC3D, ROOT

sys.path.insert(0, str(ROOT / "bench"))
import sync_points as bench  # bench/sync_points.py: one protocol for the bench and here

#: The issue's bounds on the protocol (performers="different", mean L1 % over the segments);
#: measured 1.19 with two exact points, 0.74 with four (2.24 without, 1.33 / 1.05 with the
#: points as constraints only).
TWO_POINTS_PERCENT, FOUR_POINTS_PERCENT = 1.2, 0.8
#: The points 3 frames off as soft points of tolerance 3 against the exact ones: measured
#: 1.00x (two points) and 1.18x (four).
OFF_RATIO = 1.25
HARD_FRAMES = 0.5  # a hard point: the nearest target frame
ROUNDING = 1e-9


@pytest.fixture(scope="module")
def protocol_cases():
    return bench.cases(0.0, (0, 1, 2))


@pytest.fixture(scope="module")
def free_errors(protocol_cases):
    return bench.measure(protocol_cases, 0, 0.0, True)[0]


@pytest.mark.parametrize(("count", "bound"), [(2, TWO_POINTS_PERCENT), (4, FOUR_POINTS_PERCENT)])
def test_sync_points_settle_the_timing_of_two_performers(protocol_cases, free_errors, count, bound):
    exact, _ = bench.measure(protocol_cases, count, 0.0, True)
    assert exact.mean() <= bound, exact
    assert np.all(exact <= free_errors + ROUNDING), (exact, free_errors)
    off, _ = bench.measure(protocol_cases, count, bench.OFF_FRAMES, True)
    assert off.mean() <= OFF_RATIO * exact.mean(), (off.mean(), exact.mean())


@pytest.fixture(scope="module")
def pair():
    lead = ma.load_bvh(DATA / "cmu_salsa_60_02_lead.bvh")
    follow = ma.load_bvh(DATA / "cmu_salsa_61_02_follow.bvh")
    return (
        lead.with_positions(lead.positions[:600]).resampled(300),
        follow.with_positions(follow.positions[:600]).resampled(280),
    )


@pytest.mark.parametrize("performers", ["same", "different"])
def test_points_are_passed_within_their_tolerance(pair, performers):
    reference, target = pair
    rng = np.random.default_rng(5)
    problem = ma.prepare(reference, target, performers=performers)
    for _ in range(12):
        truth = ma.random_warp(
            reference.frames, target.frames, strength=0.5, seed=int(rng.integers(1 << 30))
        )
        count = int(rng.integers(1, 5))
        rows = np.sort(rng.choice(np.arange(20, reference.frames - 20), count, replace=False))
        points = []
        for row in rows:
            tolerance = float(rng.choice([0.0, 0.0, 2.0, 4.0]))
            shift = rng.uniform(-tolerance, tolerance) if tolerance else 0.0
            points.append((int(row), float(truth.samples[row]) + shift, tolerance))
        warp = problem.solve(anchors=points)
        for row, tgt, tolerance in points:
            allowed = HARD_FRAMES if tolerance == 0 else tolerance
            assert abs(warp.samples[row] - tgt) <= allowed + ROUNDING, (row, tgt, tolerance)


def test_a_soft_point_the_free_warp_meets_does_not_bend_it(pair):
    reference, target = pair
    free = ma.align(reference, target)
    row = 100
    near = float(free.samples[row]) + 2.0
    soft = ma.align(reference, target, anchors=[(row, near, 3.0)])
    assert np.allclose(soft.samples, free.samples)
    hard = ma.align(reference, target, anchors=[(row, near)])
    assert abs(hard.samples[row] - near) <= HARD_FRAMES


def test_the_default_tolerance_does_not_loosen_a_sync_point(pair):
    # The case: (100, 121) came out at 96 with the keyframe corridor's tolerance.
    reference, target = pair
    warp = ma.align(reference, target, anchors=[(100, 121)], tolerance=0.1)
    assert abs(warp.samples[100] - 121) <= HARD_FRAMES


@pytest.mark.parametrize(
    ("anchors", "named"),
    [
        (
            [(200, 121), (100, 130)],
            "sync point 1 (reference frame 100, target frame 130) is out of order",
        ),
        (
            [(100, 121), (101, 200)],
            "sync point 1 (reference frame 101, target frame 200) cannot be reached",
        ),
        ([(100, 121, -1)], "sync point 0 (100, 121, -1)"),
        ([(0, 5)], "sync point 0 (reference frame 0, target frame 5) must lie strictly inside"),
        ([(100,)], "sync point 0 (100,)"),
        ("100:121", "sync point 0"),
    ],
)
def test_refused_points_are_named(pair, anchors, named):
    reference, target = pair
    with pytest.raises(ValueError, match=named.replace("(", r"\(").replace(")", r"\)")):
        ma.align(reference, target, anchors=anchors)


def test_the_evidence_says_what_it_weighed(pair):
    reference, target = pair
    warp = ma.align(reference, target, performers="different", anchors=[(100, 110), (200, 190)])
    weights = warp.sync_weights
    assert len(weights) == 5 and abs(sum(weights.values()) - 1) < 1e-9
    assert ma.align(reference, target, performers="different").sync_weights is None
    assert ma.align(reference, target, anchors=[(100, 110), (200, 190)]).sync_weights is None


@NEEDS_EZC3D
def test_the_evidence_takes_marker_data():
    # C3D markers (no body frame for some configurations on some takes): whatever cannot be
    # prepared is left out, the points still hold.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = ma.load_c3d(DATA / "c3d" / "c3dorg_sample00_mac_walk1.c3d")
        b = ma.load_c3d(DATA / "c3d" / "c3dorg_sample03_gait_pig.c3d")
    points = [(50, 40), (100, 75)]
    warp = ma.align(a, b, performers="different", anchors=points)
    assert warp.sync_weights and abs(sum(warp.sync_weights.values()) - 1) < 1e-9
    for ref, tgt in points:
        assert abs(warp.samples[ref] - tgt) <= HARD_FRAMES
