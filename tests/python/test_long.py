"""Long clips: coarse-to-fine DP, the memory guard, and batches of clips."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma

from conftest import DATA
from test_cli import run

#: coarse-to-fine against the full DP, L1 points (measured: srvt_r3 0.0, gram 0.0024 — 0.03 of
#: a frame over 1247 — with the mismatch estimated on 77,000 cells; 0.00084 on 250,000, whose
#: smaller mismatch made the slope penalty 11 times weaker).
COARSE_GAP_POINTS = 0.0035


@pytest.fixture(scope="module")
def long_pair(samples):
    """The 1247-frame CMU take and a seeded reparameterisation of it."""
    ref = samples["cmu_131_02_start_walk_stop.bvh"]
    psi = ma.random_warp(ref.frames, ref.frames, strength=0.5, seed=5)
    return ref, ma.reparameterize(ref, psi), psi


@pytest.mark.parametrize("method", ["srvt_r3", "gram"])
def test_coarse_to_fine_matches_the_full_dp(long_pair, method):
    ref, tgt, psi = long_pair
    full = ma.align(ref, tgt, method=method, coarse_to_fine="off")
    coarse = ma.align(ref, tgt, method=method, coarse_to_fine="on")
    assert coarse.result.coarse_levels >= 1 and full.result.coarse_levels == 0
    truth = psi.inverse()
    assert abs(ma.l1_error(coarse, truth) - ma.l1_error(full, truth)) <= COARSE_GAP_POINTS
    assert ma.l1_error(coarse, full) <= COARSE_GAP_POINTS
    assert np.all(np.diff(coarse.samples) > 0)


def test_auto_switches_above_the_threshold(long_pair):
    ref, tgt, _ = long_pair
    assert ma.align(ref, tgt).result.coarse_levels == 0  # 1247^2 < 4M cells
    w = ma.align(ref, tgt, coarse_to_fine_cells=500_000)
    assert w.result.coarse_levels >= 1


def test_memory_guard_refuses_with_a_pointer_to_coarse_to_fine(long_pair):
    ref, tgt, _ = long_pair
    with pytest.raises(ValueError, match=r"needs about \d+ MB.*coarse_to_fine"):
        ma.align(ref, tgt, coarse_to_fine="off", max_memory_mb=1)
    # "auto" picks what fits: coarse-to-fine, recursively, until every level is under the limit.
    assert ma.align(ref, tgt, max_memory_mb=1).result.coarse_levels >= 2


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"coarse_to_fine": "maybe"}, "coarse_to_fine"),
        ({"band": 0}, "band"),
        ({"max_memory_mb": 0}, "max_memory_mb"),
        ({"coarse_to_fine_cells": 0}, "cells"),
    ],
)
def test_bad_long_clip_options(karate, options, message):
    with pytest.raises(ValueError, match=message):
        ma.align(karate, karate, **options)


def test_align_many_matches_align(samples):
    template = samples["karate_right_arm_1.bvh"]
    clips = [
        ma.reparameterize(template, ma.random_warp(n, template.frames, seed=n))
        for n in (150, 180, 210, 240)
    ]
    warps = ma.align_many(template, clips, runner=2)
    for clip, warp in zip(clips, warps, strict=True):
        assert np.array_equal(warp.samples, ma.align(template, clip).samples)
    bad = ma.Motion(np.random.default_rng(0).normal(size=(10, 2, 3)), ["a", "b"])
    with pytest.raises(ValueError, match="joints"):
        ma.align_many(template, [clips[0], bad])
    mixed = ma.align_many(template, [clips[0], bad], on_error="collect")
    assert isinstance(mixed[0], ma.Warp) and isinstance(mixed[1], ValueError)
    with pytest.raises(ValueError, match="runner"):
        ma.align_many(template, clips, runner=0)


def test_batch_command(tmp_path):
    r = run(
        "batch",
        str(DATA / "karate_right_arm_1.bvh"),
        str(DATA / "karate_right_arm_2.bvh"),
        str(DATA / "karate_right_arm_1.bvh"),
        "--out",
        str(tmp_path),
        "--workers",
        "2",
    )
    assert r.returncode == 0, r.stderr
    assert "aligned 2 of 2 clips" in r.stdout
    assert (tmp_path / "karate_right_arm_2_warp.json").exists()
    assert ma.load_bvh(tmp_path / "karate_right_arm_2_aligned.bvh").frames == 202
    r = run(
        "batch",
        str(DATA / "karate_right_arm_1.bvh"),
        str(DATA / "cmu_07_01_walk.bvh"),
        "--out",
        str(tmp_path / "x"),
        "--match",
        "names",
    )
    assert r.returncode == 1 and "joints" in r.stderr
