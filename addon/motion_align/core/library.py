"""A mocap library: the elastic distance between every pair of clips, and the clips closest to a
query, on every core or on a Dask cluster (docs/python.md, "Libraries").

The distance between two clips is the energy of their alignment (the DP's optimum,
``align(a, b).energy``): for the elastic methods, ``int |q_a - sqrt(gamma') q_b o gamma|^2`` over
the best warp. With the default options it is symmetric up to rounding (the reparameterisation
acts by isometries and the slope neighbourhood is symmetric); each unordered pair is aligned
once, the earlier clip as the reference, unless ``directions=2`` asks for the mean of both ways
(for options that make it asymmetric, such as normalisation across rigs).
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .align import alignment_energy
from .distribute import (
    Clip,
    Runner,
    check_clip,
    chunks,
    dask_client,
    executor_for,
    load_clip,
    names_of,
    runner_of,
    slots_of,
    stream,
)
from .motion import Motion
from .options import native_options, with_performers

DISTANCES_FORMAT = "motion_align.distances"
#: Largest side of a distance_matrix block (a block is one task).
LARGEST_BLOCK = 16
#: Most clips one search task aligns in full, and one part of a SearchIndex holds (a coarse
#: ranking task takes a part: fewer, larger tasks there, measured faster on Dask).
LARGEST_TASK = 16
LARGEST_INDEX_PART = 64
#: search()'s coarse level: each clip on 1/COARSE_FACTOR of its frames, at least
#: COARSE_MIN_FRAMES.
COARSE_FACTOR = 8
COARSE_MIN_FRAMES = 16
#: Clips search() aligns in full by default, per hit asked for (chosen on a 400-clip library of
#: seed 7: recall@10 1.0 over 12 queries with 2 per hit; bench/library.py measures it on another).
CANDIDATES_PER_HIT = 3


def _pair_distance(a: Motion, b: Motion, o: Any, directions: int) -> float:
    d = alignment_energy(a, b, o)
    return 0.5 * (d + alignment_energy(b, a, o)) if directions == 2 else d


def _block_task(
    rows: list[tuple[int, Clip]],
    cols: list[tuple[int, Clip]],
    upper: bool,
    method: str,
    joints: Sequence[str] | None,
    directions: int,
    options: dict,
) -> list[tuple[int, int, float | str]]:
    """One task of distance_matrix: the pairs (i, j) of rows x cols (with `upper`, i < j only),
    each a distance or the message of its ValueError."""
    o = native_options(method, joints, **options)
    loaded: dict[int, Motion | str] = {}

    def get(index: int, clip: Clip) -> Motion | str:
        if index not in loaded:
            try:
                loaded[index] = load_clip(clip)
            except ValueError as exc:
                loaded[index] = str(exc)
        return loaded[index]

    out: list[tuple[int, int, float | str]] = []
    for i, ci in rows:
        for j, cj in cols:
            if upper and j <= i:
                continue
            a, b = get(i, ci), get(j, cj)
            if isinstance(a, str) or isinstance(b, str):
                out.append((i, j, a if isinstance(a, str) else b))
                continue
            try:
                out.append((i, j, _pair_distance(a, b, o, directions)))
            except ValueError as exc:
                out.append((i, j, str(exc)))
    return out


@dataclass
class DistanceMatrix:
    """Elastic distances between the clips of a library.

    Attributes:
        values: float64 (n, n), symmetric, zero on the diagonal; ``inf`` for a pair that could
            not be aligned (its message in ``errors``).
        names: the n clip names (file names without .bvh, or ``clip<i>``).
        method: the alignment method.
        info: options, directions, pairs, seconds, errors ({"a / b": message}).
    """

    values: np.ndarray
    names: list[str]
    method: str
    info: dict[str, Any] = field(default_factory=dict)

    def save(self, path: str | os.PathLike) -> str:
        """Writes the matrix as .npy at `path` (unless it is already the file the values are
        mapped from) and the names beside it (same stem, .json); returns the .json path."""
        path = _npy_path(path)
        mapped = getattr(self.values, "filename", None)
        if mapped is not None and os.path.abspath(mapped) == os.path.abspath(path):
            self.values.flush()
        else:
            np.save(path, self.values)
        sidecar = path[:-4] + ".json"
        with open(sidecar, "w", encoding="utf-8") as f:
            json.dump(
                {
                    "format": DISTANCES_FORMAT,
                    "version": 1,
                    "matrix": os.path.basename(path),
                    "names": self.names,
                    "method": self.method,
                    "info": self.info,
                },
                f,
                indent=1,
                default=str,
            )
            f.write("\n")
        return sidecar

    @classmethod
    def load(cls, path: str | os.PathLike) -> DistanceMatrix:
        """Reads a matrix written by save() (the .npy path)."""
        path = os.fspath(path)
        sidecar = path[:-4] + ".json" if path.endswith(".npy") else path + ".json"
        try:
            with open(sidecar, encoding="utf-8") as f:
                meta = json.load(f)
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"{sidecar}: not the names of a distance matrix ({exc})") from None
        if meta.get("format") != DISTANCES_FORMAT:
            raise ValueError(f"{sidecar}: not a {DISTANCES_FORMAT} file")
        values = np.load(path, allow_pickle=False)
        if values.shape != (len(meta["names"]),) * 2:
            raise ValueError(f"{path}: shape {values.shape} for {len(meta['names'])} names")
        return cls(values, list(meta["names"]), meta["method"], meta.get("info", {}))


def _npy_path(path: str | os.PathLike) -> str:
    path = os.fspath(path)
    if not path.endswith(".npy"):
        raise ValueError(f"the distance matrix is written as .npy, not {path!r}")
    return path


def _resolve(
    method: str | None, joints: Sequence[str] | None, options: dict[str, Any]
) -> tuple[str, dict[str, Any]]:
    """The method and options align() will run (performers resolved), validated once here."""
    method, options = with_performers(method, options.pop("performers", "same"), options)
    native_options(method, joints, **options)
    return method, options


def distance_matrix(
    motions: Sequence[Clip],
    method: str | None = None,
    joints: Sequence[str] | None = None,
    *,
    names: Sequence[str] | None = None,
    directions: int = 1,
    block: int | None = None,
    runner: Runner = None,
    progress: bool = False,
    on_error: str = "raise",
    out: str | os.PathLike | None = None,
    **options: Any,
) -> DistanceMatrix:
    """The elastic distance between every pair of clips (Motions or BVH paths).

    The pairs are cut into blocks of up to `block` x `block` clips (default: enough blocks to
    keep every worker busy, at most LARGEST_BLOCK a side), one task each, run on this machine's
    threads, or on the `runner` (an executor, or a Dask client: the workers read the files).

    Args:
        method: as for align() (default srvt_r3).
        directions: 1 (each pair aligned once, the earlier clip as reference) or 2 (the mean of
            both ways).
        on_error: "raise" (a pair that cannot be aligned stops the job) or "collect" (its entry
            is inf and info["errors"] says why).
        out: a .npy path: the matrix is filled there block by block (memory-mapped, so it may
            exceed the memory), and the names are written beside it when done (as save()).
        **options: as for align().
    """
    if directions not in (1, 2):
        raise ValueError("directions must be 1 or 2")
    if on_error not in ("raise", "collect"):
        raise ValueError("on_error must be 'raise' or 'collect'")
    runner = runner_of(runner, options)
    clips = [check_clip(m, f"motions[{i}]") for i, m in enumerate(motions)]
    labels = names_of(clips, names)
    method, options = _resolve(method, joints, dict(options))
    options.setdefault("threads", 1)
    n = len(clips)
    if out is None:
        values = np.zeros((n, n))
    else:
        values = np.lib.format.open_memmap(_npy_path(out), mode="w+", shape=(n, n))
        values[np.diag_indices(n)] = 0.0
    errors: dict[str, str] = {}
    start = time.perf_counter()
    with executor_for(runner) as pool:
        if block is None:
            block = max(1, min(LARGEST_BLOCK, int(n / math.sqrt(8 * slots_of(pool)))))
        if isinstance(block, bool) or not isinstance(block, int) or block < 1:
            raise ValueError(f"block must be an integer >= 1, got {block!r}")
        groups = [list(range(a, min(n, a + block))) for a in range(0, n, block)]
        tasks = [
            ([(i, clips[i]) for i in gi], [(j, clips[j]) for j in gj], gi is gj, method, joints,
             directions, options)
            for a, gi in enumerate(groups) for gj in groups[a:]
        ]  # fmt: skip

        def pairs(task: tuple) -> int:
            rows, cols = len(task[0]), len(task[1])
            return rows * (rows - 1) // 2 if task[2] else rows * cols

        for results in stream(
            pool, _block_task, tasks, total=n * (n - 1) // 2, progress=progress,
            desc="distances", unit="pair", size=pairs,
        ):  # fmt: skip
            for i, j, d in results:
                if isinstance(d, str):
                    if on_error == "raise":
                        raise ValueError(f"{labels[i]} / {labels[j]}: {d}")
                    errors[f"{labels[i]} / {labels[j]}"] = d
                    d = math.inf
                values[i, j] = values[j, i] = d
    info = {
        "options": options,
        "joints": list(joints) if joints else None,
        "directions": directions,
        "pairs": n * (n - 1) // 2,
        "block": block,
        "seconds": time.perf_counter() - start,
        "errors": errors,
    }
    matrix = DistanceMatrix(values, labels, method, info)
    if out is not None:
        matrix.save(out)
    return matrix


# ---------------------------------------------------------------------------------------------
# Search


def coarse_clip(motion: Motion, factor: int) -> Motion:
    """The clip on 1/factor of its frames (at least COARSE_MIN_FRAMES): what search ranks the
    library with before aligning the best candidates in full."""
    return motion.resampled(max(COARSE_MIN_FRAMES, round(motion.frames / factor)))


def _coarse_index_task(
    items: list[tuple[int, Clip]], factor: int
) -> list[tuple[int, Motion | ValueError]]:
    """One index task: each clip's coarse version (or why it could not be read)."""
    out: list[tuple[int, Motion | ValueError]] = []
    for index, clip in items:
        try:
            out.append((index, coarse_clip(load_clip(clip), factor)))
        except ValueError as exc:
            out.append((index, exc))
    return out


def _failures(part: list[tuple[int, Motion | ValueError]]) -> dict[int, str]:
    """The clips of an index part that could not be read: {index: message}."""
    return {i: str(c) for i, c in part if isinstance(c, ValueError)}


def _distances_task(
    query: Clip, items: list[tuple[int, Clip | ValueError]], method: str,
    joints: Sequence[str] | None, options: dict,
) -> list[tuple[int, float | str]]:  # fmt: skip
    """One search task: the query's distance to each clip of `items` (or the clip's error);
    clips an index could not read (a ValueError in their place) are left out."""
    reference = load_clip(query, cache=True)
    o = native_options(method, joints, **options)
    out: list[tuple[int, float | str]] = []
    for index, clip in items:
        if isinstance(clip, ValueError):
            continue
        try:
            out.append((index, _pair_distance(reference, load_clip(clip), o, 1)))
        except ValueError as exc:
            out.append((index, str(exc)))
    return out


class SearchIndex:
    """A library ready to search: its clips, their names, and each clip's coarse version
    (1/factor of its frames), made once for many queries. Built on a Dask cluster
    (`runner=client`), the coarse clips stay on the workers that made them and the searches run
    there: only the query and the distances travel.

    Build it with the method and options the searches use; search() takes them from here.
    """

    def __init__(
        self,
        clips: Sequence[Clip],
        method: str | None = None,
        joints: Sequence[str] | None = None,
        *,
        names: Sequence[str] | None = None,
        factor: int = COARSE_FACTOR,
        runner: Runner = None,
        **options: Any,
    ) -> None:
        runner = runner_of(runner, options)
        if isinstance(factor, bool) or not isinstance(factor, int) or factor < 1:
            raise ValueError(f"factor must be an integer >= 1, got {factor!r}")
        self.clips: list[Clip] = [check_clip(c, f"library[{i}]") for i, c in enumerate(clips)]
        self.names: list[str] = names_of(self.clips, names)
        self.joints = list(joints) if joints else None
        self.method, self.options = _resolve(method, joints, dict(options))
        self.options.setdefault("threads", 1)
        self.factor = factor
        #: Clips that could not be read: {index: message}; never searched.
        self.errors: dict[int, str] = {}
        #: The coarse clips as search tasks take them, part by part: lists of (index, coarse
        #: Motion or ValueError), or on Dask the futures of those lists, held on the workers.
        self._parts: list[Any] = []
        self._client: Any = None
        start = time.perf_counter()
        with executor_for(runner) as pool:
            parts = chunks(len(self.clips), slots_of(pool), LARGEST_INDEX_PART)
            tasks = [([(i, self.clips[i]) for i in part], factor) for part in parts]
            self._client = dask_client(pool)
            if self._client is not None:
                self._parts = [
                    self._client.submit(_coarse_index_task, *task, pure=False) for task in tasks
                ]
                for failed in self._client.gather(
                    self._client.map(_failures, self._parts, pure=False)
                ):
                    self.errors.update(failed)
            else:
                self._parts = list(stream(pool, _coarse_index_task, tasks, total=len(self.clips)))
                for part in self._parts:
                    self.errors.update(_failures(part))
        self.seconds = time.perf_counter() - start

    def __len__(self) -> int:
        return len(self.clips)

    def parts_for(self, executor: cf.Executor) -> list[Any]:
        """The coarse parts as tasks on `executor` take them: the futures on the cluster that
        holds them, the lists themselves elsewhere (fetched once from a cluster)."""
        if self._client is None:
            return self._parts
        if dask_client(executor) is self._client:
            return self._parts
        self._parts = self._client.gather(self._parts)
        self._client = None
        return self._parts


@dataclass
class Hit:
    """One clip found: its index in the library, its name and its distance to the query."""

    index: int
    name: str
    distance: float


@dataclass
class SearchResult:
    """The k clips closest to a query, nearest first, and what it cost.

    Attributes:
        hits: up to k Hits, by increasing distance (ties by index).
        evaluated: library clips aligned in full (the others were ranked out at the coarse
            level).
        library_size: clips in the library.
        seconds: wall time of the search (the index's own build not included).
        coarse_seconds: of which the coarse ranking (0 without it).
        errors: clips that could not be aligned to the query {name: message}.
    """

    hits: list[Hit]
    evaluated: int
    library_size: int
    seconds: float
    coarse_seconds: float = 0.0
    errors: dict[str, str] = field(default_factory=dict)

    @property
    def pruning_rate(self) -> float:
        """Share of the library never aligned in full, in [0, 1]."""
        return 1.0 - self.evaluated / self.library_size if self.library_size else 0.0


def _ranked(
    pool: cf.Executor, query: Clip, parts: list[Any], method: str,
    joints: Sequence[str] | None, options: dict, errors: dict[int, str],
) -> list[tuple[float, int]]:  # fmt: skip
    """(distance, index) of the query to each clip of the parts (lists of (index, clip), or
    futures of them), sorted; failures go to `errors`."""
    tasks = [(query, part, method, joints, options) for part in parts]  # a query is small
    found = []
    for results in stream(pool, _distances_task, tasks, total=len(tasks), unit="part"):
        for i, d in results:
            if isinstance(d, str):
                errors[i] = d
            else:
                found.append((d, i))
    return sorted(found)


def search(
    query: Clip,
    library: SearchIndex | Sequence[Clip],
    k: int = 10,
    method: str | None = None,
    joints: Sequence[str] | None = None,
    *,
    candidates: int | None = None,
    prune: bool = True,
    runner: Runner = None,
    **options: Any,
) -> SearchResult:
    """The k clips of `library` closest to `query` (distance as in distance_matrix, the query
    as reference).

    Two levels: every clip's coarse version (SearchIndex) is aligned to the query's, and only
    the `candidates` closest there are aligned in full and ranked. The coarse ranking is an
    approximation: recall@k against the brute force (prune=False, every clip aligned in full)
    is measured in bench/library.py and docs/measurements.md; the distances returned are the
    full ones.

    Args:
        library: a SearchIndex (built once for many queries; it fixes the method and options)
            or clips (Motions or BVH paths), indexed for this query.
        k: how many clips to return (>= 1).
        candidates: clips aligned in full (default: CANDIDATES_PER_HIT * k).
        prune: False aligns every clip in full (exact, the reference for recall).
    """
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    if candidates is not None and (
        isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < k
    ):
        raise ValueError(f"candidates must be an integer >= k ({k}), got {candidates!r}")
    runner = runner_of(runner, options)
    query = check_clip(query, "query")
    if isinstance(library, SearchIndex):
        if method is not None or joints is not None or options:
            raise ValueError(
                "the SearchIndex fixes the method, joints and options: build it with them"
            )
        index = library
    else:
        index = SearchIndex(library, method, joints, runner=runner, **options)
    start = time.perf_counter()
    errors = dict(index.errors)
    usable = [i for i in range(len(index)) if i not in errors]
    if candidates is None:
        candidates = CANDIDATES_PER_HIT * k
    with executor_for(runner) as pool:
        reference = load_clip(query)
        chosen = usable
        coarse_start = time.perf_counter()
        if prune and len(usable) > candidates:
            coarse = _ranked(
                pool, coarse_clip(reference, index.factor), index.parts_for(pool), index.method,
                index.joints, index.options, errors,
            )  # fmt: skip
            chosen = sorted(i for _, i in coarse[:candidates])
        coarse_seconds = time.perf_counter() - coarse_start if chosen is not usable else 0.0
        full = _ranked(
            pool, query,  # a path is read by the workers, a Motion travels
            [[(i, index.clips[i]) for i in (chosen[j] for j in part)]
             for part in chunks(len(chosen), slots_of(pool), LARGEST_TASK)],
            index.method, index.joints, index.options, errors,
        )  # fmt: skip
    hits = [Hit(i, index.names[i], d) for d, i in full[:k]]
    return SearchResult(
        hits, len(chosen), len(index), time.perf_counter() - start, coarse_seconds,
        {index.names[i]: m for i, m in errors.items()},
    )  # fmt: skip
