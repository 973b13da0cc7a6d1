"""Sync points as evidence, not only as constraints: with two or more points the user is sure
of, the configurations a pair could be aligned with (methods and frames) are each solved through
the points and their warps averaged, each weighted by how well it predicts every point from the
others (leave-one-out). A convex combination of increasing warps through the points is itself
increasing and through the points (a soft point: within its tolerance), so the constraints
hold; the evidence only decides between the configurations.

Measured on the salsa two-performer protocol (docs/measurements.md, "Sync points").
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

#: The configurations weighed for performers="different" besides the preset's own (method,
#: frame, mirror): the elastic methods on the heights and in the body's frame.
DIFFERENT_PERFORMERS_CONFIGURATIONS: tuple[dict, ...] = (
    {"method": "srvt_r3", "frame": "height", "mirror": "auto"},
    {"method": "srvt_r3", "frame": "body", "mirror": "auto"},
    {"method": "gram", "frame": "height", "mirror": "auto"},
    {"method": "moving_frames", "frame": "body", "mirror": "auto"},
)

#: The weight of a configuration is 1 / (PLAY + its mean leave-one-out miss in target frames):
#: a frame's miss is within what a click can mean, so configurations that all predict the
#: points to within a frame weigh about alike.
PLAY_FRAMES = 1.0


def leave_one_out_miss(
    solve: Callable[[list], np.ndarray],
    points: Sequence[tuple[float, float, float]],
) -> float:
    """Mean distance (target frames) by which the warp solved through all points but one
    misses that one, beyond its tolerance; `solve(points)` gives a warp's samples."""
    misses = []
    for k, (ref, tgt, tol) in enumerate(points):
        samples = solve([p for i, p in enumerate(points) if i != k])
        at = float(np.interp(ref, np.arange(len(samples)), samples))
        misses.append(max(0.0, abs(at - tgt) - tol))
    return float(np.mean(misses))


def weighted_warp(
    solvers: Sequence[Callable[[list], np.ndarray]],
    points: Sequence[tuple[float, float, float]],
    first: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The evidence-weighted mean of the warps through `points` of each configuration
    (`solvers[c](points)` gives its samples; `first`, when given, is the first one's, already
    solved), and the weights (summing to 1)."""
    warps = [
        first if c == 0 and first is not None else solve(list(points))
        for c, solve in enumerate(solvers)
    ]
    misses = np.array([leave_one_out_miss(solve, points) for solve in solvers])
    weights = 1.0 / (PLAY_FRAMES + misses)
    weights /= weights.sum()
    return np.einsum("c,cn->n", weights, np.array(warps)), weights
