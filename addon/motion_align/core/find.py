"""find(): the segments of a long take that move like a reference (a move inside a capture day).

Each search is align() with free target ends (the DP may start and end anywhere in the take,
its energy normalised by the matched parts), so one search costs time linear in the take's length
for a fixed reference. k segments: the best one, then the best in what is left on either side of
it, and so on (non-overlapping). Long takes are searched coarse first by the core's
multiresolution strategy, as every alignment above `coarse_to_fine_cells` grid cells is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from .align import align
from .motion import Motion
from .warp import Warp


@dataclass
class Segment:
    """A match of the reference in a take: take frames start..end (inclusive), the normalised
    energy of the match (E / S in [0, 1]: 0 for identical features, lower is closer) and the
    warp from the reference frames to the segment's frames (counted from `start`)."""

    start: int
    end: int
    energy: float
    warp: Warp

    @property
    def frames(self) -> int:
        return self.end - self.start + 1


def _search(reference: Motion, take: Motion, first: int, last: int, **options: Any):
    """The best segment of take frames first..last, or None when too short."""
    piece = take.with_positions(take.positions[first : last + 1])
    warp = align(reference, piece, ends="free", **options)
    t0, t1 = warp.result.target_range
    return Segment(first + t0, first + t1, warp.result.normalized_energy, warp)


def _greedy(reference: Motion, take: Motion, k: int, shortest: int, **options: Any):
    """Up to k non-overlapping segments, best first: the best of each unsearched piece."""
    pieces = {(0, take.frames - 1): None}
    found: list[Segment] = []
    while len(found) < k:
        for piece, best in pieces.items():
            if best is None and piece[1] - piece[0] + 1 >= shortest:
                pieces[piece] = _search(reference, take, piece[0], piece[1], **options)
        scored = [(best.energy, piece) for piece, best in pieces.items() if best is not None]
        if not scored:
            break
        _, piece = min(scored)
        best = pieces.pop(piece)
        found.append(best)
        for part in ((piece[0], best.start - 1), (best.end + 1, piece[1])):
            if part[1] - part[0] + 1 >= shortest:
                pieces[part] = None
    return found


def find(
    reference: Motion,
    take: Motion,
    k: int = 1,
    method: str = "srvt_r3",
    joints: Sequence[str] | None = None,
    shortest: float = 0.5,
    **options: Any,
) -> list[Segment]:
    """The k segments of `take` that best match `reference`, best first, non-overlapping.

    Args:
        reference: the motion to look for.
        take: the long motion to search (same joints, or a rig align() maps).
        k: how many segments, >= 1 (fewer when the take has no room left for another).
        method: a method of align().
        shortest: a piece of the take shorter than this fraction of the reference is not
            searched, in (0, 1].
        **options: align()'s options (not ends); coarse_to_fine_cells decides where a search
            runs coarse first.

    Raises:
        ValueError: bad arguments or motions (the message names the problem).
    """
    if not isinstance(k, int) or isinstance(k, bool) or k < 1:
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    if not 0 < shortest <= 1:
        raise ValueError(f"shortest must be in (0, 1], got {shortest!r}")
    if "ends" in options or "reference_ends" in options:
        raise ValueError("find() frees the take's ends itself; do not pass ends")
    if not isinstance(reference, Motion) or not isinstance(take, Motion):
        raise ValueError("reference and take must be motion_align.Motion objects")
    opts = {"method": method, "joints": joints, **options}
    least = max(3, math.ceil(shortest * reference.frames))
    return _greedy(reference, take, k, least, **opts)
