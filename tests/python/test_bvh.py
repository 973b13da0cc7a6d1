"""BVH reading and writing from Python: samples, malformed files, the retimed output."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import motion_align as ma

from conftest import DATA, ROOT, SAMPLES

GOOD = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 2 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 0 1
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.04
0 0 0 0 0 0 0 0 0
1 2 3 90 0 0 90 0 0
2 2 3 90 0 0 45 0 0
"""


@pytest.mark.parametrize("name", SAMPLES)
def test_samples_load(samples, name):
    m = samples[name]
    assert m.positions.dtype == np.float64 and m.positions.ndim == 3
    assert m.positions.shape == (m.frames, len(m.joint_names), 3)
    assert np.all(np.isfinite(m.positions))
    assert any(n.endswith("_end") for n in m.joint_names)
    # Z is up: the skeleton is taller than it is deep in every sample.
    extent = np.ptp(m.positions[0], axis=0)
    assert extent[2] == extent.max()


def test_sample_frame_counts(samples):
    expected = {
        "cmu_131_01_start_walk_stop.bvh": (994, 120.0),
        "cmu_131_02_start_walk_stop.bvh": (1247, 120.0),
        "karate_right_arm_1.bvh": (202, 100.0),
        "karate_right_arm_2.bvh": (238, 100.0),
    }
    for name, (frames, fps) in expected.items():
        assert samples[name].frames == frames
        assert samples[name].fps == pytest.approx(fps, rel=1e-4)


def test_hand_computed_positions(tmp_path):
    path = tmp_path / "two.bvh"
    path.write_text(GOOD)
    m = ma.load_bvh(path)
    assert m.joint_names == ["Hips", "Chest", "Chest_end"]
    assert m.fps == pytest.approx(25.0)
    np.testing.assert_allclose(m.positions[1], [[1, -3, 2], [-1, -3, 2], [0, -3, 2]], atol=1e-9)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty file"),
        ("   \n\n", "empty file"),
        ("HIERARCHY\nROOT Hips\n{\n", ":3: unexpected end of file"),
        (GOOD.replace("OFFSET 0 2 0", "OFFSET 0 two 0"), ":8: expected a number, got 'two'"),
        (GOOD.replace("1 2 3 90 0 0 90 0 0", "1 2 3 90 0 0 90 0"), ":20: frame 1 has 8 values"),
        (GOOD.replace("2 2 3 90 0 0 45 0 0\n", ""), "truncated: 3 frames declared, 2 found"),
        (GOOD.replace("CHANNELS 3", "CHANNELS 2"), ":9: CHANNELS declares 2 channels"),
        (GOOD.replace("Frame Time: 0.04", "Frame Time: -1"), "frame time must be positive"),
        (GOOD.replace("HIERARCHY", "HIERARCHIE"), ":1: expected HIERARCHY"),
        (
            GOOD.replace("Xrotation Yrotation Zrotation", "Xrotation Yrotation Qrotation"),
            "unknown channel 'Qrotation'",
        ),
        (GOOD.replace("1 2 3 90", "1 2 3 nan"), "non-finite number"),
        ("\x00\x01\x02binary", ":1: expected HIERARCHY"),
    ],
)
def test_malformed_files(tmp_path, text, message):
    path = tmp_path / "bad.bvh"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        ma.load_bvh(path)


def test_frame_lines_past_the_declared_count_are_read(tmp_path):
    """As Blender's importer reads them: real files (Debian's assimp-testmodels Boxing_Toes.bvh)
    declare one frame fewer than they hold."""
    path = tmp_path / "extra.bvh"
    path.write_text(GOOD.replace("Frames: 3", "Frames: 2"))
    assert ma.load_bvh(path).frames == 3


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="cannot open"):
        ma.load_bvh(tmp_path / "nope.bvh")


def test_retimed_bvh_plays_on_the_reference_timeline(tmp_path, samples):
    ref = samples["karate_right_arm_1.bvh"]
    tgt = ma.load_bvh(DATA / "karate_right_arm_2.bvh")
    w = ma.align(ref, tgt)
    out = tmp_path / "aligned.bvh"
    ma.save_retimed_bvh(tgt, w, out, frame_time=1.0 / ref.fps)
    back = ma.load_bvh(out)
    assert back.frames == ref.frames
    assert back.fps == pytest.approx(ref.fps, rel=1e-6)
    assert back.joint_names == tgt.joint_names
    # Positions of the written file match the target reparameterised by the warp (forward
    # kinematics of slerped rotations vs linear interpolation of positions: close, not equal).
    expected = ma.reparameterize(tgt, w).positions
    height = np.ptp(tgt.positions[..., 2])
    assert np.abs(back.positions - expected).max() < 0.02 * height
    # Identity retiming reproduces the target's own positions to the written precision.
    same = tmp_path / "same.bvh"
    ma.save_retimed_bvh(tgt, ma.Warp.identity(tgt.frames), same)
    np.testing.assert_allclose(ma.load_bvh(same).positions, tgt.positions, atol=1e-3)


def test_retime_needs_a_bvh_motion(karate):
    with pytest.raises(ValueError, match="load_bvh"):
        ma.save_retimed_bvh(karate, ma.Warp.identity(karate.frames), "x.bvh")


def _chain(depth: int) -> str:
    """A BVH with a chain of `depth` joints and one frame."""
    lines = [
        "HIERARCHY",
        "ROOT j0",
        "{",
        "OFFSET 0 0 0",
        "CHANNELS 3 Zrotation Xrotation Yrotation",
    ]
    for d in range(1, depth):
        lines += [f"JOINT j{d}", "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    lines += ["}"] * depth
    lines += ["MOTION", "Frames: 1", "Frame Time: 0.1", " ".join(["0"] * (3 * depth))]
    return "\n".join(lines) + "\n"


def test_deep_hierarchies(tmp_path):
    path = tmp_path / "deep.bvh"
    path.write_text(_chain(500))
    assert ma.load_bvh(path).joints == 500
    path.write_text(_chain(1100))
    with pytest.raises(ValueError, match="deeper than 1000"):
        ma.load_bvh(path)


PEAK_MEMORY_SLACK_MB = 20  # a file that declares 10^12 frames against one that declares 3


def _peak_memory_mb(path) -> tuple[float, list[str]]:
    """Peak resident memory of a fresh Python that loads `path` (ValueError caught)."""
    code = (
        "import resource, sys\n"
        "import motion_align as ma\n"
        "try:\n    ma.load_bvh(sys.argv[1])\nexcept ValueError as e:\n    print(e)\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "addon")}
    out = subprocess.run(
        [sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True, env=env
    ).stdout.splitlines()
    return float(out[-1]), out[:-1]


def test_huge_declared_frame_count_allocates_nothing(tmp_path):
    small, huge = tmp_path / "small.bvh", tmp_path / "huge.bvh"
    small.write_text(GOOD)
    huge.write_text(GOOD.replace("Frames: 3", "Frames: 999999999999"))
    base, _ = _peak_memory_mb(small)
    peak, messages = _peak_memory_mb(huge)
    assert messages and "truncated: 999999999999 frames declared, 3 found" in messages[0]
    assert peak - base < PEAK_MEMORY_SLACK_MB, (base, peak)


def test_crlf_tabs_and_non_ascii_names(tmp_path):
    text = GOOD.replace("Chest", "Brustkörper_胸").replace("  ", "\t").replace("\n", "\r\n")
    path = tmp_path / "crlf.bvh"
    path.write_bytes(text.encode("utf-8"))
    m = ma.load_bvh(path)
    assert m.joint_names == ["Hips", "Brustkörper_胸", "Brustkörper_胸_end"]
    np.testing.assert_allclose(m.positions[1], [[1, -3, 2], [-1, -3, 2], [0, -3, 2]], atol=1e-9)
