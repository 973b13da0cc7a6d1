"""Motions: joint positions over time, Z up, frame k at t = k / (K - 1).

The leaf of the core: it imports nothing of the package but the compiled module.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .native import _native


@dataclass(frozen=True)
class Event:
    """A labelled moment of a motion (a gait event of a C3D file): what happened ("Foot
    Strike", "Foot Off"), its context ("Left", "Right", "General") and the fractional frame, in
    the motion's own numbering (0 = its first frame)."""

    label: str
    context: str
    frame: float


class Motion:
    """A motion of N joints over K frames.

    Attributes:
        positions: float64 array of shape (K, N, 3), world coordinates, Z up.
        joint_names: N distinct names (generated as ``joint0`` ... when not given).
        named: whether the names were given (generated names say nothing about which joint is
            which: unnamed motions align joint by joint, and only with as many joints).
        fps: frames per second of the recording.
        parents: N parent indices (-1 for a root), or None when the hierarchy is unknown; lets
            map_joints read skeletons whose names say little.
        events: labelled moments (Event), in time order: a C3D file's gait events; else empty.
        notes: what reading the file changed (markers dropped, gaps filled), one line each.
    """

    def __init__(
        self,
        positions: np.ndarray | Sequence,
        joint_names: Sequence[str] | None = None,
        fps: float = 30.0,
        *,
        parents: Sequence[int] | None = None,
        events: Sequence[Event] = (),
        _bvh: object | None = None,
        _named: bool | None = None,
    ) -> None:
        try:
            array = np.array(positions, dtype=np.float64, copy=True, order="C")
        except (TypeError, ValueError) as exc:
            raise ValueError(f"positions must be numbers of shape (K, N, 3): {exc}") from None
        if array.ndim != 3 or array.shape[2] != 3:
            raise ValueError(f"positions must have shape (K, N, 3), got {array.shape}")
        if joint_names is None:
            names = [f"joint{j}" for j in range(array.shape[1])]
        else:
            if isinstance(joint_names, str):
                raise ValueError("joint_names must be a sequence of names, not one string")
            names = [str(n) for n in joint_names]
        try:
            fps = float(fps)
        except (TypeError, ValueError):
            raise ValueError(f"fps must be a number, got {fps!r}") from None
        if parents is not None:
            if isinstance(parents, (str, bytes)):
                raise ValueError("parents must be a sequence of joint indices")
            try:
                parents = [int(p) for p in parents]
            except (TypeError, ValueError):
                raise ValueError("parents must be a sequence of joint indices") from None
        self.positions: np.ndarray = array
        self.joint_names: list[str] = names
        self.fps: float = fps
        self.parents: list[int] | None = parents
        self.named: bool = joint_names is not None if _named is None else bool(_named)
        self.events: list[Event] = sorted(events, key=lambda e: e.frame)
        self.notes: list[str] = []
        self._bvh = _bvh
        _native.validate_motion(self.core(), "motion", 0)

    @classmethod
    def from_core(cls, core: object, *, named: bool = True, parents: bool = True) -> Motion:
        """A Motion from the compiled core's (``_native.Motion``); `parents` False drops a
        hierarchy the caller did not have."""
        return cls(
            core.positions,
            core.joint_names or None,
            core.fps,
            parents=core.parents if parents and core.parents else None,
            _named=named,
        )

    def core(self, names: bool | None = None) -> object:
        """The motion as the compiled core takes it (``_native.Motion``), built from the current
        attributes; with the joint names only when the motion names its joints (or `names`)."""
        use_names = self.named if names is None else names
        return _native.Motion(
            self.positions, self.joint_names if use_names else [], self.fps, self.parents or []
        )

    @property
    def native_names(self) -> list[str]:
        """The names the compiled core sees: none for an unnamed motion."""
        return self.joint_names if self.named else []

    @property
    def frames(self) -> int:
        """Number of frames K."""
        return int(self.positions.shape[0])

    @property
    def joints(self) -> int:
        """Number of joints N."""
        return int(self.positions.shape[1])

    @property
    def duration(self) -> float:
        """Duration in seconds, (K - 1) / fps."""
        return (self.frames - 1) / self.fps

    def index(self, name: str) -> int:
        """Index of a joint by name; ValueError listing the known names otherwise."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise ValueError(
                f"unknown joint name {name!r}; known: {', '.join(self.joint_names)}"
            ) from None

    def joint(self, name: str) -> np.ndarray:
        """Trajectory of one joint by name, shape (K, 3)."""
        return self.positions[:, self.index(name), :]

    def select(self, names: Sequence[str]) -> Motion:
        """The motion restricted to the named joints, in that order (each joint's parent becomes
        its nearest selected ancestor)."""
        index = [self.index(name) for name in names]
        selected = _native.select_joints(self.core(names=True), index)
        return Motion.from_core(selected, named=self.named, parents=self.parents is not None)

    def with_positions(self, positions: np.ndarray) -> Motion:
        """A motion with the same joints, names, hierarchy and fps but other positions (any
        frame count)."""
        return Motion(
            positions, self.joint_names, self.fps, parents=self.parents, _named=self.named
        )

    def resampled(self, frames: int) -> Motion:
        """The same motion over the same time span on `frames` frames (linear interpolation)."""
        linear = _native.Warp.linear(int(frames), self.frames)
        return self.with_positions(_native.reparameterize(self.core(), linear).positions)

    def __reduce__(self) -> tuple:
        """Pickles the positions, names, fps and hierarchy, nothing more (a Motion sent to a
        worker costs its array; the parsed BVH stays behind, so an unpickled motion cannot be
        written back retimed: read its file where it is needed)."""
        return (
            _restore_motion,
            (self.positions, self.joint_names, self.fps, self.parents, self.named, self.events),
        )

    def __repr__(self) -> str:
        return f"Motion(frames={self.frames}, joints={self.joints}, fps={self.fps:g})"


def _restore_motion(
    positions: np.ndarray,
    joint_names: list[str],
    fps: float,
    parents: list[int] | None,
    named: bool,
    events: list[Event] = (),
) -> Motion:
    """Motion.__reduce__'s inverse."""
    return Motion(positions, joint_names, fps, parents=parents, events=events, _named=named)
