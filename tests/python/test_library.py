"""The mocap library at scale: align_many on any executor and on a real Dask LocalCluster (worker
processes), the distance matrix, search, pickling, and the batch / distances / search commands."""

from __future__ import annotations

import collections
import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import pickle
import subprocess
import sys
import threading
from collections.abc import Iterator

import numpy as np
import pytest

import motion_align as ma
from motion_align.testing import make_library

from conftest import DATA, ROOT

distributed = pytest.importorskip("distributed")

#: Clips of the test library: cut from the two CMU walks (one rig, 45 joints), resampled and
#: warped (tuning of search was done on salsa clips: these are held out).
LIBRARY_CLIPS = 30
#: Relative difference allowed between align(a, b) and align(b, a)'s energies (measured: 3e-16).
SYMMETRY = 1e-9
#: Recall@k the coarse-to-full search must reach on the held-out test library (measured: 1.0).
RECALL = 0.9
#: Pickled bytes beyond the array a Motion / Warp may cost (names, fps, info).
PICKLE_OVERHEAD = 4096


@pytest.fixture(scope="module")
def library(tmp_path_factory) -> list[str]:
    """Paths of the test library's BVH clips."""
    out = tmp_path_factory.mktemp("library")
    sources = [DATA / "cmu_07_01_walk.bvh", DATA / "cmu_08_02_walk.bvh"]
    return make_library(sources, LIBRARY_CLIPS, out, seed=11, frames=(60, 140))


@pytest.fixture(scope="module")
def motions(library) -> list[ma.Motion]:
    return [ma.load_bvh(p) for p in library]


@pytest.fixture(scope="module")
def local_matrix(library) -> ma.DistanceMatrix:
    return ma.distance_matrix(library, runner=2)


#: How long a test waits for a cluster's workers to be there (a busy machine starts a worker
#: process slowly; a restarted one more slowly still).
WORKERS_TIMEOUT = 300


@contextlib.contextmanager
def local_cluster() -> Iterator[distributed.Client]:
    """A real Dask cluster: two worker processes (one thread each) behind nannies, both there."""
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as c:  # fmt: skip
        c.wait_for_workers(2, timeout=WORKERS_TIMEOUT)
        yield c


@pytest.fixture(scope="module")
def client():
    """A cluster no test harms: its two workers stay up."""
    with local_cluster() as c:
        yield c


@pytest.fixture(scope="module")
def restarting_client():
    """A cluster of its own for the tests that restart a worker: on a busy machine the
    restarted worker may take minutes to come back, and the other tests need both."""
    with local_cluster() as c:
        yield c


def same_warps(a: list, b: list) -> bool:
    return len(a) == len(b) and all(
        np.array_equal(x.samples, y.samples) and x.energy == y.energy
        for x, y in zip(a, b, strict=True)
    )


# --- pickling ---------------------------------------------------------------------------------


def test_motion_and_warp_pickle_compactly(motions):
    motion = motions[0]
    data = pickle.dumps(motion)
    assert len(data) < motion.positions.nbytes + PICKLE_OVERHEAD
    back = pickle.loads(data)
    assert np.array_equal(back.positions, motion.positions)
    assert (back.joint_names, back.fps, back.parents, back.named) == (
        motion.joint_names, motion.fps, motion.parents, motion.named,
    )  # fmt: skip
    with pytest.raises(ValueError, match="load_bvh"):  # the parsed BVH stays behind
        ma.save_retimed_bvh(back, ma.Warp.identity(back.frames), "/nonexistent/x.bvh")
    warp = ma.align(motions[0], motions[1], combine="median")
    data = pickle.dumps(warp)
    joint_bytes = sum(w.samples.nbytes for w in warp.joint_warps)
    assert len(data) < warp.samples.nbytes + joint_bytes + 2 * PICKLE_OVERHEAD + len(
        str(warp.result.to_dict())
    )
    back = pickle.loads(data)
    assert np.array_equal(back.samples, warp.samples) and back.energy == warp.energy
    assert back.result == warp.result and len(back.joint_warps) == len(warp.joint_warps)


# --- align_many on executors ------------------------------------------------------------------


def test_align_many_takes_paths_and_any_executor(library, motions):
    local = ma.align_many(motions[0], motions, runner=1)
    assert same_warps(local, [ma.align(motions[0], m) for m in motions])
    assert same_warps(ma.align_many(library[0], library, runner=2), local)
    with cf.ThreadPoolExecutor(3) as pool:
        assert same_warps(ma.align_many(motions[0], motions, runner=pool), local)
    context = multiprocessing.get_context("spawn")  # the Motions pickled to other processes
    with cf.ProcessPoolExecutor(2, mp_context=context) as pool:
        assert same_warps(ma.align_many(motions[0], motions[:6], runner=pool), local[:6])


def test_iter_align_many_streams_every_clip_once(library):
    seen = [i for i, _ in ma.iter_align_many(library[0], library, runner=2)]
    assert sorted(seen) == list(range(len(library)))


def test_align_many_errors(library, motions, tmp_path):
    missing = str(tmp_path / "missing.bvh")
    out = ma.align_many(library[0], [library[1], missing, library[2]], on_error="collect")
    assert isinstance(out[0], ma.Warp) and isinstance(out[2], ma.Warp)
    assert isinstance(out[1], ValueError) and "missing.bvh" in str(out[1])
    with pytest.raises(ValueError, match="missing.bvh"):
        ma.align_many(library[0], [library[1], missing])
    with pytest.raises(ValueError, match="give runner= instead"):
        ma.align_many(motions[0], motions, workers=2)
    with pytest.raises(ValueError, match="Executor"):
        ma.align_many(motions[0], motions, runner="threads")
    with pytest.raises(ValueError, match="number of threads >= 1"):
        ma.align_many(motions[0], motions, runner=0)
    with pytest.raises(ValueError, match="path of a BVH"):
        ma.align_many(motions[0], [motions[1], 3])


# --- distances and search ---------------------------------------------------------------------


def test_distance_matrix_is_the_alignment_energy(library, motions, local_matrix):
    d = local_matrix.values
    n = len(library)
    assert d.shape == (n, n) and np.array_equal(d, d.T) and np.all(np.diag(d) == 0)
    assert np.all(np.isfinite(d)) and np.all(d >= 0)
    assert local_matrix.names == [os.path.basename(p)[:-4] for p in library]
    for i, j in ((0, 1), (3, 17), (5, 29)):
        ab = ma.align(motions[i], motions[j]).energy
        ba = ma.align(motions[j], motions[i]).energy
        assert d[i, j] == ab
        assert abs(ab - ba) <= SYMMETRY * ab  # one direction suffices (measured: 3e-16)
    both = ma.distance_matrix(motions[:6], directions=2, runner=2)
    assert np.allclose(both.values, d[:6, :6], rtol=SYMMETRY, atol=0)
    for block in (1, 4, 64):  # any blocking, the same matrix
        assert np.array_equal(ma.distance_matrix(library[:9], block=block).values, d[:9, :9])


def test_distance_matrix_saves_with_names(local_matrix, tmp_path):
    sidecar = local_matrix.save(tmp_path / "d.npy")
    assert sidecar.endswith("d.json")
    assert np.array_equal(np.load(tmp_path / "d.npy"), local_matrix.values)
    back = ma.DistanceMatrix.load(tmp_path / "d.npy")
    assert back.names == local_matrix.names and back.method == "srvt_r3"
    assert np.array_equal(back.values, local_matrix.values)
    with pytest.raises(ValueError, match="npy"):
        local_matrix.save(tmp_path / "d.txt")


def test_distance_matrix_fills_a_file(library, local_matrix, tmp_path):
    """out=: the matrix is memory-mapped in the .npy as blocks finish (larger than memory)."""
    m = ma.distance_matrix(library, runner=2, block=4, out=tmp_path / "big.npy")
    assert isinstance(m.values, np.memmap)
    assert np.array_equal(np.asarray(m.values), local_matrix.values)
    back = ma.DistanceMatrix.load(tmp_path / "big.npy")
    assert back.names == local_matrix.names
    assert np.array_equal(back.values, local_matrix.values)
    with pytest.raises(ValueError, match="npy"):
        ma.distance_matrix(library[:3], out=tmp_path / "big.csv")


def test_distance_matrix_errors(library, tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nnot a bvh\n")
    with pytest.raises(ValueError, match="bad"):
        ma.distance_matrix([library[0], str(bad), library[1]])
    m = ma.distance_matrix([library[0], str(bad), library[1]], on_error="collect")
    assert np.isinf(m.values[0, 1]) and np.isinf(m.values[1, 2]) and np.isfinite(m.values[0, 2])
    assert any("bad" in pair for pair in m.info["errors"])
    with pytest.raises(ValueError, match="directions"):
        ma.distance_matrix(library[:3], directions=3)
    with pytest.raises(ValueError, match="block"):
        ma.distance_matrix(library[:3], block=0)


def test_exhaustive_search_is_the_matrix_ranking(library, local_matrix):
    for q in (0, 7, 21):
        result = ma.search(library[q], library, k=5, prune=False, runner=2)
        order = sorted(range(len(library)), key=lambda j: (local_matrix.values[q, j], j))
        assert [h.index for h in result.hits] == order[:5]
        assert result.evaluated == len(library) and result.pruning_rate == 0
        for h in result.hits:
            assert h.distance == pytest.approx(local_matrix.values[q, h.index], rel=SYMMETRY)
            assert h.name == local_matrix.names[h.index]


def test_coarse_search_recall(library, local_matrix):
    """Held-out queries (clips of other walks than the tuning's salsa), k = 5."""
    index = ma.SearchIndex(library, runner=2)
    recalls = []
    for q in range(0, LIBRARY_CLIPS, 3):
        result = ma.search(library[q], index, k=5, runner=2)
        truth = sorted(range(len(library)), key=lambda j: (local_matrix.values[q, j], j))[:5]
        recalls.append(len({h.index for h in result.hits} & set(truth)) / 5)
        assert result.evaluated == 15 and result.pruning_rate == pytest.approx(0.5)
        for h in result.hits:  # the full distances, not the coarse ones
            assert h.distance == pytest.approx(local_matrix.values[q, h.index], rel=SYMMETRY)
    assert np.mean(recalls) >= RECALL


def test_search_errors(library, tmp_path):
    with pytest.raises(ValueError, match="k must"):
        ma.search(library[0], library, k=0)
    with pytest.raises(ValueError, match="candidates"):
        ma.search(library[0], library, k=5, candidates=2)
    index = ma.SearchIndex(library[:5])
    with pytest.raises(ValueError, match="fixes the method"):
        ma.search(library[0], index, method="gram")
    missing = str(tmp_path / "gone.bvh")
    result = ma.search(library[0], [*library[:5], missing], k=3)
    assert "gone" in result.errors and len(result.hits) == 3


# --- on a real Dask cluster -------------------------------------------------------------------


def test_dask_gives_the_local_results(client, library, motions, local_matrix):
    local = ma.align_many(library[0], library)
    assert same_warps(ma.align_many(library[0], library, runner=client), local)
    assert same_warps(ma.align_many(motions[0], motions, runner=client), local)  # scattered
    assert same_warps(ma.align_many(library[0], library, runner=client.get_executor()), local)
    assert np.array_equal(ma.distance_matrix(library, runner=client).values, local_matrix.values)
    for prune in (True, False):
        on_cluster = ma.search(library[4], library, k=5, prune=prune, runner=client)
        here = ma.search(library[4], library, k=5, prune=prune)
        assert on_cluster.hits == here.hits and on_cluster.evaluated == here.evaluated
    # An index built on the cluster keeps its coarse clips there; searched from threads, it
    # fetches them once.
    index = ma.SearchIndex(library, runner=client)
    here = ma.search(library[9], library, k=5)
    assert ma.search(library[9], index, k=5, runner=client).hits == here.hits
    assert ma.search(library[9], index, k=5, runner=2).hits == here.hits


def test_dask_collects_a_failing_clip(client, library, tmp_path):
    missing = str(tmp_path / "missing.bvh")
    out = ma.align_many(library[0], [library[1], missing], runner=client, on_error="collect")
    assert isinstance(out[0], ma.Warp) and "missing.bvh" in str(out[1])


def test_a_worker_restarted_mid_run_loses_no_clip(restarting_client, library):
    """One of the two workers is restarted while it aligns: its tasks are redone elsewhere or
    after the restart, and every clip comes back, equal to the local run."""
    client = restarting_client
    client.wait_for_workers(2, timeout=WORKERS_TIMEOUT)
    clips = library * 4  # 120 clips, 15 tasks of 8
    local = ma.align_many(library[0], library)
    results: dict[int, ma.Warp] = {}
    restarted: list[str] = []

    def restart_when_busy() -> None:
        for _ in range(2000):
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:
                restarted.append(busy[0])
                try:
                    client.restart_workers([busy[0]], timeout=WORKERS_TIMEOUT)
                except Exception as exc:  # the nanny restarts it even when the reply is lost
                    restarted.append(f"reply lost: {exc!r}")
                return
            threading.Event().wait(0.005)

    thread = threading.Thread(target=restart_when_busy)
    thread.start()
    for index, warp in ma.iter_align_many(library[0], clips, runner=client):
        results[index] = warp
    thread.join()
    assert restarted, "no worker was busy to restart"
    log = client.run_on_scheduler(
        lambda dask_scheduler: [(t[0], t[2]) for t in dask_scheduler.transition_log]
    )
    runs = collections.Counter(key for key, state in log if state == "processing")
    assert any(n > 1 for n in runs.values()), "the restart hit no task in progress"
    assert sorted(results) == list(range(len(clips)))
    assert same_warps([results[i] for i in range(len(clips))], local * 4)


def test_results_lost_with_a_worker_before_they_are_fetched_are_recomputed(
    restarting_client, library
):
    """Every task has finished but the results wait on the workers; one worker is restarted
    with results on it: they are computed again and every clip still comes back."""
    client = restarting_client
    client.wait_for_workers(2, timeout=WORKERS_TIMEOUT)  # the other test's restart is over
    clips = library * 2
    local = ma.align_many(library[0], library)
    stream = ma.iter_align_many(library[0], clips, runner=client)
    results = dict([next(stream)])
    for _ in range(2000):  # until nothing is left to run
        if not any(client.processing().values()):
            break
        threading.Event().wait(0.01)
    holding = [w for w, keys in client.has_what().items() if keys]
    assert holding, "no results waiting on the workers"
    client.restart_workers([holding[0]], timeout=WORKERS_TIMEOUT)
    results.update(stream)
    assert sorted(results) == list(range(len(clips)))
    assert same_warps([results[i] for i in range(len(clips))], local * 2)


# --- the command line -------------------------------------------------------------------------


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "motion_align", *args], capture_output=True, text=True,
        cwd=ROOT, timeout=600,
    )  # fmt: skip


def test_distances_and_search_commands(library, local_matrix, tmp_path):
    folder = os.path.dirname(library[0])
    r = run("distances", folder, "--out", str(tmp_path / "d.npy"), "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert f"{LIBRARY_CLIPS * (LIBRARY_CLIPS - 1) // 2} pairs of {LIBRARY_CLIPS} clips" in r.stdout
    back = ma.DistanceMatrix.load(tmp_path / "d.npy")
    order = [local_matrix.names.index(name) for name in back.names]  # the folder's sorted
    assert sorted(order) == list(range(LIBRARY_CLIPS))
    # Another order, so some pairs aligned the other way round: equal within the symmetry.
    expected = local_matrix.values[np.ix_(order, order)]
    assert np.allclose(back.values, expected, rtol=SYMMETRY, atol=0)
    r = run("search", library[7], folder, "-k", "3", "--json", str(tmp_path / "hits.json"))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].split()[-1] == library[7] and "pruned at the coarse level" in lines[-1]
    r = run("distances", str(tmp_path / "empty"), "--out", str(tmp_path / "e.npy"))
    assert r.returncode == 2 and "no such file or folder" in r.stderr


def test_search_command_on_a_scheduler(client, library):
    """The command joins a running cluster by its scheduler's address."""
    folder = os.path.dirname(library[0])
    address = client.scheduler.address
    client.wait_for_workers(2, timeout=WORKERS_TIMEOUT)
    r = run("search", library[2], folder, "-k", "4", "--scheduler", address, "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert "on a Dask cluster of 2 workers" in r.stdout.splitlines()[-1]
    here = ma.search(library[2], library, k=4)
    assert [line.split()[-1] for line in r.stdout.splitlines()[:4]] == [
        library[h.index] for h in here.hits
    ]
    r = run("search", library[2], folder, "--scheduler", "tcp://127.0.0.1:1")
    assert r.returncode == 2 and "cannot reach the Dask scheduler" in r.stderr


def test_batch_command_on_a_local_dask_cluster(library, tmp_path):
    folder = os.path.dirname(library[0])
    r = run(
        "batch", library[0], folder, "--out", str(tmp_path / "out"), "--scheduler", "local",
        "--workers", "2",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert f"aligned {LIBRARY_CLIPS} of {LIBRARY_CLIPS} clips" in r.stdout
    assert "Dask cluster of 2 workers" in r.stdout
    stem = os.path.basename(library[5])[:-4]
    warp = ma.Warp.load(tmp_path / "out" / f"{stem}_warp.json")
    here = ma.align(ma.load_bvh(library[0]), ma.load_bvh(library[5]))
    assert np.array_equal(warp.samples, here.samples)
