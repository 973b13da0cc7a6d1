"""Many clips against one template, on every core (the native library releases the GIL)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from .align import align
from .motion import Motion
from .warp import Warp


def align_many(
    template: Motion,
    motions: Sequence[Motion],
    method: str | None = None,
    joints: Sequence[str] | None = None,
    workers: int | None = None,
    progress: bool = False,
    on_error: str = "raise",
    **options: Any,
) -> list[Warp | ValueError]:
    """Aligns every motion to `template` (the reference): result n is align(template, motions[n]).

    Args:
        workers: threads (default: the CPUs this process may use); each alignment runs on one.
        progress: show a progress bar on the terminal (stderr).
        on_error: "raise" (the first ValueError stops the batch) or "collect" (the failing
            clip's entry is its ValueError, the others go on).
        **options: as for align().
    """
    if on_error not in ("raise", "collect"):
        raise ValueError("on_error must be 'raise' or 'collect'")
    if workers is None:
        workers = (
            len(os.sched_getaffinity(0))
            if hasattr(os, "sched_getaffinity")
            else (os.cpu_count() or 1)
        )
    if int(workers) < 1:
        raise ValueError("workers must be >= 1")
    options.setdefault("threads", 1)

    def one(motion: Motion) -> Warp | ValueError:
        try:
            return align(template, motion, method=method, joints=joints, **options)
        except ValueError as exc:
            if on_error == "raise":
                raise
            return exc

    results: list[Warp | ValueError] = []
    with ThreadPoolExecutor(max_workers=int(workers)) as pool:
        iterator = pool.map(one, motions)
        if progress:
            from tqdm import tqdm

            iterator = tqdm(iterator, total=len(motions), unit="clip", desc="aligning")
        results.extend(iterator)
    return results
