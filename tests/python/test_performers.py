"""Two different performers: the salsa protocol (lead and follower captured together, so the true
warp between them is the identity) with performers="different" (CTW on the joints' heights,
mirror images tried); ctw on one performer no worse than srvt_r3; frame and mirror options;
their errors."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import motion_align as ma

from conftest import DATA, ROOT

sys.path.insert(0, str(ROOT / "bench"))
import performers as protocol  # bench/performers.py: one protocol for the bench and here

#: The salsa protocol (5-second segments, the follower retimed by strength-0.5 random warps):
#: measured mean 1.62 % (2.23 with stiffness 8 kept); the third segment of 60_02 repeats one
#: step and, under one of its warps, the stiff DP kept the steady step rate: 5.9 % against 6.5 %
#: for no alignment; its energy rose past stiffness_rise there, the stiffness is halved, and the
#: segment's error is 0.35 of no alignment's (the issue's goal: each under half).
SALSA_MEAN_PERCENT = 2.0
SALSA_IDENTITY_RATIO = 0.5  # each segment under half of no alignment's; measured 0.35 at worst
#: The whole takes, lead against follower (the true warp is the identity): mean and worst frames
#: off, measured 7.6 / 38 (60_02) and 5.0 / 19 (60_03); 41 / 186 and 6.6 / 40 without stiffness.
WHOLE_MEAN_FRAMES, WHOLE_WORST_FRAMES = 12.0, 48.0
SINGLE_SLACK = 1e-9  # ctw on one performer: no worse than srvt_r3 (its refinement finds it)


@pytest.fixture(scope="module")
def salsa_errors():
    cases = protocol.cases()
    identity, _ = protocol.evaluate(lambda r, t: ma.Warp.linear(r.frames, t.frames), cases)
    errors, _ = protocol.evaluate(lambda r, t: ma.align(r, t, performers="different"), cases)
    return errors, identity


def test_different_performers_are_aligned_on_the_salsa_protocol(salsa_errors):
    errors, identity = salsa_errors
    assert len(errors) == 6
    assert errors.mean() <= SALSA_MEAN_PERCENT
    assert np.all(errors <= SALSA_IDENTITY_RATIO * identity), errors / identity


@pytest.mark.parametrize(("lead", "follow"), protocol.PAIRS)
def test_whole_salsa_takes_are_in_sync(lead, follow):
    """Two people recorded together: the warp between their whole takes is the identity."""
    warp = ma.align(ma.load_bvh(DATA / lead), ma.load_bvh(DATA / follow), performers="different")
    off = np.abs(warp.samples - np.arange(warp.reference_frames))
    assert off.mean() <= WHOLE_MEAN_FRAMES and off.max() <= WHOLE_WORST_FRAMES, off.max()


def test_the_salsa_partner_is_found_mirrored():
    _, lead, follow = protocol.segments()[0]
    warp = ma.align(lead, follow, performers="different")
    assert warp.result.mirrored and warp.result.frame == "height"
    assert warp.result.method == "ctw" and warp.result.performers == "different"
    assert warp.result.ctw_rounds >= 1 and 0 < warp.result.ctw_correlations[0] <= 1


@pytest.mark.parametrize("name", ["karate_right_arm_1.bvh", "cmu_07_01_walk.bvh"])
def test_ctw_on_one_performer_is_no_worse_than_srvt_r3(name):
    motion = ma.load_bvh(DATA / name)
    srvt = ma.consistency_check(motion, method="srvt_r3", runs=4, frames=(50, 185), seed=0)
    ctw = ma.consistency_check(motion, method="ctw", runs=4, frames=(50, 185), seed=0)
    assert ctw.mean_error <= srvt.mean_error + SINGLE_SLACK


def test_height_frame_ignores_place_facing_and_mirror():
    _, lead, follow = protocol.segments()[1]
    p = follow.positions.copy()
    angle = 2.0
    c, s = np.cos(angle), np.sin(angle)
    turned = p.copy()
    turned[..., 0] = c * p[..., 0] - s * p[..., 1] + 3
    turned[..., 1] = s * p[..., 0] + c * p[..., 1]
    a = ma.align(lead, follow, frame="height", mirror=True)
    b = ma.align(lead, follow.with_positions(turned), frame="height", mirror=True)
    assert ma.l1_error(a, b) < 1e-9


def test_the_options_are_checked():
    lead = ma.load_bvh(DATA / "cmu_salsa_60_02_lead.bvh").resampled(80)
    with pytest.raises(ValueError, match="multiple of 3"):
        ma.align(lead, lead, method="ctw", ctw_dimensions=4)
    with pytest.raises(ValueError, match="unknown frame 'side'"):
        ma.align(lead, lead, frame="side")
    with pytest.raises(ValueError, match="performers must be one of same, different"):
        ma.align(lead, lead, performers="two")
    unnamed = ma.Motion(lead.positions)
    with pytest.raises(ValueError, match="mirror needs joint names"):
        ma.align(unnamed, unnamed, mirror=True)
    still = lead.with_positions(np.zeros_like(lead.positions))
    with pytest.raises(ValueError):
        ma.align(still, still, frame="body")
