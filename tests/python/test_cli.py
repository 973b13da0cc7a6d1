"""The command line: align, check, demo, help and errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import motion_align as ma

from conftest import DATA, NEEDS_MATPLOTLIB, ROOT


def run(*args: str, cwd=None) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"))
    return subprocess.run(
        [sys.executable, "-m", "motion_align", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=600,
    )


def test_help():
    r = run("--help")
    assert r.returncode == 0
    for word in ("align", "check", "demo"):
        assert word in r.stdout
    r = run("align", "--help")
    assert "--warp-out" in r.stdout and "--bvh-out" in r.stdout and "--method" in r.stdout


def test_align_writes_warp_and_bvh(tmp_path):
    warp_path = tmp_path / "w.json"
    bvh_path = tmp_path / "sub" / "aligned.bvh"
    r = run(
        "align",
        str(DATA / "karate_right_arm_1.bvh"),
        str(DATA / "karate_right_arm_2.bvh"),
        "--warp-out",
        str(warp_path),
        "--bvh-out",
        str(bvh_path),
    )
    assert r.returncode == 0, r.stderr
    what, summary = r.stdout.splitlines()[:2]
    assert "238 frames" in what and "202 frames" in what
    assert "energy" in summary and "ms" in summary and "DP cells" in summary
    # The summary printed is the result's own (the headless tool and the panel show it too).
    assert summary == ma.Warp.load(warp_path).result.summary()
    data = json.loads(warp_path.read_text())
    assert data["format"] == "motion_align.warp"
    assert data["reference_frames"] == 202 and data["target_frames"] == 238
    assert len(data["samples"]) == 202
    assert ma.load_bvh(bvh_path).frames == 202


def test_align_with_joints_and_combine(tmp_path):
    r = run(
        "align",
        str(DATA / "karate_right_arm_1.bvh"),
        str(DATA / "karate_right_arm_2.bvh"),
        "--joints",
        "RightArm,RightForearm,RightHand",
        "--combine",
        "median",
    )
    assert r.returncode == 0, r.stderr
    assert "srvt_r3/median over 3 joints" in r.stdout


def test_check_prints_the_table():
    r = run("check", str(DATA / "karate_right_arm_1.bvh"), "--runs", "3", "--frames", "60:90")
    assert r.returncode == 0, r.stderr
    assert "| run | frames |" in r.stdout
    assert r.stdout.count("\n| ") >= 4


def test_errors_are_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT x\n")
    r = run("align", str(bad), str(DATA / "karate_right_arm_1.bvh"))
    assert r.returncode == 2
    assert "bad.bvh:2: unexpected end of file" in r.stderr and "Traceback" not in r.stderr
    r = run(
        "align", str(DATA / "karate_right_arm_1.bvh"), str(DATA / "cmu_07_01_walk.bvh"),
        "--match", "names",
    )  # fmt: skip
    assert r.returncode == 2 and "joints" in r.stderr
    r = run("align", str(DATA / "karate_right_arm_1.bvh"), str(bad), "--map", str(bad))
    assert r.returncode == 2 and "not JSON" in r.stderr
    r = run("align", "x.bvh", "y.bvh", "--method", "nope")
    assert r.returncode == 2 and "invalid choice" in r.stderr
    r = run("check", str(DATA / "karate_right_arm_1.bvh"), "--frames", "fifty")
    assert r.returncode == 2 and "LO:HI" in r.stderr


@NEEDS_MATPLOTLIB
def test_demo(tmp_path):
    r = run("demo", "--data", str(DATA), "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    names = sorted(os.listdir(tmp_path / "out"))
    assert names == [
        "cmu_131_aligned.bvh",
        "cmu_131_warp.json",
        "karate_aligned.bvh",
        "karate_warp.json",
        "report",
    ]
    report = sorted(os.listdir(tmp_path / "out" / "report"))
    assert report == ["correspondence.png", "elevation.png", "energy.png", "table.md"]
    assert "| SRVT in R³ |" in r.stdout


def test_map_and_align_across_rigs(tmp_path):
    """`map` shows and writes the mapping; align takes it back with --map."""
    out = tmp_path / "map.json"
    ref, tgt = DATA / "karate_right_arm_1.bvh", DATA / "cmu_07_01_walk.bvh"
    r = run("map", str(ref), str(tgt), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "forearm.L    LeftForeArm  (name)" in r.stdout
    data = json.loads(out.read_text())
    assert data["target"]["joints"]["upper_arm.R"] == "RightArm"
    data["target"]["joints"]["spine"] = "LowerBack"
    out.write_text(json.dumps(data))
    warp_out, bvh_out = tmp_path / "w.json", tmp_path / "aligned.bvh"
    r = run(
        "align", str(ref), str(tgt), "--map", str(out), "--warp-out", str(warp_out),
        "--bvh-out", str(bvh_out),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    retimed = ma.load_bvh(bvh_out)  # the target's own skeleton on the reference's timeline
    assert retimed.joint_names == ma.load_bvh(tgt).joint_names
    assert retimed.frames == ma.load_bvh(ref).frames
    assert "canonical joints (different skeletons)" in r.stdout
    info = json.loads(warp_out.read_text())["result"]
    assert info["target_map"]["joints"]["spine"] == "LowerBack"
    assert info["target_map"]["sources"]["spine"] == "override"


def test_find_prints_the_segments_and_align_frees_the_ends(tmp_path):
    r = run("find", str(DATA / "karate_right_arm_1.bvh"), str(DATA / "karate_right_arm_2.bvh"))
    assert r.returncode == 0, r.stderr
    assert "found 1 segment(s) of karate_right_arm_2.bvh (238 frames)" in r.stdout
    assert "| rank | first frame | last frame |" in r.stdout
    bvh_path = tmp_path / "partial.bvh"
    r = run(
        "align", str(DATA / "karate_right_arm_1.bvh"), str(DATA / "karate_right_arm_2.bvh"),
        "--ends", "free", "--bvh-out", str(bvh_path),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "free ends: reference frames 0-201 matched target frames" in r.stdout
    assert ma.load_bvh(bvh_path).frames == 202
    r = run(
        "find",
        str(DATA / "karate_right_arm_1.bvh"),
        str(DATA / "karate_right_arm_2.bvh"),
        "-k",
        "0",
    )
    assert r.returncode == 2 and "k must be an integer >= 1" in r.stderr


def test_align_takes_sync_points_from_flags_and_a_file(tmp_path):
    ref, tgt = str(DATA / "karate_right_arm_1.bvh"), str(DATA / "karate_right_arm_2.bvh")
    points = tmp_path / "points.json"
    points.write_text(json.dumps({"anchors": [{"reference": 60, "target": 75},
                                              [140, 170, 2]]}))  # fmt: skip
    for flags in (
        ["--anchor", "60:75", "--anchor", "140:170:2"],
        ["--anchors", "60:75,140:170:2"],
        ["--anchors", str(points)],
    ):
        out = tmp_path / "w.json"
        r = run("align", ref, tgt, "--warp-out", str(out), *flags)
        assert r.returncode == 0, r.stderr
        samples = json.loads(out.read_text())["samples"]
        assert abs(samples[60] - 75) <= 0.5 and abs(samples[140] - 170) <= 2 + 1e-9, flags
    r = run("align", ref, tgt, "--anchor", "60")
    assert r.returncode == 2 and "sync point 0 '60'" in r.stderr, r.stderr
    r = run("align", ref, tgt, "--anchors", "140:170,60:75")
    assert r.returncode != 0 and "out of order" in r.stderr, r.stderr
