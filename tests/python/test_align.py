"""align(): reflexivity, consistency, monotonicity, and clear errors for bad input."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma

REFLEXIVITY_PERCENT = 0.01  # align(R, R) is the identity within 0.01 % (0.000 measured)
COMBINES = ("stacked", "median", "mean")


def assert_valid_warp(w: ma.Warp, ref_frames: int, tgt_frames: int) -> None:
    s = w.samples
    assert s.shape == (ref_frames,) and s.dtype == np.float64
    assert np.all(np.isfinite(s))
    assert s[0] == 0.0 and s[-1] == tgt_frames - 1
    assert np.all(np.diff(s) > 0)


def test_warps_are_strictly_increasing_on_random_input():
    rng = np.random.default_rng(1234)
    for _ in range(30):
        k1, k2 = rng.integers(3, 60, size=2)
        if max(k1, k2) - 1 > 7 * (min(k1, k2) - 1):  # no path in the 7-neighbourhood
            continue
        joints = int(rng.integers(1, 5))
        a = ma.Motion(rng.normal(size=(k1, joints, 3)))
        b = ma.Motion(rng.normal(size=(k2, joints, 3)))
        for combine in COMBINES:
            w = ma.align(a, b, combine=combine)
            assert_valid_warp(w, k1, k2)
            assert np.isfinite(w.energy) and w.energy >= 0


def test_result_carries_energy_and_info(karate):
    target = ma.reparameterize(karate, ma.random_warp(100, karate.frames, seed=2))
    w = ma.align(karate, target)
    assert w.energy > 0
    assert w.result.method == "srvt_r3" and w.result.combine == "stacked"
    assert list(w.result.joints) == karate.joint_names
    assert w.result.cells > 0 and w.result.seconds > 0
    inv = w.inverse()
    assert (inv.reference_frames, inv.target_frames) == (100, karate.frames)


def test_joints_subset_by_name(karate):
    names = ["RightArm", "RightForearm", "RightHand"]
    w = ma.align(karate, karate, joints=names)
    assert list(w.result.joints) == names


def test_joint_order_is_matched_by_name(karate):
    order = list(reversed(karate.joint_names))
    shuffled = karate.select(order)
    w = ma.align(karate, shuffled)
    assert ma.l1_error(w, ma.Warp.identity(karate.frames)) <= REFLEXIVITY_PERCENT


# ---- bad input: ValueError naming the problem, never a crash or a NaN warp ---------------------


def test_nan_and_inf_positions(karate):
    p = karate.positions.copy()
    p[5, 2, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite position"):
        ma.Motion(p, karate.joint_names)
    p[5, 2, 1] = np.inf
    with pytest.raises(ValueError, match="non-finite position.*frame 5, joint 2"):
        ma.Motion(p, karate.joint_names)


def test_fewer_than_three_frames(karate):
    short = ma.Motion(karate.positions[:2], karate.joint_names)
    with pytest.raises(ValueError, match="at least 3 frames"):
        ma.align(karate, short)
    with pytest.raises(ValueError, match="at least 3 frames"):
        ma.align(short, karate)


def test_zero_joints():
    with pytest.raises(ValueError, match="zero joints"):
        ma.Motion(np.zeros((10, 0, 3)))


def test_wrong_shapes():
    with pytest.raises(ValueError, match=r"shape \(K, N, 3\)"):
        ma.Motion(np.zeros((10, 4)))
    with pytest.raises(ValueError, match=r"shape \(K, N, 3\)"):
        ma.Motion(np.zeros((10, 4, 2)))
    with pytest.raises(ValueError, match="numbers"):
        ma.Motion([["a", "b", "c"]])
    with pytest.raises(ValueError, match="joint names"):
        ma.Motion(np.zeros((10, 2, 3)), ["a"])
    with pytest.raises(ValueError, match="duplicate joint name 'a'"):
        ma.Motion(np.zeros((10, 2, 3)), ["a", "a"])
    with pytest.raises(ValueError, match="fps"):
        ma.Motion(np.zeros((10, 2, 3)), fps=0)


def test_mismatched_joint_counts(karate):
    fewer = ma.Motion(karate.positions[:, :5], [f"x{j}" for j in range(5)])
    with pytest.raises(ValueError, match="21 joints and target 5.*joints="):
        ma.align(karate, fewer, match="names")
    # Other names: the canonical mapping is tried, and says what it found on each side.
    with pytest.raises(ValueError, match="only 0 body joints.*target: none.*reference_map"):
        ma.align(karate, fewer)


@pytest.mark.parametrize(
    "options",
    [{}, {"method": "gram"}, {"method": "keyframes"}, {"anchored": True}, {"combine": "median"}],
)
def test_unnamed_motions_of_different_joint_counts_are_refused(options):
    rng = np.random.default_rng(5)
    five = ma.Motion(np.cumsum(rng.normal(size=(50, 5, 3)), axis=0))
    six = ma.Motion(np.cumsum(rng.normal(size=(60, 6, 3)), axis=0))
    assert not five.named and not six.named
    with pytest.raises(ValueError, match="5 joints and target 6.*joint counts differ.*names"):
        ma.align(five, six, **options)
    with pytest.raises(ValueError, match="joint counts differ.*names"):
        ma.align(five, six, joints=["joint0", "joint1"], **options)
    with pytest.raises(ValueError, match="5 and 6 joints.*joint_names"):
        ma.pose_distance(five, ma.Motion(six.positions[:50]))
    # As many joints: joint by joint, by index, as before; names may pick some of them.
    same = ma.Motion(six.positions[:, :5])
    used = ma.align(five, same, **options).result
    assert used.target_joints == used.reference_joints
    assert all(name in same.joint_names for name in used.target_joints)
    picked = ma.align(five, same, joints=["joint1", "joint3"])
    assert picked.result.joints == ("joint1", "joint3")


def test_unknown_joint_names(karate):
    with pytest.raises(ValueError, match="unknown joint name.*'Tail'"):
        ma.align(karate, karate, joints=["Hips", "Tail"])
    with pytest.raises(ValueError, match="listed twice"):
        ma.align(karate, karate, joints=["Hips", "Hips"])
    with pytest.raises(ValueError, match="not one string"):
        ma.align(karate, karate, joints="Hips")


def test_unknown_method_and_options(karate):
    with pytest.raises(
        ValueError,
        match="unknown method 'dtw'; valid methods: keyframes, srvt_r3, gram, moving_frames, "
        "srvt_s2",
    ):
        ma.align(karate, karate, method="dtw")
    with pytest.raises(ValueError, match="unknown option.*bogus.*valid options"):
        ma.align(karate, karate, bogus=1)
    with pytest.raises(ValueError, match="unknown combine"):
        ma.align(karate, karate, combine="average")
    with pytest.raises(ValueError, match="neighbourhood"):
        ma.align(karate, karate, neighbourhood=0)
    with pytest.raises(ValueError, match=r"neighbourhood must be in \[1, 16\], got 17"):
        ma.align(karate, karate, neighbourhood=17)
    with pytest.raises(ValueError, match="neighbourhood must be an integer"):
        ma.align(karate, karate, neighbourhood=2.5)
    with pytest.raises(ValueError, match="Motion"):
        ma.align(karate.positions, karate)


def test_motionless_motions_are_refused(karate):
    still = ma.Motion(np.repeat(karate.positions[:1], 50, axis=0), karate.joint_names)
    with pytest.raises(ValueError, match="target: no joint moves"):
        ma.align(karate, still)
    with pytest.raises(ValueError, match="reference: no joint moves"):
        ma.align(still, karate, method="keyframes")
    # One joint that moves is enough.
    positions = still.positions.copy()
    positions[:, 3, 2] += np.sin(np.linspace(0, 3, 50))
    moving = ma.Motion(positions, karate.joint_names)
    assert_valid_warp(ma.align(moving, moving), 50, 50)


def test_frame_counts_beyond_the_neighbourhood(karate):
    long = karate.resampled(100)
    short = karate.resampled(10)
    with pytest.raises(ValueError, match="no path"):
        ma.align(long, short, neighbourhood=3)
