"""The paper's consistency check (section 3.3): align(R, R o psi) should give psi^-1."""

from __future__ import annotations

import statistics
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .align import align
from .motion import Motion
from .warp import Warp, l1_error, random_warp, reparameterize


@dataclass
class ConsistencyRun:
    """One run of the check: frames, the seeded warp psi, the error and the time."""

    frames: int
    seed: int
    error: float  #: L1 error in % between align(R, R o psi) and psi^-1
    seconds: float  #: time of align() alone
    warp: Warp  #: what align returned
    truth: Warp  #: psi^-1


@dataclass
class ConsistencyResult:
    """Per-run errors and times of consistency_check()."""

    method: str
    options: dict[str, Any]
    runs: list[ConsistencyRun] = field(default_factory=list)

    @property
    def errors(self) -> list[float]:
        """L1 errors in %, one per run."""
        return [r.error for r in self.runs]

    @property
    def times(self) -> list[float]:
        """Seconds of align(), one per run."""
        return [r.seconds for r in self.runs]

    @property
    def mean_error(self) -> float:
        """Mean L1 error in % (the paper's Table 1 figure)."""
        return float(np.mean(self.errors))

    @property
    def median_time(self) -> float:
        """Median seconds of align()."""
        return float(statistics.median(self.times))

    def table(self) -> str:
        """Markdown table of the runs with their mean."""
        lines = ["| run | frames | seed | L1 error % | time ms |", "|---:|---:|---:|---:|---:|"]
        for n, r in enumerate(self.runs):
            lines.append(
                f"| {n + 1} | {r.frames} | {r.seed} | {r.error:.3f} | {1e3 * r.seconds:.2f} |"
            )
        lines.append(
            f"| mean | | | {self.mean_error:.3f} | {1e3 * self.median_time:.2f} (median) |"
        )
        return "\n".join(lines)


def consistency_frames(runs: int, frames: tuple[int, int]) -> list[int]:
    """Frame counts of the runs: evenly spread over [frames[0], frames[1]]."""
    lo, hi = int(frames[0]), int(frames[1])
    if runs < 1:
        raise ValueError("runs must be >= 1")
    if lo < 3 or hi < lo:
        raise ValueError(f"frames must be (lo, hi) with 3 <= lo <= hi, got {frames}")
    return [int(v) for v in np.rint(np.linspace(lo, hi, runs))]


def consistency_check(
    motion: Motion,
    method: str | None = None,
    runs: int = 7,
    frames: tuple[int, int] = (50, 185),
    seed: int = 0,
    strength: float = 0.5,
    transform: Callable[[Motion], Motion] | None = None,
    **options: Any,
) -> ConsistencyResult:
    """Runs the paper's consistency protocol on one motion.

    For run n: the motion is resampled to K_n frames (K spread over `frames`), giving the
    reference R; a seeded random warp psi (seed + n, `strength`) gives the target R o psi, also
    K_n frames; align(R, R o psi, method, **options) is compared with psi^-1 by the L1 error.
    `transform` changes the target further without changing its timing (e.g. rig.other_rig: the
    same motion on another rig), so the check measures alignment across that change.
    """
    result = ConsistencyResult(method=method or "srvt_r3", options=dict(options))
    for n, k in enumerate(consistency_frames(runs, frames)):
        reference = motion.resampled(k)
        psi = random_warp(k, k, strength=strength, seed=seed + n)
        target = reparameterize(reference, psi)
        if transform is not None:
            target = transform(target)
        warp = align(reference, target, method=method, **options)
        truth = psi.inverse()
        result.runs.append(
            ConsistencyRun(k, seed + n, l1_error(warp, truth), warp.result.seconds, warp, truth)
        )
    return result
