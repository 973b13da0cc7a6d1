"""The paper's procedures: reflexivity, consistency against the paper, symmetry, anchors."""

from __future__ import annotations

import numpy as np
import pytest

import motion_align as ma
from motion_align.experiments.report import PAPER

from conftest import PAIRS, SAMPLES
from test_align import REFLEXIVITY_PERCENT, assert_valid_warp

DP_METHODS = ("srvt_r3", "gram", "moving_frames", "srvt_s2")
VARIANTS = [("keyframes", False)] + [(m, a) for m in DP_METHODS for a in (False, True)]
#: align(T, R) against align(R, T)^-1 on the real take pairs: 0.0015 % measured (keyframes on
#: the two walkers), 0.000 for every DP method without anchors: the DP is symmetric.
SYMMETRY_GAP_PERCENT = 0.0023
#: With keyframe anchors the checks decide per direction (the corridor is a band of target frames
#: per reference frame, not the same band transposed): measured 0.00 on the walks and karate,
#: on the CMU 131 pair (body frame) 0.062 gram, 0.709 srvt_s2, 9.47 moving frames, whose anchor
#: sets differ by one kept anchor between the directions.
ANCHORED_SYMMETRY_GAP_PERCENT = {"keyframes": 0.0023, "srvt_r3": 0.0023, "gram": 0.093,
                                 "srvt_s2": 1.06, "moving_frames": 14.0}  # fmt: skip
#: The consistency protocol's mean L1 error % over the six samples, measured (DP; anchored the
#: same or lower), with a fifth more as the margin; the paper's figures are 4 to 80 times higher.
CONSISTENCY_MEASURED = {
    "keyframes": 0.450,
    "srvt_r3": 0.143,
    "gram": 0.197,
    "moving_frames": 0.663,  # anchored 0.567
    "srvt_s2": 0.148,
}
CONSISTENCY_MARGIN = 1.2
#: anchored DP never worse than DP by more than this (L1 points; measured: equal, moving frames
#: 0.096 better).
ANCHOR_SLACK_POINTS = 0.05
#: Anchored DP's cells over the plain DP's, protocol total: 0.59-0.60 measured with the default
#: stiffness (the corridor check's DPs without it, then one with it), 0.31 moving frames (none).
ANCHORED_CELLS_FRACTION = 0.75


@pytest.mark.parametrize("name", SAMPLES)
@pytest.mark.parametrize(
    ("method", "anchored", "combine"),
    [*((m, a, "stacked") for m, a in VARIANTS), ("srvt_r3", False, "median"),
     ("srvt_r3", False, "mean")],
)  # fmt: skip
def test_reflexivity(samples, name, method, anchored, combine):
    m = samples[name]
    w = ma.align(m, m, method=method, anchored=anchored, combine=combine)
    assert_valid_warp(w, m.frames, m.frames)
    assert ma.l1_error(w, ma.Warp.identity(m.frames)) <= REFLEXIVITY_PERCENT


@pytest.mark.parametrize(("method", "anchored"), VARIANTS)
def test_random_inputs_give_valid_warps(method, anchored):
    rng = np.random.default_rng(99)
    for _ in range(10):
        k1, k2 = (int(v) for v in rng.integers(8, 60, size=2))
        if max(k1, k2) - 1 > 7 * (min(k1, k2) - 1):
            continue
        names = ["LeftHip", "LeftKnee", "Chest", "RightShoulder", "RightElbow", "RightHand"]
        a = ma.Motion(np.cumsum(rng.normal(size=(k1, 6, 3)), axis=0), names)
        b = ma.Motion(np.cumsum(rng.normal(size=(k2, 6, 3)), axis=0), names)
        w = ma.align(a, b, method=method, anchored=anchored)
        assert_valid_warp(w, k1, k2)
        assert np.isfinite(w.energy)


@pytest.fixture(scope="module")
def consistency(samples):
    """Consistency protocol for every method, DP and anchored, over every sample."""
    out = {}
    for method, anchored in VARIANTS:
        results = [ma.consistency_check(samples[n], method, anchored=anchored) for n in SAMPLES]
        out[method, anchored] = results
    return out


@pytest.mark.parametrize(("method", "anchored"), VARIANTS)
def test_consistency_holds_what_was_measured(consistency, method, anchored):
    results = consistency[method, anchored]
    assert all([r.frames for r in res.runs] == [50, 72, 95, 118, 140, 162, 185] for res in results)
    mean = float(np.mean([e for r in results for e in r.errors]))
    assert mean <= CONSISTENCY_MARGIN * CONSISTENCY_MEASURED[method]
    paper_dp, _, paper_anchored, _ = PAPER[method]
    assert mean < paper_anchored if anchored else mean < paper_dp


@pytest.mark.parametrize("method", DP_METHODS)
def test_anchored_is_as_accurate_and_visits_fewer_cells(consistency, method):
    dp, anchored = consistency[method, False], consistency[method, True]
    mean_dp = np.mean([e for r in dp for e in r.errors])
    mean_anchored = np.mean([e for r in anchored for e in r.errors])
    assert mean_anchored <= mean_dp + ANCHOR_SLACK_POINTS
    total_dp = total_anchored = 0
    for r_dp, r_an in zip(dp, anchored, strict=True):
        for a, b in zip(r_dp.runs, r_an.runs, strict=True):
            total_dp += a.warp.result.cells
            total_anchored += b.warp.result.cells
            # Without a kept anchor it is the plain DP and its check; with stiffness the corridor
            # check and the final DP are two DPs in the corridor.
            if b.warp.result.keyframes and not b.warp.result.slope_penalty:
                assert b.warp.result.cells < a.warp.result.cells
    assert total_anchored < ANCHORED_CELLS_FRACTION * total_dp


@pytest.mark.parametrize(("ref", "tgt"), PAIRS)
@pytest.mark.parametrize(("method", "anchored"), VARIANTS)
def test_symmetry_on_real_pairs(samples, ref, tgt, method, anchored):
    r, t = samples[ref], samples[tgt]
    forward = ma.align(r, t, method=method, anchored=anchored)
    backward = ma.align(t, r, method=method, anchored=anchored)
    limit = ANCHORED_SYMMETRY_GAP_PERCENT[method] if anchored else SYMMETRY_GAP_PERCENT
    assert ma.l1_error(backward, forward.inverse()) < limit


def test_explicit_anchors_are_passed_exactly(karate):
    target = ma.reparameterize(karate, ma.random_warp(110, karate.frames, seed=8))
    anchors = [(30, 20), (80, 75)]
    w = ma.align(karate, target, anchors=anchors, tolerance=0.0)
    for i, j in anchors:
        assert w.samples[i] == pytest.approx(j)
    assert w.result.anchored and w.result.keyframes == ((30.0, 20.0), (80.0, 75.0))
    loose = ma.align(karate, target, anchors=anchors, tolerance=0.05)
    for i, j in anchors:
        assert abs(loose.samples[i] - j) <= 0.05 * (target.frames - 1) + 1


def test_tolerance_zero_splits_into_sub_grids(karate):
    target = ma.reparameterize(karate, ma.random_warp(110, karate.frames, seed=8))
    full = ma.align(karate, target)
    split = ma.align(karate, target, anchored=True, tolerance=0.0)
    assert split.result.cells < full.result.cells / 2
    assert_valid_warp(split, karate.frames, target.frames)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"anchors": [(200, 5)]}, "strictly inside the grid"),
        ({"anchors": [(50, 40), (40, 60)]}, "out of order"),
        ({"anchors": [(1, 2, 3, 4)]}, r"sync point 0 \(1, 2, 3, 4\): expected"),
        ({"anchors": [(np.nan, 3)]}, "must be finite"),
        ({"anchored": True, "tolerance": 1.5}, r"tolerance must be in \[0, 1\]"),
        ({"anchored": True, "tolerance": -0.1}, r"tolerance must be in \[0, 1\]"),
        ({"anchored": True, "keyframe_joints": ["Nope"]}, "unknown joint name.*'Nope'"),
        ({"keyframe_events": "some"}, "keyframe_events"),
        ({"keyframe_swing": 0.0}, "keyframe_swing"),
        ({"anchors": [(30, 20)], "tolerance": "wide"}, "tolerance must be a number"),
        ({"anchored": True, "anchor_confidence": 1.5}, r"anchor_confidence must be in \[0, 1\]"),
        ({"anchored": True, "anchor_spacing": -0.1}, r"anchor_spacing must be in \[0, 1\]"),
        ({"anchored": True, "anchor_energy_rise": np.nan}, "anchor_energy_rise must be >= 0"),
        ({"anchored": True, "anchor_checks": "yes"}, None),
    ],
)
def test_bad_anchor_options(karate, options, message):
    method = (
        "keyframes" if "keyframe_events" in options or "keyframe_swing" in options else ("srvt_r3")
    )
    if message is None:  # a truthy value passes for a boolean, as in the rest of the API
        ma.align(karate, karate, method=method, **options)
        return
    with pytest.raises(ValueError, match=message):
        ma.align(karate, karate, method=method, **options)


def test_keyframes_report_their_joints(samples):
    m = samples["karate_right_arm_1.bvh"]
    w = ma.align(m, samples["karate_right_arm_2.bvh"], method="keyframes")
    assert w.result.keyframe_joints[0].startswith("Right")
    assert 1 <= len(w.result.keyframes) <= 3
    extrema = ma.align(m, m.resampled(150), method="keyframes", keyframe_events="extrema")
    assert_valid_warp(extrema, m.frames, 150)


def test_gram_uses_the_paper_joint_set(samples):
    w = ma.align(samples["cmu_07_01_walk.bvh"], samples["cmu_08_02_walk.bvh"], method="gram")
    assert list(w.result.joints) == [
        "LeftUpLeg",
        "LeftLeg",
        "LeftFoot",
        "RightUpLeg",
        "RightLeg",
        "RightFoot",
        "LowerBack",
        "Spine1",
        "RightHand",
        "RightFingerBase",
    ]


def test_energy_field(karate):
    target = ma.reparameterize(karate, ma.random_warp(100, karate.frames, seed=1))
    w = ma.align(karate, target, keep_energy_field=True, anchored=True)
    field = w.energy_field
    assert field.shape == (karate.frames, 100)
    inside = np.isfinite(field)
    assert inside.sum() < field.size  # cells outside the corridor are masked
    # The field holds each cell's best energy with its slope penalty: the last cell's is the
    # energy and the warp's regularization.
    end = w.energy + w.result.regularization
    assert field[0, 0] == 0 and field[-1, -1] == pytest.approx(end, rel=1e-9, abs=1e-9)
    assert np.all(field[inside] >= 0)
    assert ma.align(karate, target).energy_field is None


@pytest.mark.parametrize("method,anchored", [*VARIANTS, ("ctw", False)])
def test_every_instruction_set_gives_the_same_warp(samples, method, anchored):
    """The DP kernel's inner loop runs on AVX-512, AVX2 or x86-64's baseline, the widest this CPU
    has (dp_instruction_set()); each one this CPU runs gives the same warp and energy bit for bit,
    on every method, on a real pair (the karate takes, whose 238 target frames are no multiple of
    any vector width)."""
    from motion_align import _native

    ref, tgt = samples["karate_right_arm_1.bvh"], samples["karate_right_arm_2.bvh"]
    chosen = _native.dp_instruction_set()
    assert chosen in ("avx512", "avx2", "default")
    runs = {}
    try:
        for isa in ("default", "avx2", "avx512"):
            try:
                _native.set_dp_instruction_set(isa)
            except ValueError as error:
                assert isa in str(error)  # this CPU does not run it, and the error says which
                continue
            warp = ma.align(ref, tgt, method=method, anchored=anchored)
            runs[isa] = (warp.samples.tobytes(), warp.result.energy)
    finally:
        _native.set_dp_instruction_set("")
    assert _native.dp_instruction_set() == chosen
    assert "default" in runs and len(set(runs.values())) == 1, sorted(runs)


def test_an_unknown_instruction_set_is_refused():
    from motion_align import _native

    with pytest.raises(ValueError, match="sse9"):
        _native.set_dp_instruction_set("sse9")
