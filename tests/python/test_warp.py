"""Warps from Python: algebra, errors, JSON."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import motion_align as ma


def test_identity_and_linear():
    w = ma.Warp.identity(5)
    assert w.samples.dtype == np.float64 and w.samples.shape == (5,)
    assert np.array_equal(w.samples, np.arange(5.0))
    lin = ma.Warp.linear(3, 9)
    assert lin.target_frames == 9 and lin(1.0) == pytest.approx(4.0)


@pytest.mark.parametrize(
    ("samples", "frames", "message"),
    [
        ([0.0, 2.0, 1.0, 3.0], 4, "strictly increasing"),
        ([0.5, 1.0, 3.0], 4, "first sample"),
        ([0.0, 1.0, 2.0], 4, "last sample"),
        ([0.0, np.nan, 3.0], 4, "non-finite"),
        ([0.0], 4, "at least 2"),
    ],
)
def test_invalid_samples(samples, frames, message):
    with pytest.raises(ValueError, match=message):
        ma.Warp(samples, frames)


def test_inverse_and_compose_keep_the_frame_counts():
    # Their exactness is the core's (tests/cpp/test_warp.cpp); here, what Python sees.
    w = ma.random_warp(300, 200, strength=0.7, seed=3)
    inv = w.inverse()
    assert (inv.reference_frames, inv.target_frames) == (200, 300)
    assert isinstance(inv.compose(w), ma.Warp) and inv.compose(w).reference_frames == 300
    with pytest.raises(ValueError, match="compose"):
        w.compose(w)


def test_vectorised_evaluation_checks_its_range():
    w = ma.random_warp(30, 40, seed=1)
    assert np.allclose(w(np.arange(30.0)), w.samples)
    with pytest.raises(ValueError, match=r"reference frames must lie in \[0, 29\]"):
        w(np.array([0.0, 30.0]))


def test_random_warp_is_seeded():
    a = ma.random_warp(100, seed=4)
    b = ma.random_warp(100, seed=4)
    c = ma.random_warp(100, seed=5)
    assert np.array_equal(a.samples, b.samples)
    assert not np.array_equal(a.samples, c.samples)
    with pytest.raises(ValueError, match="strength"):
        ma.random_warp(100, strength=-1)
    with pytest.raises(ValueError, match="seed"):
        ma.random_warp(100, seed=-1)


def test_reparameterize_keeps_the_motion_and_checks_the_warp(karate):
    # Its interpolation is the core's (tests/cpp/test_warp.cpp); here, what Python keeps.
    psi = ma.random_warp(150, karate.frames, strength=0.5, seed=1)
    played = ma.reparameterize(karate, psi)
    assert played.frames == 150 and played.joint_names == karate.joint_names
    assert played.parents == karate.parents and played.fps == karate.fps
    with pytest.raises(ValueError, match="warp targets"):
        ma.reparameterize(karate, ma.Warp.identity(10))


def test_json_round_trip(tmp_path, karate):
    w = ma.random_warp(50, 70, seed=2)
    w.energy = 1.5
    w.metadata["source"] = "a.bvh"
    path = tmp_path / "w.json"
    w.save(path)
    back = ma.Warp.load(path)
    assert np.array_equal(back.samples, w.samples)
    assert back.target_frames == 70 and back.energy == 1.5 and back.metadata["source"] == "a.bvh"
    assert back.result is None
    # An alignment's result comes back typed, equal field by field.
    aligned = ma.align(karate, ma.reparameterize(karate, ma.random_warp(90, karate.frames)))
    aligned.save(path)
    again = ma.Warp.load(path)
    assert again.result == aligned.result and again.result.turn.how == "body"
    assert again.result.target_range == (0, 89)
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.result.method = "gram"  # frozen
    # A file of the first format (a plain "info" dict) still reads.
    old = {"format": "motion_align.warp", "version": 1, "reference_frames": 3,
           "target_frames": 3, "energy": 0.5, "samples": [0, 1, 2],
           "info": {"method": "gram", "target_range": [0, 2], "source": "b.bvh"}}  # fmt: skip
    (tmp_path / "old.json").write_text(json.dumps(old))
    first = ma.Warp.load(tmp_path / "old.json")
    assert first.result.method == "gram" and first.result.target_range == (0, 2)
    assert first.metadata == {"source": "b.bvh"}
    with pytest.warns(DeprecationWarning, match="warp.result"):  # the old view, deprecated
        assert first.info["source"] == "b.bvh" and first.info["method"] == "gram"
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="not a motion_align.warp"):
        ma.Warp.load(tmp_path / "bad.json")
