"""Motions: joint positions over time, Z up, frame k at t = k / (K - 1)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .native import _native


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
    """

    def __init__(
        self,
        positions: np.ndarray | Sequence,
        joint_names: Sequence[str] | None = None,
        fps: float = 30.0,
        *,
        parents: Sequence[int] | None = None,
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
        _native.validate_motion(array, names, fps, "motion", 0, parents or [])
        self.positions: np.ndarray = array
        self.joint_names: list[str] = names
        self.fps: float = fps
        self.parents: list[int] | None = parents
        self.named: bool = joint_names is not None if _named is None else bool(_named)
        self._bvh = _bvh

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
        positions, names, parents = _native.select_joints(
            self.positions, self.joint_names, self.parents or [], index
        )
        return Motion(
            positions, names, self.fps, parents=parents if self.parents else None, _named=self.named
        )

    def with_positions(self, positions: np.ndarray) -> Motion:
        """A motion with the same joints, names, hierarchy and fps but other positions (any
        frame count)."""
        return Motion(
            positions, self.joint_names, self.fps, parents=self.parents, _named=self.named
        )

    def resampled(self, frames: int) -> Motion:
        """The same motion over the same time span on `frames` frames (linear interpolation)."""
        from .warp import Warp

        return Warp.linear(frames, self.frames).apply(self)

    def __repr__(self) -> str:
        return f"Motion(frames={self.frames}, joints={self.joints}, fps={self.fps:g})"


def pose_distance(
    a: Motion, b: Motion, joints: Sequence[str] | None = None, match: str = "auto"
) -> float:
    """Mean distance between the joints of two motions played frame by frame, after centring each
    frame on its joints' mean (so that where the performers stand does not count). Both must have
    as many frames.

    With ``match="names"`` (or "auto" when they share joint names) `joints` (default: the names
    both have) are matched by name. With "canonical" (or "auto" when they share none) both are
    mapped onto the canonical joints they both have and `b` is normalised onto `a` (proportions,
    place, heading) first, in `a`'s units; `joints` are then canonical names.
    """
    if a.frames != b.frames:
        raise ValueError(f"pose_distance needs as many frames, got {a.frames} and {b.frames}")
    if match not in ("auto", "names", "canonical"):
        raise ValueError(f"unknown match {match!r}; valid: auto, names, canonical")
    if (not a.named or not b.named) and joints is None and a.joints != b.joints:
        raise ValueError(
            f"pose_distance: the motions have {a.joints} and {b.joints} joints and do not both "
            "name them, so which joints correspond is unknown; give joint_names"
        )
    shared = [n for n in a.joint_names if n in b.joint_names]
    if match == "canonical" or (match == "auto" and not shared and joints is None):
        from .rig import canonical_motion, normalize

        a, b = canonical_motion(a), canonical_motion(b)
        shared = [n for n in a.joint_names if n in b.joint_names]
        if not shared:
            raise ValueError("pose_distance: the motions share no canonical joint")
        a, b = a.select(shared), b.select(shared)
        b, _ = normalize(b, a)
    names = list(joints) if joints is not None else shared
    if not names:
        raise ValueError("pose_distance: the motions share no joint names")
    pa = a.select(names).positions
    pb = b.select(names).positions
    pa = pa - pa.mean(axis=1, keepdims=True)
    pb = pb - pb.mean(axis=1, keepdims=True)
    return float(np.linalg.norm(pa - pb, axis=2).mean())
