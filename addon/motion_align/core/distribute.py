"""Running many independent tasks on the threads of this machine, on any
``concurrent.futures.Executor``, or on a Dask cluster, with results as they finish.

Library jobs (align_many, distance_matrix, search) cut their work into tasks here. A task is a
module-level function of plain arguments: clips travel as BVH paths when the caller gave paths
(the worker reads the file itself) and as pickled Motions otherwise.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import functools
import math
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from .bvh import MOTION_EXTENSIONS, load_motion
from .motion import Motion

#: A clip of a library: a Motion, or the path of a BVH file the worker reads.
Clip = Motion | str | os.PathLike


def available_cpus() -> int:
    """The CPUs this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def check_clip(clip: Any, what: str) -> Clip:
    """`clip` if it is a Motion or a path; ValueError naming `what` otherwise."""
    if isinstance(clip, (Motion, str, os.PathLike)):
        return clip
    raise ValueError(
        f"{what} must be a motion_align.Motion or the path of a BVH file, got {type(clip).__name__}"
    )


def clip_name(clip: Clip, index: int) -> str:
    """What a clip is called in results: its file name without .bvh, or ``clip<index>``."""
    if isinstance(clip, Motion):
        return f"clip{index}"
    base = os.path.basename(os.fspath(clip))
    stem, ext = os.path.splitext(base)
    return stem if ext.lower() in MOTION_EXTENSIONS else base


@functools.lru_cache(maxsize=4)
def _cached_bvh(path: str, mtime_ns: int) -> Motion:
    del mtime_ns  # part of the key only: a file rewritten is read again
    return load_motion(path)


def load_clip(clip: Clip, *, cache: bool = False) -> Motion:
    """The clip's motion: a Motion as it is, a path read (ValueError naming the file when it
    cannot be read). `cache` keeps the last few files read (a template read by every task)."""
    if isinstance(clip, Motion):
        return clip
    path = os.fspath(clip)
    try:
        if cache:
            return _cached_bvh(path, os.stat(path).st_mtime_ns)
        return load_motion(path)
    except OSError as exc:
        raise ValueError(f"cannot read {path}: {exc.strerror or exc}") from None


def chunks(count: int, slots: int, largest: int) -> list[range]:
    """Splits 0..count-1 into consecutive ranges: about four per slot (so a slow one does not
    leave the others idle), none longer than `largest`."""
    if count == 0:
        return []
    size = max(1, min(largest, math.ceil(count / (4 * max(1, slots)))))
    return [range(a, min(count, a + size)) for a in range(0, count, size)]


def dask_client(executor: cf.Executor) -> Any:
    """The Dask client behind `executor` (``Client.get_executor()``), or None: Dask work goes
    through the client itself (see stream)."""
    if type(executor).__module__.startswith("distributed"):
        return executor._client
    return None


def slots_of(executor: cf.Executor) -> int:
    """How many tasks `executor` runs at once (Dask: the cluster's threads), at least 1."""
    client = dask_client(executor)
    if client is not None:
        return max(1, sum(client.nthreads().values()))
    return max(1, int(getattr(executor, "_max_workers", 0) or available_cpus()))


#: What a library job runs on: None (this machine's threads, one per CPU), a number of threads,
#: any concurrent.futures.Executor (threads, processes, a Dask ``client.get_executor()``) or a
#: ``dask.distributed.Client`` (its cluster: a worker lost mid-run has its tasks redone).
Runner = Any

#: What runner= was called before it was one argument.
_OLD_NAMES = ("executor", "client", "workers")


def runner_of(runner: Runner, options: dict[str, Any]) -> Runner:
    """The runner, with the earlier keywords (executor=, client=, workers=) taken out of
    `options` and refused with a message that names runner=."""
    old = [name for name in _OLD_NAMES if name in options]
    if old:
        raise ValueError(
            f"{', '.join(f'{n}=' for n in old)}: give runner= instead (threads, an executor or a "
            "Dask client)"
        )
    return runner


@contextlib.contextmanager
def executor_for(runner: Runner) -> Iterator[cf.Executor]:
    """The executor a job runs on (Runner): an executor as given, a Dask client's (tasks not
    pure: the same clip twice is aligned twice), or this machine's threads (default every CPU;
    the compiled core releases the GIL), shut down afterwards."""
    if isinstance(runner, cf.Executor):
        yield runner
        return
    if runner is not None and not isinstance(runner, (int, bool)):
        if not hasattr(runner, "get_executor"):
            raise ValueError(
                "runner must be a number of threads, a concurrent.futures.Executor or a "
                f"dask.distributed.Client, got {type(runner).__name__}"
            )
        yield runner.get_executor(pure=False)
        return
    workers = available_cpus() if runner is None else runner
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"runner must be a number of threads >= 1, got {workers!r}")
    with cf.ThreadPoolExecutor(max_workers=workers) as pool:
        yield pool


def shared(executor: cf.Executor, value: Any) -> Any:
    """`value` as tasks on `executor` should take it: on Dask a Motion is sent to every worker
    once (the tasks get a reference to it), elsewhere as it is."""
    client = dask_client(executor)
    if client is not None and isinstance(value, Motion):
        return client.scatter(value, broadcast=True, hash=False)
    return value


def stream(
    executor: cf.Executor,
    function: Callable[..., Any],
    tasks: Iterable[tuple],
    *,
    total: int,
    progress: bool = False,
    desc: str = "",
    unit: str = "clip",
    size: Callable[[tuple], int] = lambda task: 1,
) -> Iterator[Any]:
    """Submits function(*task) for every task and yields the results as they finish; the
    progress bar (stderr) counts `size(task)` units per finished task, out of `total`. When the
    consumer stops early (or a task raises), the tasks not started are cancelled.

    On Dask the tasks go through the client itself (its futures and ``as_completed``), not the
    ``concurrent.futures`` wrapper: a result lost with its worker before it was fetched is then
    recomputed and waited for, where the wrapper fails."""
    futures: dict[Any, tuple] = {}
    client = dask_client(executor)
    bar = None
    try:
        for task in tasks:
            if client is not None:
                futures[client.submit(function, *task, pure=False)] = task
            else:
                futures[executor.submit(function, *task)] = task
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=total, unit=unit, desc=desc)
        if client is not None:
            from distributed import as_completed

            finished = as_completed(futures)
        else:
            finished = cf.as_completed(futures)
        for future in finished:
            result = future.result()
            if bar is not None:
                bar.update(size(futures[future]))
            yield result
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            client.cancel([f for f in futures if not f.done()])
        else:
            for future in futures:
                future.cancel()


def names_of(clips: Sequence[Clip], names: Sequence[str] | None) -> list[str]:
    """The clips' names: `names` as given (as many as clips) or clip_name's."""
    if names is None:
        return [clip_name(c, i) for i, c in enumerate(clips)]
    names = [str(n) for n in names]
    if len(names) != len(clips):
        raise ValueError(f"{len(names)} names for {len(clips)} clips")
    return names
