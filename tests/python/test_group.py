"""Group-wise alignment (ma.align_group): copies of a take, each retimed by its own seeded warp
and given its own smoothed noise, are brought to one timing: their relative warps are
recovered as well as direct pairwise alignment recovers them, the warps' mean is the identity,
the template is closer to the noiseless take than any copy; relative warps are transitive; the
same group on a Dask LocalCluster as on threads; the command line writes the group."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

import motion_align as ma

from conftest import DATA, NEEDS_MATPLOTLIB, ROOT

sys.path.insert(0, str(ROOT / "bench"))
import group as protocol  # bench/group.py: one protocol for the bench and here

#: Relative warps against direct pairwise alignment's error on the same pairs (the issue's
#: bound); measured 0.82x (4.78 % against 5.85 %) on the walk, 8 copies of 300 frames.
RELATIVE_RATIO = 1.2
#: The warps' mean against the identity (%): the issue asks 1 %; exact by construction,
#: measured 5e-15.
MEAN_IDENTITY_PERCENT = 1e-9
#: The template's distance to the noiseless take against the nearest copy's: measured 0.59
#: (0.54 against 0.91).
TEMPLATE_RATIO = 0.75
TRANSITIVE = 1e-9  # target frames
ROUNDS = 10


@pytest.fixture(scope="module")
def walk_group():
    take, copies, truths = protocol.known_warps(DATA / "cmu_07_01_walk.bvh", count=8, seed=0)
    return take, copies, truths, ma.align_group(copies)


def test_known_warps_are_recovered(walk_group):
    take, copies, truths, group = walk_group
    grouped, direct = protocol.relative_errors(group, copies, truths)
    assert grouped <= RELATIVE_RATIO * direct, (grouped, direct)
    assert group.info["iterations"] <= ROUNDS and group.info["converged"]
    frames = group.template.frames
    mean = np.mean([w.samples / (w.target_frames - 1) for w in group.warps], axis=0)
    assert 100 * np.abs(mean - np.linspace(0, 1, frames)).max() <= MEAN_IDENTITY_PERCENT
    template = protocol.distance_to(take, group.template)
    assert template <= TEMPLATE_RATIO * min(protocol.distance_to(take, c) for c in copies)


def test_relative_warps_are_transitive(walk_group):
    *_, group = walk_group
    x = np.linspace(0, group.warps[0].target_frames - 1, 97)
    for i, j, k in ((0, 1, 2), (3, 5, 7), (6, 2, 4)):
        direct = group.frame_map(i, k, x)
        through = group.frame_map(j, k, group.frame_map(i, j, x))
        assert np.abs(direct - through).max() <= TRANSITIVE
    w = group.warp(0, 1)
    assert w.reference_frames == group.warps[0].target_frames
    assert w.target_frames == group.warps[1].target_frames


def test_a_cluster_gives_the_threads_result():
    pytest.importorskip("distributed")
    from distributed import Client, LocalCluster

    _, copies, _ = protocol.known_warps(DATA / "karate_right_arm_1.bvh", count=100, seed=3,
                                        frames=60)  # fmt: skip
    on_threads = ma.align_group(copies, iterations=3, runner=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:  # fmt: skip
        on_dask = ma.align_group(copies, iterations=3, runner=client)
    assert on_dask.info["iterations"] == on_threads.info["iterations"]
    for a, b in zip(on_dask.warps, on_threads.warps, strict=True):
        assert np.array_equal(a.samples, b.samples)
    assert np.array_equal(on_dask.template.positions, on_threads.template.positions)


def test_bad_groups_are_refused():
    take = ma.load_bvh(DATA / "karate_right_arm_1.bvh")
    with pytest.raises(ValueError, match="at least two takes"):
        ma.align_group([take])
    with pytest.raises(ValueError, match="template index 5"):
        ma.align_group([take, take], template=5)
    with pytest.raises(ValueError, match="iterations"):
        ma.align_group([take, take], iterations=0)
    with pytest.raises(ValueError, match="joints not in every take: Nope"):
        ma.align_group([take, take], joints=["Nope"])


@NEEDS_MATPLOTLIB
def test_the_command_line_writes_the_group(tmp_path):
    from test_cli import run

    out = tmp_path / "group"
    r = run("group", str(DATA / "karate_right_arm_1.bvh"), str(DATA / "karate_right_arm_2.bvh"),
            "--out", str(out), "--workers", "1")  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "aligned 2 takes to their common timing" in r.stdout
    for name in ("template.bvh", "group.png", "karate_right_arm_1_aligned.bvh",
                 "karate_right_arm_2_warp.json"):  # fmt: skip
        assert (out / name).stat().st_size > 0, name
    template = ma.load_bvh(out / "template.bvh")
    aligned = ma.load_bvh(out / "karate_right_arm_2_aligned.bvh")
    assert template.frames == aligned.frames
    warp = json.loads((out / "karate_right_arm_1_warp.json").read_text())
    assert warp["reference_frames"] == template.frames
