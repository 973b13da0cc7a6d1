"""Warps from Python: algebra, errors, JSON."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma

EXACT = 1e-12
INTERPOLATION_PERCENT = 5e-3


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


def test_inverse_and_compose():
    w = ma.random_warp(300, 200, strength=0.7, seed=3)
    inv = w.inverse()
    assert (inv.reference_frames, inv.target_frames) == (200, 300)
    assert np.allclose(w(inv.samples), np.arange(200), atol=1e-9)
    assert ma.l1_error(inv.compose(w), ma.Warp.identity(300)) < INTERPOLATION_PERCENT
    with pytest.raises(ValueError, match="compose"):
        w.compose(w)


def test_l1_error_is_exact():
    eta = ma.Warp([0.0, 1.5, 2.0], 3)
    assert ma.l1_error(ma.Warp.identity(3), eta) == pytest.approx(12.5, abs=EXACT)
    assert ma.l1_error(ma.Warp.linear(5, 9), ma.Warp.linear(17, 3)) == pytest.approx(0, abs=EXACT)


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


def test_reparameterize_then_inverse_restores(karate):
    psi = ma.random_warp(150, karate.frames, strength=0.5, seed=1)
    played = ma.reparameterize(karate, psi)
    assert played.frames == 150
    # Playing back through the inverse recovers the motion up to linear interpolation.
    back = ma.reparameterize(played, psi.inverse())
    span = np.ptp(karate.positions.reshape(-1, 3), axis=0).max()
    assert np.abs(back.positions - karate.positions).mean() < 0.01 * span
    with pytest.raises(ValueError, match="warp targets"):
        ma.reparameterize(karate, ma.Warp.identity(10))


def test_json_round_trip(tmp_path):
    w = ma.random_warp(50, 70, seed=2)
    w.energy = 1.5
    w.info["method"] = "srvt_r3"
    path = tmp_path / "w.json"
    w.save(path)
    back = ma.Warp.load(path)
    assert np.array_equal(back.samples, w.samples)
    assert back.target_frames == 70 and back.energy == 1.5 and back.info["method"] == "srvt_r3"
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="not a motion_align.warp"):
        ma.Warp.load(tmp_path / "bad.json")
