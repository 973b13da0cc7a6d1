"""A warp as few Bezier keys (core/time_curve.py): within the tolerance with few keys on a real
pair, the curve read back as Blender evaluates it, edits that break it named."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma
from motion_align.core import time_curve

#: On the CMU 131 pair (994 reference frames): keys and largest distance, measured: 114 keys
#: (one per 8.7 frames) within the tolerance 0.25 (77 at stiffness 8, whose warp is smoother
#: but misses the takes' stop: the default halves it there).
TOLERANCE = 0.25
FRAMES_PER_KEY = 8


@pytest.fixture(scope="module")
def warp(samples):
    return ma.align(samples["cmu_131_01_start_walk_stop.bvh"],
                    samples["cmu_131_02_start_walk_stop.bvh"])  # fmt: skip


def test_few_keys_within_the_tolerance(warp):
    curve = time_curve.simplify(warp, TOLERANCE)
    assert curve.frames[0] == 0 and curve.frames[-1] == warp.reference_frames - 1
    assert len(curve.frames) * FRAMES_PER_KEY <= warp.reference_frames
    back = curve.warp()
    assert np.abs(back.samples - warp.samples).max() == pytest.approx(curve.max_error)
    assert curve.max_error <= TOLERANCE
    # Looser: fewer keys; a key limit stops the fit early and says how far it got.
    assert len(time_curve.simplify(warp, 1.0).frames) < len(curve.frames)
    capped = time_curve.simplify(warp, TOLERANCE, max_keys=5)
    assert len(capped.frames) == 5 and capped.max_error > TOLERANCE


def test_the_curve_never_runs_backwards(warp):
    curve = time_curve.simplify(warp, 2.0)
    fine = np.linspace(0, warp.reference_frames - 1, 20 * warp.reference_frames)
    values = ma._native.evaluate_time_curve(
        ma._native.time_curve_from_keys(curve.keys, curve.handle_left, curve.handle_right,
                                        warp.target_frames), fine)  # fmt: skip
    assert np.all(np.diff(values) >= -1e-9)


def test_an_edit_that_breaks_the_curve_is_named(warp):
    curve = time_curve.simplify(warp, TOLERANCE)
    keys, left, right = curve.keys.copy(), curve.handle_left.copy(), curve.handle_right.copy()
    i = len(keys) // 2
    for a in (keys, left, right):
        a[i, 1] -= 200.0  # dragged far below its neighbour
    with pytest.raises(ValueError, match="must always move forward, but at reference frame"):
        time_curve.warp_from_keys(keys, left, right, warp.target_frames)
    keys, left, right = curve.keys.copy(), curve.handle_left.copy(), curve.handle_right.copy()
    keys[-1, 1] -= 5.0
    with pytest.raises(ValueError, match="end at its last"):
        time_curve.warp_from_keys(keys, left, right, warp.target_frames)
    with pytest.raises(ValueError, match="tolerance must be"):
        time_curve.simplify(warp, 0.0)
    with pytest.raises(ValueError, match="max_keys"):
        time_curve.simplify(warp, TOLERANCE, max_keys=1)
    with pytest.raises(ValueError, match=r"\(K, 2\)"):
        time_curve.warp_from_keys(keys[:, :1], left, right, warp.target_frames)
