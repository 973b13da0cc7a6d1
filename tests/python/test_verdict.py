"""The verdict (core/verdict.py): good on the samples' take pairs, poor for a salsa against a walk,
none for a method whose share does not compare, and the same take flagged. Its thresholds come
from held-out captures (bench/verdict.py), not from these pairs."""

from __future__ import annotations

import pytest

import motion_align as ma
from motion_align.core.verdict import GOOD_NEXT

from conftest import DATA, PAIRS


@pytest.mark.parametrize(("ref", "tgt"), PAIRS)
def test_the_samples_take_pairs_are_good(samples, ref, tgt):
    v = ma.verdict(ma.align(samples[ref], samples[tgt]))
    assert v.level == "good" and v.advice == GOOD_NEXT and 0.01 < v.share < 0.7, v
    assert "good:" in v.text and "as close as two takes of one action come" in v.text


def test_a_salsa_against_a_walk_is_poor(samples):
    salsa = ma.load_bvh(DATA / "cmu_salsa_60_02_lead.bvh")
    v = ma.verdict(ma.align(salsa, samples["cmu_07_01_walk.bvh"]))
    assert v.level == "poor" and "may not show the same action" in v.text
    assert "unexplained" not in v.text and "difference" in v.text
    assert any("performers" in a for a in v.advice) and any("free ends" in a for a in v.advice)
    free = ma.verdict(ma.align(salsa, samples["cmu_07_01_walk.bvh"], ends="free"))
    assert free.level == "poor" and any("find()" in a for a in free.advice)


def test_the_same_take_and_unjudged_methods(samples):
    walk = samples["cmu_07_01_walk.bvh"]
    same = ma.verdict(ma.align(walk, walk))
    assert same.level == "good" and "the same motion" in same.text and same.advice
    assert ma.verdict(ma.align(walk, walk, method="moving_frames")).level == "none"
    with pytest.raises(ValueError, match="not made by align"):
        ma.verdict(ma.Warp.linear(10, 12))
