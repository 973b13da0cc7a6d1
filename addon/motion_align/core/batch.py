"""Many clips against one template: on every core of this machine (the native library releases
the GIL), on any concurrent.futures executor, or on a Dask cluster."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

from .align import align
from .distribute import (
    Clip,
    Runner,
    check_clip,
    chunks,
    executor_for,
    load_clip,
    runner_of,
    shared,
    slots_of,
    stream,
)
from .warp import Warp

#: Most clips one task aligns (tasks stream back as they finish).
LARGEST_TASK = 8


def _align_chunk(
    template: Clip,
    items: list[tuple[int, Clip]],
    method: str | None,
    joints: Sequence[str] | None,
    collect: bool,
    options: dict[str, Any],
) -> list[tuple[int, Warp | ValueError]]:
    """One task: the clips of `items` aligned to the template, where they run (a worker reads
    the files itself). A clip's ValueError is its result with `collect`, raised otherwise."""
    reference = load_clip(template, cache=True)
    out: list[tuple[int, Warp | ValueError]] = []
    for index, clip in items:
        try:
            out.append((index, align(reference, load_clip(clip), method, joints, **options)))
        except ValueError as exc:
            if not collect:
                raise
            out.append((index, exc))
    return out


def iter_align_many(
    template: Clip,
    motions: Sequence[Clip],
    method: str | None = None,
    joints: Sequence[str] | None = None,
    *,
    runner: Runner = None,
    progress: bool = False,
    on_error: str = "raise",
    **options: Any,
) -> Iterator[tuple[int, Warp | ValueError]]:
    """align_many's results as they finish: pairs (index into `motions`, warp or, with
    on_error="collect", the clip's ValueError), in the order the work completes."""
    if on_error not in ("raise", "collect"):
        raise ValueError("on_error must be 'raise' or 'collect'")
    template = check_clip(template, "template")
    motions = [check_clip(m, f"motions[{i}]") for i, m in enumerate(motions)]
    runner = runner_of(runner, options)
    options.setdefault("threads", 1)  # parallel over clips instead
    with executor_for(runner) as pool:
        tasks = [
            (shared(pool, template), [(i, motions[i]) for i in part], method, joints,
             on_error == "collect", options)
            for part in chunks(len(motions), slots_of(pool), LARGEST_TASK)
        ]  # fmt: skip
        for results in stream(
            pool, _align_chunk, tasks, total=len(motions), progress=progress, desc="aligning",
            size=lambda task: len(task[1]),
        ):  # fmt: skip
            yield from results


def align_many(
    template: Clip,
    motions: Sequence[Clip],
    method: str | None = None,
    joints: Sequence[str] | None = None,
    *,
    runner: Runner = None,
    progress: bool = False,
    on_error: str = "raise",
    **options: Any,
) -> list[Warp | ValueError]:
    """Aligns every motion to `template` (the reference): result n is align(template, motions[n]).

    Clips (template included) are Motions or BVH paths; paths are read where the work runs, so
    on a cluster only the paths travel (the files must be readable there).

    Args:
        runner: what the work runs on (distribute.Runner): None (every CPU of this machine), a
            number of threads, a concurrent.futures.Executor, or a ``dask.distributed.Client``
            (its cluster; a worker lost mid-run has its tasks redone by Dask).
        progress: show a progress bar on the terminal (stderr), counting finished clips.
        on_error: "raise" (the first ValueError stops the batch) or "collect" (the failing
            clip's entry is its ValueError, the others go on).
        **options: as for align().
    """
    results: list[Warp | ValueError | None] = [None] * len(motions)
    for index, result in iter_align_many(
        template, motions, method, joints, runner=runner, progress=progress, on_error=on_error,
        **options,
    ):  # fmt: skip
        results[index] = result
    return results  # type: ignore[return-value]
