"""Many takes, one timing: group-wise alignment to a template (no take is the reference).

align_group alternates, as fdasrsf's ``srsf_align`` does for functions: align every take to the
current template (align_many, on the library's runner), then make the template the mean of the
takes played on its timeline, each turned and shifted onto it on the floor (a 2-D Procrustes
fit), until the takes' spread around it changes by less than `convergence` between rounds. The
warps are then centred so that their mean is the identity: the template's timeline is the
group's mean timing. Relative warps between takes go through the template, so they are
transitive by construction.

The template is the mean of the aligned joint positions (the L2 mean of the aligned curves),
not the SRVT-space Karcher mean turned back into positions: measured alike on the known-warp
protocol and simpler to keep in joint space, where the takes are compared (docs/methods.md).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .batch import align_many
from .distribute import Clip, Runner, check_clip, load_clip, names_of
from .motion import Motion
from .rig import canonical_motion, pose_distance
from .warp import Warp, reparameterize

#: Largest relative change of the spread (the mean pose distance of the takes to the template)
#: between two rounds at which the iteration stops (fdasrsf stops at 1 % too).
CONVERGENCE = 0.01
ITERATIONS = 10


@dataclass
class GroupAlignment:
    """What align_group found.

    Attributes:
        template: the group's mean motion on its mean timing (Motion, `frames` frames), in the
            first take's place and facing.
        warps: warps[i] maps the template's frames to take i's (like align(template, take_i));
            their mean (in normalised time) is the identity. Each keeps the result of take i's
            last alignment to the template (warps[i].result: its energy, verdict, summary).
        names: each take's name (file stem, or "motions[i]").
        info: iterations, spread per iteration (mean pose distance of the takes to the template,
            in the takes' units), amplitude variance (mean squared pose distance after
            alignment), phase variance (mean squared distance of the warps from the identity, in
            normalised time), seconds, and the joints used.
    """

    template: Motion
    warps: list[Warp]
    names: list[str]
    info: dict[str, Any] = field(default_factory=dict)

    def frame_map(self, i: int, j: int, frames: np.ndarray | float) -> np.ndarray:
        """Take i's (fractional) frames mapped to take j's through the template: warps[j] of
        warps[i]'s inverse, both evaluated exactly as the piecewise-linear maps they are, so
        frame_map(j, k, frame_map(i, j, x)) equals frame_map(i, k, x) to rounding."""
        wi, wj = self.warps[i].samples, self.warps[j].samples
        grid = np.arange(wi.size, dtype=np.float64)
        s = np.interp(np.asarray(frames, dtype=np.float64), wi, grid)
        return np.interp(s, grid, wj)

    def warp(self, i: int, j: int) -> Warp:
        """The warp from take i's frames to take j's (like align(take_i, take_j)):
        warps[j] o warps[i]^-1, transitive by construction."""
        count = self.warps[i].target_frames
        return Warp(self.frame_map(i, j, np.arange(count)), self.warps[j].target_frames)


def _floor_fit(moving: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """`moving` (K, J, 3) turned about +Z and shifted on the floor onto `fixed` (least squares
    over every frame and joint)."""
    a, b = moving[..., :2].reshape(-1, 2), fixed[..., :2].reshape(-1, 2)
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    a0, b0 = a - ca, b - cb
    angle = np.arctan2(np.sum(a0[:, 0] * b0[:, 1] - a0[:, 1] * b0[:, 0]), np.sum(a0 * b0))
    c, s = np.cos(angle), np.sin(angle)
    out = moving.copy()
    xy = moving[..., :2] - ca
    out[..., 0] = c * xy[..., 0] - s * xy[..., 1] + cb[0]
    out[..., 1] = s * xy[..., 0] + c * xy[..., 1] + cb[1]
    return out


def _spread(like: Motion, positions: np.ndarray, template: np.ndarray) -> np.ndarray:
    """rig.pose_distance of each take's placed positions (T, K, J, 3) to the template (K, J,
    3), on `like`'s joints."""
    mean = like.with_positions(template)
    return np.array([pose_distance(like.with_positions(p), mean) for p in positions])


def _on_common_joints(takes: list[Motion], joints: Sequence[str] | None) -> list[Motion]:
    """The takes on the joints they all share: by name when every take has the first one's
    joints (align's own rule, resolved_match), else through the canonical body joints (several
    rigs); `joints` chooses among them."""
    from .align import resolved_match

    unnamed = any(not t.named for t in takes)
    if unnamed and len({t.joints for t in takes}) == 1 and joints is None:
        return takes
    by_names = all(resolved_match(takes[0], t, joints) == "names" for t in takes[1:])
    if not by_names:
        takes = [canonical_motion(t) for t in takes]
    shared = [n for n in takes[0].joint_names if all(n in t.joint_names for t in takes[1:])]
    if not shared:
        raise ValueError("align_group: the takes share no joint, by name or body joint")
    names = list(joints) if joints is not None else shared
    missing = [n for n in names if n not in shared]
    if missing:
        raise ValueError(f"align_group: joints not in every take: {', '.join(missing)}")
    return [t.select(names) for t in takes]


def _centred(warps: list[Warp], frames: int) -> tuple[list[Warp], np.ndarray]:
    """The warps composed with the inverse of their mean (normalised time), and where each
    new template frame falls on the old template's timeline. Each keeps its alignment's result
    (its energy and verdict against the template)."""
    grid = np.arange(frames, dtype=np.float64)
    mean = np.mean([w.samples / (w.target_frames - 1) for w in warps], axis=0) * (frames - 1)
    old = np.interp(grid, mean, grid)  # mean^-1 at each new frame
    centred = [
        Warp(np.interp(old, grid, w.samples), w.target_frames, energy=w.energy, result=w.result)
        for w in warps
    ]
    return centred, old


def align_group(
    motions: Sequence[Clip],
    method: str | None = None,
    template: int | Motion | None = None,
    iterations: int = ITERATIONS,
    convergence: float = CONVERGENCE,
    joints: Sequence[str] | None = None,
    *,
    names: Sequence[str] | None = None,
    runner: Runner = None,
    progress: bool = False,
    on_round: Callable[[int, float], bool | None] | None = None,
    **options: Any,
) -> GroupAlignment:
    """Aligns a group of takes to their common timing.

    Args:
        motions: the takes (Motions or BVH paths), at least two; of one rig (by joint name) or
            of several (through the canonical body joints).
        method: align()'s method (default srvt_r3, or ctw with performers="different").
        template: None (start from the take closest to the group's mean, on the median frame
            count), a take's index (start from it, on its frames) or a Motion (start from it).
        iterations: most rounds of align-all then average.
        convergence: stop when the spread changes by less than this fraction between rounds.
        joints: joints used (default: every joint all takes share).
        runner: what the alignments of a round run on, as for align_many (threads, an executor
            or a dask.distributed Client).
        progress: a progress bar per round.
        on_round: called after each round with its number and the spread; returning False
            stops after it (the last template kept: an animator's Esc).
        **options: align()'s options (performers="different" included).

    Returns:
        GroupAlignment: the template, the centred warps (template -> take), names and info.

    Raises:
        ValueError: fewer than two takes, no shared joint, bad options (named).
    """
    start = time.perf_counter()
    clips = [check_clip(m, f"motions[{i}]") for i, m in enumerate(motions)]
    if len(clips) < 2:
        raise ValueError(f"align_group needs at least two takes, got {len(clips)}")
    if not 1 <= int(iterations) <= 100:
        raise ValueError(f"iterations must be in 1..100, got {iterations}")
    if not (np.isfinite(convergence) and convergence > 0):
        raise ValueError(f"convergence must be > 0, got {convergence}")
    labels = names_of(clips, names)
    takes = _on_common_joints([load_clip(c) for c in clips], joints)
    if isinstance(template, Motion):
        current = _on_common_joints([takes[0], template], None)[1]
    elif template is not None:
        if not 0 <= int(template) < len(takes):
            raise ValueError(f"template index {template} is not one of the {len(takes)} takes")
        current = takes[int(template)]
    else:
        frames = int(np.median([t.frames for t in takes]))
        resampled = [t.resampled(frames) for t in takes]
        placed = np.array([_floor_fit(r.positions, resampled[0].positions) for r in resampled])
        mean = placed.mean(axis=0)
        current = resampled[int(np.argmin(_spread(resampled[0], placed, mean)))]
    frames = current.frames
    spreads: list[float] = []
    change = np.inf
    rounds = 0
    for _ in range(int(iterations)):
        rounds += 1
        warps = align_many(
            current, takes, method, None, runner=runner, progress=progress, **options
        )
        aligned = np.array(
            [
                _floor_fit(w.apply(t).positions, current.positions)
                for w, t in zip(warps, takes, strict=True)
            ]
        )
        mean = aligned.mean(axis=0)
        spreads.append(float(_spread(current, aligned, mean).mean()))
        if len(spreads) > 1:
            change = abs(spreads[-2] - spreads[-1]) / max(spreads[-2], 1e-12)
        warps, old = _centred(warps, frames)
        current = reparameterize(current.with_positions(mean), Warp(old, frames))
        if change < convergence:
            break
        if on_round is not None and on_round(rounds, spreads[-1]) is False:
            break
    # The last round's warps lead to the template before its last averaging: align once more
    # to the final template so that warps and template belong together.
    warps = align_many(current, takes, method, None, runner=runner, progress=progress, **options)
    warps, old = _centred(warps, frames)
    current = reparameterize(current, Warp(old, frames))
    aligned = np.array(
        [
            _floor_fit(w.apply(t).positions, current.positions)
            for w, t in zip(warps, takes, strict=True)
        ]
    )
    spread = _spread(current, aligned, current.positions)
    phase = float(
        np.mean([np.mean((w.samples / (w.target_frames - 1) - np.linspace(0, 1, frames)) ** 2)
                 for w in warps])
    )  # fmt: skip
    info = {
        "iterations": rounds,
        "converged": bool(change < convergence),
        "change": change,
        "spread": [*spreads, float(spread.mean())],
        "take_spread": spread.tolist(),
        "amplitude_variance": float(np.mean(spread**2)),
        "phase_variance": phase,
        "joints": list(takes[0].joint_names),
        "seconds": time.perf_counter() - start,
    }
    return GroupAlignment(current, list(warps), labels, info)
