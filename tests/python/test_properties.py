"""Property tests (hypothesis, derandomised: the same examples every run) on random smooth warps
and random motions."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import motion_align as ma
from motion_align import testing

PROPERTY = settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
INTERPOLATION_PERCENT = 0.5  # warps resampled on their own frames: up to 0.33 % measured over
# 600 seeded warps of strength 0.5-1 at 400 frames (0.05 held only for the examples drawn so far)
CONSISTENCY_PERCENT = 0.95  # recovering a known warp of a random smooth motion (0.654 measured)
#: Reparameterised and back on a dense warp: the largest change, a share of the motion's span
#: (0.0034 measured over the examples drawn).
ROUND_TRIP_SHARE = 0.005

frames = st.integers(min_value=12, max_value=90)
seeds = st.integers(min_value=0, max_value=2**32 - 1)
strengths = st.floats(min_value=0.0, max_value=1.0)


def smooth_motion(k: int, joints: int, seed: int) -> ma.Motion:
    """A random smooth motion: each coordinate a random trigonometric series in time."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, k)[:, None, None]
    out = np.zeros((k, joints, 3))
    for n in range(1, 4):
        a = rng.normal(size=(1, joints, 3)) / n
        b = rng.normal(size=(1, joints, 3)) / n
        out += a * np.cos(2 * np.pi * n * t) + b * np.sin(2 * np.pi * n * t)
    return ma.Motion(out)


def assert_valid(w: ma.Warp, k_ref: int, k_tgt: int) -> None:
    s = w.samples
    assert s.shape == (k_ref,) and np.all(np.isfinite(s))
    assert s[0] == 0 and s[-1] == k_tgt - 1 and np.all(np.diff(s) > 0)


@PROPERTY
@given(frames, frames, seeds, strengths)
def test_random_warps_are_valid_and_invert(k1, k2, seed, strength):
    w = ma.random_warp(k1, k2, strength=strength, seed=seed)
    assert_valid(w, k1, k2)
    inv = w.inverse()
    assert_valid(inv, k2, k1)
    assert np.allclose(w(inv.samples), np.arange(k2), atol=1e-9)
    fine = ma.random_warp(400, 400, strength=strength, seed=seed)
    assert ma.l1_error(fine.inverse().compose(fine), ma.Warp.identity(400)) < INTERPOLATION_PERCENT


@PROPERTY
@given(frames, frames, st.integers(1, 4), seeds)
def test_align_gives_valid_warps_on_random_motions(k1, k2, joints, seed):
    if max(k1, k2) - 1 > 7 * (min(k1, k2) - 1):
        return
    a = smooth_motion(k1, joints, seed)
    b = smooth_motion(k2, joints, seed + 1)
    assert_valid(ma.align(a, b), k1, k2)


@PROPERTY
@given(st.integers(40, 120), seeds, st.floats(0.0, 0.6))
def test_inverse_consistency(k, seed, strength):
    m = smooth_motion(k, 3, seed)
    psi = ma.random_warp(k, k, strength=strength, seed=seed)
    w = ma.align(m, ma.reparameterize(m, psi))
    assert ma.l1_error(w, psi.inverse()) <= CONSISTENCY_PERCENT


@PROPERTY
@given(st.integers(60, 120), seeds, strengths)
def test_reparameterize_then_inverse_restores(k, seed, strength):
    m = smooth_motion(k, 2, seed)
    psi = ma.random_warp(4 * k, k, strength=strength, seed=seed)  # dense: little interpolation
    back = ma.reparameterize(ma.reparameterize(m, psi), psi.inverse())
    span = np.ptp(m.positions)
    assert np.abs(back.positions - m.positions).max() <= ROUND_TRIP_SHARE * span


SKELETONS = ("cmu_07_01_walk.bvh", "cmu_131_01_start_walk_stop.bvh", "karate_right_arm_1.bvh")


@PROPERTY
@given(
    sample=st.sampled_from(SKELETONS),
    family=st.sampled_from(sorted(testing.NAMING_FAMILIES)),
    seed=seeds,
    degrees=st.floats(min_value=-180.0, max_value=180.0),
    anonymous=st.booleans(),
)
def test_mapping_survives_other_names_proportions_and_facing(
    samples, sample, family, seed, degrees, anonymous
):
    """A skeleton renamed into any family (or into meaningless names), its bones changed by up
    to +-20 %, turned and moved, maps its limbs to the same joints."""

    motion = samples[sample]
    original = ma.map_joints(motion)
    other = testing.other_rig(motion, family, seed=seed, degrees=degrees)
    if anonymous:
        other = ma.Motion(
            other.positions, [f"n{j}" for j in range(other.joints)], parents=other.parents
        )
    mapping = ma.map_joints(other)
    for canonical, joint in original.joints.items():
        if not canonical.endswith((".L", ".R")) or canonical not in mapping:
            continue
        assert mapping[canonical] == other.joint_names[motion.index(joint)], canonical
    limbs = [c for c in original.joints if c.endswith((".L", ".R"))]
    assert len([c for c in limbs if c in mapping]) >= len(limbs) - 2  # kinect: no clavicles
